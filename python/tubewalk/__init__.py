"""tubewalk: certified gain-scheduled tube MPC along reference walks (docs/python.md).

The C++ libraries behind the ``tubewalk`` command line, callable from Python: load a problem,
design (LMI + tube sets), plan a reference, simulate the closed loop, run a whole mission, a
Monte-Carlo campaign or a study; or close the loop yourself with :class:`TubeMpc` and
:class:`Plant`. Long calls release the GIL and stop on Ctrl-C at their next progress point.
Errors in user input raise :class:`InputError` (``file``, ``line``, ``field``, ``value``, ``rule``).
"""

import csv as _csv
import json as _json
import os as _os
import tempfile as _tempfile

from ._tubewalk import (  # noqa: F401  (re-exported)
    Design,
    Graph,
    InputError,
    Plant,
    PlanError,
    Problem,
    Reference,
    TubeMpc,
    __version__,
    design,
    load_design,
    load_problem,
    load_reference,
    parse_problem,
    plan,
    simulate,
)
from . import _tubewalk

__all__ = [
    "Design", "Graph", "InputError", "Plant", "PlanError", "Problem", "Reference", "TubeMpc", "__version__",
    "design", "load_design", "load_problem", "load_reference", "parse_problem", "plan", "simulate",
    "mission", "montecarlo", "study", "read_csv", "log_arrays",
]


def read_csv(path):
    """A CSV file written by tubewalk as ``{column: numpy array}`` (float64 where every cell parses
    as a number, else str), in file order."""
    import numpy as _np  # numpy is needed by the arrays, not by `import tubewalk`

    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(header):
        cells = [r[j] if j < len(r) else "" for r in body]
        try:
            out[name] = _np.array([float(c) for c in cells], dtype=float)
        except ValueError:
            out[name] = _np.array(cells, dtype=str)
    return out


def log_arrays(columns, state_names, input_names):
    """log.csv columns (:func:`read_csv`) grouped as :func:`simulate` returns them: t, x, x_ref, u,
    u_ref (2-D arrays), node, status, qp_status, iterations, solve_time."""
    import numpy as _np

    def block(prefix, names):
        return _np.column_stack([columns[prefix + s] for s in names]) if names else _np.zeros((len(columns["t"]), 0))
    out = {
        "t": columns["t"],
        "x": block("x_", state_names),
        "x_ref": block("x_ref_", state_names),
        "u": block("u_", input_names),
        "u_ref": block("u_ref_", input_names),
        "state_names": list(state_names),
        "input_names": list(input_names),
    }
    for key in ("node", "iterations"):
        if key in columns:
            out[key] = columns[key].astype(int)
    for key in ("status", "qp_status"):
        if key in columns:
            out[key] = [str(s) for s in columns[key]]
    if "solve_time" in columns:
        out["solve_time"] = columns["solve_time"]
    return out


def _read_json(path):
    with open(path) as f:
        return _json.load(f)


def _read_text(path):
    with open(path) as f:
        return f.read()


class _OutDir:
    """``out`` or a temporary directory removed afterwards."""

    def __init__(self, out):
        self._tmp = None if out is not None else _tempfile.TemporaryDirectory(prefix="tubewalk-")
        self.path = _os.fspath(out) if out is not None else self._tmp.name

    def __enter__(self):
        return self.path

    def __exit__(self, *exc):
        if self._tmp is not None:
            self._tmp.cleanup()
        return False


def _design_path(design, directory):
    """A DESIGN.json path for the missions library: '' for None, a saved copy for a Design."""
    if design is None:
        return ""
    if isinstance(design, Design):
        path = _os.path.join(directory, "given_design.json")
        design.save(path)
        return path
    return _os.fspath(design)


def _names_of(directory):
    with open(_os.path.join(directory, "design.json")) as f:
        d = _json.load(f)
    return d["state_names"], d["input_names"]


