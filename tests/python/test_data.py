"""read_episode, write_episode, Model.predict and train against the command line's files."""

import h5py
import numpy as np
import pytest

import alvinn
from conftest import LENGTH_M, cli_error, run_cli


def test_read_episode_matches_the_hdf5_file(expert_episode_file):
    e = alvinn.read_episode(expert_episode_file)
    with h5py.File(expert_episode_file, "r") as f:
        for name in ("frames", "time_s", "expert_curvature_per_m", "expert_bin",
                     "driver_curvature_per_m", "driver_is_expert", "pose_x_m", "pose_y_m",
                     "pose_heading_rad", "pose_speed_mps", "lateral_offset_m",
                     "heading_error_rad", "intervention", "commands"):
            assert np.array_equal(e[name], f[name][()]), name
            assert e[name].dtype == f[name].dtype, name
        assert e["attrs"]["seed"] == f.attrs["seed"]
        scenario = f.attrs["scenario"]
        assert e["attrs"]["scenario"] == (scenario.decode() if isinstance(scenario, bytes)
                                          else scenario) == "oval"
    assert e["frames"].shape[1:] == (30, 32, 1)


def test_expert_label_equals_the_command_lines_expert(expert_episode_file):
    # The same episode (scenario, seed, length) driven from Python with the expert's labels
    # gives the frames, labels and offsets that `alvinn collect --policy expert` recorded.
    e = alvinn.read_episode(expert_episode_file)
    with alvinn.Env(length_m=LENGTH_M) as env:
        obs, info = env.reset(seed=3)
        frames, labels, offsets = [], [], []
        while True:
            frames.append(obs)
            labels.append(info["expert_curvature_per_m"])
            offsets.append(info["lateral_offset_m"])
            obs, _, terminated, truncated, info = env.step(info["expert_curvature_per_m"])
            if terminated or truncated:
                break
    assert len(labels) == len(e["expert_curvature_per_m"])
    assert np.array_equal(np.array(labels), e["expert_curvature_per_m"])
    assert np.array_equal(np.array(offsets), e["lateral_offset_m"])
    assert np.array_equal(np.stack(frames), e["frames"][..., 0])


def test_model_predict_equals_alvinn_drive_decisions(small_model, tmp_path):
    # `alvinn collect --policy MODEL --beta 0` records each frame the network saw and its
    # output units (softmax); predict() on those frames gives them again, and driving the
    # Env with predict() reproduces the command line's closed loop step for step.
    data = tmp_path / "learner"
    run_cli("collect", "--policy", small_model, "--beta", 0, "--episodes", 1, "--seed", 4,
            "--length-m", LENGTH_M, "--out", data)
    e = alvinn.read_episode(sorted(data.glob("*.h5"))[0])
    model = alvinn.Model.load(small_model)
    assert model.input_shape == (30, 32, 1) and model.head == "bins"
    p = model.predict(e["frames"])
    assert p.outputs.shape == (len(e["frames"]), 30)
    np.testing.assert_allclose(p.probabilities, e["driver_output"], rtol=0, atol=1e-6)
    one = model.predict(e["frames"][0, :, :, 0])
    assert one.outputs.shape == (30,) and np.isscalar(float(one.curvature_per_m))
    with alvinn.Env(length_m=LENGTH_M, camera=small_model) as env:
        obs, info = env.reset(seed=4)
        frames = []
        while True:
            frames.append(obs)
            obs, _, terminated, truncated, info = env.step(model.predict(obs).curvature_per_m)
            if terminated or truncated:
                break
    assert np.array_equal(np.stack(frames), e["frames"][..., 0])
    with pytest.raises(alvinn.Error, match="takes frames of 30x32x1"):
        model.predict(np.zeros((2, 16, 16), np.uint8))
    with pytest.raises(alvinn.Error, match="no command input"):
        model.predict(e["frames"], commands=np.zeros(len(e["frames"])))


def test_a_command_model_hears_the_recorded_commands(expert_dataset, tmp_path):
    # An MLP with the route command (mlp:K=4) driving a junction network: predict() with the
    # episode's recorded commands gives the outputs `alvinn collect` recorded, step for step;
    # without commands it refuses, and the commands change the outputs.
    model_file = alvinn.train([expert_dataset], arch="mlp:K=4", epochs=1, seed=1,
                              out=tmp_path / "cmd.alv")
    model = alvinn.Model.load(model_file)
    assert model.command_categories == 4
    data = tmp_path / "grid"
    run_cli("collect", "--policy", model_file, "--beta", 0, "--episodes", 1, "--seed", 2,
            "--scenario", "grid:2", "--length-m", 400, "--out", data)
    e = alvinn.read_episode(sorted(data.glob("*.h5"))[0])
    assert e["commands"].dtype == np.uint8 and set(e["commands"]) - {0}, "no junction command"
    with pytest.raises(alvinn.Error, match="takes a route command per frame"):
        model.predict(e["frames"])
    with pytest.raises(alvinn.Error, match="integers in 0..5"):
        model.predict(e["frames"], commands=np.full(len(e["frames"]), 6))
    # A model of 4 categories hears follow-lane for the lane changes (4, 5), as it drove.
    np.testing.assert_array_equal(
        model.predict(e["frames"], commands=np.full(len(e["frames"]), 4)).outputs,
        model.predict(e["frames"], commands=np.zeros(len(e["frames"]), np.uint8)).outputs)
    p = model.predict(e["frames"], commands=e["commands"])
    np.testing.assert_allclose(p.probabilities, e["driver_output"], rtol=0, atol=1e-6)
    others = model.predict(e["frames"], commands=(e["commands"] + 1) % 4)
    assert np.abs(p.outputs - others.outputs).max() > 1e-4


def test_write_episode_then_train_reads_it(tmp_path, expert_episode_file):
    e = alvinn.read_episode(expert_episode_file)
    d = tmp_path / "from-numpy"
    f = alvinn.write_episode(d, e["frames"][..., 0], e["expert_curvature_per_m"], seed=3)
    back = alvinn.read_episode(f)
    assert np.array_equal(back["frames"], e["frames"])
    assert np.array_equal(back["expert_curvature_per_m"], e["expert_curvature_per_m"])
    assert np.array_equal(back["expert_bin"], e["expert_bin"])
    out = alvinn.train(d, arch="mlp", epochs=1, out=tmp_path / "m.alv")
    assert alvinn.Model.load(out).outputs == 30


def test_errors_carry_the_command_lines_messages(tmp_path):
    missing = tmp_path / "nothing"
    message = cli_error("train", "--data", missing, "--out", tmp_path / "x.alv")
    with pytest.raises(alvinn.Error) as e:
        alvinn.train([missing], arch="mlp", out=tmp_path / "x.alv", quiet=False)
    assert str(e.value) == message
    junk = tmp_path / "junk.alv"
    junk.write_bytes(b"not a model at all")
    with pytest.raises(alvinn.Error, match="junk.alv"):
        alvinn.Model.load(junk)
    with pytest.raises(alvinn.Error, match="junk.h5"):
        alvinn.read_episode(tmp_path / "junk.h5")
    with pytest.raises(alvinn.Error, match="--epochs"):
        alvinn.train([missing], arch="mlp", epochs=0, out=tmp_path / "y.alv")
    with pytest.raises(alvinn.Error, match="uint8"):
        alvinn.write_episode(tmp_path / "d", np.zeros((2, 30, 32)), np.zeros(2))
