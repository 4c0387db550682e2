"""`cmake --install` of the Python package (python/CMakeLists.txt): the installed package imports
from Debian's Python path under the prefix and draws figures through the installed render module,
found relative to the installed extension (python/module.cc)."""
import glob
import os
import subprocess
import sys

from conftest import ROOT

BUILD = os.environ.get("BOOMSIM_BUILD_DIR", str(ROOT / "build" / "release"))


def test_the_installed_package_runs_and_draws(tmp_path):
    prefix = tmp_path / "prefix"
    done = subprocess.run(["cmake", "--install", BUILD, "--prefix", str(prefix)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    site, = glob.glob(str(prefix / "lib" / "python3*" / "dist-packages"))
    code = ("import boomsim, sys; boomsim.run(None, outputs=('figures',), out=sys.argv[1]); "
            "print(boomsim.__file__)")
    env = {"PATH": os.environ.get("PATH", ""), "PYTHONPATH": site, "PYTHONDONTWRITEBYTECODE": "1"}
    ran = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run")], capture_output=True,
                         text=True, env=env, cwd=tmp_path)
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.strip() == os.path.join(site, "boomsim", "__init__.py")
    assert (tmp_path / "run" / "fig6_Q2.png").exists()
