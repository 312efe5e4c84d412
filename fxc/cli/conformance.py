"""``fxc conformance PATH...``: run .shader_test files and report.

Input:  argparse namespace from fxc.cli (paths, --json, --report-only, --sm, --gpu, --cpu,
        --jobs, --in-process).
Output: a progress bar, failure details and a summary table on stdout (or JSON with --json);
        exit 1 when any case fails or errors (0 with --report-only), 2 for bad arguments or
        when no GL context can be made.
Invariants: the verdicts and counts are the runner's (fxc/conformance); a case that kills its
        worker is that case's error, never the end of the run (below).
Files run in worker processes (fxc.conformance.isolate) unless --in-process: a case that kills
its process (a GPU driver's signal) is reported as that case's error and the run goes on.
"""
from __future__ import annotations

import json
import os
import sys
from typing import TYPE_CHECKING, Callable, Iterable

from fxc.conformance.conditions import ConditionError, parse_model
from fxc.conformance.runner import DEFAULT_MODELS, CaseResult, Runner

if TYPE_CHECKING:
    from fxc.conformance.isolate import WorkerPool


def collect(paths: list[str]) -> list[str]:
    """Files as given; folders searched recursively for *.shader_test, sorted."""
    out: list[str] = []
    for p in paths:
        if os.path.isdir(p):
            for root, _, files in os.walk(p):
                out += [os.path.join(root, f) for f in files if f.endswith(".shader_test")]
        else:
            out.append(p)
    return sorted(dict.fromkeys(out))


# The D3D shader models a .shader_test can target (profiles vs/ps_2_0 .. 5_0).
KNOWN_MODELS = (2.0, 3.0, 4.0, 4.1, 5.0)


def models_from(values: list[str]) -> tuple[float, ...]:
    if not values:
        return DEFAULT_MODELS
    out = []
    for v in values:
        for part in v.split(","):
            m = parse_model(part)
            if m not in KNOWN_MODELS:
                raise ConditionError(f"unknown shader model '{part.strip()}' (use "
                                     + ", ".join(f"{k:.1f}" for k in KNOWN_MODELS) + ")")
            out.append(m)
    return tuple(dict.fromkeys(out))


def run_all(files: list[str], runner: "Runner | WorkerPool", progress: bool = True) -> list[CaseResult]:
    """Every file's results in the order of ``files``; ``runner`` is an in-process ``Runner``
    or a ``WorkerPool``."""
    def each(tick: Callable[[str, list[CaseResult]], None]) -> None:
        if isinstance(runner, Runner):
            for f in files:
                tick(f, runner.run_path(f))
        else:
            for f, res in runner.run(files):
                tick(f, res)

    by_file: dict[str, list[CaseResult]] = {}
    if not progress:
        each(lambda f, res: by_file.__setitem__(f, res))
        return [r for f in files for r in by_file[f]]
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn)
    cols = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("[green]{task.fields[ok]} ok[/] [red]{task.fields[bad]} bad[/]"),
            TimeElapsedColumn())
    with Progress(*cols, transient=True) as bar:
        task = bar.add_task("conformance", total=len(files), ok=0, bad=0)
        counts = {"ok": 0, "bad": 0}

        def tick(f: str, res: list[CaseResult]) -> None:
            by_file[f] = res
            counts["ok"] += sum(r.status == "pass" for r in res)
            counts["bad"] += sum(r.status in ("fail", "error") for r in res)
            bar.update(task, description=os.path.basename(f), advance=1, ok=counts["ok"],
                       bad=counts["bad"])
        each(tick)
    return [r for f in files for r in by_file[f]]


def _results(files: list[str], models: Iterable[float], gpu: bool, jobs: int,
             in_process: bool, progress: bool) -> tuple[list[CaseResult], str]:
    """(results, renderer description)."""
    if in_process:
        from fxc.conformance.gl import GLBackend
        backend = GLBackend(gpu=gpu)
        return run_all(files, Runner(backend=backend, models=models), progress), backend.renderer
    from fxc.conformance.isolate import WorkerPool
    pool = WorkerPool(models, gpu, jobs=jobs)
    return run_all(files, pool, progress), pool.renderer


def run(args) -> int:
    from rich.console import Console
    from fxc.conformance import report
    try:
        models = models_from(list(getattr(args, "sm", []) or []))
    except ConditionError as e:
        print(f"fxc conformance: {e}", file=sys.stderr)
        return 2
    files = collect(list(args.paths))
    missing = [f for f in files if not os.path.exists(f)]
    if missing:
        print(f"fxc conformance: no such file: {missing[0]}", file=sys.stderr)
        return 2
    if not files:
        print(f"fxc conformance: no .shader_test files in {', '.join(args.paths)}",
              file=sys.stderr)
        return 2
    jobs = int(getattr(args, "jobs", 1) or 1)
    if jobs < 1:
        print("fxc conformance: --jobs needs a number >= 1", file=sys.stderr)
        return 2
    console = Console(stderr=bool(args.json))
    from fxc.conformance.isolate import WorkerError
    try:
        # llvmpipe unless --gpu: CI results must not depend on the machine's GPU driver.
        results, renderer = _results(files, models, bool(getattr(args, "gpu", False)), jobs,
                                     bool(getattr(args, "in_process", False)),
                                     console.is_terminal and not args.json)
    except WorkerError as e:
        print(f"fxc conformance: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report.to_json(results, models, renderer), indent=1))
    else:
        out = Console() if console.is_terminal else Console(width=120)
        report.render(out, results)
        out.print(f"renderer: {renderer}; shader models "
                  + ", ".join(f"{m:.1f}" for m in models), highlight=False)
    bad = any(r.status in ("fail", "error") for r in results)
    return 0 if args.report_only or not bad else 1
