"""alvinn.Env and alvinn.VectorEnv: the Gymnasium API round trip on real SUMO and OSMesa."""

import numpy as np
import pytest

import alvinn
from conftest import LENGTH_M, run_cli


def drive_expert(env, seed, steps=None):
    """Drives one episode with the expert's labels; returns (frames, infos, rewards, last)."""
    obs, info = env.reset(seed=seed)
    frames, infos, rewards = [obs], [info], []
    while steps is None or len(rewards) < steps:
        obs, reward, terminated, truncated, info = env.step(info["expert_curvature_per_m"])
        rewards.append(reward)
        infos.append(info)
        if terminated or truncated:
            return frames, infos, rewards, (terminated, truncated, info)
        frames.append(obs)
    return frames, infos, rewards, None


def test_version_is_the_command_lines():
    assert run_cli("--version").stdout.split()[1] == alvinn.__version__


def test_round_trip_reset_step_close():
    env = alvinn.Env(length_m=LENGTH_M)
    assert env.observation_space.shape == (30, 32)
    assert env.observation_space.dtype == np.uint8
    assert env.action_space.shape == (1,)
    assert float(env.action_space.high[0]) > 0.05
    obs, info = env.reset(seed=2)
    assert obs.shape == (30, 32) and obs.dtype == np.uint8
    assert obs.std() > 5, "the camera frame should show a road, not a flat image"
    for key in ("expert_curvature_per_m", "lateral_offset_m", "heading_error_rad", "pose"):
        assert key in info
    frames, infos, rewards, last = drive_expert(env, 2)
    assert last is not None
    terminated, truncated, final = last
    assert truncated and not terminated  # the episode's length ended it
    m = final["episode"]
    assert m["end_reason"] == "distance"
    assert m["distance_m"] == pytest.approx(LENGTH_M, abs=2.0)
    assert sum(rewards) == pytest.approx(m["distance_m"])  # no interventions: reward = metres
    assert m["interventions"] == 0
    assert all(not i.get("intervention", False) for i in infos)
    with pytest.raises(alvinn.Error, match="reset"):
        env.step(0.0)  # the episode is over
    env.close()
    env.close()  # idempotent
    with pytest.raises(alvinn.Error, match="closed"):
        env.reset()


def test_same_seed_same_episode_with_two_envs_at_once():
    a = alvinn.Env(length_m=LENGTH_M)
    b = alvinn.Env(length_m=LENGTH_M)
    try:
        oa, ia = a.reset(seed=5)
        ob, ib = b.reset(seed=5)
        # Stepped alternately: two SUMO simulations in two workers at the same time.
        for _ in range(40):
            assert np.array_equal(oa, ob)
            assert ia["expert_curvature_per_m"] == ib["expert_curvature_per_m"]
            assert ia["pose"] == ib["pose"]
            oa, ra, ta, tra, ia = a.step(ia["expert_curvature_per_m"] + 0.01)
            ob, rb, tb, trb, ib = b.step(ib["expert_curvature_per_m"] + 0.01)
            assert (ra, ta, tra) == (rb, tb, trb)
        # A reset with the same seed gives the same episode again.
        again, info = a.reset(seed=5)
        first, info_b = b.reset(seed=5)
        assert np.array_equal(again, first) and info == info_b
    finally:
        a.close()
        b.close()


def test_steering_off_the_road_is_an_intervention():
    with alvinn.Env(length_m=LENGTH_M, intervention_penalty=10.0) as env:
        env.reset(seed=1)
        hit = None
        for _ in range(200):
            _, reward, terminated, truncated, info = env.step(0.2)  # hard left, always
            if info.get("intervention"):
                hit = reward
                break
            assert not (terminated or truncated)
        assert hit is not None, "a car steering hard left must leave its lane"
        assert hit < 0  # metres driven minus the penalty


def test_bin_actions_and_render():
    with alvinn.Env(length_m=LENGTH_M, action="bins", render_mode="rgb_array") as env:
        assert env.action_space.n == 30
        assert env.bin_curvature(0) == pytest.approx(-env.bin_kappa_max_per_m)
        obs, info = env.reset(seed=1)
        assert isinstance(info["expert_action"], int)
        obs, _, _, _, info = env.step(info["expert_action"])
        frame = env.render()
        assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
        assert frame.shape[0] > 240 and frame.shape[1] > 256  # camera 8x plus display and map
        assert frame.std() > 10
        with pytest.raises(alvinn.Error, match="bin action"):
            env.step(30)


