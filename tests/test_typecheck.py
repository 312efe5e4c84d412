"""STYLE.md rule 9: the compiler core and the runtime are type-checked (mypy) in CI."""
from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("package", ["fxc", "runtime"])
def test_mypy_finds_no_errors(package):
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", package], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
