"""alvinn.Env and alvinn.VectorEnv: the Gymnasium API over episodes stepped in worker
processes (drive/episodes/episode_runner.h: begin, then sense -> act -> advance -> judge)."""

import json
import math
import struct

import numpy as np

from . import spaces
from ._protocol import Error, Worker


# The fixed part of an "obs" reply (tools/python/wire.h, struct ObservationRecord): distance,
# judged offset, expert label, lateral offset, heading error, time, speed, pose x/y/heading/
# speed; step; rows, cols, channels; extra JSON bytes; kind, intervention, collision,
# lane departure, route command.
_RECORD = struct.Struct("<11dq3iI5B3x")
_KIND_RESET, _KIND_STEP, _KIND_END = 0, 1, 2

# Route command codes (drive/world/route_commands.h, the episode files' `commands`).
COMMAND_FOLLOW_LANE, COMMAND_LEFT, COMMAND_RIGHT, COMMAND_STRAIGHT = 0, 1, 2, 3
COMMAND_CHANGE_LEFT, COMMAND_CHANGE_RIGHT = 4, 5
COMMAND_COUNT = 6


def _stack_obs(obs):
    """Stacks per-environment observations: arrays into one, dicts key by key."""
    if isinstance(obs[0], dict):
        return {k: np.stack([np.asarray(o[k]) for o in obs]) for k in obs[0]}
    return np.stack(obs)


