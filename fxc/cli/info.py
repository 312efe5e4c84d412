"""``fxc check FILE`` and ``fxc info FILE``.

Input:  the parsed ``argparse`` namespace of ``fxc.cli`` (file, defines, include_dirs,
        diagnostics_format; ``werror`` for check; ``json``/``registers`` for info).
Output: diagnostics on stderr (in the chosen format); check prints
        ``FILE: ok (N techniques, M passes, K warnings)`` (singular for 1) on stdout; info prints rich tables, or
        with ``--json`` exactly ``json.dumps(Effect.to_json(), indent=2)``.
Exit status: 0 when the effect loads (and, with ``-W``, has no warnings), 1 otherwise.
Invariants: nothing here decides what an effect means: both commands print what the facade
        built (``fxc.api.front_end`` + ``build``), and ``--json`` is ``Effect.to_json()``
        unchanged; errors are rendered diagnostics with exit 1, never a traceback.
"""
from __future__ import annotations

import json
import os
import re
import sys
from typing import Any

from fxc.api import Compilation, build, compile_all, front_end
from fxc.cli.options import counted, folded_table, limits_of, parse_defines, werror_failure
from fxc.diagnostics import Diagnostics, FxcError, Severity
from fxc.effect.model import Annotation, Effect, ScriptCommand
from fxc.limits import not_an_effect  # noqa: F401  (also fxc.cli.render's)
from fxc.limits import path_allowed, resolve_resource
from fxc.source import Origin


def run(args: Any) -> int:
    if args.command == "check":
        # `fxc check *.fx`, as glslangValidator and fxc's compile take many files: each is
        # checked and reported on its own; the status is 1 when any of them failed.
        # A folder is every .fx below it, as `fxc compile DIR` takes it.
        from fxc.cli.compile import expand_inputs, no_effect_in
        rc = 0
        for item in args.files:
            found = [f for f, _ in expand_inputs([item])]
            if not found:
                _report(no_effect_in([item]), args.diagnostics_format)
                rc = 1
            for f in found:
                args.file = f
                rc = max(rc, check(args))
        return rc
    return info(args)


def _load(args: Any) -> tuple[Compilation | None, Effect | None, Diagnostics]:
    why = not_an_effect(args.file)
    if why:
        d = Diagnostics()
        d.error("E0001", why)
        return None, None, d
    try:
        comp = front_end(args.file, defines=parse_defines(args.defines),
                         include_dirs=args.include_dirs, limits=limits_of(args))
    except FxcError as e:
        return None, None, e.diagnostics
    effect = build(comp)
    return comp, effect, comp.diagnostics


def _report(diags: Diagnostics, fmt: str, always: bool = False) -> None:
    if diags.items or (always and fmt == "json"):
        print(diags.render(fmt), file=sys.stderr)


def _warnings(diags: Diagnostics) -> int:
    return sum(d.severity is Severity.WARNING for d in diags.items)


def check(args: Any) -> int:
    """Everything short of writing files: front end, effect model, and every pass lowered to
    GLSL 330 (so errors only lowering finds, e.g. ps_2_0 limits, are reported too)."""
    _, effect, diags = _load(args)
    if effect is not None and not diags.has_errors:
        compile_all(effect)
        _texture_files(args, effect, diags)
        if not effect.techniques:
            # compile (E0502) and render (E0612) refuse it: check should not just say ok
            diags.warning("W0315", f"'{args.file}' has no technique: fxc compile and fxc "
                                   f"render need a 'technique Name {{ pass P {{ ... }} }}' "
                                   f"block (compile one function with -E NAME -T ps_3_0)",
                          Origin(args.file, 1, 1))
    fmt = args.diagnostics_format
    nwarn = _warnings(diags)
    werror = bool(getattr(args, "werror", False)) and nwarn > 0 and effect is not None \
        and not diags.has_errors
    if werror and fmt == "json":        # one JSON document on stderr (as fxc compile's)
        diags.error("E0510", werror_failure(args.file, nwarn))
    _report(diags, fmt, always=True)
    if werror:
        if fmt != "json":
            print(werror_failure(args.file, nwarn), file=sys.stderr)
        return 1
    if effect is None or diags.has_errors:
        return 1
    npasses = sum(len(t.passes) for t in effect.techniques)
    print(f"{args.file}: ok ({counted(len(effect.techniques), 'technique')}, "
          f"{counted(npasses, 'pass')}, {counted(nwarn, 'warning')})")
    return 0


