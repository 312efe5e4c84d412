"""Finding the external tools fxc drives: glslangValidator, spirv-val, spirv-dis, naga,
spirv-cross.

Input:  a tool name from ``TOOLS``.
Output: ``find_tool`` gives the absolute path of the binary or None; ``require_tool`` adds an
        E0701 diagnostic saying exactly how to install a missing tool and returns None.

Invariants:
- Search order: the environment variable ``FXC_<NAME>`` (e.g. ``FXC_GLSLANGVALIDATOR``,
  ``FXC_NAGA``; a path to the binary), then ``PATH``, then ``~/.cargo/bin`` (where
  ``cargo install naga-cli`` puts naga without touching PATH), then ``/usr/local/bin``.
- Nothing is cached: the search is a few ``stat`` calls, and tests change PATH.
- The in-process glslang (``libfxcglslang.so``, fxc/back/tools/glslang_lib.py) is found here
  too, by ``find_glslang_lib``, so that the compile cache can key on it without loading it:
  ``$FXC_GLSLANG_LIB`` (a path; one that is not a file, e.g. ``none``, means "no library"),
  else ``<sys.prefix>/lib/fxc/libfxcglslang.so``, where ``make setup`` builds it in the venv.
"""
from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from fxc.diagnostics import Diagnostics


class ToolInfo:
    """A tool's binary name and how to get it, shown when it is missing (a plain class, not a
    typing.NamedTuple: a cache hit imports this module and not typing)."""

    __slots__ = ("name", "install")

    def __init__(self, name: str, install: str) -> None:
        self.name = name
        self.install = install


TOOLS: dict[str, ToolInfo] = {
    "glslangValidator": ToolInfo(
        "glslangValidator", "install glslang-tools (apt-get install glslang-tools, or `make setup`)"),
    "spirv-val": ToolInfo(
        "spirv-val", "install spirv-tools (apt-get install spirv-tools, or `make setup`)"),
    "spirv-dis": ToolInfo(
        "spirv-dis", "install spirv-tools (apt-get install spirv-tools, or `make setup`)"),
    "naga": ToolInfo("naga", "install naga-cli (cargo install naga-cli, or `make setup`)"),
    "spirv-cross": ToolInfo(
        "spirv-cross", "install spirv-cross (apt-get install spirv-cross, or `make setup`)"),
}

EXTRA_DIRS = ("~/.cargo/bin", "/usr/local/bin")
GLSLANG_LIB_ENV = "FXC_GLSLANG_LIB"
GLSLANG_LIB_NAME = "libfxcglslang.so"
GLSLANG_LIB = "libfxcglslang"     # its name where tools are listed (cache keys, test needs)


_ENV_VARS: dict[str, str] = {}


def env_var(name: str) -> str:
    """``FXC_<NAME>``: the variable that names tool ``name``'s binary (a pure function of the
    name, spelled once per name: every tool step asks)."""
    var = _ENV_VARS.get(name)
    if var is None:
        var = _ENV_VARS[name] = "FXC_" + "".join(c if c.isalnum() else "_" for c in name).upper()
    return var


def find_tool(name: str) -> str | None:
    """Absolute path of tool ``name``, or None when it is nowhere to be found."""
    override = os.environ.get(env_var(name))
    if override:
        return override if _executable(override) else None
    found = _which(name)
    if found:
        return os.path.abspath(found)
    for d in EXTRA_DIRS:
        cand = os.path.join(os.path.expanduser(d), name)
        if _executable(cand):
            return cand
    return None


def _which(name: str) -> str | None:
    """``shutil.which`` for a bare name on POSIX and Windows (PATHEXT), without importing
    shutil: its archive modules (bz2, lzma) cost a cache hit, which looks tools up to key
    on them."""
    exts = [""]
    if os.name == "nt":
        exts = [""] + [e.lower() for e in os.environ.get("PATHEXT", ".EXE").split(os.pathsep)]
    # PATH read as os.get_exec_path reads it, without its `import warnings`
    for d in os.environ.get("PATH", os.defpath).split(os.pathsep):
        for ext in exts:
            cand = os.path.join(d or os.curdir, name + ext)
            if _executable(cand):
                return cand
    return None


def _executable(path: str) -> bool:
    return os.path.isfile(path) and os.access(path, os.X_OK)


def missing_message(name: str) -> str:
    info = TOOLS.get(name, ToolInfo(name, f"install {name}"))
    where = os.environ.get(env_var(name))
    looked = f"{env_var(name)}={where}" if where else "PATH, " + ", ".join(EXTRA_DIRS)
    return f"external tool '{info.name}' not found (looked in {looked}): {info.install}"


def require_tool(name: str, diags: Diagnostics) -> str | None:
    """Path of tool ``name``; when missing, add E0701 with the install hint and return None."""
    path = find_tool(name)
    if path is None:
        diags.error("E0701", missing_message(name))
    return path


def glslang_lib_candidates() -> list[str]:
    """Where the in-process glslang is looked for, in order."""
    override = os.environ.get(GLSLANG_LIB_ENV)
    if override is not None:
        return [override]
    return [os.path.join(sys.prefix, "lib", "fxc", GLSLANG_LIB_NAME)]


def find_glslang_lib() -> str | None:
    """Absolute path of the first candidate that is a file, or None."""
    for path in glslang_lib_candidates():
        if path and os.path.isfile(path):
            return os.path.abspath(path)
    return None
