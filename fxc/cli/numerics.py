"""``fxc stability FILE`` and ``fxc accuracy FILE -t TECH``.

Input:  the parsed ``argparse`` namespace of ``fxc.cli``: file, technique, pass_name, json,
        defines, include_dirs; ``strict``/``precision`` for stability; ``size``, ``reps``,
        ``gpu``/``cpu`` for accuracy.
Output: a rich table on stdout (or, with ``--json``, the report's ``to_json()``).
        stability: one row per source expression that produced NaN/Inf from finite operands
        (location, expression, kind, trigger inputs, lanes), then (``--bits N``) one row per
        expression where float32 first loses more than N bits against float64 (location,
        expression, bits lost, trigger and the worst input, float32 vs float64, suggested
        stable form); accuracy: time (GPU/wall) | max
        abs err | max rel err | max ulp | worst input.
Exit status: stability 0 (it is a report), 1 with ``--strict`` when issues or losses were found;
accuracy 0, or 1 when the check is not available (the reason is printed).
"""
from __future__ import annotations

import json
import sys
from typing import Any

from fxc.analysis import numerics
from fxc.cli.options import parse_defines
from fxc.diagnostics import FxcError


def run(args: Any) -> int:
    if args.command == "stability":
        return stability(args)
    return accuracy(args)


def _console() -> Any:
    from rich.console import Console
    return Console(highlight=False, soft_wrap=False, width=max(140, Console().width))


def stability(args: Any) -> int:
    rep = numerics.stability(args.file, args.technique, args.pass_name,
                             precision=args.precision, defines=parse_defines(args.defines),
                             include_dirs=tuple(args.include_dirs),
                             bits=args.bits if args.bits and args.bits > 0 else None)
    if args.json:
        print(json.dumps(rep.to_json(), indent=2))
    else:
        _print_stability(rep)
        _print_losses(rep)
    return 1 if args.strict and (rep.issues or rep.losses) else 0


def _print_losses(rep: numerics.StabilityReport) -> None:
    if rep.bits is None:
        return
    from rich.table import Table
    con = _console()
    if not rep.losses:
        con.print(f"{rep.path}: float32 loses at most {rep.bits:g} bits against float64")
        return
    table = Table(title=f"precision loss in {rep.path} (float32 loses > {rep.bits:g} of 24 bits "
                        "against float64, finite values)")
    table.add_column("location", no_wrap=True)
    for col in ("pass / stage", "expression", "bits lost", "input (worst lane)",
                "float32 / float64", "stable form"):
        table.add_column(col, overflow="fold")
    for x in rep.losses:
        passes = f"{x.technique}/{x.pass_name}" + (f" (+{len(x.also)})" if x.also else "")
        vals = ", ".join(f"{v:.6g}" for v in x.float32) + " / " + \
            ", ".join(f"{v:.6g}" for v in x.float64)
        bits = f"{x.bits:.1f}" + (f" ({x.kind})" if x.kind != "rounding" else "")
        table.add_row(x.where, f"{passes} {x.stage}", x.expression, bits,
                      _trigger_text(x.trigger), vals, x.suggestion or "")
    con.print(table)
    con.print(f"{len(rep.losses)} precision loss(es)")


def _trigger_text(t: numerics.Trigger) -> str:
    return t.value if not t.input else f"{t.input} = {t.value}"


def _print_stability(rep: numerics.StabilityReport) -> None:
    from rich.table import Table
    con = _console()
    table = Table(title=f"stability of {rep.path} ({rep.precision}, NaN/Inf from finite "
                        "operands)", show_lines=False)
    table.add_column("location", no_wrap=True)
    for col in ("pass / stage", "expression", "kind", "triggered by", "lanes"):
        table.add_column(col, overflow="fold")
    for i in rep.issues:
        trig = ", ".join(_trigger_text(t) for t in i.triggers[:4])
        if len(i.triggers) > 4:
            trig += f", ... (+{len(i.triggers) - 4})"
        passes = f"{i.technique}/{i.pass_name}" + (f" (+{len(i.also)})" if i.also else "")
        kind = i.kind if rep.precision != "both" else f"{i.kind} ({i.precision})"
        table.add_row(i.where, f"{passes} {i.stage}", i.expression, kind,
                      trig, str(i.lanes))
    if rep.issues:
        con.print(table)
    else:
        con.print(f"{rep.path}: no NaN/Inf from finite inputs ({rep.precision})")
    for c in rep.checked:
        con.print(f"  checked {c}")
    for s in rep.skipped:
        con.print(f"  [yellow]skipped[/yellow] {s}")
    for n in rep.notes:
        con.print(f"  note: {n}")
    con.print(f"{len(rep.issues)} issue(s)")


def _size(text: str | None) -> tuple[int, int]:
    """--size WxH, checked as `fxc render` checks it (E0605); 128x128 probe pixels by default."""
    from fxc.cli.render import _size as render_size
    return render_size(text) or (128, 128)


def accuracy(args: Any) -> int:
    gpu = True if args.gpu else (False if args.cpu else None)
    try:
        rep = numerics.accuracy(args.file, args.technique, args.pass_name, size=_size(args.size),
                                reps=args.reps, gpu=gpu, defines=parse_defines(args.defines),
                                include_dirs=tuple(args.include_dirs))
    except FxcError:
        raise
    except Exception as e:  # no GL context, or the compiled pass does not link/run
        print(f"fxc accuracy: not available: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(rep.to_json(), indent=2))
        return 0
    from rich.table import Table
    con = _console()
    table = Table(title=f"accuracy of {rep.technique}/{rep.pass_name} ({rep.entry}) on "
                        f"{rep.device}, {rep.size[0]}x{rep.size[1]} pixels, {rep.reps} draws")
    for col in ("time (GPU/wall)", "max abs err", "max rel err", "max ulp (mean)",
                "f32 interp ulp", "worst input"):
        table.add_column(col, overflow="fold")
    gpu_t = f"{rep.gpu_time_ms:.3f} ms" if rep.gpu_time_ms is not None else "n/a"
    w = rep.worst
    worst = ""
    if w:
        ins = "; ".join(f"{k}=({', '.join(f'{x:.6g}' for x in v)})" for k, v in
                        w["inputs"].items())
        worst = (f"pixel {tuple(w['pixel'])} {w['output']}.{w['component']}: gpu {w['gpu']:.9g}"
                 f" vs ref {w['reference']:.9g}; {ins}")
    table.add_row(f"{gpu_t} / {rep.wall_time_ms:.3f} ms", f"{rep.max_abs:.3g}",
                  f"{rep.max_rel:.3g}", f"{rep.max_ulp} ({rep.mean_ulp:.2f})",
                  str(rep.f32_max_ulp), worst)
    con.print(table)
    if rep.nonfinite_mismatch:
        con.print(f"  [yellow]{rep.nonfinite_mismatch} pixel(s) NaN/Inf on one side only[/yellow]")
    for n in rep.notes:
        con.print(f"  note: {n}")
    return 0
