"""tubewalk.mission / montecarlo / study: the missions library the CLI runs, the same numbers as
the CLI's summary.json, log.csv, montecarlo.json/csv and horizon/study CSVs (docs/python.md)."""
import json

import numpy as np
import pytest

import tubewalk
from conftest import example, run_cli

MISSION = example("missions", "crazyflie_forward.yaml")


def without_times(x):
    """A summary without wall times and output paths (they differ between two runs)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items()
                if k not in ("seconds", "flight_seconds", "solve_us_median", "solve_us_max", "origin")}
    return x


@pytest.fixture(scope="module")
def cli_mission(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_mission")
    run_cli("mission", MISSION, "--out", out, "--no-sets", "--extra-samples", "5", "--no-plots", "--quiet")
    return out


def test_mission_equals_cli_summary_and_log(cli_mission, tmp_path):
    lines = []
    r = tubewalk.mission(MISSION, out=tmp_path / "py", no_sets=True, extra_samples=5, progress=lines.append)
    assert r["exit_code"] == 0, r["stderr"]
    with open(cli_mission / "summary.json") as f:
        cli = json.load(f)
    s = r["summary"]
    assert without_times(s) == without_times(cli)
    assert s["certified"] is False and s["state_constraint_violations"] == 0
    cols = tubewalk.read_csv(cli_mission / "log.csv")
    cli_log = tubewalk.log_arrays(cols, r["log"]["state_names"], r["log"]["input_names"])
    for key in ("t", "x", "x_ref", "u", "u_ref", "node"):
        assert np.array_equal(r["log"][key], cli_log[key]), key
    assert r["log"]["x"].shape == (s["samples"], 6)
    assert s["max_abs_error"]["z"] == np.max(np.abs(r["log"]["x"][:, 1] - r["log"]["x_ref"][:, 1]))
    assert r["reference"].to_csv() == open(cli_mission / "reference.csv").read()
    assert r["design"].to_dict()["nodes"] == json.load(open(cli_mission / "design.json"))["nodes"]
    assert "# Mission report" in r["report"] and r["out"] == str(tmp_path / "py")
    assert any(line.startswith("[") and "plan" in line for line in lines) and r["stderr"] == ""
    assert "certified no" in r["stdout"]


def test_mission_in_a_temporary_directory_reusing_a_design(cli_mission):
    d = tubewalk.load_design(cli_mission / "design.json")
    r = tubewalk.mission(MISSION, design=d, no_sets=True, extra_samples=5)
    assert r["exit_code"] == 0 and r["out"] is None and "reused" in r["summary"]["design"]["origin"]
    with pytest.raises(tubewalk.InputError) as e:
        tubewalk.mission(example("missions", "obstacle.yaml"), design=d, no_sets=True)
    assert e.value.field == "--design" and "problem hash" in e.value.rule


def test_montecarlo_equals_cli(cli_mission, tmp_path):
    args = ("--runs", "2", "--seed", "4", "--extra-samples", "5", "--no-plots", "--quiet",
            "--design", cli_mission / "design.json", "--threads", "1")
    run_cli("montecarlo", MISSION, "--out", tmp_path / "cli", "--no-sets", *args)
    steps = []
    r = tubewalk.montecarlo(MISSION, runs=2, seed=4, extra_samples=5, threads=1, no_sets=True,
                            design=cli_mission / "design.json", out=tmp_path / "py", progress=steps.append)
    assert r["exit_code"] == 0
    cli = json.load(open(tmp_path / "cli" / "montecarlo.json"))
    assert without_times(r["summary"]) == without_times(cli)
    cli_runs = tubewalk.read_csv(tmp_path / "cli" / "montecarlo.csv")
    assert r["runs"].keys() == cli_runs.keys() and len(r["runs"]["run"]) == 2
    for k, v in cli_runs.items():
        assert np.array_equal(r["runs"][k], v), k
    assert any("flights" in s for s in steps)


def test_horizon_study_equals_cli(tmp_path):
    path = example("studies", "horizon.yaml")
    run_cli("study", path, "--out", tmp_path / "cli", "--quick", "--quiet", "--no-sets")
    r = tubewalk.study(path, out=tmp_path / "py", quick=True, no_sets=True)
    assert r["kind"] == "horizon" and r["exit_code"] == 0
    cli = tubewalk.read_csv(tmp_path / "cli" / "horizon.csv")
    assert r["table"].keys() == cli.keys()
    for k, v in cli.items():
        assert np.array_equal(r["table"][k], v), k
    assert "Without tube sets" in r["report"]


def test_feasibility_study_equals_cli(tmp_path):
    # cells_vs_pitch_error.yaml on one grid point (the example's quick mode takes ~50 s).
    path = tmp_path / "study.yaml"
    path.write_text(f"""title: one point of cells_vs_pitch_error
problem: {example("studies", "forward_sector.yaml")}
grid:
  - {{parameter: partition.cells, values: [1, 2]}}
bisection:
  parameters: [bounds.jacobian_ranges.v_f, bounds.jacobian_ranges.v_u]
  lower: 0.0
  upper: 10.0
  tolerance: 5.0
sample_check: 0
""")
    run_cli("study", path, "--out", tmp_path / "cli", "--quiet")
    r = tubewalk.study(path, out=tmp_path / "py")
    assert r["kind"] == "feasibility" and r["exit_code"] == 0
    cli = tubewalk.read_csv(tmp_path / "cli" / "study.csv")
    drop = {k for k in cli if "second" in k or k.endswith("_s")}
    for k, v in cli.items():
        if k not in drop:
            assert np.array_equal(r["table"][k], v), k
    with pytest.raises(tubewalk.InputError):
        tubewalk.study(path, no_sets=True)


def test_envelope_study_equals_cli(tmp_path):
    # The tiny pendulum envelope (tests/design/data/envelope_tiny.yaml, about 3 s).
    import os
    path = os.path.join(os.path.dirname(__file__), "..", "design", "data", "envelope_tiny.yaml")
    run_cli("study", path, "--out", tmp_path / "cli", "--quiet")
    r = tubewalk.study(path, out=tmp_path / "py")
    assert r["kind"] == "envelope" and r["exit_code"] == 0
    with open(tmp_path / "cli" / "envelope.csv") as f:
        cli_text = f.read()
    with open(tmp_path / "py" / "envelope.csv") as f:
        assert f.read() == cli_text  # results only: the same bytes
    assert "certified" in r["table"] and len(r["table"]["search"]) > 0
    assert "## Envelope" in r["report"]
