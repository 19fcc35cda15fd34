"""Episode files, models and training, run by the shared worker with the command line's code."""

import collections
import os
import tempfile

import numpy as np

from ._protocol import Error, shared_request

_COMMAND_COUNT = 6  # route command codes 0..5 (env.COMMAND_COUNT, drive/world/route_commands.h)

Prediction = collections.namedtuple("Prediction", ["outputs", "probabilities", "curvature_per_m"])
Prediction.__doc__ = """What Model.predict returns: the output units [N, units] (logits of the
bins head), their softmax for a bins head (what `alvinn drive` records as driver_output;
the outputs themselves for other heads) and the decoded curvature [N] in 1/m."""


def read_episode(path):
    """An episode file (HDF5, datasets/episode_file.h) as a dict of numpy arrays: frames
    [N, rows, cols, channels] uint8, time_s, expert_curvature_per_m, expert_bin,
    driver_curvature_per_m, driver_is_expert, driver_output (when recorded), pose_x_m,
    pose_y_m, pose_heading_rad, pose_speed_mps, lateral_offset_m, heading_error_rad,
    intervention, commands (uint8 route command per step: 0 follow-lane, 1 left, 2 right,
    3 straight, 4 change lane left, 5 change lane right; all 0 for files written before commands were recorded); and "attrs", a dict
    of the file's attributes. Raises alvinn.Error naming
    the file for a missing, foreign or corrupt file."""
    h, arrays = shared_request("read_episode", path=os.fspath(path))
    arrays["attrs"] = h["attrs"]
    return arrays


def write_episode(dataset_dir, frames, expert_curvature_per_m, *, driver_curvature_per_m=None,
                  driver_is_expert=None, lateral_offset_m=None, intervention=None,
                  scenario="python", seed=0, dagger_iteration=0, beta=1.0,
                  control_rate_hz=10.0):
    """Appends one episode to a dataset folder (made if missing; manifest.json updated) that
    `alvinn train --data` and alvinn.train read. frames: [N, rows, cols] or [N, rows, cols, C]
    uint8; expert_curvature_per_m: the labels [N] in 1/m. The driver's curvature defaults to
    the labels, who drove to the expert, offsets to 0, interventions to none. Returns the
    episode file's path. Raises alvinn.Error (the folder and the problem) on bad input."""
    frames = np.asarray(frames)
    if frames.dtype != np.uint8:
        raise Error(f"{dataset_dir}: frames must be uint8, not {frames.dtype}")
    if frames.ndim == 3:
        frames = frames[..., None]
    if frames.ndim != 4:
        raise Error(f"{dataset_dir}: frames must be [N, rows, cols] or [N, rows, cols, C], "
                    f"not of shape {frames.shape}")
    n = frames.shape[0]

    def column(values, default, dtype, name):
        a = np.full(n, default, dtype=dtype) if values is None else np.asarray(values, dtype=dtype)
        if a.shape != (n,):
            raise Error(f"{dataset_dir}: {name} has shape {a.shape}, the frames need ({n},)")
        return a

    expert = column(expert_curvature_per_m, 0.0, np.float64, "expert_curvature_per_m")
    arrays = {
        "frames": frames,
        "expert_curvature_per_m": expert,
        "driver_curvature_per_m": expert if driver_curvature_per_m is None else column(
            driver_curvature_per_m, 0.0, np.float64, "driver_curvature_per_m"),
        "driver_is_expert": column(driver_is_expert, 1, np.uint8, "driver_is_expert"),
        "lateral_offset_m": column(lateral_offset_m, 0.0, np.float64, "lateral_offset_m"),
        "intervention": column(intervention, 0, np.uint8, "intervention"),
    }
    h, _ = shared_request("write_episode", arrays, dir=os.fspath(dataset_dir), steps=int(n),
                          rows=int(frames.shape[1]), cols=int(frames.shape[2]),
                          channels=int(frames.shape[3]), scenario=str(scenario), seed=int(seed),
                          dagger_iteration=int(dagger_iteration), beta=float(beta),
                          control_rate_hz=float(control_rate_hz))
    return h["file"]


