"""What ``fxc compile`` says on stderr, kept for ``--Fe FILE`` (fxc.exe's ``/Fe``: "Output
warnings and errors to the given file"), which build lines written for fxc.exe carry.

Input:  each text the command prints as what it has to say about the compile (``say``): an
        input's diagnostics as its job rendered them, the command's own errors about an
        input or the command line (E0507, E0509, ...), a note (an fxc.exe option ignored),
        ``--diagnostics-format json``'s one array, an internal error's line; ``args.Fe``.
Output: stderr as without ``--Fe``, and FILE holding exactly those texts in the order said,
        each ending in a line break: empty for a compile that said nothing, so a file of an
        earlier run's errors never outlives them. Written when the command ends, failed or
        not, only when its bytes change (``write_if_changed``: its mtime then stays).
Invariants: the progress bar, a batch's summary table and the files listed on stdout are
        not warnings or errors and are not in FILE; a usage error (exit 2) runs no command,
        so it writes no FILE (as no other output); FILE is never a file the command reads
        (E0507) nor another of its outputs (E0509: fxc/cli/compile.py), both before anything
        is compiled. A FILE that cannot be written is E0507, exit 1.
"""
from __future__ import annotations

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
    """``run(args)`` with what it says kept (``args.said``), then ``--Fe``'s file written;
    the exit status (1 where the file cannot be written)."""
    args.said = []
    code = int(run(args))
    if args.said is None:           # FILE was refused (fxc/cli/compile.py)
        return code
    from fxc.build.outputs import write_if_changed
    try:
        write_if_changed(args.Fe, "".join(args.said))
    except OSError as e:
        print(f"fxc: error[E0507]: cannot write '{args.Fe}': {e.strerror or e} (--Fe)",
              file=sys.stderr)
        return 1
    return code
