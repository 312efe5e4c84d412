"""``fxc demo``: render every scene of a folder, one table row per image; a broken sample fails
alone.

Input:  the argparse namespace of ``fxc demo`` (samples folder, output folder, device,
        ``--isolate``, ``--limit``/``--allow-path``).
Output: ``<output>/<scene>[_<variant>].png``, a rich table on stdout, diagnostics on stderr;
        then (``--tradeoffs``, the default) the seed's trade-offs (``TRADEOFFS``: bloom target
        size x taps, blur rounds, parallax steps; those whose file is in the samples folder):
        ``<output>/tradeoff_<name>.png`` (error against GPU time) and ``.json``, one table
        row each; exit 1 when any sample or trade-off failed (the others still run), else 0.

Invariants:
- With ``--isolate`` (the default) each scene renders in its own worker process
  (``python -m fxc.cli.demo --worker``), which sends back one JSON record per image. A worker
  that dies (a GPU driver raising SIGFPE or SIGSEGV on one shader, as llvmpipe does on an
  integer division trap) fails that scene's row as "crashed (SIGFPE)" and the demo goes on with
  the next scene. ``--no-isolate`` renders in this process (faster start, no protection).
- A row is ok, failed (an FxcError: its diagnostics are printed), scene error (the .toml),
  internal error, or crashed; every row is printed whatever happened to the others.
- ``FXC_WORKER_PYTHON`` names the interpreter for workers (default: this one); tests point it
  at a wrapper that crashes on purpose.
- Each trade-off runs as ``python -m fxc tradeoff ... --json --plot`` in its own process (a
  driver crash fails that row only), whatever ``--isolate`` says.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import signal
import subprocess
import sys
import time
from typing import Any

from fxc.cli.options import folded_table, limits_of
from fxc.diagnostics import FxcError
from fxc.runtime.errors import error


def _row(label: str, status: str, message: str = "", **kw: Any) -> dict[str, Any]:
    return {"label": label, "status": status, "message": message, **kw}


def render_scene_jobs(rt: Any, path: str, output: str) -> list[dict[str, Any]]:
    """Render one scene and its variants with ``rt``: one record per image."""
    from fxc.runtime.render import RenderStats
    from fxc.runtime.scene import load_scene
    from fxc.runtime.textures import write_image
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        scene = load_scene(path)
    except FxcError as e:
        return [_row(name, "scene error", e.diagnostics.render())]
    rows = []
    for variant, label in [(None, name)] + [(v.name, f"{name}_{v.name}") for v in scene.variants]:
        stats = RenderStats()
        try:
            img = rt.render_scene(scene, variant=variant, stats=stats)
            write_image(os.path.join(output, f"{label}.png"), img)
            ms = stats.gpu_ms if stats.gpu_ms is not None else stats.wall_ms
            rows.append(_row(label, "ok", size=f"{img.shape[1]}x{img.shape[0]}",
                             technique=stats.technique, passes=stats.passes, draws=stats.draws,
                             kib=stats.target_bytes / 1024, ms=ms))
        except FxcError as e:
            rows.append(_row(label, "failed", e.diagnostics.render()))
        except Exception as e:  # noqa: BLE001 - one broken sample must not stop the demo
            rows.append(_row(label, "internal error",
                             f"{path}: internal error: {type(e).__name__}: {e}"))
    return rows


# The seed's trade-offs: (name, file in the samples folder, technique, --vary items, --size).
# The post effects run at 128x128: their float64 reference (numpy, every pass and tap) costs
# seconds per pass at that size, minutes at 256x256; the scene keeps its own size.
TRADEOFFS: list[tuple[str, str, str, list[str], str | None]] = [
    ("bloom", "bloom.fx", "Bloom", ["BLOOM_SCALE=0.5,0.25,0.125", "BLOOM_TAPS=3,5,7"],
     "128x128"),
    ("blur", "blur.fx", "Repeat", ["Passes=1,2,3,4,5,6,7,8"], "128x128"),
    ("pom", "pom.toml", "POM", ["NumSteps=4,8,16,32,64"], None),
]


def run_tradeoffs(args: argparse.Namespace) -> list[dict[str, Any]]:
    """Each trade-off of ``TRADEOFFS`` whose file is in the samples folder: one record each
    (name, status, message, variants, front, json/plot paths)."""
    python = os.environ.get("FXC_WORKER_PYTHON") or sys.executable
    rows = []
    for name, file, tech, vary, size in TRADEOFFS:
        path = os.path.join(args.samples, file)
        if not os.path.exists(path):
            continue
        plot = os.path.join(args.output, f"tradeoff_{name}.png")
        cmd = [python, "-m", "fxc", "tradeoff", path, "-t", tech, "--reps",
               str(args.tradeoff_reps), "--json", "--plot", plot, *_worker_args(args)]
        for v in vary:
            cmd += ["--vary", v]
        if size:
            cmd += ["--size", size]
        proc = subprocess.run(cmd, capture_output=True, text=True, errors="replace")
        label = f"tradeoff_{name}"
        if proc.returncode < 0:
            rows.append(_row(label, f"crashed ({_signal_name(proc.returncode)})",
                             f"{path}: the trade-off process was killed"))
            continue
        try:
            data = json.loads(proc.stdout)
        except ValueError:
            rows.append(_row(label, "failed", proc.stderr.strip()[-2000:]))
            continue
        with open(os.path.join(args.output, f"{label}.json"), "w", encoding="utf-8") as f:
            json.dump(data, f, indent=2)
        front = [v["label"] for v in data["variants"] if v["pareto"]]
        rows.append(_row(label, "ok", variants=len(data["variants"]), front=front,
                         reference=data["reference"], plot=plot))
    return rows


def _worker_args(args: argparse.Namespace) -> list[str]:
    out = ["--gpu"] if getattr(args, "gpu", False) else ["--cpu"] if getattr(args, "cpu", False) \
        else []
    for item in getattr(args, "limits", None) or ():
        out += ["--limit", item]
    for d in getattr(args, "allow_paths", None) or ():
        out += ["--allow-path", d]
    if getattr(args, "allow_any_path", False):
        out.append("--allow-any-path")
    return out


def _signal_name(rc: int) -> str:
    try:
        return signal.Signals(-rc).name
    except ValueError:
        return f"signal {-rc}"


def render_isolated(path: str, args: argparse.Namespace) -> tuple[list[dict[str, Any]], str]:
    """Render one scene in a worker process: its records and the warnings it rendered."""
    python = os.environ.get("FXC_WORKER_PYTHON") or sys.executable
    cmd = [python, "-m", "fxc.cli.demo", "--worker", path, args.output, *_worker_args(args)]
    proc = subprocess.run(cmd, capture_output=True, text=True, errors="replace")
    name = os.path.splitext(os.path.basename(path))[0]
    if proc.returncode < 0:
        why = _signal_name(proc.returncode)
        return [_row(name, f"crashed ({why})", f"{path}: the worker rendering this scene was "
                     f"killed by {why} (a GPU driver crash?); the other scenes go on"
                     + (f"\n{proc.stderr.strip()[-2000:]}" if proc.stderr.strip() else ""))], ""
    try:
        result = json.loads(proc.stdout.strip().splitlines()[-1])
        return result["rows"], result.get("warnings", "")
    except (IndexError, ValueError, KeyError, TypeError):
        return [_row(name, "internal error", f"{path}: worker exited with status "
                     f"{proc.returncode}: {proc.stderr.strip()[-2000:]}")], ""


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from fxc.cli.render import _device
    from fxc.runtime.textures import check_output_path

    if not os.path.isdir(args.samples):
        raise error("E0613", f"demo: '{args.samples}' is not a folder of scenes (*.toml)")
    scenes = sorted(glob.glob(os.path.join(args.samples, "*.toml")))
    if not scenes:
        raise error("E0613", f"demo: no scenes (*.toml) in '{args.samples}'")
    check_output_path(os.path.join(args.output, "demo.png"))   # the folder, before any render

    # Not a terminal (CI logs, pipes): a fixed width so sample names are not cut.
    console = Console() if sys.stdout.isatty() else Console(width=120)
    err = Console(stderr=True, soft_wrap=True)   # diagnostics keep their own lines
    rt = None
    device = "worker processes" if args.isolate else ""
    if not args.isolate:
        from fxc.runtime.render import Runtime
        rt = Runtime(gpu=_device(args), limits=limits_of(args))
        device = rt.gl.describe()
    else:
        _device(args)   # --gpu with --cpu is a usage error before any worker starts
    table = Table(title=f"fxc demo: {args.samples} ({device})")
    numeric = ("passes", "draws", "targets KiB", "render ms")
    for col in ("sample", "size", "technique", *numeric, "status"):
        table.add_column(col, justify="right" if col in numeric else "left")
    ok = failed = 0
    warnings: list[str] = []
    total = time.perf_counter()
    for path in scenes:
        if rt is None:
            rows, warned = render_isolated(path, args)
            if warned:
                warnings.append(warned)
        else:
            rows = render_scene_jobs(rt, path, args.output)
        for r in rows:
            if r["status"] == "ok":
                ok += 1
                table.add_row(r["label"], r["size"], r["technique"], str(r["passes"]),
                              str(r["draws"]), f"{r['kib']:.0f}", f"{r['ms']:.1f}",
                              "[green]ok[/green]")
            else:
                failed += 1
                table.add_row(r["label"], "-", "-", "-", "-", "-", "-",
                              f"[red]{r['status']}[/red]")
                err.print(r["message"], markup=False, highlight=False)
    console.print(table)
    if args.tradeoffs:
        os.makedirs(args.output, exist_ok=True)
        trows = run_tradeoffs(args)
        if trows:
            tt = folded_table(f"trade-offs: error against GPU time (median of "
                              f"{args.tradeoff_reps} timer queries) -> "
                              f"{args.output}/tradeoff_*.png",
                              ("trade-off", "variants", "reference", "Pareto front", "status"))
            for r in trows:
                if r["status"] == "ok":
                    tt.add_row(r["label"], str(r["variants"]), r["reference"],
                               "; ".join(r["front"]), "[green]ok[/green]")
                else:
                    failed += 1
                    tt.add_row(r["label"], "-", "-", "-", f"[red]{r['status']}[/red]")
                    err.print(r["message"], markup=False, highlight=False)
            console.print(tt)
    if rt is not None and rt.warnings.diagnostics.items:
        warnings.append(rt.warnings.diagnostics.render())
    for w in warnings:
        err.print(w, markup=False, highlight=False)
    console.print(f"{ok} rendered, {failed} failed, {len(scenes)} scenes in "
                  f"{time.perf_counter() - total:.1f} s -> {args.output}")
    return 1 if failed else 0


def worker(argv: list[str]) -> int:
    """``python -m fxc.cli.demo --worker SCENE OUTPUT [--gpu|--cpu] [policy options]``: render
    one scene, print ``{"rows": [...], "warnings": "..."}`` as the last line of stdout."""
    from fxc.cli.parser import _policy
    from fxc.cli.render import _device
    from fxc.runtime.render import Runtime
    ap = argparse.ArgumentParser(prog="fxc demo --worker")
    ap.add_argument("scene")
    ap.add_argument("output")
    ap.add_argument("--gpu", action="store_true")
    ap.add_argument("--cpu", action="store_true")
    _policy(ap)
    args = ap.parse_args(argv)
    name = os.path.splitext(os.path.basename(args.scene))[0]
    try:
        rt = Runtime(gpu=_device(args), limits=limits_of(args))
        rows = render_scene_jobs(rt, args.scene, args.output)
        warned = rt.warnings.diagnostics.render() if rt.warnings.diagnostics.items else ""
    except FxcError as e:
        rows, warned = [_row(name, "failed", e.diagnostics.render())], ""
    except Exception as e:  # noqa: BLE001 - reported as a row, like any other failure
        rows, warned = [_row(name, "internal error", f"{args.scene}: internal error: "
                             f"{type(e).__name__}: {e}")], ""
    print(json.dumps({"rows": rows, "warnings": warned}))
    return 0


if __name__ == "__main__":
    if sys.argv[1:2] != ["--worker"]:
        sys.exit("usage: python -m fxc.cli.demo --worker SCENE OUTPUT [options]")
    sys.exit(worker(sys.argv[2:]))
