"""What ``fxc compile`` shows while it works: outputs, diagnostics, progress, the summary.

Input:  the inputs with their destinations and options (fxc/cli/compile.py decided them).
Output: outputs written as each input finishes, the depfile, the exit status (1 if any input
        failed).

Invariants:
- Diagnostics (errors and warnings) always go to stderr, each input's as it finishes, with
  their locations; ``-q`` silences only the listing, the progress bar and the summary. With
  ``--diagnostics-format json`` they, and the command's own errors about an input (E0510 of
  ``-W``, E0507 of a failed write), come at the end as ONE array, and no summary table:
  stderr is one JSON document.
- With ``-W`` an input that gave a warning has failed: none of its outputs is written (nor
  the depfile) and the exit status is 1, whether it was compiled or came from the cache.
- The progress bar is drawn only when stderr is a terminal; the summary table is printed for
  a batch (several inputs), on stderr: stdout holds only what one input's compile lists
  (the files it wrote, or its code without ``-o``); a batch prints nothing there.
- The depfile is written after the outputs (a build that sees it newer than the outputs
  would otherwise run again), only when every input succeeded; its target is each input's
  manifest (``-o DIR``) or output file, its dependencies every file the compile read. With
  one depfile per input (``-MD`` in a batch), each is written when its own input succeeded.
"""
from __future__ import annotations

import os
import sys

from fxc.build import batch as B
from fxc.build.outputs import OutputIsInput
from fxc.build.job import JobOptions, JobResult
from fxc.build.writer import Destination, Written, write
from fxc.cli.options import counted, werror_failure
from fxc.diagnostics import Diagnostic, Severity

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from typing import Any


def _print_code(result: JobResult) -> None:
    for name, data in result.files.items():
        print(f"// ---- {name}")
        if name.endswith(".spv"):
            print(f"// ({len(data)} bytes of binary output; use -o)")
        else:
            sys.stdout.write(data.decode("utf-8", "replace"))