def test_vector_env_matches_single_envs_and_autoresets():
    with alvinn.VectorEnv(2, seed=7, length_m=30.0) as venv:
        obs, infos = venv.reset()
        assert obs.shape == (2, 30, 32)
        assert infos["expert_curvature_per_m"].shape == (2,)
        single = alvinn.Env(length_m=30.0)
        o1, i1 = single.reset(seed=8)
        assert np.array_equal(obs[1], o1)  # environment i runs seed 7 + i
        saw_reset = False
        for _ in range(200):
            actions = infos["expert_curvature_per_m"]
            obs, rewards, terminated, truncated, infos = venv.step(actions)
            assert rewards.shape == (2,)
            if np.any(terminated | truncated):
                assert "final_info" in infos
                done = np.flatnonzero(terminated | truncated)
                assert "episode" in infos["final_info"][done[0]]
                saw_reset = True
                break
            o1, _, _, _, i1 = single.step(i1["expert_curvature_per_m"])
            assert np.array_equal(obs[1], o1)
        single.close()
        assert saw_reset


def test_observe_command_gives_a_dict_of_image_and_command():
    with alvinn.Env(scenario="grid:2", seed=2, length_m=400, traffic=0,
                    observe_command=True) as env:
        assert set(env.observation_space.keys()) == {"image", "command"}
        obs, info = env.reset()
        commands = []
        while True:
            assert obs["image"].shape == (30, 32) and obs["image"].dtype == np.uint8
            assert obs["command"] == info["command"] and 0 <= obs["command"] < alvinn.COMMAND_COUNT
            commands.append(obs["command"])
            obs, _, terminated, truncated, info = env.step(info["expert_curvature_per_m"])
            if terminated or truncated:
                break
    assert set(commands) - {0}, "a junction route without a command"
    with alvinn.Env(length_m=50) as env:
        obs, info = env.reset(seed=1)
        assert isinstance(obs, np.ndarray) and info["command"] == 0


def test_bad_input_raises_with_the_command_lines_message():
    from conftest import cli_error
    message = cli_error("drive", "--scenario", "no-such-track", "--out", "/tmp/unused-py17")
    with pytest.raises(alvinn.Error) as e:
        alvinn.Env(scenario="no-such-track")
    assert str(e.value) == message
    with pytest.raises(alvinn.Error, match="unknown key 'zoom'"):
        alvinn.Env(camera={"zoom": 2})
    with pytest.raises(alvinn.Error, match="action"):
        alvinn.Env(action="throttle")


def test_a_dead_worker_is_an_error_that_says_why():
    import os
    import signal
    env = alvinn.Env(length_m=LENGTH_M)
    env.reset(seed=1)
    os.kill(env._worker.pid, signal.SIGKILL)
    with pytest.raises(alvinn.Error, match="killed by signal 9"):
        env.step(0.0)
    env.close()


def test_observed_route_commands_are_the_command_lines(tmp_path):
    # On a junction network, Env(observe_command=True) observes {"image", "command"}; the
    # commands heard along an expert episode are those `alvinn collect` recorded for the same
    # scenario and seed, info["command"] says the same, and some of them name a junction.
    data = tmp_path / "grid"
    run_cli("collect", "--policy", "expert", "--episodes", 1, "--seed", 2, "--scenario",
            "grid:2", "--length-m", 400, "--out", data)
    e = alvinn.read_episode(sorted(data.glob("*.h5"))[0])
    with alvinn.Env(scenario="grid:2", length_m=400, observe_command=True) as env:
        obs, info = env.reset(seed=2)
        commands, frames = [], []
        while True:
            assert set(obs) == {"image", "command"}
            assert obs["command"] == info["command"]
            commands.append(obs["command"])
            frames.append(obs["image"])
            obs, _, terminated, truncated, info = env.step(info["expert_curvature_per_m"])
            if terminated or truncated:
                break
    assert np.array_equal(np.array(commands, dtype=np.uint8), e["commands"])
    assert np.array_equal(np.stack(frames), e["frames"][..., 0])
    assert set(commands) - {alvinn.COMMAND_FOLLOW_LANE}, "no junction command on the route"
