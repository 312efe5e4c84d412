"""Whole-technique error of every seed sample: ``fxc accuracy SCENE.toml --whole`` for each
``samples/*.toml`` (its first object or post effect, technique, parameters, camera, input).

Run: ``.venv/bin/python benches/bench_reference.py [--json]``; prints a Markdown table (the
one in benches/README.md) of max abs error and PSNR against the ideal float64 reference, the
part the target formats cause, the part float32 arithmetic adds, and the first pass over 2/255.
"""
from __future__ import annotations

import glob
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from fxc.analysis.whole import whole_accuracy  # noqa: E402


def _f(v: float, psnr: bool = False) -> str:
    if math.isinf(v):
        return "inf"
    return f"{v:.1f}" if psnr else f"{v:.2g}"


def main() -> int:
    rows = []
    out = []
    for scene in sorted(glob.glob(os.path.join(HERE, "..", "samples", "*.toml"))):
        t0 = time.perf_counter()
        rep = whole_accuracy(scene, None)
        dt = time.perf_counter() - t0
        name = os.path.basename(scene)
        out.append({"scene": name, "seconds": dt, **rep.to_json()})
        t, f, a = rep.total, rep.formats, rep.arithmetic
        rows.append(f"| {name} | {rep.technique} | {len(rep.passes)} | {_f(t.max_abs)} / "
                    f"{_f(t.psnr, True)} | {_f(f.max_abs)} / {_f(f.psnr, True)} | "
                    f"{_f(a.max_abs)} / {_f(a.psnr, True)} | {rep.first_pass_over or '-'} | |")
        print(rows[-1], file=sys.stderr, flush=True)
    if "--json" in sys.argv:
        print(json.dumps(out, indent=2))
        return 0
    print("| scene | technique | passes | total: max abs / PSNR dB | formats | arithmetic | "
          "first pass > 2/255 | GPU machine: total |")
    print("|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
