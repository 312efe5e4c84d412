"""Compile time as a build sees it: whole ``fxc compile`` processes, side by side with
glslang's HLSL front end, and the goals of issue 12 checked on the numbers of this one run.

Per sample effect (samples/*.fx), the minimum and median over ``--repeats`` runs, each a new
process (start-up, imports and tool processes included, as in a build):

- ``glsl330``: ``fxc compile X --all -T glsl330 -o DIR --no-cache`` (GLSL checked by glslang).
- ``spirv``: ``fxc compile X --all -T spirv -o DIR --no-cache`` (glslang in process where
  ``make setup`` built it, fxc/back/tools/glslang_lib.py, else one glslangValidator process
  per pass; either compiles, validates and disassembles).
- ``hit``: the same spirv command answered from the compile cache (a fresh cache filled once).
- ``glslang``: ``glslangValidator -D -e ENTRY -S vert|frag -V`` once per distinct entry point
  the techniques compile, on a plain-HLSL copy of the effect (benches/hlsl_strip.py), one
  process each: what a build would run to get the same modules from HLSL.
- ``spirv / glslang``: the ratio of the medians (goal <= 0.5).

- ``spirv (server warm)``: the spirv command again with ``fxc server start`` run first (in
  a temporary FXC_SERVER_DIR; stopped at the end): the client process hands the command line
  to the warm server, whose forked child compiles (fxc/cli/handover.py, zygote.py). Wall /
  the client process's own CPU + the server child's CPU on the request's path (its mean per
  run, from the server's counts: ``status``'s ``cpu_s`` less ``cpu_ahead_s``), then in
  brackets what the child spent before the request as a spare (copying the pages a compile
  writes first: fxc/cli/prefault.py) and how many runs a spare served; each run is checked
  to have been served. ``server / glslang``: wall over wall, and client + child CPU (the
  request's path) over glslang's CPU; the line below the table gives it with the spare's CPU
  too. Every other column runs with FXC_NO_SERVER=1: the cold whole-process numbers.

Then one process compiles every sample cold (``fxc compile samples/ -T T -o DIR --no-cache``),
timed whole, divided by the entry points it compiled (goal <= 3.2 ms per entry point).

The batch is timed through the server too (``batch via the server``).

Goals (issue 12): small effect to GLSL 330 well under 0.3 s; spirv/glslang <= 0.5; batch cold
<= 3.2 ms per entry point; cache hit <= 80 ms. Each is printed with its measured value, with
the bare interpreter's start-up (``python -c pass``, and ``-S``: without site, i.e. without the
editable install's import finder, which a pip-installed fxc does not have) for scale, and the
load average before and after (the numbers mean little on a loaded machine).

The child processes run with bytecode caching on (``PYTHONDONTWRITEBYTECODE`` removed, the
first warm-up run writes the .pyc files), as an installed package has them: without .pyc every
process recompiles every module it imports, which more than doubles a compile's start-up.

``--baseline TREE`` adds the same commands run by an earlier checkout, interleaved with this
tree's; ``--baseline-env NAME=VALUE`` runs the baseline with that variable set (with no TREE:
this tree), e.g. ``--baseline-env FXC_GLSLANG_LIB=none`` for glslangValidator processes
against glslang in process, side by side in one run.

Usage: python benches/bench_compile.py [--repeats N] [--quick] [--baseline TREE]
       [--baseline-env NAME=VALUE] [samples/x.fx ...]
"""
from __future__ import annotations

import argparse
import os
import pathlib
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benches"))

import hlsl_strip  # noqa: E402

from fxc.diagnostics import Diagnostics  # noqa: E402



def fxc_command(python: str) -> list[str]:
    """How a build runs fxc: the ``fxc`` console script beside the interpreter (what CMake's
    module and a shell call; ``python -m fxc`` costs ~5 ms more, runpy's imports), else
    ``python -m fxc``."""
    script = os.path.join(os.path.dirname(python), "fxc")
    return [script] if os.access(script, os.X_OK) else [python, "-m", "fxc"]


FXC = fxc_command(sys.executable)