def _texture_files(args: Any, effect: Effect, diags: Diagnostics) -> None:
    """W0314 where a texture's ResourceName finds no file the runtime would load (it is
    looked up as the runtime does: the effect's folder, then each -I folder, letter case and
    Windows separators tolerated; outside those folders only with --allow-path): ``fxc render``
    would stop there with E0604, so check says so, at the annotation. A texture no pass
    samples is never loaded, so its file is not looked for."""
    base = os.path.dirname(os.path.abspath(args.file))
    search = list(args.include_dirs or ())
    limits = limits_of(args)
    for tex in effect.textures:
        if not tex.resource_name or tex.render_target or tex.depth_target:
            continue
        if not tex.used_by:
            # no pass samples it, so no render loads it (the runtime loads what the executed
            # technique reaches): "fxc render needs --texture" was untrue, and -W failed on it
            continue
        loc = tex.resource_location or tex.location
        where = Origin(loc.file, loc.line, loc.col) if loc is not None else None
        path = resolve_resource(tex.resource_name, base, search)
        if path is None:
            diags.warning("W0314", f"texture '{tex.name}': image file '{tex.resource_name}' "
                                   f"not found in the effect's folder or the -I folders "
                                   f"(fxc render needs --texture {tex.name}=FILE)", where)
        elif not path_allowed(path, [base, *search], limits):
            diags.warning("W0314", f"texture '{tex.name}': '{tex.resource_name}' is outside "
                                   f"the effect's folder and the -I folders (fxc render "
                                   f"needs --allow-path DIR)", where)


def info(args: Any) -> int:
    _, effect, diags = _load(args)
    _report(diags, args.diagnostics_format)
    if effect is None or diags.has_errors:
        return 1
    if args.json:
        print(json.dumps(effect.to_json(), indent=2))
        return 0
    _tables(effect)
    if getattr(args, "registers", False):
        _registers(effect)
    return 0


# --- rich tables ---------------------------------------------------------------------------------

def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "{" + ", ".join(_fmt(x) for x in v) + "}"
    if isinstance(v, str):
        return v
    return str(v)


def _anns(anns: list[Annotation]) -> str:
    return "\n".join(f"{a.name}={_fmt(a.value)}" for a in anns)


def _script(cmds: list[ScriptCommand] | None) -> str:
    if cmds is None:
        return ""
    out = []
    for c in cmds:
        idx = str(c.index) if c.index and c.command == "RenderColorTarget" else ""
        val = f"{c.value}{c.index}" if c.command == "Clear" and c.index else c.value
        out.append(f"{c.command}{idx}={val};")
    return " ".join(out)


