"""Shared fixtures of the Python tests (run by CTest: tests/python/CMakeLists.txt sets
PYTHONPATH to the build's python/ folder and ALVINN_BINARY to its alvinn command)."""

import os
import subprocess

import pytest

import alvinn

# Short episodes keep the whole Python suite within about a minute and a half.
LENGTH_M = 60.0


def alvinn_binary():
    return os.environ["ALVINN_BINARY"]


def run_cli(*args, check=True):
    """Runs `alvinn ARGS...`; returns the CompletedProcess (text)."""
    p = subprocess.run([alvinn_binary(), *map(str, args)], capture_output=True, text=True,
                       env={**os.environ, "SUMO_HOME": "/usr/share/sumo"})
    if check and p.returncode != 0:
        raise AssertionError(f"alvinn {' '.join(map(str, args))} failed:\n{p.stderr}")
    return p


def cli_error(*args):
    """The message `alvinn ARGS...` prints after 'alvinn: error: ' (it must fail)."""
    p = run_cli(*args, check=False)
    assert p.returncode != 0, p.stdout
    lines = [l for l in p.stderr.splitlines() if l.startswith("alvinn: error: ")]
    assert lines, p.stderr
    return lines[-1][len("alvinn: error: "):]


@pytest.fixture(scope="session")
def expert_dataset(tmp_path_factory):
    """`alvinn collect` of three short expert episodes (seeds 3, 4, 5) on the default scenario
    (the trainer splits validation off by episode, so one would leave no training data)."""
    d = tmp_path_factory.mktemp("expert") / "data"
    run_cli("collect", "--policy", "expert", "--episodes", 3, "--seed", 3, "--length-m",
            LENGTH_M, "--out", d)
    return d


@pytest.fixture(scope="session")
def expert_episode_file(expert_dataset):
    """The episode of seed 3."""
    files = sorted(expert_dataset.glob("*.h5"))
    assert len(files) == 3
    return files[0]


@pytest.fixture(scope="session")
def small_model(expert_dataset, tmp_path_factory):
    """An ALVINN MLP trained by alvinn.train for two epochs on the expert episode."""
    out = tmp_path_factory.mktemp("model") / "mlp.alv"
    return alvinn.train([expert_dataset], arch="mlp", epochs=2, seed=1, out=out)
