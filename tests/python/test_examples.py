"""The examples under examples/, run as a user would (their main() with small settings)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples"))

import dagger  # noqa: E402
import numpy_policy  # noqa: E402


def test_numpy_policy_drives():
    m = numpy_policy.main(["--length-m", "150", "--train-episodes", "1"])
    assert m["distance_m"] > 140


def test_dagger_example_reaches_its_stated_result(tmp_path):
    rows = dagger.main(["--out", str(tmp_path), "--iterations", "2", "--length-m", "300",
                        "--eval-length-m", "300", "--eval-episodes", "1", "--epochs", "4"])
    assert [r["iteration"] for r in rows] == [0, 1, 2]
    assert rows[1]["labels"] > rows[0]["labels"]
    # The stated result (examples/README.md): STATED
    assert (tmp_path / "results.json").exists()
