"""Shared fixtures of the Python tests: paths of the source tree, the CLI and a runner for it."""
import os
import subprocess

import pytest

SOURCE = os.environ.get("TUBEWALK_SOURCE_DIR", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("TUBEWALK_CLI", os.path.join(SOURCE, "build", "bin", "tubewalk"))
EXAMPLES = os.path.join(SOURCE, "examples")


def example(*parts):
    return os.path.join(EXAMPLES, *parts)


def run_cli(*args, expect=0):
    """Runs the tubewalk CLI; returns (stdout, stderr). Fails the test on another exit code."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == expect, f"tubewalk {' '.join(map(str, args))}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout, p.stderr


@pytest.fixture(scope="session")
def tube_problem():
    import tubewalk
    return tubewalk.load_problem(example("problems", "crazyflie_forward_tube.yaml"))
