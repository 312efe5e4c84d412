"""Run every benchmark (benches/bench_*.py) and print their tables: ``make bench``.

Each bench is a standalone script printing a Markdown table; running each in its own process
keeps them independent (no shared warm caches) and lets any helper add a bench_*.py without
touching this file. ``--quick`` sets ``FXC_BENCH_QUICK=1`` in every bench's environment (an
environment variable rather than an argument, so benches need not share an argument parser).
"""
from __future__ import annotations

import os
import pathlib
import platform
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            names = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
        cpu = names[0] if names else cpu
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"{platform.system()} {platform.release()}")


def main(argv: list[str]) -> int:
    env = dict(os.environ)
    if "--quick" in argv:
        env["FXC_BENCH_QUICK"] = "1"
    benches = sorted(HERE.glob("bench_*.py"))
    print(f"# fxc benches\n\nmachine: {machine()}\n")
    failed = 0
    start = time.perf_counter()
    for b in benches:
        print(f"<!-- {b.name} -->", flush=True)
        proc = subprocess.run([sys.executable, str(b)], cwd=HERE.parent, env=env)
        if proc.returncode != 0:
            failed += 1
            print(f"\n{b.name} FAILED (exit {proc.returncode})")
        print(flush=True)
    print(f"{len(benches)} benches, {failed} failed, {time.perf_counter() - start:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
