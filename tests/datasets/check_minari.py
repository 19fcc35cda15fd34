#!/usr/bin/python3
"""Checks a Minari export (alvinn dataset export) against its source episodes, with h5py alone.

Usage: check_minari.py OUT ACTIONS SOURCE_DIR [SOURCE_DIR ...]. ACTIONS is driver or expert.
Reads OUT/data/metadata.json and OUT/data/main_data.hdf5, and every episode file the source
manifests count (in order), and compares field by field. Prints OK, or the first mismatch
and exits 1.
"""
import json
import os
import sys

import h5py
import numpy as np


def source_episodes(dirs):
    for d in dirs:
        with open(os.path.join(d, "manifest.json")) as f:
            for entry in json.load(f)["episodes"]:
                yield os.path.join(d, entry["file"])


def check(out, actions, dirs):
    with open(os.path.join(out, "data", "metadata.json")) as f:
        meta = json.load(f)
    assert meta["data_format"] == "hdf5", meta["data_format"]
    assert meta["actions"] == actions, meta["actions"]
    obs_space = json.loads(meta["observation_space"])
    act_space = json.loads(meta["action_space"])
    assert obs_space["type"] == "Box" and obs_space["dtype"] == "uint8", obs_space
    assert act_space["type"] == "Box" and act_space["shape"] == [1], act_space
    assert np.array(obs_space["low"]).shape == tuple(obs_space["shape"])
    exported = 0
    steps = 0
    with h5py.File(os.path.join(out, "data", "main_data.hdf5"), "r") as m:
        for path in source_episodes(dirs):
            with h5py.File(path, "r") as src:
                n = src["time_s"].shape[0]
                if n < 2:
                    continue
                g = m["episode_%d" % exported]
                t = n - 1
                assert int(g.attrs["id"]) == exported
                assert int(g.attrs["total_steps"]) == t, (g.attrs["total_steps"], t)
                assert int(g.attrs["seed"]) == int(src.attrs["seed"])
                assert g.attrs["scenario"] == src.attrs["scenario"]
                assert g.attrs["source"] == path, (g.attrs["source"], path)
                obs = g["observations"][...]
                frames = src["frames"][...]
                if frames.shape[3] == 1:
                    frames = frames[..., 0]
                assert obs.dtype == np.uint8 and obs.shape == frames.shape, obs.shape
                assert tuple(obs_space["shape"]) == obs.shape[1:]
                assert np.array_equal(obs, frames), "observations differ from frames"
                key = "expert_curvature_per_m" if actions == "expert" else "driver_curvature_per_m"
                act = g["actions"][...]
                assert act.shape == (t, 1), act.shape
                assert np.array_equal(act[:, 0], src[key][:t]), "actions differ"
                rate = float(src.attrs["control_rate_hz"])
                assert np.allclose(g["rewards"][...], src["pose_speed_mps"][:t] / rate,
                                   rtol=0, atol=1e-12), "rewards differ"
                term, trunc = g["terminations"][...], g["truncations"][...]
                assert term.dtype == np.bool_ and trunc.dtype == np.bool_, (term.dtype, trunc.dtype)
                assert not term.any() and trunc[-1] and not trunc[:-1].any()
                infos = g["infos"]
                for name, src_name in [
                        ("expert_curvature_per_m", None), ("expert_bin", None),
                        ("driver_curvature_per_m", None), ("driver_is_expert", None),
                        ("intervention", None), ("lateral_offset_m", None),
                        ("heading_error_rad", None), ("pose_x_m", None), ("pose_y_m", None),
                        ("pose_heading_rad", None), ("pose_speed_mps", None), ("time_s", None)]:
                    a, b = infos[name][...], src[src_name or name][...]
                    assert a.shape == (n,) and np.array_equal(a, b), "infos/" + name + " differs"
                # Route commands; an episode recorded without them exports follow-lane (0).
                want = src["commands"][...] if "commands" in src else np.zeros(n, np.uint8)
                assert infos["commands"].dtype == np.uint8
                assert np.array_equal(infos["commands"][...], want), "infos/commands differs"
                exported += 1
                steps += t
        assert len(m.keys()) == exported, (len(m.keys()), exported)
    assert meta["total_episodes"] == exported and meta["total_steps"] == steps, meta
    print("OK")


if __name__ == "__main__":
    try:
        check(sys.argv[1], sys.argv[2], sys.argv[3:])
    except AssertionError as e:
        print("MISMATCH", e)
        sys.exit(1)