def _cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (ru.ru_utime + ru.ru_stime) * 1000.0


def timed(cmd: list[str], repeats: int, env: dict[str, str],
          cwd: str | None = None) -> tuple[float, float]:
    """(median wall ms, median CPU ms of the process and its tools) of ``repeats`` runs of
    ``cmd``; a failing run is an error. CPU time is what a loaded machine inflates least."""
    return timed_ab([(cmd, env, cwd)], repeats)[0]


def timed_ab(runs: list[tuple[list[str], dict[str, str], str | None]], repeats: int
             ) -> list[tuple[float, float]]:
    """``timed`` of several commands, their runs interleaved (a b a b ...) so that the load of
    the moment falls on each alike: how ``--baseline`` compares two trees."""
    walls: list[list[float]] = [[] for _ in runs]
    cpus: list[list[float]] = [[] for _ in runs]
    for _ in range(repeats):
        for i, (cmd, env, cwd) in enumerate(runs):
            t, c = time.perf_counter(), _cpu()
            r = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE)
            walls[i].append((time.perf_counter() - t) * 1000.0)
            cpus[i].append(_cpu() - c)
            if r.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)} failed: {r.stderr.decode()[-400:]}")
    return [(statistics.median(w), statistics.median(c)) for w, c in zip(walls, cpus)]


class Server:
    """A compile server for the bench's environment, in a temporary folder."""

    def __init__(self, env: dict[str, str], folder: str) -> None:
        self.env = dict(env, FXC_SERVER_DIR=folder)
        self.env.pop("FXC_NO_SERVER", None)
        self.folder = folder
        t = time.perf_counter()
        subprocess.run([*FXC, "server", "start", "-q", "--idle-timeout", "900"], env=self.env,
                       check=True)
        self.start_ms = (time.perf_counter() - t) * 1000.0

    def status(self) -> dict[str, object]:
        from fxc.cli.server import ask
        socks = [n for n in os.listdir(self.folder) if n.endswith(".sock")]
        st = ask(os.path.join(self.folder, socks[0]), "status") if len(socks) == 1 else None
        if st is None:
            raise RuntimeError(f"the bench's server does not answer ({socks})")
        return st

    def timed(self, cmd: list[str], repeats: int) -> tuple[float, float, float, float, int]:
        """(median wall ms, median client CPU ms, mean server-child CPU ms on the request's
        path, mean CPU ms a spare spent before it, runs a spare served) of ``cmd``, every run
        checked to have been served."""
        before = self.status()
        wall, cpu = timed(cmd, repeats, self.env)
        after = self.status()

        def delta(key: str) -> float:
            return float(after[key]) - float(before[key])  # type: ignore[arg-type]
        if delta("served") != repeats:
            raise RuntimeError(f"{' '.join(cmd)}: {delta('served'):.0f} of {repeats} runs "
                               "were served")
        ahead = delta("cpu_ahead_s") * 1000.0 / repeats
        child = delta("cpu_s") * 1000.0 / repeats - ahead
        return wall, cpu, child, ahead, int(delta("from_spare"))

    def stop(self) -> None:
        subprocess.run([*FXC, "server", "stop", "-q", "--all"], env=self.env, check=False)


def glslang_entries(path: pathlib.Path) -> tuple[str, list[tuple[str, str]]]:
    from fxc.front import preprocess  # the bench may use the front end
    d = Diagnostics()
    pp = preprocess.preprocess(path.read_text(encoding="utf-8"), str(path), defines={},
                               include_dirs=[], diags=d)
    return hlsl_strip.strip(pp.text)


def glslang_cmds(path: pathlib.Path, work: str) -> list[list[str]]:
    hlsl, entries = glslang_entries(path)
    src = os.path.join(work, f"{path.stem}.hlsl")
    with open(src, "w", encoding="utf-8") as f:
        f.write(hlsl)
    exe = shutil.which("glslangValidator") or "glslangValidator"
    return [[exe, "-D", "-e", entry, "-S", {"vertex": "vert", "fragment": "frag"}[stage], "-V",
             "-o", os.path.join(work, f"{path.stem}.{entry}.spv"), src]
            for entry, stage in entries]


