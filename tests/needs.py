"""What a test needs from the machine: an external tool or an OpenGL context.

Without ``CI=1`` (a developer's machine) a missing need skips the test with the reason; with
``CI=1`` (``.ci/run`` sets it) it is a failure: CI machines are set up by ``make setup``, so a
missing tool there is a broken setup, never a reason to test less.
"""
from __future__ import annotations

import os
import shutil
from typing import NoReturn

import pytest

from fxc.back.tools.locate import GLSLANG_LIB, find_tool

CI = os.environ.get("CI", "") not in ("", "0", "false")

# The tools each compile target runs (glslang validates every target; SPIR-V adds spirv-tools,
# WGSL adds naga on top of the SPIR-V, MSL spirv-cross).
TARGET_TOOLS = {"glsl330": ("glslangValidator",), "glsl450": ("glslangValidator",),
                "essl300": ("glslangValidator",),
                "spirv": ("glslangValidator", "spirv-val", "spirv-dis"),
                "wgsl": ("glslangValidator", "spirv-val", "spirv-dis", "naga"),
                "msl": ("glslangValidator", "spirv-val", "spirv-dis", "spirv-cross")}


def missing(what: str) -> NoReturn:
    """Skip (developer machine) or fail (``CI=1``) because ``what`` is not there."""
    if CI:
        pytest.fail(f"{what} (CI=1: a missing tool or GL context is a failure; run make setup)",
                    pytrace=False)
    pytest.skip(what)


def tools(*names: str) -> None:
    """Go on only if every named tool is found (see ``missing``). ``libfxcglslang`` is glslang
    in process (fxc/back/tools/glslang_lib.py): it must be there and load."""
    absent = [n for n in names if not _found(n)]
    if absent:
        missing(f"{', '.join(absent)} not found (make setup "
                f"{'installs naga with cargo' if absent == ['naga'] else 'installs or builds it'})")


def on_path(name: str) -> str:
    """The path of a program on PATH that fxc does not locate itself (cmake, ninja, make),
    or ``missing``."""
    path = shutil.which(name)
    if path is None:
        missing(f"{name} not found on PATH (make setup installs it)")
    return path


def _found(name: str) -> bool:
    if name == GLSLANG_LIB:
        from fxc.back.tools import glslang_lib
        return glslang_lib.load() is not None
    return find_tool(name) is not None


def gl_context() -> None:
    """Go on only if an OpenGL context can be made (see ``missing``)."""
    try:
        from fxc.runtime.context import shared_context
        shared_context(None)
    except Exception as e:  # noqa: BLE001 - any failure to make a context is the reason
        missing(f"no OpenGL context: {e}")


def local_folder() -> str:
    """A folder for scratch files on a filesystem whose changes inotify sees
    (fxc.cli.watch.LOCAL_FS): the temporary folder, else /dev/shm; a need where neither is
    (a CI machine whose /tmp is a shared or network mount fails here, rather than in the
    middle of a server test)."""
    import tempfile

    from fxc.cli import watch
    for folder in (tempfile.gettempdir(), "/dev/shm"):
        if os.path.isdir(folder) and watch.filesystem_of(folder) in watch.LOCAL_FS:
            return folder
    missing("a temporary folder on a local filesystem (inotify)")