def compile_and_write(items: list[tuple[str, str]], dests: list[Destination],
                      opts: JobOptions, args: Any, *, batch: bool,
                      depfile: str | None, depfiles: list[str] | None = None) -> int:
    """``depfile``: one for every input (written when all succeeded); ``depfiles``: one per
    input instead (``-MD`` in a batch), each written when its input succeeded."""
    quiet = bool(args.quiet)
    written: dict[int, Written] = {}
    failures: list[int] = []
    progress: Any = None
    task: Any = None
    if batch and not quiet and sys.stderr.isatty():
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn)
        progress = Progress(TextColumn("[bold]fxc compile"), BarColumn(), MofNCompleteColumn(),
                            TimeElapsedColumn(), TextColumn("{task.description}"),
                            console=Console(stderr=True), transient=True)
        progress.start()
        task = progress.add_task("", total=len(items))

    werror = bool(getattr(args, "werror", False))
    # --diagnostics-format json: the diagnostics of every input, and the command's own errors
    # about one, in one array printed at the end (and no summary table): stderr is one JSON
    # document, as a tool reading it expects, where it was an array per input and plain lines
    collected: list[Any] | None = [] if opts.diagnostics_format == "json" else None

    def show(text: str) -> None:
        """One input's diagnostics, as the job rendered them, or a line of the command's."""
        if progress is not None:
            progress.console.print(text, markup=False, highlight=False)
        else:
            print(text, file=sys.stderr)
        if getattr(args, "said", None) is not None:       # --Fe (fxc.exe's /Fe)
            from fxc.cli.said import keep
            keep(args, text)

    def command_error(code: str, line: str) -> dict[str, Any]:
        """An error of the command's about an input (``line``, the input's path first; its
        source is not at fault, so it has no place of its own), as the json format writes
        every diagnostic (``Diagnostic.to_json``)."""
        return Diagnostic(Severity.ERROR, code, line).to_json()

    def failed(r: JobResult, code: str, line: str) -> None:
        """``r`` fails by an error of the command's about it (``command_error``)."""
        r.ok = False
        r.errors += 1
        if collected is not None:
            collected.append(command_error(code, line))
        else:
            show(line)

    def on_result(i: int, r: JobResult) -> None:
        if r.diagnostics.strip():
            if collected is not None:
                import json
                try:
                    collected.extend(json.loads(r.diagnostics))
                except ValueError:      # fxc.build.batch's E0000 of a compile that broke
                    collected.append(command_error("E0000", r.diagnostics.strip()))
            else:
                show(r.diagnostics.rstrip("\n"))
        if r.ok and werror and r.warnings:
            # -W (/WX): the input fails and nothing of it is written, as fxc.exe's /WX; a
            # cache hit's warnings count here too (they are replayed with their count)
            failed(r, "E0510", werror_failure(r.path, r.warnings))
        if r.ok:
            d = dests[i] if dests else Destination()
            if not d.writes():
                _print_code(r)
            else:
                try:
                    written[i] = write(r, d, opts.target)
                except OSError as e:   # checked up front, but the disk can still fill or vanish
                    where = e.filename if isinstance(e, OutputIsInput) else \
                        d.folder or d.file or d.header or d.listing
                    failed(r, "E0507", f"{r.path}: error[E0507]: cannot write '{where}': "
                                       f"{e.strerror or e}")
                if i in written and not quiet and not batch:
                    for p in written[i].paths:
                        print(p)
        if not r.ok:
            failures.append(i)
        if progress is not None:
            progress.update(task, advance=1, description=os.path.basename(r.path))

    try:
        from fxc.cli.ending import process_ends
        results = B.run([p for p, _ in items], opts, jobs=max(1, int(args.jobs or 1)),
                        isolate=bool(args.isolate), on_result=on_result,
                        process_ends=process_ends())
    finally:
        if progress is not None:
            progress.stop()
    from fxc.cli.said import error_file_refused
    refused = error_file_refused(args, results, [
        p for w in written.values() for p in w.paths] + [p for p in [depfile, *(depfiles or [])]
                                                         if p])
    if refused is not None:             # --Fe names a file read or written: FILE is not
        if collected is not None:       # written, and the command fails
            collected += [d.to_json() for d in refused.items]
        else:
            print(refused.render(opts.diagnostics_format), file=sys.stderr)
    if collected is not None:
        import json
        from fxc.cli.said import say
        say(args, json.dumps(collected, indent=2))
    elif batch and not quiet:
        _summary(items, results, written)
    if depfile and not failures:
        _write_depfile(depfile, results, dests, written)
    for i, path in enumerate(depfiles or []):
        if i not in failures:
            w = written.get(i)
            _write_depfile(path, [results[i]], [dests[i]], {} if w is None else {0: w})
    return 1 if failures or refused is not None else 0


