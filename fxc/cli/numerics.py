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
        ``--whole``: the technique's final image on the GPU path against the float64 reference
        (fxc/analysis/whole.py): one row each for total error (ideal float64 targets), the
        part the target formats cause (emulated vs ideal) and the part float32 arithmetic
        adds (GPU vs emulated); then one row per pass and the first pass over --threshold.
        ``--rounds N`` (fxc/analysis/rounds.py): the same three errors, one row per round
        count 1..N (a LoopByCount parameter, or frames), and the first round over --threshold.
Exit status: stability 0 (it is a report), 1 with ``--strict`` when issues or losses were found;
accuracy 0, or 1 when the check is not available (the reason is printed).
Invariants: the figures are the analyses' own (``fxc.analysis.numerics``, ``halfprec``,
        ``iterations``, ``whole``, ``rounds``); this module formats them, and ``--json`` is the
        report's ``to_json()`` unchanged.
"""
from __future__ import annotations

import json
import sys
from typing import Any, Sequence

from fxc.analysis import halfprec, iterations, numerics
from fxc.cli.options import counted, folded_table, parse_defines
from fxc.diagnostics import FxcError


def run(args: Any) -> int:
    if args.command == "stability":
        return stability(args)
    return accuracy(args)


def _console() -> Any:
    from rich.console import Console
    return Console(highlight=False, soft_wrap=False, width=max(140, Console().width))


def stability(args: Any) -> int:
    defines, dirs = parse_defines(args.defines), tuple(args.include_dirs)
    rep = numerics.stability(args.file, args.technique, args.pass_name,
                             precision=args.precision, defines=defines, include_dirs=dirs,
                             bits=args.bits if args.bits and args.bits > 0 else None)
    loops = None
    if getattr(args, "iterations", False):
        loops = iterations.iterations(args.file, args.technique, args.pass_name,
                                      uniforms=_set_values(getattr(args, "set_uniforms", [])),
                                      defines=defines, include_dirs=dirs)
    half = None
    tol = getattr(args, "half_tol", 0.0)
    if tol and tol > 0:
        half = halfprec.half_changes(args.file, args.technique, args.pass_name, tol=tol,
                                     defines=defines, include_dirs=dirs)
    if args.json:
        d = rep.to_json()
        if loops is not None:
            d["loops"] = loops.to_json()["loops"]
        if half is not None:
            d["half"] = half.to_json()
        print(json.dumps(d, indent=2))
    else:
        _print_stability(rep)
        _print_losses(rep)
        if loops is not None:
            _print_loops(loops)
        if half is not None and half.uses_half:
            _print_half(half)
    found = rep.issues or rep.losses or (half is not None and half.changes)
    return 1 if args.strict and found else 0


def _set_values(items: list[str]) -> dict[str, list[float]]:
    """``--set NAME=V[,V...]`` -> {NAME: [V, ...]}; a bad item is a usage error (exit 2)."""
    out: dict[str, list[float]] = {}
    for item in items:
        name, eq, vals = item.partition("=")
        try:
            if not eq or not name:
                raise ValueError
            out[name.strip()] = [float(v) for v in vals.split(",")]
        except ValueError:
            print(f"fxc stability: --set expects NAME=V[,V...], got '{item}'", file=sys.stderr)
            raise SystemExit(2) from None
    return out


def _sampled(n: int) -> list[int]:
    """Iterations to show in the table: 1, 2, 4, 8, ... and the last."""
    ks, k = [], 1
    while k < n:
        ks.append(k)
        k *= 2
    return ks + [n] if n else ks


def _located_table(title: str, columns: tuple[str, ...]) -> Any:
    """A rich Table of source sites: the location column, then ``columns`` (folded)."""
    table = folded_table(title, ())
    table.add_column("location", no_wrap=True)
    for col in columns:
        table.add_column(col, overflow="fold")
    return table


def _pair(a: Sequence[float], b: Sequence[float]) -> str:
    """Two lane values side by side: "a0, a1 / b0, b1"."""
    return ", ".join(f"{v:.6g}" for v in a) + " / " + ", ".join(f"{v:.6g}" for v in b)


def _print_loops(rep: iterations.IterationReport) -> None:
    con = _console()
    if not rep.loops:
        con.print(f"{rep.path}: no loops run")
        return
    table = _located_table(f"error against the iteration count in {rep.path} (float32 vs "
                           "float64, loop-carried variables, max over lanes)",
                           ("loop", "variable", "iterations", "bits lost at iteration k",
                            "max abs err (last)"))
    for x in rep.loops:
        for var, pts in x.series.items():
            by_k = {p.k: p for p in pts}
            cells = [f"{k}: {by_k[k].max_bits:.1f}" for k in _sampled(x.iterations) if k in by_k]
            table.add_row(x.where, x.text, var, str(x.iterations), "  ".join(cells),
                          f"{pts[-1].max_abs:.3g}" if pts else "")
    con.print(table)
    for s in rep.skipped:
        con.print(f"  [yellow]skipped[/yellow] {s}")


def _print_half(rep: halfprec.HalfReport) -> None:
    con = _console()
    if not rep.changes:
        con.print(f"{rep.path}: fp16 evaluation of half code stays within {rep.tol:g} of float32")
        return
    table = _located_table(f"half precision in {rep.path} (fp16 moves the value more than "
                           f"{rep.tol:g} from float32)",
                           ("pass / stage", "expression", "rel. error", "input (worst lane)",
                            "fp16 / float32"))
    for x in rep.changes:
        ins = "; ".join(f"{k} = ({', '.join(f'{v:.6g}' for v in vs)})"
                        for k, vs in x.inputs.items())
        vals = _pair(x.half, x.float32)
        err = f"{x.rel_error:.3g}" + (f" ({x.kind})" if x.kind != "rounding" else "")
        table.add_row(x.where, f"{x.technique}/{x.pass_name} {x.stage}", x.expression, err,
                      ins, vals)
    con.print(table)
    con.print(counted(len(rep.changes), 'half-precision change'))


def _print_losses(rep: numerics.StabilityReport) -> None:
    if rep.bits is None:
        return
    con = _console()
    if not rep.losses:
        con.print(f"{rep.path}: float32 loses at most {rep.bits:g} bits against float64")
        return
    table = _located_table(f"precision loss in {rep.path} (float32 loses > {rep.bits:g} of 24 "
                           "bits against float64, finite values)",
                           ("pass / stage", "expression", "bits lost", "input (worst lane)",
                            "float32 / float64", "stable form"))
    for x in rep.losses:
        passes = f"{x.technique}/{x.pass_name}" + (f" (+{len(x.also)})" if x.also else "")
        vals = _pair(x.float32, x.float64)
        bits = f"{x.bits:.1f}" + (f" ({x.kind})" if x.kind != "rounding" else "")
        table.add_row(x.where, f"{passes} {x.stage}", x.expression, bits,
                      _trigger_text(x.trigger), vals, x.suggestion or "")
    con.print(table)
    con.print(counted(len(rep.losses), 'precision loss'))


def _trigger_text(t: numerics.Trigger) -> str:
    return t.value if not t.input else f"{t.input} = {t.value}"


def _print_stability(rep: numerics.StabilityReport) -> None:
    con = _console()
    table = _located_table(f"stability of {rep.path} ({rep.precision}, NaN/Inf from finite "
                           "operands)",
                           ("pass / stage", "expression", "kind", "triggered by", "lanes"))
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
    con.print(counted(len(rep.issues), 'issue'))


def _size(text: str | None) -> tuple[int, int]:
    """--size WxH, checked as `fxc render` checks it (E0605); 128x128 probe pixels by default."""
    from fxc.cli.render import _size as render_size
    return render_size(text) or (128, 128)


def accuracy(args: Any) -> int:
    if getattr(args, "rounds", None) is not None:
        return rounds(args)
    if getattr(args, "whole", False):
        return whole(args)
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
    con = _console()
    table = folded_table(f"accuracy of {rep.technique}/{rep.pass_name} ({rep.entry}) on "
                         f"{rep.device}, {rep.size[0]}x{rep.size[1]} pixels, {rep.reps} draws",
                         ("time (GPU/wall)", "max abs err", "max rel err", "max ulp (mean)",
                          "f32 interp ulp", "worst input"))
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
        con.print(f"  [yellow]{counted(rep.nonfinite_mismatch, 'pixel')} NaN/Inf on one side "
                  f"only[/yellow]")
    for n in rep.notes:
        con.print(f"  note: {n}")
    return 0


def _err(c: Any) -> tuple[str, str, str]:
    w = c.worst
    worst = ""
    if w:
        worst = (f"({w['x']}, {w['y']}): " + ", ".join(f"{v:.6g}" for v in w["gpu"]) + " vs "
                 + ", ".join(f"{v:.6g}" for v in w["reference"]))
    return f"{c.max_abs:.3g}", f"{c.psnr:.1f}", worst


def _whole_inputs(args: Any) -> tuple[bool | None, Any, dict[str, Any]]:
    """--gpu/--cpu, --input and --set of ``accuracy --whole`` and ``--rounds``."""
    from fxc.cli.render import _pairs
    gpu = True if args.gpu else (False if args.cpu else None)
    image = None
    if args.input_image:
        from fxc.runtime.textures import read_image
        image = read_image(args.input_image).faces[0][0]
    return gpu, image, _pairs(args.set, "--set")


def _whole_run(args: Any, run: Any) -> Any:
    """Run ``accuracy --whole`` or ``--rounds`` (``run(**common options)``) with the options
    both share; prints the JSON under --json. None (after a message) when there is no GL
    context; FxcError (bad input) propagates to the located report."""
    from fxc.cli.render import _size as render_size
    gpu, image, params = _whole_inputs(args)
    try:
        rep = run(size=render_size(args.size), params=params, input=image,
                  threshold=args.threshold, gpu=gpu, defines=parse_defines(args.defines),
                  include_dirs=tuple(args.include_dirs))
    except FxcError:
        raise
    except RuntimeError as e:  # no GL context
        print(f"fxc accuracy: not available: {type(e).__name__}: {e}", file=sys.stderr)
        return None
    if args.json:
        print(json.dumps(rep.to_json(), indent=2))
    return rep


def rounds(args: Any) -> int:
    from fxc.analysis.rounds import rounds_accuracy
    rep = _whole_run(args, lambda **kw: rounds_accuracy(args.file, args.technique, args.rounds,
                                                         by=args.rounds_of, **kw))
    if rep is None or args.json:
        return 1 if rep is None else 0
    con = _console()
    what = "frames" if rep.by == "frames" else f"LoopByCount={rep.by}"
    table = folded_table(f"{rep.path} technique {rep.technique} on {rep.device}, "
                         f"{rep.size[0]}x{rep.size[1]}: final image against float64 per round "
                         f"({what}): max abs / PSNR dB",
                         ("round", "total (GPU vs ideal)", "target formats (emulated vs ideal)",
                          "float32 arithmetic (GPU vs emulated)", "worst pixel (total)"))
    for r in rep.rounds:
        cells = [f"{_err(c)[0]} / {_err(c)[1]}" for c in (r.total, r.formats, r.arithmetic)]
        w = r.total.worst
        table.add_row(str(r.k), *cells, f"({w['x']}, {w['y']})" if w else "")
    con.print(table)
    over = rep.first_round_over
    con.print(f"first round over {rep.threshold:.3g}: {over if over is not None else 'none'}")
    for n in rep.notes:
        con.print(f"  note: {n}")
    return 0


def whole(args: Any) -> int:
    from fxc.analysis.whole import whole_accuracy
    rep = _whole_run(args, lambda **kw: whole_accuracy(args.file, args.technique,
                                                        frames=args.frames, **kw))
    if rep is None or args.json:
        return 1 if rep is None else 0
    from rich.table import Table
    con = _console()
    table = folded_table(f"{rep.path} technique {rep.technique} on {rep.device}, "
                         f"{rep.size[0]}x{rep.size[1]}: final image against float64",
                         ("error", "max abs", "PSNR dB", "pixels > threshold",
                          "worst pixel (x, y): GPU vs reference"))
    for label, c in (("total (GPU vs ideal targets)", rep.total),
                     ("target formats (emulated vs ideal)", rep.formats),
                     ("float32 arithmetic (GPU vs emulated)", rep.arithmetic)):
        m, p, w = _err(c)
        table.add_row(label, m, p, str(c.over), w)
    con.print(table)
    ptab = Table(title="per pass (colour target 0 after the pass): max abs / PSNR dB")
    for col in ("#", "pass", "target", "total", "formats", "arithmetic"):
        ptab.add_column(col)
    for row in rep.passes:
        cells = []
        for key in ("total", "formats", "arithmetic"):
            r = row.get(key)
            cells.append(f"{r['max_abs']:.3g} / {r['psnr']:.1f}" if r else "")
        ptab.add_row(str(row["index"]), row["pass"], row["target"], *cells)
    con.print(ptab)
    t = f"{rep.threshold:.3g}"
    con.print(f"first pass over {t}: {rep.first_pass_over or 'none'} (against ideal targets); "
              f"{rep.first_pass_over_arithmetic or 'none'} (against emulated formats)")
    if rep.total.excluded:
        con.print(f"  {counted(rep.total.excluded, 'pixel')} on outline edges within rounding of a "
                  f"sample left out")
    for n in rep.notes:
        con.print(f"  note: {n}")
    return 0
