"""Running one external tool: a private temp dir, a timeout, captured output.

Input:  a resolved binary path, arguments, input files to write first.
Output: ``ToolRun`` (exit code, stdout, stderr, the output files it asked for), or None with an
        E0702 diagnostic when the tool could not be run at all (timeout, OS error).

Invariants:
- Every run gets its own ``tempfile.mkdtemp`` folder, removed afterwards, so concurrent runs
  (pytest -n, parallel compiles) never share files; arguments refer to files by bare name and
  the tool runs with that folder as its working directory.
- A tool's non-zero exit is not an error here: the caller reads the messages and decides.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field

from ..diagnostics import Diagnostics

DEFAULT_TIMEOUT_S = 60.0


@dataclass(frozen=True, slots=True)
class ToolRun:
    returncode: int
    stdout: str
    stderr: str
    outputs: dict[str, bytes] = field(default_factory=dict)   # requested output files that exist

    @property
    def text(self) -> str:
        """stdout then stderr (tools disagree on which one carries their messages)."""
        return self.stdout + ("\n" if self.stdout and self.stderr else "") + self.stderr


def run_tool(binary: str, args: list[str], diags: Diagnostics, *,
             inputs: dict[str, bytes | str] | None = None, outputs: tuple[str, ...] = (),
             timeout: float = DEFAULT_TIMEOUT_S) -> ToolRun | None:
    """Run ``binary args`` in a fresh temp dir holding ``inputs``; collect ``outputs``."""
    tool = os.path.basename(binary)
    tmp = tempfile.mkdtemp(prefix="fxc-tool-")
    try:
        for name, data in (inputs or {}).items():
            with open(os.path.join(tmp, name), "wb") as f:
                f.write(data if isinstance(data, bytes) else data.encode("utf-8"))
        try:
            proc = subprocess.run([binary, *args], cwd=tmp, capture_output=True,
                                  timeout=timeout, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            diags.error("E0702", f"external tool '{tool}' timed out after {timeout:g} s")
            return None
        except OSError as e:
            diags.error("E0702", f"cannot run external tool '{binary}': {e.strerror or e}")
            return None
        got: dict[str, bytes] = {}
        for name in outputs:
            p = os.path.join(tmp, name)
            if os.path.isfile(p):
                with open(p, "rb") as f:
                    got[name] = f.read()
        return ToolRun(proc.returncode, proc.stdout.decode("utf-8", "replace"),
                       proc.stderr.decode("utf-8", "replace"), got)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
