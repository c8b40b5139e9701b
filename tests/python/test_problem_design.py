"""tubewalk.load_problem / parse_problem / Problem / Graph, design / load_design / Design, InputError,
the GIL release and Ctrl-C of a long call (docs/python.md)."""
import json
import math
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import tubewalk
from conftest import SOURCE, example, run_cli


def finite_or_none(values):
    return [v if math.isfinite(v) else None for v in values]


def test_version_is_the_cli_version():
    out, _ = run_cli("--version")
    assert tubewalk.__version__ in out
    assert tubewalk.__version__.count(".") == 2


def test_load_problem_graph_equals_cli_graph_json():
    path = example("problems", "crazyflie_forward.yaml")
    p = tubewalk.load_problem(path)
    cli = json.loads(run_cli("graph", path, "--json")[0])
    assert p.hash == cli["problem_hash"]
    assert p.state_names == cli["states"] and p.input_names == cli["inputs"]
    g = p.graph
    assert g.nodes == [n["id"] for n in cli["nodes"]] and sorted(g.nodes) == [0, 1, 7]
    assert [list(e) for e in g.edges] == cli["edges"]
    assert len(g.edges) == cli["edge_count"] == 7 and len(g) == 3
    for n in cli["nodes"]:
        i = n["id"]
        assert g.cells[i][:, 0].tolist() == n["cell"]["lower"] and g.cells[i][:, 1].tolist() == n["cell"]["upper"]
        assert finite_or_none(g.regions[i][:, 0]) == n["region"]["lower"]
        assert finite_or_none(g.regions[i][:, 1]) == n["region"]["upper"]
        assert g.x_center[i].tolist() == n["x_center"] and g.u_center[i].tolist() == n["u_center"]
        assert g.L[i].tolist() == n["L"] and g.R[i].tolist() == n["R"]
        assert g.successors(i) == n["successors"]
    # networkx-style edge list: (from, to) tuples, self-loops included.
    assert all(isinstance(e, tuple) and len(e) == 2 for e in g.edges) and (7, 7) in g.edges


def test_problem_to_dict_is_plain_and_complete():
    p = tubewalk.load_problem(example("problems", "crazyflie_16cells.yaml"))
    d = p.to_dict()
    json.dumps(d)  # plain lists and dicts only
    assert d["name"] == "crazyflie_16cells" and d["hash"] == p.hash and d["model"] == "crazyflie_longitudinal"
    assert d["bounds"]["state_error"] == [0.3, 0.2, 0.1, 0.1, 0.1, 0.2]
    assert d["bounds"]["input_limits"] == {"lower": [0.0, -3.0], "upper": [0.6, 3.0]}
    assert [n["id"] for n in d["graph"]["nodes"]] == list(range(4, 12))
    assert d["graph"]["coordinates"][0]["boundaries"][1] == -2.0
    assert len(d["graph"]["edges"]) == 40 and d["mpc"]["horizon"] == 6


def bad_problem_text():
    with open(example("problems", "crazyflie_forward.yaml")) as f:
        text = f.read()
    assert "  cells: 8\n" in text
    return text.replace("  cells: 8\n", "  cells: -8\n")