def timed_all(cmds: list[list[str]], repeats: int) -> tuple[float, float]:
    walls, cpus = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), _cpu()
        for cmd in cmds:
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls.append((time.perf_counter() - t) * 1000.0)
        cpus.append(_cpu() - c)
    return statistics.median(walls), statistics.median(cpus)


def entry_points(manifest_dir: pathlib.Path) -> int:
    import json
    total = 0
    for m in manifest_dir.rglob("manifest.json"):
        seen = set()
        for p in json.loads(m.read_text())["programs"]:
            for stage, s in p["stages"].items():
                seen.add((stage, s["entry"]))
        total += len(seen)
    return total


def table(headers: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    return "\n".join(out + ["| " + " | ".join(r) + " |" for r in rows])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("effects", nargs="*", help="effects to time (default: samples/*.fx)")
    ap.add_argument("--repeats", type=int, default=5, help="processes per measurement")
    ap.add_argument("--quick", action="store_true", help="1 repeat, first 2 samples")
    ap.add_argument("--baseline", metavar="TREE",
                    help="also time the fxc of TREE (a checkout of an earlier commit), each run "
                    "interleaved with this tree's: the 'before' columns")
    ap.add_argument("--baseline-python", metavar="PY",
                    help="the interpreter for --baseline (default: TREE/.venv/bin/python); "
                    "`python -m fxc` run in TREE imports TREE's fxc")
    ap.add_argument("--baseline-env", action="append", default=[], metavar="NAME=VALUE",
                    help="run the baseline with NAME=VALUE in its environment (without "
                    "--baseline: this tree is the baseline), e.g. FXC_GLSLANG_LIB=none")
    args = ap.parse_args(argv)
    paths = [pathlib.Path(p) for p in args.effects] or sorted((ROOT / "samples").glob("*.fx"))
    repeats = args.repeats
    if args.quick or os.environ.get("FXC_BENCH_QUICK"):
        paths, repeats = paths[:2], 1
    work = tempfile.mkdtemp(prefix="fxc-bench-")
    # FXC_NO_SERVER=1: the cold columns are whole processes even if a server of this
    # environment runs (the server columns use the bench's own server)
    env = dict(os.environ, FXC_CACHE_DIR=os.path.join(work, "cache"), FXC_NO_SERVER="1")
    # no PYTHON* variable (a shell's PYTHONDONTWRITEBYTECODE recompiles every module; any
    # one makes .venv/bin/fxc, the native client, leave a served compile to Python's client)
    for name in [k for k in env if k.startswith("PYTHON")]:
        del env[name]
    server: Server | None = None
    start = time.perf_counter()
    load_before = os.getloadavg()
    rows, ratios, hits, glsl_small = [], [], [], []
    server_ratios: list[tuple[float, float, float]] = []
    server_batch: list[tuple[str, tuple[float, float, float, float, int], int]] = []
    before: list[tuple[str, float, float, float]] = []     # effect, CPU ms glsl, spirv, hit
    base: tuple[list[str], dict[str, str], str] | None = None
    if args.baseline or args.baseline_env:
        tree = os.path.abspath(args.baseline or ROOT)
        py = args.baseline_python or (os.path.join(tree, ".venv", "bin", "python")
                                      if args.baseline else sys.executable)
        extra = dict(item.split("=", 1) for item in args.baseline_env)
        base = (fxc_command(py),
                dict(env, FXC_CACHE_DIR=os.path.join(work, "cache-base"), **extra), tree)

    def ab(fxc_args: list[str], n: int) -> tuple[tuple[float, float], tuple[float, float]]:
        """(this tree, the baseline ((0, 0) without one)) of ``fxc fxc_args``."""
        runs = [([*FXC, *fxc_args], env, None)]
        if base is not None:
            runs.append(([*base[0], *[a.replace(work, work + "/base") for a in fxc_args]],
                         base[1], base[2]))
        got = timed_ab(runs, n)
        return got[0], (got[1] if base is not None else (0.0, 0.0))

    try:
        # the parser table is built once (like any first run after an install), not timed
        warm = ["compile", str(paths[0]), "--all", "-o", os.path.join(work, "warm"), "-q"]
        subprocess.run([*FXC, *warm], env=env, check=True)
        server = Server(env, os.path.join(work, "srv"))
        if base is not None:
            subprocess.run([*base[0], *warm[:-2], os.path.join(work, "base", "warm"), "-q"],
                           env=base[1], cwd=base[2], check=True)
        for path in paths:
            out = os.path.join(work, path.stem)
            glsl, b_glsl = ab(["compile", str(path), "--all", "-T", "glsl330", "-o",
                               out + "-glsl", "-q", "--no-cache"], repeats)
            spirv, b_spirv = ab(["compile", str(path), "--all", "-T", "spirv", "-o",
                                 out + "-spv", "-q", "--no-cache"], repeats)
            warm_spirv = server.timed([*FXC, "compile", str(path), "--all", "-T", "spirv", "-o",
                                       out + "-srv", "-q", "--no-cache"], repeats)
            fill = ["compile", str(path), "--all", "-T", "spirv", "-o", out + ".hit", "-q"]
            subprocess.run([*FXC, *fill], env=env, check=True)       # fill the cache
            if base is not None:
                subprocess.run([*base[0], *[a.replace(work, work + "/base") for a in fill]],
                               env=base[1], cwd=base[2], check=True)
            hit, b_hit = ab(fill, repeats)
            before.append((path.name, b_glsl[1], b_spirv[1], b_hit[1]))
            cmds = glslang_cmds(path, work)
            ref = timed_all(cmds, repeats)
            eps = entry_points(pathlib.Path(out + "-spv"))
            ratios.append((spirv[0] / ref[0], spirv[1] / ref[1]))
            server_ratios.append((warm_spirv[0] / ref[0],
                                  (warm_spirv[1] + warm_spirv[2]) / ref[1],
                                  (warm_spirv[1] + warm_spirv[2] + warm_spirv[3]) / ref[1]))
            hits.append(hit)
            glsl_small.append((eps, glsl, path.name))
            rows.append([path.name, str(eps), f"{glsl[0]:.0f} / {glsl[1]:.0f}",
                         f"{spirv[0]:.0f} / {spirv[1]:.0f}", f"{hit[0]:.0f} / {hit[1]:.0f}",
                         f"{ref[0]:.0f} / {ref[1]:.0f}",
                         f"{spirv[0] / ref[0]:.2f} / {spirv[1] / ref[1]:.2f}",
                         f"{warm_spirv[0]:.0f} / {warm_spirv[1]:.0f} + {warm_spirv[2]:.0f} "
                         f"(+{warm_spirv[3]:.0f}; {warm_spirv[4]}/{repeats})",
                         f"{server_ratios[-1][0]:.2f} / {server_ratios[-1][1]:.2f}"])
        bare = timed([sys.executable, "-c", "pass"], repeats, env)
        no_site = timed([sys.executable, "-S", "-c", "pass"], repeats, env)
        batch = []
        for target in ("glsl330", "spirv"):
            bout = pathlib.Path(work) / f"batch-{target}"
            files = [str(p) for p in paths]
            ms, b_ms = ab(["compile", *files, "-T", target, "--all", "-o", str(bout), "-q",
                           "--no-cache"], max(1, repeats // 2))
            n = entry_points(bout)
            batch.append((target, ms, n, b_ms))
            sout = pathlib.Path(work) / f"batch-srv-{target}"
            got = server.timed([*FXC, "compile", *files, "-T", target, "--all", "-o", str(sout),
                                "-q", "--no-cache"], max(1, repeats // 2))
            server_batch.append((target, got, entry_points(sout)))
        server_start = server.start_ms
    finally:
        if server is not None:
            server.stop()
        shutil.rmtree(work, ignore_errors=True)
    load = os.getloadavg()
    print(f"## bench_compile: whole processes, wall / CPU ms (medians of {repeats} runs; "
          f"load average {load_before[0]:.1f} before, {load[0]:.1f} after (5 min: "
          f"{load[1]:.1f}) on {os.cpu_count()} cores)\n")
    print(table(["effect", "entry points", "fxc glsl330", "fxc spirv", "fxc spirv cache hit",
                 "glslang HLSL->SPIR-V", "spirv / glslang", "fxc spirv (server warm)",
                 "server / glslang"], rows))
    print()
    print("(server warm: wall / the client process's CPU + the server child's CPU on the "
          "request's path (+ the CPU it spent before, as a spare; runs a spare served); server "
          "/ glslang: wall, and client + child CPU on the request's path over glslang's CPU)\n")
    for target, (wall, cpu), n, (_, b_cpu) in batch:
        print(f"- batch cold, one process, {len(paths)} effects -> {target}: {wall:.0f} / "
              f"{cpu:.0f} ms for {n} entry points = {wall / max(n, 1):.1f} / "
              f"{cpu / max(n, 1):.1f} ms per entry point (goal <= 3.2)"
              + (f"; baseline {b_cpu / max(n, 1):.1f} ms CPU per entry point" if base else ""))
    for target, (wall, cpu, child, ahead, spared), n in server_batch:
        runs = max(1, repeats // 2)
        print(f"- batch via the server (warm), {len(paths)} effects -> {target}: {wall:.0f} ms "
              f"wall, client {cpu:.0f} + child {child:.0f} ms CPU (+{ahead:.0f} as a spare; "
              f"{spared}/{runs} runs a spare's) for {n} entry points = "
              f"{wall / max(n, 1):.1f} ms wall, {(cpu + child) / max(n, 1):.1f} ms CPU per "
              f"entry point (goal <= 3.2; {(cpu + child + ahead) / max(n, 1):.1f} with the "
              "spare's)")
    print(f"- spirv via the server / glslang: wall {min(r[0] for r in server_ratios):.2f} .. "
          f"{max(r[0] for r in server_ratios):.2f}, CPU (client + child) "
          f"{min(r[1] for r in server_ratios):.2f} .. {max(r[1] for r in server_ratios):.2f} "
          f"(goal <= 0.5; with the spare's CPU {min(r[2] for r in server_ratios):.2f} .. "
          f"{max(r[2] for r in server_ratios):.2f}); `fxc server start` took "
          f"{server_start:.0f} ms wall (not in any column)")
    eps, (wall, cpu), name = min(glsl_small)
    print(f"- smallest effect ({name}, {eps} entry points) to glsl330: {wall:.0f} / {cpu:.0f} ms"
          " whole process (goal well under 300)")
    print(f"- spirv / glslang: wall {min(r[0] for r in ratios):.2f} .. "
          f"{max(r[0] for r in ratios):.2f}, CPU {min(r[1] for r in ratios):.2f} .. "
          f"{max(r[1] for r in ratios):.2f} (goal <= 0.5)")
    print(f"- cache hit: wall {min(h[0] for h in hits):.0f} .. {max(h[0] for h in hits):.0f} ms,"
          f" CPU {min(h[1] for h in hits):.0f} .. {max(h[1] for h in hits):.0f} ms "
          "(goal <= 80)")
    print(f"- for scale, the bare interpreter: `python -c pass` {bare[0]:.0f} / {bare[1]:.0f} ms, "
          f"`python -S -c pass` (no site, no editable-install finder) {no_site[0]:.0f} / "
          f"{no_site[1]:.0f} ms")
    if base is not None:
        what = " ".join([args.baseline or "this tree", *args.baseline_env])
        print(f"\n### before / after, CPU ms (baseline: {what}, each run interleaved "
              "with this tree's)\n")
        brows = []
        for (name, bg, bs, bh), row, h in zip(before, rows, hits):
            g, sp = (float(row[2].split(" / ")[1]), float(row[3].split(" / ")[1]))
            brows.append([name, f"{bg:.0f} -> {g:.0f}", f"{bs:.0f} -> {sp:.0f}",
                          f"{bh:.0f} -> {h[1]:.0f}"])
        print(table(["effect", "glsl330", "spirv", "spirv cache hit"], brows))
    print(f"\ntotal bench time {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