class Model:
    """A model file (.alv) loaded in the shared worker; predict() runs its forward."""

    def __init__(self, _header, path):
        self._id = _header["id"]
        self.path = os.fspath(path)
        self.architecture = _header["architecture"]
        self.head = _header["head"]
        self.bins = _header["bins"]
        rows, cols, channels = _header["input_shape"]
        self.input_shape = (rows, cols, channels)
        self.outputs = _header["outputs"]
        # Route-command categories of the model's command input (0: it has none).
        self.command_categories = int(_header.get("command_categories", 0))

    @classmethod
    def load(cls, path):
        """Loads and checks `path`; raises alvinn.Error naming the file when it is bad."""
        h, _ = shared_request("load_model", path=os.fspath(path))
        return cls(h, path)

    def predict(self, frames, commands=None):
        """Prediction(outputs, probabilities, curvature_per_m) for frames [N, rows, cols]
        (or [N, rows, cols, C], or one frame [rows, cols]) uint8, computed as `alvinn drive`
        computes a step. commands: the route command of each frame (N ints, or one int for
        one frame: 0 follow-lane, 1 left, 2 right, 3 straight, 4 change lane left, 5 change lane
        right; a model of 4 categories hears 0 for 4 and 5, as in `alvinn drive`), required by a
        model with a command input (command_categories > 0) and refused by one without."""
        rows, cols, channels = self.input_shape
        frames = np.asarray(frames)
        single = frames.ndim == 2 or frames.shape == (rows, cols, channels)
        if single:
            frames = frames[None]
        if frames.ndim == 3:
            frames = frames[..., None]
        if frames.dtype != np.uint8:
            raise Error(f"{self.path}: frames must be uint8, not {frames.dtype}")
        if frames.ndim != 4 or frames.shape[1:] != (rows, cols, channels):
            raise Error(f"{self.path}: the model takes frames of {rows}x{cols}x{channels}, "
                        f"not an array of shape {frames.shape}")
        arrays = {"frames": frames}
        if self.command_categories == 0:
            if commands is not None:
                raise Error(f"{self.path}: this model has no command input "
                            "(commands must be None)")
        else:
            if commands is None:
                raise Error(f"{self.path}: this model takes a route command per frame "
                            "(commands=, 0..5: 0 follow-lane, 1 left, 2 right, 3 straight, "
                            "4/5 change lane left/right)")
            c = np.asarray(commands).reshape(-1)
            if c.shape != (frames.shape[0],):
                raise Error(f"{self.path}: {c.size} commands for {frames.shape[0]} frames")
            if c.dtype.kind not in "iu" or np.any(c < 0) or np.any(c >= _COMMAND_COUNT):
                raise Error(f"{self.path}: commands must be integers in "
                            f"0..{_COMMAND_COUNT - 1}, not {c!r}")
            # As `alvinn drive` does: a model of 4 categories (made before the lane-change
            # commands) hears follow-lane for 4 and 5.
            c = np.where(c < self.command_categories, c, 0)
            arrays["commands"] = c.astype(np.uint8)
        _, a = shared_request("predict", arrays, id=self._id, n=int(frames.shape[0]))
        p = Prediction(a["outputs"], a["probabilities"], a["curvature_per_m"])
        return Prediction(*(x[0] for x in p)) if single else p


def train(data_dirs, arch="cnn", out=None, *, epochs=None, seed=None, quiet=True, **options):
    """Trains a model with `alvinn train`'s own code: --data DATA_DIRS... --model ARCH --out
    OUT, plus every other option of `alvinn train --help` as a keyword (lr=1e-3 for --lr,
    val_fraction=0.1 for --val-fraction, recovery=True for the flag --recovery).
    arch: mlp | mlp:H=8 | cnn | an architecture text | FILE.alv (warm start). out: the
    model file to write (default: a new temporary folder's model.alv). Returns its path.
    Raises alvinn.Error with the command line's message."""
    if isinstance(data_dirs, (str, os.PathLike)):
        data_dirs = [data_dirs]
    if out is None:
        out = os.path.join(tempfile.mkdtemp(prefix="alvinn-train-"), "model.alv")
    args = ["--data", *[os.fspath(d) for d in data_dirs], "--model", str(arch),
            "--out", os.fspath(out)]
    if epochs is not None:
        args += ["--epochs", str(int(epochs))]
    if seed is not None:
        args += ["--seed", str(int(seed))]
    if quiet:
        args.append("--quiet")
    for key, value in options.items():
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif value is not False and value is not None:
            args += [flag, str(value)]
    shared_request("train", args=args)
    return os.fspath(out)
