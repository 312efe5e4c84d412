"""Putting one ``JobResult`` on disk: an output folder, one output file, or a C header.

Input:  a successful ``JobResult`` and where it goes (``Destination``).
Output: the files written (only those whose bytes changed are touched), the stale outputs of
        the previous compile into the same folder removed, and the list of output paths (for
        the depfile and the command's listing).

Invariants:
- Folder: each shader file, then ``manifest.json`` (its ``files`` lists what this compile
  wrote, which is how the next compile knows what is stale; its ``source`` is relative to the
  folder). Written through ``outputs.write_if_changed``: atomic, untouched when unchanged,
  except that an unchanged manifest gets a new mtime (it is the folder's build stamp).
- File (``-o FILE`` / ``/Fo``): only for a compile with one product (an ``-E`` entry point);
  no manifest; never a file the compile read (``outputs.OutputIsInput``, before any
  write). Header (``/Fh``): that product as a C array (``outputs.c_header``).
- Listing (``--listing``/``/Fc``): every output file's code, SPIR-V disassembled, in one
  file (``listing``), beside any of the others or alone.
"""
from __future__ import annotations

import os

from fxc.build import manifest as M
from fxc.build import outputs
from fxc.build.job import JobResult
from fxc.record import Record


class Destination(Record):
    """Where one result goes (plain records, fxc/record.py: no ``dataclasses`` on a hit)."""

    __slots__ = ("folder", "file", "header", "variable", "listing")
    folder: str | None               # -o DIR
    file: str | None                 # -o FILE / /Fo FILE
    header: str | None               # /Fh FILE
    variable: str | None             # /Vn NAME (default g_<entry>)
    listing: str | None              # --listing FILE / /Fc FILE

    def __init__(self, folder: str | None = None, file: str | None = None,
                 header: str | None = None, variable: str | None = None,
                 listing: str | None = None) -> None:
        self.folder = folder
        self.file = file
        self.header = header
        self.variable = variable
        self.listing = listing

    def writes(self) -> bool:
        """Whether the result goes to a file (else its code is printed)."""
        return any(d is not None for d in (self.folder, self.file, self.header, self.listing))


class Written(Record):
    __slots__ = ("paths", "changed", "removed")
    paths: list[str]                 # every output (as the user spelled the destination)
    changed: list[str]               # those whose bytes changed
    removed: list[str]               # stale outputs deleted

    def __init__(self, paths: list[str], changed: list[str], removed: list[str]) -> None:
        self.paths = paths
        self.changed = changed
        self.removed = removed


def write(result: JobResult, dest: Destination, target: str) -> Written:
    w = Written([], [], [])
    if dest.listing:                 # before anything is written: all or nothing
        outputs.check_not_read(dest.listing, result.deps)
    if dest.folder is not None:
        folder = dest.folder
        names = list(result.files)
        mpath = os.path.join(folder, outputs.MANIFEST)
        programs = result.programs_json if result.programs_json is not None \
            else M.programs_text(result.programs)
        man = M.manifest_text(programs, target=target, source=result.path, folder=folder,
                              files=names).encode("utf-8")
        old = outputs.read_bytes(mpath)
        # the same manifest lists the same files: nothing is stale, and nothing to parse
        unchanged = old == man
        for name, data in result.files.items():
            path = os.path.join(folder, name)
            w.paths.append(path)
            if outputs.write_if_changed(path, data):
                w.changed.append(path)
        w.paths.append(mpath)
        if not unchanged:
            outputs.write_atomic(mpath, man)
            w.changed.append(mpath)
            w.removed = [os.path.join(folder, n) for n in outputs.remove_stale(
                folder, outputs.listed_outputs(old), set(names))]
        else:
            # The manifest is the build's stamp for the folder: a Make rule targets it, and
            # Make (unlike Ninja) does not re-stat outputs, so it must look newer than the
            # inputs it was just checked against. Its bytes stay; the shader files' mtimes too.
            os.utime(mpath)
    if result.single is not None and (dest.file or dest.header):
        for one in (dest.file, dest.header):     # both checked before either is written
            if one:
                outputs.check_not_read(one, result.deps)
        data = result.files[result.single]
        if dest.file:
            w.paths.append(dest.file)
            if outputs.write_if_changed(dest.file, data):
                w.changed.append(dest.file)
        if dest.header:
            entry = result.programs[0]["stages"]
            stage = next(iter(entry.values())) if entry else {"entry": "shader"}
            var = dest.variable or f"g_{stage['entry']}"
            text = outputs.c_header(data, var, source=os.path.basename(result.path))
            w.paths.append(dest.header)
            if outputs.write_if_changed(dest.header, text):
                w.changed.append(dest.header)
    if dest.listing:
        w.paths.append(dest.listing)
        if outputs.write_if_changed(dest.listing, listing(result)):
            w.changed.append(dest.listing)
    return w


def listing(result: JobResult) -> str:
    """fxc.exe's ``/Fc`` for fxc's outputs: each file of ``result`` under a ``// NAME`` line,
    its code as written (GLSL, WGSL, MSL) or, for a SPIR-V module, its disassembly
    (``spirv-dis``: the listing is read by people, so it is made only when asked for, never
    kept in the cache). ``OSError`` where spirv-dis cannot disassemble one."""
    from fxc.back.tools.spirv import disassemble
    from fxc.diagnostics import Diagnostics
    parts: list[str] = []
    for name, data in result.files.items():
        if name.endswith(".spv"):
            d = Diagnostics()
            text = disassemble(data, d)
            if text is None:
                said = "; ".join(i.message for i in d.items) or "no output"
                raise OSError(0, f"spirv-dis could not disassemble {name}: {said}")
        else:
            text = data.decode("utf-8", "replace")
        parts.append(f"// {name}\n{text.rstrip()}\n")
    return "\n".join(parts)