class Env:
    """One driving episode at a time on a scenario, in its own worker process.

    scenario: a built-in name ("oval", the default; "NAME:lane=N") or a scenario TOML file;
    net: a SUMO .net.xml to drive instead (automatic route, `traffic` vehicles, 30 default);
    seed: the first episode's seed (each reset() without a seed takes the next one);
    camera: None (the default camera), a model file whose camera to use, or a dict of
      camera settings (height_m, pitch_down_deg, hfov_deg, forward_m, left_m, rows, cols,
      supersample, colour = "gray" | "rgb" | "blue");
    action: "curvature" (a Box of one float, [1/m], positive left) or "bins" (a Discrete
      over the default 30 steering bins, bin i at -kmax + i*2kmax/(N-1));
    length_m / length_s / traffic: override the scenario's episode length and traffic;
    render_mode: "rgb_array" to make render() return the video layout's frame;
    intervention_penalty: subtracted from the step's reward at an intervention;
    terminate_on_intervention: end the episode at the first intervention (the command line
      puts the car back on the lane and goes on, which is the default here too);
    observe_command: observations become a dict {"image": the frame, "command": the route
      command} (a Gymnasium Dict space of the Box and a Discrete(6)), for command-conditioned
      policies; off by default (the frame alone, as before).

    Observation: the camera frame, uint8, (rows, cols) for one channel else (rows, cols, C);
    with observe_command, {"image": frame, "command": int} where the route command is 0
    follow-lane, 1 turn left, 2 turn right, 3 straight (drive/world/route_commands.h: from
    40 m before a junction where the route has a choice until it is crossed), 4 change lane
    left, 5 change lane right (from 10 m before the route's lane change until it is done).
    Reward: the metres driven in the step, minus intervention_penalty at an intervention.
    info: expert_curvature_per_m (the expert's label for the observed state), expert_action
    (the same in the action space), lateral_offset_m, heading_error_rad, step, time_s,
    speed_mps, pose, command (the route command, always); after a step also intervention, collision, lane_departure; at the end
    "episode" (the episode's metrics as in stats.json, with end_reason).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario=None, net=None, seed=1, camera=None, *, action="curvature",
                 length_m=None, length_s=None, traffic=None, render_mode=None,
                 intervention_penalty=10.0, terminate_on_intervention=False,
                 observe_command=False):
        if action not in ("curvature", "bins"):
            raise Error(f"alvinn.Env: action must be 'curvature' or 'bins', not {action!r}")
        if render_mode not in (None, "rgb_array"):
            raise Error(f"alvinn.Env: render_mode must be None or 'rgb_array', not {render_mode!r}")
        self.render_mode = render_mode
        self._action_kind = action
        self._penalty = float(intervention_penalty)
        self._terminate_on_intervention = bool(terminate_on_intervention)
        self._observe_command = bool(observe_command)
        self._next_seed = int(seed)
        config = {"seed": int(seed), "render": render_mode == "rgb_array"}
        if scenario is not None:
            config["scenario"] = str(scenario)
        if net is not None:
            config["net"] = str(net)
        if camera is not None:
            config["camera"] = camera if isinstance(camera, dict) else str(camera)
        if length_m is not None:
            config["length_m"] = float(length_m)
        if length_s is not None:
            config["length_s"] = float(length_s)
        if traffic is not None:
            config["traffic"] = int(traffic)
        self._worker = Worker()
        try:
            d, _ = self._worker.request("env_open", config=config)
        except Exception:
            self._worker.close()
            self._worker = None
            raise
        self.scenario = d["scenario"]
        self.control_hz = d["control_hz"]
        rows, cols, channels = d["frame_shape"]
        self._frame_shape = (rows, cols) if channels == 1 else (rows, cols, channels)
        self.observation_space = spaces.box(0, 255, self._frame_shape, np.uint8)
        if self._observe_command:
            self.observation_space = spaces.dict_space(
                {"image": self.observation_space, "command": spaces.discrete(COMMAND_COUNT)})
        self._command = 0
        kmax = float(d["max_curvature_per_m"])
        self.bin_count = int(d["bins"]["count"])
        self.bin_kappa_max_per_m = float(d["bins"]["kappa_max_per_m"])
        if action == "bins":
            self.action_space = spaces.discrete(self.bin_count)
        else:
            self.action_space = spaces.box(-kmax, kmax, (1,), np.float32)
        self._obs = None
        self._running = False

    # -- the Gymnasium API -------------------------------------------------------------
    def reset(self, seed=None, options=None):
        """Starts an episode: (observation, info)."""
        self.send_reset(seed, options)
        return self.receive_reset()

    def step(self, action):
        """One control step: (observation, reward, terminated, truncated, info)."""
        self._check_step(action)
        try:
            text, payload = self._worker._w.step(self._curvature(action))
        except RuntimeError as e:
            raise Error(f"alvinn.Env worker: {e}") from None
        return self._step_result(text, payload)

    def render(self):
        """The video layout (camera, ALVINN's output display, map, HUD) as RGB uint8."""
        self._check_open()
        self._worker.send("render")
        h, payload = self._receive_raw(keep_running=True)
        return self._json_frame(h, payload)

    def close(self):
        """Ends the worker process (idempotent)."""
        if self._worker is not None:
            self._worker.close()
            self._worker = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    # -- conversions -------------------------------------------------------------------
    def bin_curvature(self, index):
        """[1/m] of steering bin `index` (0 = hardest right)."""
        n, k = self.bin_count, self.bin_kappa_max_per_m
        return -k + int(index) * 2.0 * k / (n - 1)

    def curvature_bin(self, curvature_per_m):
        """The steering bin nearest to `curvature_per_m` (clamped to the bins)."""
        n, k = self.bin_count, self.bin_kappa_max_per_m
        return int(np.clip(np.rint((curvature_per_m + k) * (n - 1) / (2.0 * k)), 0, n - 1))

    def _curvature(self, action):
        if self._action_kind == "bins":
            i = int(np.asarray(action).reshape(-1)[0])
            if not 0 <= i < self.bin_count:
                raise Error(f"alvinn.Env: bin action {i} outside 0..{self.bin_count - 1}")
            return self.bin_curvature(i)
        if type(action) is float:  # the common case, without numpy's conversions
            k = action
        else:
            k = float(np.asarray(action, dtype=np.float64).reshape(-1)[0])
        if not math.isfinite(k):
            raise Error(f"alvinn.Env: the curvature action is not finite ({k})")
        return k

    # -- split calls, so that a VectorEnv steps its workers at the same time ------------
    def _check_open(self):
        if self._worker is None:
            raise Error("alvinn.Env: the environment is closed")

    def send_reset(self, seed=None, options=None):
        del options  # no options yet (Gymnasium passes them through)
        self._check_open()
        if seed is None:
            seed = self._next_seed
        self._next_seed = int(seed) + 1
        self._worker.send("reset", seed=int(seed))

    def receive_reset(self):
        text, payload = self._receive_text()
        record = self._record(text, payload)
        self._obs = self._frame(record, payload)
        self._running = True
        self._command = record[20]
        return self._presented(), self._record_info(record, payload)

    def _check_step(self, action):
        del action
        self._check_open()
        if not self._running:
            raise Error("alvinn.Env: step() without a running episode: call reset() first")

    def send_step(self, action):
        self._check_step(action)
        try:
            self._worker._w.send_step(self._curvature(action))
        except RuntimeError as e:
            raise Error(f"alvinn.Env worker: {e}") from None

    def receive_step(self):
        return self._step_result(*self._receive_text())

    def _step_result(self, text, payload):
        record = self._record(text, payload)
        info = self._record_info(record, payload)
        done = record[16] == _KIND_END
        if not done:
            self._obs = self._frame(record, payload)
            self._command = record[20]
        intervention = bool(record[17])
        reward = record[0] - (self._penalty if intervention else 0.0)
        terminated = done and info["episode"].get("end_reason") == "route_end"
        truncated = done and not terminated
        if self._terminate_on_intervention and intervention and not done:
            terminated = True
        if terminated or truncated:
            self._running = False
        return self._presented(), reward, terminated, truncated, info

    def _receive_text(self):
        self._check_open()
        try:
            return self._worker._w.receive()
        except RuntimeError as e:
            raise Error(f"alvinn.Env worker: {e}") from None

    def _receive_raw(self, keep_running=False):
        """A JSON reply: (header, payload); raises the worker's error."""
        text, payload = self._receive_text()
        h = json.loads(text)
        self._raise_error(h, keep_running)
        return h, payload

    def _raise_error(self, h, keep_running=False):
        if "error" in h:
            if not keep_running:
                self._running = False
            raise Error(h["error"])

    def _record(self, text, payload):
        """The ObservationRecord of an "obs" reply, as a tuple; raises a JSON reply's error."""
        if text != "obs":
            self._raise_error(json.loads(text))
            raise Error(f"alvinn.Env worker: an unexpected reply {text[:80]!r}")
        return _RECORD.unpack_from(payload)

    def _frame(self, record, payload):
        rows, cols, channels = record[12], record[13], record[14]
        shape = (rows, cols) if channels == 1 else (rows, cols, channels)
        # A read-only view of the reply's bytes (immutable): callers get copies.
        return np.frombuffer(payload, dtype=np.uint8, count=rows * cols * channels,
                             offset=_RECORD.size).reshape(shape)

    @staticmethod
    def _json_frame(h, payload):
        """The image of a JSON reply (render): its shape in the header, its bytes the payload."""
        rows, cols, channels = h["frame_shape"]
        shape = (rows, cols) if channels == 1 else (rows, cols, channels)
        return np.frombuffer(payload, dtype=np.uint8).reshape(shape).copy()

    def _record_info(self, r, payload):
        """The info dict of a record (keys in the order the JSON replies had them)."""
        kind = r[16]
        if kind == _KIND_END:
            info = {"collision": bool(r[18]), "intervention": bool(r[17]),
                    "judged_lateral_offset_m": r[1], "lane_departure": bool(r[19])}
        else:
            k = r[2]
            info = {"expert_curvature_per_m": k, "heading_error_rad": r[4],
                    "lateral_offset_m": r[3],
                    "pose": {"heading_rad": r[9], "speed_mps": r[10], "x_m": r[7], "y_m": r[8]},
                    "speed_mps": r[6], "step": r[11], "time_s": r[5], "command": r[20]}
            if kind == _KIND_STEP:
                info["collision"] = bool(r[18])
                info["intervention"] = bool(r[17])
                info["judged_lateral_offset_m"] = r[1]
                info["lane_departure"] = bool(r[19])
            info["expert_action"] = (self.curvature_bin(k) if self._action_kind == "bins"
                                     else np.array([k], dtype=np.float32))
        if r[15]:
            at = _RECORD.size + r[12] * r[13] * r[14]
            info.update(json.loads(payload[at:at + r[15]]))
        return info

    def _presented(self):
        if self._observe_command:
            return {"image": self._obs.copy(), "command": self._command}
        return self._obs.copy()


class VectorEnv:
    """n Envs, each in its own worker process, stepped at the same time.

    reset(seed=None) -> (observations [n, ...], infos); step(actions [n] or [n, 1]) ->
    (observations, rewards [n], terminated [n], truncated [n], infos). Environment i's
    seed is seed + i. An environment whose episode ended is reset at once with its next
    seed (Gymnasium 0.29's autoreset): its observation is the new episode's first one and
    infos["final_observation"][i] / infos["final_info"][i] hold the last. infos holds an
    array per numeric key of the Envs' info dicts.
    """

    def __init__(self, n, seed=1, **env_kwargs):
        if int(n) < 1:
            raise Error(f"alvinn.VectorEnv: n must be at least 1, not {n}")
        self.num_envs = int(n)
        self.envs = []
        try:
            for i in range(self.num_envs):
                self.envs.append(Env(seed=int(seed) + i, **env_kwargs))
        except Exception:
            self.close()
            raise
        self._stride = self.num_envs
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space

    def reset(self, seed=None, options=None):
        for i, e in enumerate(self.envs):
            e.send_reset(None if seed is None else int(seed) + i, options)
        results = [e.receive_reset() for e in self.envs]
        return _stack_obs([r[0] for r in results]), self._stack_infos([r[1] for r in results])

    def step(self, actions):
        actions = np.asarray(actions)
        if len(actions) != self.num_envs:
            raise Error(f"alvinn.VectorEnv: {len(actions)} actions for {self.num_envs} envs")
        for e, a in zip(self.envs, actions):
            e.send_step(a)
        results = [e.receive_step() for e in self.envs]
        obs = [r[0] for r in results]
        infos = [r[4] for r in results]
        done = [r[2] or r[3] for r in results]
        final_obs = [None] * self.num_envs
        final_info = [None] * self.num_envs
        # Each environment's next seed skips the others', so that no two share a seed.
        for i, e in enumerate(self.envs):
            if done[i]:
                final_obs[i], final_info[i] = obs[i], infos[i]
                e._next_seed += self._stride - 1
                e.send_reset()
        for i, e in enumerate(self.envs):
            if done[i]:
                obs[i], infos[i] = e.receive_reset()
        out = self._stack_infos(infos)
        if any(done):
            out["final_observation"] = np.array(final_obs, dtype=object)
            out["final_info"] = np.array(final_info, dtype=object)
        return (_stack_obs(obs), np.array([r[1] for r in results]),
                np.array([r[2] for r in results]), np.array([r[3] for r in results]), out)

    @staticmethod
    def _stack_infos(infos):
        out = {}
        for k in infos[0]:
            if all(k in i and isinstance(i[k], (bool, int, float)) for i in infos):
                out[k] = np.array([i[k] for i in infos])
        return out

    def close(self):
        for e in self.envs:
            e.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
