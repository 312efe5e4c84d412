"""``fxc tradeoff FILE [-t TECH] --vary NAME=v1,v2,... [--vary ...]``.

Input:  the argparse namespace of ``fxc tradeoff`` (file, technique, vary, best, reps, size,
        input, metric, json, plot, device, -D/-I, limits).
Output: a rich table on stdout, one row per variant sorted by GPU time (median of ``--reps``
        timer queries), its error against the most accurate variant's reference image (max
        abs, RMS, PSNR, worst pixel), the Pareto front marked ``*``, and with ``precision``
        varied the reference-side error of each variant (``ref max``/``ref RMS``: its own
        float64 or real-fp16 reference against the best's); or ``--json``;
        ``--plot FILE.png`` writes error against time, one labelled point per variant, the
        front joined by a line (matplotlib, Agg backend, imported only here).
Exit status: 0, or 1 on errors (located diagnostics).
Invariants: variants, timings, errors and the Pareto front are ``fxc.analysis.tradeoff``'s; this
        module formats them; matplotlib is imported only for ``--plot``.
"""
from __future__ import annotations

import json
from typing import Any

from fxc.analysis.tradeoff import TradeoffReport, tradeoff
from fxc.cli.options import limits_of, name_values, parse_defines


def _pairs(items: list[str]) -> dict[str, str]:
    """``--best`` NAME=VALUE items; E0575 (the variants' code) for a malformed one."""
    from fxc.analysis.variants import vary_error
    return name_values(items, lambda it: vary_error(f"--best {it!r}: expected NAME=VALUE"))


def run(args: Any) -> int:
    from fxc.cli.render import _device, _size
    from fxc.runtime.textures import check_output_path
    if args.plot:
        check_output_path(args.plot)         # before the renders: a bad path costs nothing
    rep = tradeoff(args.file, args.vary, technique=args.technique, reps=args.reps,
                   size=_size(args.size), gpu=_device(args), defines=parse_defines(args.defines),
                   include_dirs=tuple(args.include_dirs), input_image=args.input_image,
                   best=_pairs(args.best), metric=args.metric, limits=limits_of(args))
    if args.plot:
        write_plot(rep, args.plot)
    if args.json:
        print(json.dumps(rep.to_json(), indent=2))
    else:
        print_table(rep)
        if args.plot:
            print(f"wrote {args.plot}")
    return 0


def print_table(rep: TradeoffReport) -> None:
    from rich.console import Console
    from rich.table import Table
    con = Console(highlight=False, soft_wrap=False, width=max(120, Console().width))
    table = Table(title=f"trade-off of {rep.path} ({rep.technique}), {rep.size[0]}x{rep.size[1]}"
                        f" on {rep.device}; GPU time: median of {rep.reps} timer queries; error "
                        f"against the {rep.reference} image of {rep.best}")
    table.add_column("front", justify="center")
    table.add_column("variant", overflow="fold")
    for col in ("GPU ms", "max abs err", "RMS err", "PSNR dB"):
        table.add_column(col, justify="right")
    with_ref = any(r.ref_rms is not None for r in rep.rows)
    if with_ref:
        table.add_column("ref max", justify="right")
        table.add_column("ref RMS", justify="right")
    table.add_column("worst pixel", overflow="fold")
    for r in rep.rows:
        w = r.worst
        worst = (f"({w['pixel'][0]}, {w['pixel'][1]}).{w['channel']}: {w['gpu']:.5g} vs "
                 f"{w['reference']:.5g}") if r.max_abs > 0 else ""
        psnr = "inf" if r.psnr == float("inf") else f"{r.psnr:.1f}"
        label = r.label + (" [dim](reference)[/dim]" if r.best else "")
        ref_cols = [f"{r.ref_max_abs:.3g}" if r.ref_max_abs is not None else "",
                    f"{r.ref_rms:.3g}" if r.ref_rms is not None else ""] if with_ref else []
        table.add_row("*" if r.pareto else "", label, f"{r.time_ms:.3f}", f"{r.max_abs:.3g}",
                      f"{r.rms:.3g}", psnr, *ref_cols, worst)
    con.print(table)
    con.print(f"* = Pareto front (no other variant is both faster and more accurate, "
              f"by {rep.metric} error)")
    for n in rep.notes:
        con.print(f"  note: {n}")


def plot_points(rep: TradeoffReport) -> list[tuple[str, float, float, bool]]:
    """(label, GPU ms, error, on the front) of each variant: what ``write_plot`` draws."""
    return [(r.label, r.time_ms, r.error(rep.metric), r.pareto) for r in rep.rows]


def ref_points(rep: TradeoffReport) -> list[tuple[str, float, float]]:
    """(label, GPU ms, reference-side error) of each variant that has one (``precision`` varied:
    its own float64 or fp16 reference against the best's float64 image), drawn as hollow
    markers so the plot splits the error of the arithmetic's precision from the GPU's."""
    out = []
    for r in rep.rows:
        e = r.ref_rms if rep.metric == "rms" else r.ref_max_abs
        if e is not None:
            out.append((r.label, r.time_ms, e))
    return out


def build_figure(rep: TradeoffReport) -> Any:
    """The matplotlib Figure of error against time (Agg canvas; nothing is shown)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    pts = plot_points(rep)
    fig = Figure(figsize=(7.0, 4.8), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    xs = [p[1] for p in pts]
    ys = [p[2] for p in pts]
    colors = ["tab:red" if p[3] else "tab:blue" for p in pts]
    ax.scatter(xs, ys, c=colors, zorder=3)
    refs = ref_points(rep)
    if refs:
        ax.scatter([p[1] for p in refs], [p[2] for p in refs], facecolors="none",
                   edgecolors="tab:gray", zorder=3, label="reference side (float64 / fp16)")
    front = sorted((p for p in pts if p[3]), key=lambda p: p[1])
    if len(front) > 1:
        ax.plot([p[1] for p in front], [p[2] for p in front], color="tab:red", linewidth=1,
                zorder=2, label="Pareto front")
    if len(front) > 1 or refs:
        ax.legend(loc="best", fontsize=8)
    for label, x, y, _ in pts:
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(5, 4), fontsize=7)
    device = rep.device.split(" (")[0]
    ax.set_xlabel(f"GPU time, ms (median of {rep.reps} timer queries, {device})")
    ax.margins(x=0.12, y=0.08)
    ax.set_ylabel(f"{rep.metric} error against the {rep.reference} image of the best")
    ax.set_title(f"{rep.path} ({rep.technique}): error against time")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def write_plot(rep: TradeoffReport, path: str) -> None:
    """``path`` (PNG) written atomically, as every fxc output file is."""
    import os
    import tempfile
    from fxc.runtime.errors import error
    fig = build_figure(rep)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".plot-", suffix=".png")
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png")
        os.replace(tmp, path)
    except OSError as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise error("E0616", f"cannot write plot '{path}': {e.strerror or e}") from None