class PathCell:
    """An effect's path in the summary, as wide as its column lets it be: whole when it fits,
    else cut at the left at a folder (``…/shaders/water.fx``), so the row stays one line and
    ends in the whole file name (the last line of the summary names failed inputs in full).
    A rich renderable: the table gives it its column's width."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.parts = path.replace(os.sep, "/").split("/")

    def shown(self, width: int) -> str:
        if len(self.path) <= width:
            return self.path
        for i in range(1, len(self.parts)):
            tail = "…/" + "/".join(self.parts[i:])
            if len(tail) <= width:
                return tail
        return "…" + self.parts[-1]   # narrower than the name: rich folds this one

    def __rich_measure__(self, console: Any, options: Any) -> Any:
        from rich.measure import Measurement
        # the narrowest that keeps the file name whole, so the table narrows the other
        # columns first
        return Measurement(min(len(self.path), len(self.parts[-1]) + 2), len(self.path))

    def __rich_console__(self, console: Any, options: Any) -> Any:
        from rich.text import Text
        yield Text(self.shown(options.max_width), overflow="fold")


def _summary(items: list[tuple[str, str]], results: list[JobResult],
             written: dict[int, Written]) -> None:
    from rich.console import Console
    from rich.measure import Measurement
    console = Console(stderr=True, width=None if sys.stderr.isatty() else _log_width(),
                      highlight=False)
    table = _table(items, results, written, padding=(0, 1))
    if Measurement.get(console, console.options, table).minimum >= console.width:
        # too narrow for every file name whole beside the counts (80 columns and a 23-letter
        # name): the cells lose their padding (14 columns) before a name folds
        table = _table(items, results, written, padding=0)
    console.print(table)
    failed = sum(1 for r in results if not r.ok)
    names = [items[i][0] for i, r in enumerate(results) if not r.ok]
    print(f"fxc compile: {len(results) - failed} of {len(results)} effects compiled"
          + (f", {failed} failed: {', '.join(names)}" if failed else ""), file=sys.stderr)


def _table(items: list[tuple[str, str]], results: list[JobResult],
           written: dict[int, Written], padding: Any) -> Any:
    from rich.table import Table
    table = Table(title="fxc compile", title_justify="left", padding=padding)
    table.add_column("effect")
    table.add_column("result", max_width=len("compiled"))
    for col in ("entry points", "files written", "unchanged", "warnings", "errors"):
        # a count's column is as wide as its header's longest word ('entry' over 'points'):
        # at its whole width a header took the width the effect's path needs (80 columns
        # folded a path mid-name)
        table.add_column(col, justify="right", max_width=max(len(w) for w in col.split()))
    for i, r in enumerate(results):
        w = written.get(i)
        state = ("[red]FAILED[/red]" if not r.ok else "cached" if r.cached else "compiled")
        n_changed = len(w.changed) if w else 0
        n_same = (len(w.paths) - n_changed) if w else 0
        table.add_row(PathCell(items[i][0]), state, str(r.entry_points), str(n_changed),
                      str(n_same), str(r.warnings), str(r.errors))
    return table


def _log_width() -> int:
    """The summary's width when stderr is no terminal (a log): $COLUMNS where the build sets
    it, as rich takes it on a terminal, else 120."""
    columns = os.environ.get("COLUMNS", "")
    return int(columns) if columns.isdigit() and int(columns) > 0 else 120


def _write_depfile(path: str, results: list[JobResult], dests: list[Destination],
                   written: dict[int, Written]) -> None:
    from fxc.build.depfile import write_depfile
    from fxc.build.outputs import MANIFEST
    rules: list[tuple[list[str], list[str]]] = []
    for i, r in enumerate(results):
        d = dests[i] if dests else Destination()
        deps = list(r.deps)
        if d.folder is not None:
            targets = [os.path.join(d.folder, MANIFEST)]
            # The folder's shader files are prerequisites of its manifest (the target) too:
            # deleting one makes the next build recompile it (Make and Ninja rebuild a target
            # whose depfile prerequisite is missing; it was "no work to do"). The manifest is
            # written or touched after them, so they never look newer than it. Their empty
            # rules (depfile_rules, after every input's rule) keep Make from failing with "no
            # rule to make target" once one is gone, in a batch as for one input.
            w = written.get(i)
            deps += [p for p in (w.paths if w is not None else []) if p not in targets]
        else:
            targets = [t for t in (d.file, d.header) if t]
        if targets:
            rules.append((targets, deps))
    if not rules:
        return
    if len(rules) > 1:
        # Ninja takes the dependencies of a depfile's rules together for its one build edge
        # (GNU Make too, for a grouped target `a b &:`): every manifest must look newer than
        # every shader file of the batch, and an input's manifest was written before the
        # next input's files. They are the stamps, so touch them all now, last.
        for targets, _ in rules:
            for t in targets:
                try:
                    os.utime(t)
                except OSError:
                    pass
    write_depfile(path, rules, [dep for r in results for dep in r.deps])
