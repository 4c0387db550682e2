"""What the Python package's tests share: the boomsim binary they check the package against
(BOOMSIM_BINARY, set by ctest; else build/release/boomsim) and a CLI runner."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = os.environ.get("BOOMSIM_BINARY", str(ROOT / "build" / "release" / "boomsim"))


def boomsim_cli(*args, cwd=None):
    """Runs the boomsim binary; the CompletedProcess (text)."""
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.fixture
def cli():
    return boomsim_cli
