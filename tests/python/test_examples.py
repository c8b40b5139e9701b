"""examples/python/: both scripts run (quick settings) and write their plots (Agg backend)."""
import os
import subprocess
import sys

from conftest import EXAMPLES


def run_example(name, *args):
    p = subprocess.run([sys.executable, os.path.join(EXAMPLES, "python", name), *map(str, args)],
                       capture_output=True, text=True, timeout=500)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_certified_velocity_range(tmp_path):
    out = run_example("certified_velocity_range.py", "--quick", "--out", tmp_path / "v.png")
    assert "5 cells" in out and "largest certified velocity bound found" in out
    assert (tmp_path / "v.png").stat().st_size > 10000


def test_fly_forward_mission(tmp_path):
    out = run_example("fly_forward_mission.py", "--extra-samples", "5", "--out", tmp_path / "tube.png")
    # `certified` is what the mission summary reports (decision 51: a proved chain); the flight stays in the tube.
    assert "certified " in out and "state violations 0" in out and "tube exits 0" in out
    assert (tmp_path / "tube.png").stat().st_size > 10000
