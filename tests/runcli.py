"""Run the ``fxc`` command in this process and capture what it says.

Input:  the command's arguments, as a user types them after ``fxc`` (paths and numbers
        are passed as their ``str``).
Output: ``fxc(*args)``: (exit status, stdout, stderr); a usage error's SystemExit becomes its
        exit status, as the shell would see it. ``break_compiles``: a planted bug in the
        compile of some inputs (the batch's E0000).
"""
from __future__ import annotations

import io
from contextlib import redirect_stderr, redirect_stdout

from fxc.cli import main as fxc_main


def fxc(*args: object) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            rc = fxc_main([str(a) for a in args])
        except SystemExit as e:
            rc = int(e.code or 0)
    return rc, out.getvalue(), err.getvalue()


def break_compiles(monkeypatch, ending: str, message: str) -> None:
    """The compile of every input whose path ends with ``ending`` raises RuntimeError(message)
    (fxc.build.batch turns it into that input's internal error, E0000)."""
    from fxc.build import batch
    real = batch.compile_effect

    def broken(path, opts):
        if path.endswith(ending):
            raise RuntimeError(message)
        return real(path, opts)
    monkeypatch.setattr(batch, "compile_effect", broken)
