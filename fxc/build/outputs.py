"""Writing compiler outputs the way a build system needs them.

Input:  file paths and their new contents; an output folder and the manifest that described
        what a previous compile wrote there.
Output: files on disk. ``write_if_changed`` says whether it touched the file.

Invariants:
- Atomic: every file is written to a temp file in its own folder, then ``os.replace``d, so a
  reader (or a build killed half way) sees the old file or the new one, never part of one.
- A file whose bytes are already the new bytes is not rewritten (its mtime stays), so an edit
  that does not change an output does not cascade through the build.
- Written files get the mode open(2) gives a new file asked for 0666, as any compiler's
  output: 0666 less the umask, or what the folder's default ACL says where it has one (no
  umask read, no chmod: three system calls a file fewer than making it 0600 and changing its
  mode; before session 11 a default ACL was overridden by the umask's mode).
- Stale outputs: only names the previous manifest lists, that are plain file names inside the
  folder (no separator, no ``..``), and that the new compile does not write, are removed; a
  file fxc never wrote is never touched.
- An output is never a file the compile read (``check_not_read``): ``-o e.fx`` on ``e.fx``,
  or a header or depfile named as an include, fails instead of replacing the source.
"""
from __future__ import annotations

import os

from fxc.sealed import write_atomic as write_bytes_atomic

MANIFEST = "manifest.json"


def write_atomic(path: str, data: str | bytes) -> None:
    """Write ``path`` through a temp file in its folder and ``os.replace`` (fxc.sealed's one
    atomic write), with a compiler output's mode (0666 less the umask, applied by open(2))."""
    write_bytes_atomic(path, data.encode("utf-8") if isinstance(data, str) else data,
                       create_mode=0o666)


def write_if_changed(path: str, data: str | bytes) -> bool:
    """``write_atomic`` unless ``path`` already holds exactly ``data``; True when written."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        if os.path.getsize(path) == len(raw):
            with open(path, "rb") as f:
                if f.read() == raw:
                    return False
    except OSError:
        pass
    write_atomic(path, raw)
    return True


class OutputIsInput(OSError):
    """An output path names a file the compile read (``filename`` is the path as given)."""


def check_not_read(path: str, read: list[str]) -> None:
    """Raise ``OutputIsInput`` when ``path`` is one of the files ``read`` (the effect and its
    includes: a job's ``deps``), however either is spelled or linked (the same inode)."""
    try:
        st = os.stat(path)
    except OSError:                  # not there yet: no source of ours
        return
    for dep in read:
        try:
            if os.path.samestat(st, os.stat(dep)):
                raise OutputIsInput(0, "it is a file this command read (the effect, an "
                                       "include, a texture); not overwritten", path)
        except FileNotFoundError:
            pass


def read_bytes(path: str) -> bytes | None:
    """The file's bytes, None when it cannot be read."""
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError:
        return None


def listed_outputs(manifest: bytes | None) -> list[str]:
    """The file names a manifest's bytes say fxc wrote beside it (none if there was no
    manifest (None), or it is unreadable or not fxc's)."""
    if manifest is None:
        return []
    import json       # here: a cache hit whose manifest is unchanged reads none
    try:
        data = json.loads(manifest.decode("utf-8"))
    except ValueError:    # UnicodeDecodeError and JSONDecodeError are ValueErrors
        return []
    if not isinstance(data, dict) or data.get("generator") != "fxc":
        return []
    files = data.get("files")
    if not isinstance(files, list):
        return []
    return [n for n in files if isinstance(n, str) and _plain_name(n)]


def _plain_name(name: str) -> bool:
    return bool(name) and name not in (".", "..", MANIFEST) and "/" not in name \
        and "\\" not in name and "\0" not in name


def remove_stale(folder: str, previous: list[str], current: set[str]) -> list[str]:
    """Delete the files of ``previous`` not in ``current``; returns the names removed."""
    removed: list[str] = []
    for name in previous:
        if name in current or not _plain_name(name):
            continue
        path = os.path.join(folder, name)
        try:
            if os.path.isfile(path) and not os.path.islink(path):
                os.unlink(path)
                removed.append(name)
        except OSError:
            pass
    return removed


def c_identifier(name: str) -> str:
    import re
    out = re.sub(r"\W", "_", name)
    return out if out and not out[0].isdigit() else "_" + out


def c_header(data: bytes, variable: str, *, source: str = "") -> str:
    """``data`` as a C header with one array, like glslangValidator ``--vn`` and fxc.exe
    ``/Fh``: SPIR-V (a whole number of 32-bit words, little-endian) as ``uint32_t`` words,
    anything else as ``unsigned char`` bytes plus a terminating NUL (text shaders can then be
    passed to glShaderSource as a C string)."""
    var = c_identifier(variable)
    head = ["// Generated by fxc" + (f" from {source}" if source else "") + "; do not edit.",
            "#pragma once", ""]
    if len(data) % 4 == 0 and data[:4] == b"\x03\x02\x23\x07":
        head.insert(2, "#include <stdint.h>")
        words = [int.from_bytes(data[i:i + 4], "little") for i in range(0, len(data), 4)]
        return _c_array(head, "uint32_t", var, [f"0x{w:08x}" for w in words], 6,
                        f"sizeof({var})")
    return _c_array(head, "unsigned char", var, [f"0x{b:02x}" for b in data + b"\0"], 12,
                    str(len(data)))


def _c_array(head: list[str], ctype: str, var: str, cells: list[str], per_line: int,
             size: str) -> str:
    """The header: ``head``, then ``const CTYPE VAR[] = { cells }`` (``per_line`` a line) and
    ``VAR_size``."""
    body = [", ".join(cells[i:i + per_line]) for i in range(0, len(cells), per_line)]
    return "\n".join(head + [f"const {ctype} {var}[] = {{"] + [f"    {ln}," for ln in body]
                     + ["};", f"const unsigned int {var}_size = {size};", ""])