def _tables(e: Effect) -> None:
    from rich.console import Console
    con = Console(width=max(120, Console().width))
    con.print(f"[bold]{e.path}[/bold]  pack_matrix={e.pack_matrix}")
    sg = e.standards_global
    if sg is not None:
        con.print(f"STANDARDSGLOBAL {_fmt(sg.version)}: class={sg.script_class} "
                  f"order={sg.script_order} output={sg.script_output} script={_script(sg.script)}")
    t = folded_table("Parameters",
                     ("name", "type", "semantic", "annotations", "initial", "used by"))
    for prm in e.parameters:
        ty = prm.type + (f"[{prm.array_size}]" if prm.array_size else "") + (
            " (row_major)" if prm.row_major else "")
        t.add_row(prm.name, ty, prm.semantic or "", _anns(prm.annotations), _fmt(prm.initial),
                  "\n".join(prm.used_by))
    con.print(t)
    if e.textures:
        t = folded_table("Textures", ("name", "type", "semantic", "resource", "size", "format",
                                      "used by"))
        for x in e.textures:
            size = (f"{x.dimensions[0]}x{x.dimensions[1]}" if x.dimensions else
                    f"ratio {_fmt(list(x.viewport_ratio))}" if x.viewport_ratio else "")
            t.add_row(x.name, f"{x.type} ({x.resource_type})", x.semantic or "",
                      x.resource_name or "", size, x.format or "", "\n".join(x.used_by))
        con.print(t)
    if e.samplers:
        t = folded_table("Samplers", ("name", "type", "texture", "states", "used by"))
        for s in e.samplers:
            t.add_row(s.name, s.type, s.texture or "",
                      "\n".join(f"{k}={_fmt(v)}" for k, v in s.states.items()),
                      "\n".join(s.used_by))
        con.print(t)
    t = folded_table("Techniques", ("technique", "pass", "shaders", "states", "script"))
    for tech in e.techniques:
        head = tech.name + f" ({tech.kind}" + (f", group {tech.group}" if tech.group else "") + ")"
        t.add_row(head, "", "", "", _script(tech.script))
        for p in tech.passes:
            shaders = "\n".join(
                f"{st}: " + ("asm" if r.asm else "NULL" if r.entry is None else
                             f"{r.profile} {r.entry}({', '.join(_args(r))})")
                for st, r in p.shaders.items())
            sts = "\n".join(f"{s.name}{'' if s.index is None else f'[{s.index}]'}="
                            + (f"<{s.parameter}>" if s.parameter else _fmt(s.value))
                            for s in p.states)
            t.add_row("", p.name, shaders, sts, _script(p.script))
    con.print(t)


def _stage_rows(prog: Any, u: Any) -> list[tuple[str, tuple[int, int] | None]]:
    """(stage tag, registers) for each stage that reads uniform ``u``: D3D9 vertex and pixel
    shaders have separate constant files, so vs c0 and ps c0 are different registers and one
    parameter can sit in different registers in each stage (``UniformInfo.stage_registers``)."""
    tags = {"vertex": "vs", "pixel": "ps"}
    if u.stage_registers:
        return [(tags.get(st, st), u.stage_registers.get(st)) for st in u.stages]
    # A Program built without per-stage reflection: find the stages by the name's use.
    pat = re.compile(rf"\b{re.escape(u.name)}\b")
    used = [tag for tag, st in (("vs", prog.vertex), ("ps", prog.fragment))
            if st is not None and pat.search(st.code)]
    return [(tag, u.registers) for tag in used] or [("-", u.registers)]


def _reg_text(rs: str, regs: tuple[int, int] | None) -> str:
    if regs is None:
        return ""
    return f"{rs}{regs[0]}" + (f"..{rs}{regs[0] + regs[1] - 1}" if regs[1] > 1 else "")


def _registers(e: Effect) -> None:
    """The D3D constant-register map, from the compiled passes' reflection (when the compiler
    can compile them; otherwise say why)."""
    from rich.console import Console
    con = Console()
    t = folded_table("Constant registers", ("pass", "stage", "parameter", "type", "registers"))
    for tech in e.techniques:
        for p in tech.passes:
            try:
                prog = e.compile(tech.name, p.name)
            except FxcError as err:
                con.print(f"{tech.name}/{p.name}: cannot compile ({err})")
                continue
            for u in prog.uniforms:
                for tag, regs in _stage_rows(prog, u):   # one row per stage that reads it
                    t.add_row(f"{tech.name}/{p.name}", tag, u.parameter, u.type,
                              _reg_text(u.register_set, regs))
    con.print(t)


def _args(r: Any) -> list[str]:
    """Compile arguments as written; a derived one (a D3DX preshader) says so."""
    return [f"derived: {a}" if i in r.derived else a for i, a in enumerate(r.args)]
