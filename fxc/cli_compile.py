"""``fxc compile``: techniques/passes (or one entry function) to shader files + a manifest.

Input:  parsed ``argparse`` arguments (see fxc/cli.py): FILE, ``-t TECH`` (repeatable) or
        ``--all``, ``-T TARGET``, ``-E ENTRY`` with ``-T ps_3_0|vs_3_0|...``, ``-o OUTDIR``.
Output: with ``-o``: ``<tech>.<pass>.vert.<ext>`` / ``.frag.<ext>`` per pass and stage and
        ``manifest.json`` (a list of ``Program.to_json()``), each written atomically (temp file
        in the same folder, then ``os.replace``). Without ``-o`` the code goes to stdout.
        Returns the exit status (FxcError propagates to fxc/cli.py, which renders it).

Targets glsl330/glsl450/essl300 are written by fxc.emit.glsl; spirv/wgsl/msl are handed to
``fxc.emit.targets.emit_target`` (the back-ends helper's module) when it exists.
"""
from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from typing import Any

from . import api
from .diagnostics import Diagnostics, FxcError
from .program import Program

GLSL_TARGETS = ("glsl330", "glsl450", "essl300")
_EXT = {"glsl330": "glsl", "glsl450": "glsl", "essl300": "glsl", "spirv": "spv",
        "wgsl": "wgsl", "msl": "metal"}


def write_atomic(path: str, data: str | bytes) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".fxc-", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _safe_file_part(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "_"


def _stage_files(program: Program, target: str) -> list[tuple[str, str | bytes]]:
    """``<tech>.<pass>.<vert|frag>.<ext>`` for each stage; SPIR-V writes the binary module."""
    base = f"{_safe_file_part(program.technique or 'entry')}.{_safe_file_part(program.pass_name)}"
    out: list[tuple[str, str | bytes]] = []
    for st, suffix in ((program.vertex, "vert"), (program.fragment, "frag")):
        if st is None:
            continue
        binary = getattr(st, "binary", None)
        data: str | bytes = binary if binary is not None and target == "spirv" else st.code
        out.append((f"{base}.{suffix}.{_EXT.get(target, target)}", data))
    return out


def _compile_all(args: Any, defines: dict[str, str], include_dirs: list[str],
                 target: str) -> list[Program]:
    effect = api.load(args.file, defines=defines, include_dirs=include_dirs)
    names = [t.name for t in effect.techniques] if args.all or not args.technique \
        else list(args.technique)
    comp = effect._compilation
    programs: list[Program] = []
    for tname in names:
        try:
            tech = effect.technique(tname)
        except KeyError:
            d = Diagnostics()
            d.error("E0502", f"no technique '{tname}' (have: "
                    f"{', '.join(t.name for t in effect.techniques)})")
            raise FxcError(d) from None
        for p in tech.passes:
            if target in GLSL_TARGETS:
                programs.append(effect.compile(tname, p.name, target))
                continue
            try:
                from .emit.targets import emit_target
            except ImportError:
                d = Diagnostics()
                d.error("E0501", f"target '{target}' needs fxc.emit.targets (not available)")
                raise FxcError(d) from None
            d = Diagnostics(source_map=comp.diagnostics.source_map)
            programs.append(emit_target(comp, tname, p.name, target, d))
    return programs


def _manifest_entry(p: Program) -> dict[str, Any]:
    d = p.to_json()
    for stage in ("vertex", "fragment"):
        if isinstance(d.get(stage), dict) and isinstance(d[stage].get("binary"), bytes):
            d[stage]["binary"] = f"<{len(d[stage]['binary'])} bytes>"
    return d


def run(args: Any) -> int:
    from .cli import parse_defines
    defines = parse_defines(getattr(args, "defines", []))
    include_dirs = getattr(args, "include_dirs", [])
    target = args.target
    programs: list[Program] = []
    if args.entry:
        from .lower import lower_entry
        comp = api.front_end(args.file, defines=defines, include_dirs=include_dirs)
        if not re.match(r"^(vs|ps)_\d_\d$", target):
            d = Diagnostics()
            d.error("E0505", f"-E needs a shader profile with -T (vs_3_0, ps_3_0, ...), not "
                    f"'{target}'")
            raise FxcError(d)
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        programs.append(lower_entry(comp, args.entry, target, "glsl330", d))
        target_out = "glsl330"
    else:
        programs = _compile_all(args, defines, include_dirs, target)
        target_out = target
    files: list[tuple[str, str | bytes]] = []
    for prog in programs:
        files += _stage_files(prog, target_out)
    manifest = json.dumps([_manifest_entry(p) for p in programs], indent=2)
    if args.output:
        for name, data in files:
            write_atomic(os.path.join(args.output, name), data)
        write_atomic(os.path.join(args.output, "manifest.json"), manifest + "\n")
        for name, _ in files:
            print(os.path.join(args.output, name))
    else:
        for name, data in files:
            print(f"// ---- {name}")
            if isinstance(data, bytes):
                print(f"// ({len(data)} bytes of binary output; use -o)")
            else:
                sys.stdout.write(data)
    return 0