def test_input_error_carries_file_line_field_value_rule_like_the_cli(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(bad_problem_text())
    _, err = run_cli("graph", bad, expect=2)
    with pytest.raises(tubewalk.InputError) as e:
        tubewalk.load_problem(bad)
    x = e.value
    assert (x.file, x.line, x.field, x.value, x.rule) == (str(bad), 12, "partition.cells", "-8",
                                                          "must be an integer in [1, 4096]")
    assert err == f"error: {x}\n"
    assert isinstance(x, ValueError)
    with pytest.raises(tubewalk.InputError) as e2:
        tubewalk.parse_problem(bad_problem_text(), "inline.yaml")
    assert e2.value.file == "inline.yaml" and e2.value.line == 12
    with pytest.raises(tubewalk.InputError) as e3:
        tubewalk.load_design(tmp_path / "missing.json")
    assert e3.value.file.endswith("missing.json") or str(tmp_path) in str(e3.value)
    with pytest.raises(TypeError):
        tubewalk.load_problem(42)


@pytest.fixture(scope="module")
def tube_design_and_cli(tmp_path_factory):
    """The certified tube problem designed through Python (with progress) and through the CLI."""
    path = example("problems", "crazyflie_forward_tube.yaml")
    lines = []
    d = tubewalk.design(tubewalk.load_problem(path), sets=True, progress=lines.append)
    out = tmp_path_factory.mktemp("design") / "cli_design.json"
    run_cli("design", path, "-o", out)
    with open(out) as f:
        cli = json.load(f)
    return d, cli, lines, out


def strip_times(x):
    """The artifact without wall times (they differ between two runs)."""
    if isinstance(x, dict):
        return {k: strip_times(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [strip_times(v) for v in x]
    return x


def test_design_equals_cli_design_json(tube_design_and_cli):
    d, cli, lines, _ = tube_design_and_cli
    assert strip_times(d.to_dict()) == strip_times(cli)
    assert d.feasible and d.nodes == [n["id"] for n in cli["nodes"]]
    for n in cli["nodes"]:
        i = n["id"]
        assert np.array_equal(d.K[i], np.array(n["K"])) and d.K[i].shape == (2, 6)
        assert np.array_equal(d.P[i], np.array(n["P"])) and d.P[i].shape == (6, 6)
        assert d.margins[i] == n["margin"] and d.margins[i] > 0
    # Tube sets as H, h arrays; Z_x contains the origin, X_f(i) the origin.
    s = d.sets
    assert s["computed"] and s["certified"] == cli["sets"]["certified"]
    H, h = s["rpi"]["H"], s["rpi"]["h"]
    assert H.shape[1] == 6 and H.shape[0] == h.shape[0] > 0 and np.all(h >= 0)
    for i in d.nodes:
        assert s["terminal"][i]["H"].shape[1] == 6
    assert d.certificate == cli["certificate"]
    assert "vertices" in " ".join(lines) and any(line.startswith("LMI:") for line in lines)
    assert "certificate" in d.summary


def test_design_vertices_contain_the_nominal_jacobian(tube_design_and_cli):
    d = tube_design_and_cli[0]
    for i in d.nodes:
        A, B = d.vertices[i]
        assert A.ndim == 3 and A.shape[1:] == (6, 6) and B.shape[1:] == (6, 2) and A.shape[0] == B.shape[0] >= 1
        # Every entry of the nominal A lies within the vertices' entry-wise range.
        assert np.all(d.A[i] >= A.min(axis=0) - 1e-12) and np.all(d.A[i] <= A.max(axis=0) + 1e-12)


def test_save_and_load_design_round_trip(tube_design_and_cli, tmp_path):
    d, cli, _, cli_path = tube_design_and_cli
    d.save(tmp_path / "d.json")
    back = tubewalk.load_design(tmp_path / "d.json")
    assert back.to_dict() == d.to_dict()
    assert back.vertices == {}  # not in the artifact
    assert strip_times(tubewalk.load_design(cli_path).to_dict()) == strip_times(cli)


def test_progress_callback_errors_and_ctrl_c_stop_the_design(tube_problem):
    class Stop(Exception):
        pass

    def stop(_line):
        raise Stop()

    with pytest.raises(Stop):
        tubewalk.design(tube_problem, sets=False, progress=stop)

    def ctrl_c(_line):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tubewalk.design(tube_problem, sets=False, progress=ctrl_c)


def test_real_sigint_interrupts_a_design_in_a_fresh_interpreter():
    """SIGINT (Ctrl-C) delivered while the design runs with the GIL released: KeyboardInterrupt at
    the next progress point, long before the design would end."""
    code = f"""
import os, signal, threading, time, tubewalk
p = tubewalk.load_problem({example("problems", "crazyflie_16cells.yaml")!r})
threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.time()
try:
    tubewalk.design(p, sets=False)
    print("finished")
except KeyboardInterrupt:
    print("interrupted after", time.time() - t0)
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("interrupted after"), p.stdout + p.stderr


def test_design_releases_the_gil(tube_problem):
    """A design in a thread while the main thread runs Python: the main loop is never blocked
    for long (with the GIL held through the LMI solve it would stall for the whole solve)."""
    done = threading.Event()
    result = {}

    def work():
        t0 = time.perf_counter()
        result["design"] = tubewalk.design(tube_problem, sets=True)
        result["seconds"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    worst_gap, last, iterations = 0.0, time.perf_counter(), 0
    while not done.is_set():
        now = time.perf_counter()
        worst_gap = max(worst_gap, now - last)
        last = now
        iterations += 1
    t.join()
    assert result["design"].feasible
    assert result["seconds"] > 0.2, "the design must be long enough to show a stall"
    assert worst_gap < 0.5 * result["seconds"], (worst_gap, result["seconds"])
    assert iterations > 1000


def test_per_node_tubes_in_sets_and_a_malformed_artifact_refused():
    # decisions 131, 132: Z_i = {rpi.H e <= c_i} per node id, rpi is their envelope.
    data = os.path.join(SOURCE, "tests", "integration", "data")
    s = tubewalk.load_design(os.path.join(data, "forward_tube_pernode.json")).sets
    assert s["tube"] == "per_node"
    assert sorted(s["node_tube"]) == [0]
    z = s["node_tube"][0]
    assert np.array_equal(z["H"], s["rpi"]["H"]) and np.all(z["h"] <= s["rpi"]["h"])
    assert s["node_tightened_state"][0]["h"].shape == (12,)
    with pytest.raises(tubewalk.InputError) as e:
        tubewalk.load_design(os.path.join(data, "forward_tube_pernode_bad.json"))
    assert (e.value.line, e.value.field, e.value.value) == (442, "nodes[0].tube_offsets", "11 entries")
