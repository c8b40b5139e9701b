"""The installed module: `cmake --install` of this build tree into a temporary prefix, then a fresh
interpreter that sees only the prefix imports tubewalk from there and runs a call."""
import os
import subprocess
import sys

import pytest

BUILD = os.environ.get("TUBEWALK_BUILD_DIR")
CMAKE = os.environ.get("TUBEWALK_CMAKE", "cmake")
SITE = os.environ.get("TUBEWALK_PYTHON_INSTALL_DIR")


@pytest.mark.skipif(not BUILD or not SITE, reason="needs TUBEWALK_BUILD_DIR and TUBEWALK_PYTHON_INSTALL_DIR (ctest)")
def test_installed_module_imports_from_the_prefix(tmp_path):
    prefix = tmp_path / "prefix"
    p = subprocess.run([CMAKE, "--install", BUILD, "--prefix", str(prefix)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    site = prefix / SITE
    assert (site / "tubewalk" / "__init__.py").is_file()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site)
    problem = os.path.join(os.environ["TUBEWALK_SOURCE_DIR"], "examples", "problems", "crazyflie_forward.yaml")
    code = ("import tubewalk, sys; print(tubewalk.__version__); print(tubewalk.__file__); "
            f"print(len(tubewalk.load_problem({problem!r}).graph.edges))")
    q = subprocess.run([sys.executable, "-s", "-c", code], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert q.returncode == 0, q.stderr
    version, where, edges = q.stdout.split()
    assert version.count(".") == 2 and where.startswith(str(site)) and edges == "7"
    # The extension finds the installed libraries through its RPATH, not the build tree.
    ldd = subprocess.run(["ldd", str(next((site / "tubewalk").glob("_tubewalk*.so")))], capture_output=True, text=True)
    assert str(prefix) in ldd.stdout and BUILD not in ldd.stdout
