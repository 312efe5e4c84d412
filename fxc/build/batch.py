"""Many effects in one ``fxc compile``: in this process, or in worker processes with ``-j N``.

Input:  the inputs (effect paths), one ``JobOptions`` for all, the number of workers.
Output: one ``JobResult`` per input, in input order, delivered to a callback as each finishes
        (the caller writes outputs and advances the progress bar).

Invariants:
- ``jobs == 1`` and not ``isolate``: every input compiles in this process, one after the
  other (start-up paid once; the cheapest way for a few hundred effects).
- ``jobs > 1`` or ``isolate``: each input compiles in a child process forked from this one
  after the compiler is imported (so a child starts warm), at most ``jobs`` at a time. A
  child that dies (a signal, e.g. SIGSEGV or SIGKILL, or an exit without a result) fails
  only its own input, reported with the input's name and the signal; the batch goes on.
- An unexpected exception while compiling one input is that input's internal error (E0000),
  never the end of the batch.
"""
from __future__ import annotations

import os

from fxc.build.job import JobOptions, JobResult, compile_effect

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from collections.abc import Callable
    from multiprocessing.connection import Connection
    from typing import Any


def _internal(path: str, message: str) -> JobResult:
    return JobResult(path, ok=False, errors=1,
                     diagnostics=f"{path}: error[E0000]: internal compiler error: {message}")


def compile_one(path: str, opts: JobOptions) -> JobResult:
    """``compile_effect`` that turns an unexpected exception into this input's E0000."""
    try:
        return compile_effect(path, opts)
    except RecursionError:
        return _internal(path, "nesting too deep to compile (RecursionError)")
    except Exception as e:      # one input's bug must not end the batch
        if os.environ.get("FXC_DEBUG"):
            raise
        return _internal(path, f"{type(e).__name__}: {e} (set FXC_DEBUG=1 for a traceback)")


def _warm_up(opts: JobOptions) -> None:
    """Import the compiler and load (or build) the parser table before forking, so no child
    pays for it; glslang in process and its built-in tables too (no thread: this
    is before fork)."""
    from fxc.back import targets
    from fxc.front import parse
    from fxc.back.glsl import program  # noqa: F401
    from fxc.sema import check  # noqa: F401
    parse.get_table()
    if opts.target in targets.GLSL_SOURCE:
        from fxc.back.tools.glslang import warm_up
        warm_up(targets.GLSL_SOURCE[opts.target], background=False)


def _child(conn: "Connection", path: str, opts: JobOptions) -> None:
    import pickle
    try:
        result = compile_one(path, opts)
        conn.send_bytes(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))
    finally:
        conn.close()


def _died(path: str, exitcode: int | None) -> JobResult:
    import signal
    if exitcode is not None and exitcode < 0:
        try:
            what = f"was killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            what = f"was killed by signal {-exitcode}"
    else:
        what = f"exited with status {exitcode} before reporting a result"
    return JobResult(path, ok=False, errors=1,
                     diagnostics=f"{path}: error[E0000]: the compiler process {what} while "
                                 "compiling this input (an fxc bug: please report it with "
                                 "this file); the other inputs were compiled")


# The cycle collector's young generation while a batch runs: a collection every this many
# new container objects instead of CPython's 700. A compile builds tens of thousands of objects
# that live until it ends (trees, types, records, IR) and few cycles, so the default spent
# ~30-60 ms of a 450 ms batch of the samples traversing survivors (about 100 collections);
# this many keeps a few (tests/build/test_batch_gc.py counts them). The old threshold is put
# back when the batch ends (a host process compiling in process keeps its own).
# In a process that ends after the batch, what the first compile leaves alive is then frozen
# (``gc.freeze``, as the compile server does before it forks, fxc/cli/zygote.py): the
# compiler it imported (~35,000 objects: modules, functions, classes, tables, caches) and the
# first effect's few hundred cycles. They were the young generation's first 35,000 of 50,000,
# so a batch of the samples ran one ~10 ms collection that traversed them; the later compiles
# (~3,000 objects each) now reach the threshold once in ~16 effects, and no collection
# traverses the compiler again.
YOUNG_THRESHOLD = 50_000


def run(paths: list[str], opts: JobOptions, *, jobs: int = 1, isolate: bool = False,
        on_result: Callable[[int, JobResult], None] | None = None,
        process_ends: bool = False) -> list[JobResult]:
    """Compile ``paths`` (see the module docstring). ``process_ends``: the caller's process
    ends once it has used the results (the ``fxc`` command, fxc/cli/ending.py), so the cycle
    collector is left off afterwards: the compiles leave tens of thousands of objects in
    reference cycles (a batch of the samples: ~18,000, in ~125 cycles), and the collection
    that the threshold put back would start at the next allocation only traverses and frees
    them, ~13 ms of a ~230 ms batch, for a process about to end; and what the first compile
    left alive (the compiler it imported) is frozen after it (``gc.freeze``, see
    YOUNG_THRESHOLD). Otherwise the caller's threshold is put back and nothing is frozen (a
    host compiling in process keeps collecting as before)."""
    import gc
    before = gc.get_threshold()
    gc.set_threshold(max(YOUNG_THRESHOLD, before[0]), *before[1:])
    try:
        return _run(paths, opts, jobs=jobs, isolate=isolate, on_result=on_result,
                    process_ends=process_ends)
    finally:
        if process_ends:
            gc.disable()
        gc.set_threshold(*before)


def _run(paths: list[str], opts: JobOptions, *, jobs: int, isolate: bool,
         on_result: Callable[[int, JobResult], None] | None,
         process_ends: bool = False) -> list[JobResult]:
    results: list[JobResult | None] = [None] * len(paths)

    def done(i: int, r: JobResult) -> None:
        results[i] = r
        if on_result is not None:
            on_result(i, r)

    if jobs <= 1 and not isolate:
        for i, p in enumerate(paths):
            done(i, compile_one(p, opts))
            if i == 0 and process_ends and len(paths) > 1:
                import gc
                gc.freeze()             # the imported compiler: see YOUNG_THRESHOLD
        return [r for r in results if r is not None]
    import multiprocessing        # only here: its import costs more than a cache hit
    import pickle
    from multiprocessing.connection import Connection, wait
    _warm_up(opts)
    methods = multiprocessing.get_all_start_methods()
    ctx: Any = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    pending = list(enumerate(paths))
    running: dict["Connection", tuple[int, str, Any, list[bytes]]] = {}
    limit = max(1, jobs)
    while pending or running:
        while pending and len(running) < limit:
            i, p = pending.pop(0)
            recv, send = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_child, args=(send, p, opts), daemon=True)
            proc.start()
            send.close()
            running[recv] = (i, p, proc, [])
        for conn in wait(list(running)):
            assert isinstance(conn, Connection)
            i, p, proc, got = running[conn]
            try:
                got.append(conn.recv_bytes())
                continue             # the EOF comes next
            except (EOFError, OSError):
                pass
            del running[conn]
            conn.close()
            proc.join()
            result: JobResult | None = None
            if got:
                try:
                    loaded = pickle.loads(got[0])
                    result = loaded if isinstance(loaded, JobResult) else None
                except Exception:
                    result = None
            done(i, result if result is not None else _died(p, proc.exitcode))
    return [r for r in results if r is not None]
