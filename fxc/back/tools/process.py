"""Running one external tool: a private temp dir, a timeout, captured output.

Input:  a resolved binary path, arguments, input files to write first.
Output: ``ToolRun`` (exit code, stdout, stderr, the output files it asked for), or None with an
        E0702 diagnostic when the tool could not be run at all (timeout, OS error).

Invariants:
- Every run gets its own ``tempfile.mkdtemp`` folder, removed afterwards, so concurrent runs
  (pytest -n, parallel compiles) never share files; arguments refer to files by bare name and
  the tool runs with that folder as its working directory.
- A tool's non-zero exit is not an error here: the caller reads the messages and decides.
- The tools fxc runs are pure functions of their arguments and input files, so a successful
  run (exit 0) is remembered per process, keyed by a BLAKE2b hash of binary, arguments, inputs and
  requested outputs: passes that emit the same code (a shared vertex shader, one pass in two
  techniques) pay glslang's start-up (about 0.1 s for -V) once. Failed runs are not
  remembered, so their diagnostics are produced afresh. ``clear_memo()`` forgets everything.
  ``remember`` is the same memo for a run made another way (glslang in process).
- ``LAUNCHES`` counts the processes started per tool name (what tests count: a SPIR-V
  compile with the in-process glslang starts no glslangValidator at all).
"""
from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

from fxc.diagnostics import Diagnostics

DEFAULT_TIMEOUT_S = 60.0
MEMO_ENTRIES = 512
_MEMO: dict[str, "ToolRun"] = {}
LAUNCHES: dict[str, int] = {}     # tool basename -> processes started in this process


@dataclass(frozen=True, slots=True)
class ToolRun:
    """What one run of an external tool returned: exit status, output text and the files it
    wrote."""
    returncode: int
    stdout: str
    stderr: str
    outputs: dict[str, bytes] = field(default_factory=dict)   # requested output files that exist

    @property
    def text(self) -> str:
        """stdout then stderr (tools disagree on which one carries their messages)."""
        return self.stdout + ("\n" if self.stdout and self.stderr else "") + self.stderr

    @property
    def said(self) -> str:
        """Its messages on one line (blank lines dropped), or its exit status where it said
        nothing: what a diagnostic about a refusing tool quotes."""
        message = " ".join(ln.strip() for ln in self.text.splitlines() if ln.strip())
        return message or f"exit {self.returncode}"


def run_tool(binary: str, args: list[str], diags: Diagnostics, *,
             inputs: dict[str, bytes | str] | None = None, outputs: tuple[str, ...] = (),
             timeout: float = DEFAULT_TIMEOUT_S) -> ToolRun | None:
    """Run ``binary args`` in a fresh temp dir holding ``inputs``; collect ``outputs``."""
    return remember(binary, args, inputs or {}, outputs,
                    lambda: _run(binary, args, diags, inputs=inputs or {}, outputs=outputs,
                                 timeout=timeout))


def remember(binary: str, args: list[str], inputs: dict[str, bytes | str],
             outputs: tuple[str, ...], make: Callable[[], ToolRun | None]) -> ToolRun | None:
    """``make()``, or what it gave for the same (binary, args, inputs, outputs) before, if
    that succeeded (exit 0). ``binary`` names what runs (a library's path will do)."""
    key = _memo_key(binary, args, inputs, outputs)
    if key in _MEMO:
        return _MEMO[key]
    run = make()
    if run is not None and run.returncode == 0:
        if len(_MEMO) >= MEMO_ENTRIES:
            _MEMO.pop(next(iter(_MEMO)))      # oldest first
        _MEMO[key] = run
    return run


def clear_memo() -> None:
    _MEMO.clear()


def _memo_key(binary: str, args: list[str], inputs: dict[str, bytes | str],
              outputs: tuple[str, ...]) -> str:
    from fxc.sealed import blake2b          # not hashlib: it loads OpenSSL (~7 ms)
    h = blake2b()
    for part in (binary, *args, "\0", *outputs, "\0"):
        h.update(part.encode("utf-8", "surrogateescape") + b"\0")
    for name in sorted(inputs):
        data = inputs[name]
        h.update(name.encode() + b"\0" + (data if isinstance(data, bytes) else
                                           data.encode("utf-8", "surrogateescape")) + b"\0")
    return h.hexdigest()


def _run(binary: str, args: list[str], diags: Diagnostics, *, inputs: dict[str, bytes | str],
         outputs: tuple[str, ...], timeout: float) -> ToolRun | None:
    tool = os.path.basename(binary)
    # imported here: with glslang in process a compile runs no tool, and these three (with
    # signal, selectors, threading, random, bz2, lzma) were ~10% of a small compile's imports
    import shutil
    import subprocess
    import tempfile
    tmp = tempfile.mkdtemp(prefix="fxc-tool-")
    try:
        for name, data in inputs.items():
            with open(os.path.join(tmp, name), "wb") as f:
                f.write(data if isinstance(data, bytes) else data.encode("utf-8"))
        LAUNCHES[tool] = LAUNCHES.get(tool, 0) + 1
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
