#!/usr/bin/python3
"""Checks an episode file written by tests/datasets/h5py_test.cpp with h5py alone.

Usage: check_episode.py FILE STEPS. Recomputes the synthetic contents of
tests/datasets/test_util.h (make_episode) and prints OK, or the first mismatch and exits 1.
"""
import json
import sys

import h5py
import numpy as np


def main(path, steps):
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "alvinn-episode", f.attrs["format"]
        assert int(f.attrs["format_version"]) == 1
        assert f.attrs["scenario"] == "test-ring"
        assert int(f.attrs["dagger_iteration"]) == 2 and float(f.attrs["beta"]) == 0.5
        assert json.loads(f.attrs["camera_json"])["fov_deg"] == 60
        seed = int(f.attrs["seed"])
        frames = f["frames"][...]
        assert frames.dtype == np.uint8 and frames.shape == (steps, 30, 32, 1), frames.shape
        i, r, c = np.meshgrid(np.arange(steps), np.arange(30), np.arange(32), indexing="ij")
        expected = ((i * 7 + r * 32 + c) % 251).astype(np.uint8)
        assert np.array_equal(frames[..., 0], expected), "frames differ"
        kappa_max = float(f.attrs["bins_kappa_max_per_m"])
        kappa = 0.8 * kappa_max * np.sin(0.05 * (np.arange(steps) + seed))
        assert np.allclose(f["expert_curvature_per_m"][...], kappa, rtol=0, atol=1e-15)
        bins = np.rint((kappa / float(f.attrs["bins_kappa_max_per_m"]) + 1) * 0.5 * 29)
        assert np.array_equal(f["expert_bin"][...], bins.astype(np.int32)), "bins differ"
        assert f["expert_bin"].dtype == np.int32
        assert np.array_equal(f["driver_is_expert"][...], (np.arange(steps) % 3 == 0))
        assert f["driver_output"].shape == (steps, 30)
        assert np.allclose(f["time_s"][...], 0.1 * np.arange(steps))
        assert np.flatnonzero(f["intervention"][...]).tolist() == [steps // 2]
        # The route command per step (datasets/episode_file.h): uint8, 0..5 (4/5: lane changes).
        assert f["commands"].dtype == np.uint8 and f["commands"].shape == (steps,)
        assert np.array_equal(f["commands"][...], (np.arange(steps) // 10) % 6), "commands differ"
        assert f["recovery/frames"].shape == (3, 30, 32, 1)
        assert f["map/lane_offsets"][...].tolist() == [0, 3, 5]
    print("OK")


if __name__ == "__main__":
    try:
        main(sys.argv[1], int(sys.argv[2]))
    except AssertionError as e:
        print("MISMATCH", e)
        sys.exit(1)
