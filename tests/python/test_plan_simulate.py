"""tubewalk.plan / Reference / load_reference, simulate, TubeMpc and Plant against the CLI's
REF.csv and log.csv for the same inputs (docs/python.md)."""
import numpy as np
import pytest

import tubewalk
from conftest import example, run_cli

MISSION = example("missions", "crazyflie_forward.yaml")
TUBE = example("problems", "crazyflie_forward_tube.yaml")


@pytest.fixture(scope="module")
def cli_files(tmp_path_factory):
    """DESIGN.json and REF.csv of the paper's mission written by the CLI."""
    d = tmp_path_factory.mktemp("cli")
    run_cli("design", TUBE, "-o", d / "design.json")
    run_cli("plan", MISSION, "-o", d / "ref.csv")
    return d


def test_plan_equals_cli_reference_csv(cli_files):
    ref = tubewalk.plan(MISSION)
    with open(cli_files / "ref.csv") as f:
        cli_text = f.read()
    assert ref.to_csv() == cli_text  # the same digits, column for column
    cols = tubewalk.read_csv(cli_files / "ref.csv")
    assert np.array_equal(ref.t, cols["t"])
    assert ref.x_ref.shape == (len(ref), 6) and ref.u_ref.shape == (len(ref), 2)
    for j, s in enumerate(ref.state_names):
        assert np.array_equal(ref.x_ref[:, j], cols["x_ref_" + s])
    for j, s in enumerate(ref.input_names):
        assert np.array_equal(ref.u_ref[:, j], cols["u_ref_" + s])
    assert np.array_equal(ref.node, cols["node"].astype(int)) and ref.node.dtype.kind == "i"
    assert ref.status == "ok" and ref.max_dynamics_residual < 1e-6
    loaded = tubewalk.load_reference(cli_files / "ref.csv")
    assert loaded.to_csv() == cli_text and loaded.status == "loaded"
    assert ref.to_dict()["x_ref"].shape == ref.x_ref.shape


def test_plan_with_a_design_plans_on_its_nodes(cli_files):
    d = tubewalk.load_design(cli_files / "design.json")
    ref = tubewalk.plan(MISSION, design=d)
    assert set(ref.node.tolist()) <= set(d.nodes) and ref.certified_cells == d.nodes


def test_plan_error_for_an_unreachable_goal():
    path = example("..", "tests", "planning", "data", "goal_in_obstacle.yaml")
    run_cli("plan", path, "-o", "/dev/null", expect=3)
    with pytest.raises(tubewalk.PlanError) as e:
        tubewalk.plan(path)
    assert e.value.status in str(e.value) and e.value.status != "ok" and isinstance(e.value, RuntimeError)


def test_simulate_equals_cli_log_csv(cli_files, tmp_path):
    log_path = tmp_path / "log.csv"
    run_cli("simulate", TUBE, "--design", cli_files / "design.json", "--reference", cli_files / "ref.csv",
            "-o", log_path, "--disturbance", "uniform", "--seed", "3", "--offset", "z=0.02", "--extra-samples", "10")
    r = tubewalk.simulate(TUBE, cli_files / "design.json", cli_files / "ref.csv", disturbance="uniform", seed=3,
                          offset={"z": 0.02}, extra_samples=10)
    cols = tubewalk.read_csv(log_path)
    cli = tubewalk.log_arrays(cols, r["state_names"], r["input_names"])
    for key in ("t", "x", "x_ref", "u", "u_ref"):
        assert np.array_equal(r[key], cli[key]), key
    assert np.array_equal(r["node"], cli["node"]) and np.array_equal(r["iterations"], cli["iterations"])
    assert r["status"] == cli["status"] and r["qp_status"] == cli["qp_status"]
    assert r["x"].shape == (len(r["t"]), 6) and r["summary"]["samples"] == len(r["t"])
    # The csv text equals the file in every column but the wall-clock solve time.
    def strip(text):
        rows = [line.split(",") for line in text.splitlines()]
        drop = rows[0].index("solve_time")
        return [row[:drop] + row[drop + 1:] for row in rows]

    with open(log_path) as f:
        assert strip(r["csv"]) == strip(f.read())
    assert abs(r["x"][0, 1] - r["x_ref"][0, 1] - 0.02) < 1e-12


def test_tube_mpc_and_plant_loop_in_python_equals_simulate(cli_files):
    design = tubewalk.load_design(cli_files / "design.json")
    ref = tubewalk.load_reference(cli_files / "ref.csv")
    problem = tubewalk.load_problem(TUBE)
    sim = tubewalk.simulate(problem, design, ref, disturbance="vertex", seed=5)
    mpc = tubewalk.TubeMpc(design, ref, problem)
    plant = tubewalk.Plant(problem, design, disturbance="vertex", seed=5)
    assert mpc.length == len(ref) and mpc.horizon == design.to_dict()["mpc"]["horizon"]
    x = mpc.x_ref(0).copy()
    for k in range(len(sim["t"])):
        assert np.array_equal(x, sim["x"][k]), k
        u, info = mpc.step(k, x)
        assert info["status"] == sim["status"][k] and info["node"] == sim["node"][k] == mpc.node(k)
        x, u_applied, _ = plant.step(x, u)
        assert np.array_equal(u_applied, sim["u"][k]), k
    assert info["status"] in ("optimal", "suboptimal") and "x_nominal" in info
    with pytest.raises(tubewalk.InputError):
        mpc.step(0, np.zeros(3))
    u, info = mpc.step(0, np.full(6, np.nan))
    assert info["status"] == "invalid_measurement"