def mission(path, out=None, design=None, no_sets=False, seed=0, extra_samples=50, plots=False, progress=None):
    """`tubewalk mission PATH --out OUT` through the same library code: design (or reuse ``design``:
    a Design or a DESIGN.json path with a matching problem hash), plan, fly, report.

    ``out=None`` works in a temporary directory. Returns a dict: ``exit_code`` (0, or 3 when the
    design is not certified or no plan is found; bad input raises InputError), ``summary``
    (summary.json), ``log`` (log.csv as numpy, see :func:`log_arrays`), ``report`` (report.md),
    ``design`` (the Design flown), ``reference`` (the Reference), ``out`` (None for a temporary
    directory), ``stdout``/``stderr`` (what the CLI would print; progress lines go to
    ``progress(line)`` instead). ``seed=0`` uses the mission's disturbance seed.
    """
    with _OutDir(out) as d:
        r = _tubewalk._mission(_os.fspath(path), d, _design_path(design, d), bool(no_sets), int(seed),
                               int(extra_samples), bool(plots), progress)
        res = {"exit_code": r["exit_code"], "stdout": r["stdout"], "stderr": r["stderr"],
               "out": None if out is None else d}
        summary = _os.path.join(d, "summary.json")
        res["summary"] = _read_json(summary) if _os.path.exists(summary) else {}
        if _os.path.exists(_os.path.join(d, "design.json")):
            res["design"] = load_design(_os.path.join(d, "design.json"))
        if r["exit_code"] == 0:
            names = _names_of(d)
            res["log"] = log_arrays(read_csv(_os.path.join(d, "log.csv")), *names)
            res["reference"] = load_reference(_os.path.join(d, "reference.csv"))
            res["report"] = _read_text(_os.path.join(d, "report.md"))
            if _os.path.exists(_os.path.join(d, "weights.csv")):
                res["weights"] = read_csv(_os.path.join(d, "weights.csv"))
        return res


def montecarlo(path, runs=100, seed=1, threads=0, extra_samples=50, design=None, out=None, no_sets=False,
               plots=False, progress=None):
    """`tubewalk montecarlo PATH --runs RUNS --seed SEED --out OUT` through the same library code.

    Returns a dict: ``exit_code``, ``summary`` (montecarlo.json), ``runs`` (montecarlo.csv columns as
    numpy arrays, one entry per flight), ``report`` (montecarlo.md), ``stdout``/``stderr``, ``out``.
    """
    with _OutDir(out) as d:
        r = _tubewalk._montecarlo(_os.fspath(path), d, _design_path(design, d), int(runs), int(seed), int(threads),
                                  int(extra_samples), bool(no_sets), bool(plots), progress)
        res = {"exit_code": r["exit_code"], "stdout": r["stdout"], "stderr": r["stderr"],
               "out": None if out is None else d}
        if r["exit_code"] == 0:
            res["summary"] = _read_json(_os.path.join(d, "montecarlo.json"))
            res["runs"] = read_csv(_os.path.join(d, "montecarlo.csv"))
            res["report"] = _read_text(_os.path.join(d, "montecarlo.md"))
        return res


def study(path, out=None, quick=False, no_sets=False, progress=None):
    """`tubewalk study PATH --out OUT [--quick] [--no-sets]`: a feasibility study (grid and
    bisection over problem-file values), an envelope study (``type: envelope``) or a horizon study
    (``type: horizon``).

    Returns a dict: ``kind`` ('feasibility', 'envelope' or 'horizon'), ``exit_code``, ``table``
    (study.csv, envelope.csv or horizon.csv columns as numpy arrays), ``report`` (study.md,
    envelope.md or horizon.md), ``stdout``, ``out``.
    """
    with _OutDir(out) as d:
        r = _tubewalk._study(_os.fspath(path), d, bool(quick), bool(no_sets), progress)
        res = {"kind": r["kind"], "exit_code": r["exit_code"], "stdout": r["stdout"], "stderr": r["stderr"],
               "out": None if out is None else d}
        stem = {"horizon": "horizon", "envelope": "envelope"}.get(r["kind"], "study")
        if r["exit_code"] == 0:
            res["table"] = read_csv(_os.path.join(d, stem + ".csv"))
            res["report"] = _read_text(_os.path.join(d, stem + ".md"))
        return res
