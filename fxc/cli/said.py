"""What ``fxc compile`` says on stderr, kept for ``--Fe FILE`` (fxc.exe's ``/Fe``: "Output
warnings and errors to the given file"), which build lines written for fxc.exe carry.

Input:  each text the command prints as what it has to say about the compile (``say``): an
        input's diagnostics as its job rendered them, the command's own errors about an
        input or the command line (E0507, E0509, ...), a note (an fxc.exe option ignored),
        ``--diagnostics-format json``'s one array, an internal error's line; ``args.Fe``.
Output: stderr as without ``--Fe``, and FILE holding exactly those texts in the order said,
        each ending in a line break: empty for a compile that said nothing, so a file of an
        earlier run's errors never outlives a command that ran (exit 0, 1, 3). Written when
        the command ends, failed or not, only when its bytes change (``write_if_changed``:
        its mtime then stays).
Invariants: the progress bar, a batch's summary table and the files listed on stdout are
        not warnings or errors and are not in FILE. FILE is never a file the command reads
        (E0507: the effects, a folder's among them, their includes, their textures'
        ResourceName files) nor another of its outputs (E0509), nor a folder (E0507):
        fxc/cli/compile.py checks it first, before anything else the command says or does,
        and what is kept for FILE starts there; its includes and textures are known only
        once each effect was read, so they (and the outputs written) are checked again when
        the command ends, before FILE is written. A FILE refused is not written (its error
        is on stderr only), nor is one the command never checked: it could be the input.
        So FILE keeps an earlier run's text in two cases, exit 1 or 2 (the build step
        fails either way): FILE refused, and a usage error (exit 2), which runs no command
        (as it writes no other output): its command line could not be read, so what it
        would read (FILE must never be one of those) is unknown, and emptying FILE then
        could empty an input. A FILE that cannot be written is E0507, exit 1.
"""
from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any


def keep(args: Any, text: str) -> None:
    """``text``, already printed, into ``--Fe``'s file (nothing without ``--Fe``)."""
    kept = getattr(args, "said", None)
    if kept is not None:
        kept.append(text if text.endswith("\n") else text + "\n")


def say(args: Any, text: str) -> None:
    """Print ``text`` on stderr and keep it for ``--Fe``."""
    print(text, file=sys.stderr)
    keep(args, text)


def run_keeping(args: Any, run: Any) -> int:
    """``run(args)``, then ``--Fe``'s file written with what it said, where the command's
    checks of FILE passed (``args.said`` a list: fxc/cli/compile.py ``_check_error_file``);
    the exit status (1 where the file cannot be written). An error raised before those checks
    (or by them) writes no FILE: it could be the input, and the error text would replace it."""
    args.said = None
    code = int(run(args))
    if args.said is None:           # FILE was refused, or not checked yet (fxc/cli/compile.py)
        return code
    from fxc.build.outputs import write_if_changed
    try:
        write_if_changed(args.Fe, "".join(args.said))
    except OSError as e:
        print(f"fxc: error[E0507]: cannot write '{args.Fe}': {e.strerror or e} (--Fe)",
              file=sys.stderr)
        return 1
    return code


def error_file_refused(args: Any, results: list[Any], wrote: list[str]) -> Any:
    """When the command ends, before ``--Fe``'s FILE is written: the diagnostics (E0507) where
    FILE is a file a job read (an include; the effect) or a texture its effect names (a
    ResourceName, found as ``fxc render`` finds it), or (E0509) one of the outputs written
    (``wrote``: the files, manifests, depfiles); FILE is then not written (``args.said`` None).
    None where FILE is clear, or not kept. The files a job reads are known only once it ran."""
    if getattr(args, "said", None) is None:
        return None
    from fxc.build.outputs import OutputIsInput, check_not_read
    from fxc.limits import resolve_resource
    read: list[str] = []
    for r in results:
        read += [r.path, *r.deps]
        for name in r.resources:
            found = resolve_resource(name, os.path.dirname(r.path),
                                     list(getattr(args, "include_dirs", [])))
            read += [found] if found else []
    from fxc.diagnostics import Diagnostics
    d = Diagnostics()
    try:
        check_not_read(args.Fe, read)
    except OutputIsInput as e:
        d.error("E0507", f"cannot write --Fe '{args.Fe}': {e.strerror}")
    try:
        check_not_read(args.Fe, wrote)
    except OutputIsInput:
        d.error("E0509", f"--Fe '{args.Fe}' names another output of this compile: not "
                         "written")
    if not d.items:
        return None
    args.said = None
    return d
