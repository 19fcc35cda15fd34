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
    # The example's defaults (examples/dagger.py states what they gave: BC 22 interventions
    # in 0.6 km, DAgger iterations 1-3 none).
    rows = dagger.main(["--out", str(tmp_path)])
    assert [r["iteration"] for r in rows] == [0, 1, 2, 3]
    assert rows[1]["labels"] > rows[0]["labels"]
    bc, last = rows[0]["interventions"], rows[-1]["interventions"]
    assert bc >= 5, f"behaviour cloning should need interventions here, had {bc}"
    assert last <= bc / 3, f"DAgger's last iteration: {last} interventions vs BC's {bc}"
    assert (tmp_path / "results.json").exists()
