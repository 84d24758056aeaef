import pytest

import swarmik


def test_run_experiment_writes_tables_and_resumes(tmp_path):
    out = tmp_path / "adaptive"
    s = swarmik.run_experiment("adaptive", out, runs=1, iterations=20, robots=["articulated3"], plots=False)
    assert s["total"] > 0 and s["executed"] == s["total"] and s["remaining"] == 0
    tables = open(s["tables"]).read()
    assert "articulated3" in tables
    again = swarmik.run_experiment("adaptive", out, runs=1, iterations=20, robots=["articulated3"], plots=False)
    assert again["already_done"] == s["total"] and again["executed"] == 0


def test_run_experiment_rejects_unknown_names(tmp_path):
    with pytest.raises(swarmik.InvalidConfigError):
        swarmik.run_experiment("no-such-experiment", tmp_path)
    with pytest.raises(swarmik.InvalidRobotError):
        swarmik.run_experiment("adaptive", tmp_path, robots=["no_such_robot"])
