"""The seed's trade-offs (``make demo``'s: fxc.cli.demo.TRADEOFFS) as Markdown tables.

For each: every variant's GPU time (median of ``--reps`` renders, each timed by GL timer
queries), its error against the most accurate variant's image (float64 reference where the
trade-off's report says ``float64``, else that variant's GPU image) and whether it is on the
Pareto front. ``FXC_BENCH_QUICK=1``: 3 renders per variant and 64x64 post-process images.

    .venv/bin/python benches/bench_tradeoff.py [--reps 15] [--size 128x128] [--cpu|--gpu]
        [--only bloom|blur|pom|blur-half ...]

With ``precision`` varied (blur-half) the table has ``ref max``/``ref RMS``: each variant's own
reference (float64, real fp16 for half) against the best's float64 image.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Beside the demo's: the blur's half-precision variant (GLSL ES mediump on the GPU, real fp16
# on the reference side: the ref columns).
EXTRA = [("blur-half", "blur.fx", "Main", ["precision=float,half"], "128x128")]


def main(argv: list[str]) -> int:
    from fxc.analysis.tradeoff import tradeoff
    from fxc.cli.demo import TRADEOFFS
    quick = os.environ.get("FXC_BENCH_QUICK") == "1"
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3 if quick else 15)
    ap.add_argument("--size", default="64x64" if quick else None,
                    help="output size of the post-process trade-offs (default: the demo's; "
                         "scenes keep theirs)")
    ap.add_argument("--cpu", action="store_true")
    ap.add_argument("--gpu", action="store_true")
    ap.add_argument("--only", action="append", default=[], metavar="NAME",
                    help="run only these trade-offs (bloom, blur, pom, blur-half)")
    args = ap.parse_args(argv)
    gpu = True if args.gpu else False if args.cpu else None
    for name, file, tech, vary, demo_size in [*TRADEOFFS, *EXTRA]:
        if args.only and name not in args.only:
            continue
        path = str(ROOT / "samples" / file)
        text = None if file.endswith(".toml") else (args.size or demo_size)
        w, _, h = (text or "").partition("x")
        size = (int(w), int(h or w)) if text else None
        t0 = time.perf_counter()
        rep = tradeoff(path, vary, technique=tech, reps=args.reps, size=size, gpu=gpu)
        wall = time.perf_counter() - t0
        print(f"### {name}: {file} {tech}, --vary {' --vary '.join(vary)}\n")
        print(f"{rep.size[0]}x{rep.size[1]}, {rep.device}; GPU time: median of {rep.reps} "
              f"renders; error against the {rep.reference} image of {rep.best}; "
              f"{wall:.0f} s in all\n")
        with_ref = any(r.ref_rms is not None for r in rep.rows)
        ref_head = " ref max | ref RMS |" if with_ref else ""
        print("| variant | GPU ms (llvmpipe) | GPU ms (GPU machine) | max abs | RMS | PSNR dB "
              f"|{ref_head} front |")
        print("|---|---|---|---|---|---|" + ("---|---|" if with_ref else "") + "---|")
        for r in rep.rows:
            psnr = "inf" if r.psnr == float("inf") else f"{r.psnr:.1f}"
            ref = f" {r.ref_max_abs:.3g} | {r.ref_rms:.3g} |" if with_ref else ""
            print(f"| {r.label} | {r.time_ms:.2f} | | {r.max_abs:.3g} | {r.rms:.3g} | {psnr} |"
                  f"{ref} {'*' if r.pareto else ''} |")
        print()
        for n in rep.notes:
            print(f"- note: {n}")
        print(flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
