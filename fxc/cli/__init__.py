"""``fxc`` command line: argument parsing and dispatch only.

Input:  ``argv`` (``fxc COMMAND ...``, or fxc.exe's ``/T ps_3_0 /E PS ...`` spellings).
Output: the exit status of the command run: 0 success, 1 errors in the input (rendered
        diagnostics), 2 usage errors (argparse's message).
Invariants: a command's module is imported only when that command runs, so ``fxc compile``
        answering from its cache loads no other command; a compile line of the process's own
        ``sys.argv`` is first offered to a warm ``fxc server`` of this build
        (fxc/cli/handover.py, before any module of the compiler is imported), and runs here
        only when none takes it.

Each command lives in the module of this package named for it (``info``, ``compile``,
``render``, ``numerics``, ``conformance``); options shared by several are in ``options``. Every command turns ``FxcError`` into rendered diagnostics and exit 1, and
any other exception into an "internal error" message (never a traceback, unless FXC_DEBUG=1).
"""
from __future__ import annotations

import os
import sys

from fxc import __version__
from fxc import codecache

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    import argparse
    from typing import Any

# Before any module that declares a dataclass is imported (fxc.diagnostics is the first):
# their generated methods then come compiled from the user cache folder (fxc/codecache.py).
# fxc.diagnostics itself is imported in ``_main``: a compile handed over to a server
# (fxc/cli/handover.py) imports nothing of the compiler.
codecache.install()


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or with ``only`` just that command's parser (fxc/cli/parser.py,
    imported here: the common compile lines are parsed without argparse, fxc/cli/quick.py)."""
    from fxc.cli.parser import build_parser as build
    return build(only)


# Each command's module, imported only when that command runs (start-up stays fast).
COMMAND_MODULES = {
    "check": "fxc.cli.info", "info": "fxc.cli.info",
    "compile": "fxc.cli.compile", "cache": "fxc.cli.cache", "server": "fxc.cli.server",
    "render": "fxc.cli.render", "demo": "fxc.cli.demo",
    "stability": "fxc.cli.numerics", "accuracy": "fxc.cli.numerics",
    "conformance": "fxc.cli.conformance", "tradeoff": "fxc.cli.tradeoff",
}


def _command_module(command: str) -> Any:
    # __import__, not importlib.import_module: the importlib package (and warnings) is one
    # more import a cache hit would pay for
    name = COMMAND_MODULES[command]
    __import__(name)
    return sys.modules[name]


def _silence_stdout() -> None:
    """Point stdout at /dev/null so Python's exit-time flush does not fail on a closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _size_values(argv: list[str]) -> list[str]:
    """``--size -5x10`` would read as an option to argparse; join such values as --size=-5x10
    so the command reports a bad size instead of an unknown option."""
    out: list[str] = []
    it = iter(argv)
    for a in it:
        if a == "--size":
            nxt = next(it, None)
            out.append(f"--size={nxt}" if nxt is not None else a)
        else:
            out.append(a)
    return out


def _fxc_exe_first(arg: str) -> bool:
    """Whether a command line starts the way fxc.exe's does, with an option (``/T``, ``-T``,
    ``/nologo``, ``/?``) rather than a command: the top level takes only -h, --version and
    --cmake-dir, so any other option there is compile's."""
    if arg in ("-h", "--help", "--version", "--cmake-dir") or arg.startswith("--"):
        return False
    return len(arg) > 1 and arg[0] in "/-" and not os.path.exists(arg)


def is_compile(argv: list[str]) -> bool:
    """Whether ``argv`` (after the program name) is a ``fxc compile`` line, as ``_main`` reads
    it: the command, or fxc.exe's spelling of it."""
    return bool(argv) and (argv[0] == "compile" or argv[0] not in COMMAND_MODULES and (
        _fxc_exe_first(argv[0]) or os.path.isfile(argv[0])
        and any(_fxc_exe_first(a) for a in argv[1:] if a not in ("-h", "--help"))))


def run() -> None:
    """The ``fxc`` process: ``main()`` on its own command line, then the process ends the way
    Python ends it, less the teardown of its modules (fxc/cli/ending.py): the console script
    and ``python -m fxc`` come here."""
    from fxc.cli.ending import exit_process
    exit_process(main)


def main(argv: list[str] | None = None) -> int:
    if argv is None and is_compile(sys.argv[1:]):
        # The process's own command line (not a test's main([...])) goes to a warm server
        # when one runs for this build (fxc/cli/handover.py: stdlib only, before anything
        # of the compiler is imported); None: compile here, as without one.
        from fxc.cli.handover import handover
        code = handover(sys.argv)
        if code is not None:
            return code
    try:
        return _main(argv)
    except BrokenPipeError:  # `fxc --version | head -1`: argparse's own printing, before a
        _silence_stdout()    # command runs (a command's is caught in _main)
        return 0
    finally:
        codecache.save()


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a[:1] == "@" for a in argv):
        # response files (fxc.exe's @FILE, gcc's, the long command lines of MSBuild and
        # CMake): read before the command line is, for every command
        from fxc.cli.fxcexe import response_files
        try:
            argv = response_files(argv)
        except ValueError as e:
            build_parser(None).error(str(e))
    if argv and argv[0] not in COMMAND_MODULES and is_compile(argv):
        # fxc.exe has no commands: `fxc /T ps_3_0 /E main x.fx` (or `fxc x.fx /T ps_3_0 ...`)
        argv = ["compile", *argv]
    elif argv and argv[0] not in COMMAND_MODULES and not argv[0].startswith("-"):
        from fxc.cli.parser import not_a_command
        build_parser(None).error(not_a_command(argv[0], list(COMMAND_MODULES)))
    notes: list[str] = []
    args: Any = None
    if argv[:1] == ["compile"]:
        from fxc.cli.fxcexe import translate, unknown_message
        rest, notes, unknown, missing = translate(argv[1:])
        argv = ["compile", *rest]
        if unknown or missing:
            from fxc.cli.parser import command_parser
            command_parser(build_parser("compile"), "compile").error(
                "; ".join(missing + ([unknown_message(unknown)] if unknown else [])))
        from fxc.cli.quick import parse_compile
        args = parse_compile(rest)          # the common lines, without argparse
    if args is None:
        from fxc.cli.parser import command_parser, glslang_hint
        ap = build_parser(argv[0] if argv and argv[0] in COMMAND_MODULES else None)
        args, extra = ap.parse_known_args(_size_values(argv))
        if extra:
            # argparse leaves what a command's parser does not know to the top level, which
            # then printed the top-level usage line: the command's own says what it does take.
            command_parser(ap, args.command).error("unrecognized arguments: " + " ".join(extra)
                                                   + glslang_hint(extra))
        if args.command is None and not args.cmake_dir and args.targets is None:
            ap.print_help()
            return 2
    args.fxc_exe_notes = notes
    if args.cmake_dir:
        from fxc.build import cmake_dir
        print(cmake_dir())
        return 0
    if getattr(args, "targets", None) is not None:
        return _targets(args.targets)
    if getattr(args, "Fe", None):
        # fxc.exe's /Fe: what the command says, kept and written to that file as well
        from fxc.cli.said import run_keeping
        return run_keeping(args, _run)
    return _run(args)


def _targets(names: list[str]) -> int:
    """``fxc --targets [NAME...]``: the targets, one a line; with names, each that is not a
    target said on stderr (``not_a_target``: the wording pybuild's config read gives), exit 1.
    FxcEffects.cmake asks at configure time, so its list is fxc's own."""
    from fxc.back.targets import TARGETS, not_a_target
    if not names:
        print("\n".join(TARGETS))
        return 0
    said = [w for w in (not_a_target("TARGETS", n) for n in names) if w]
    for w in said:
        print(w, file=sys.stderr)
    return 1 if said else 0


def _run(args: Any) -> int:
    """The command of ``args``, its ``FxcError`` and any other exception said (see above)."""
    from fxc.diagnostics import FxcError
    try:
        return int(_command_module(args.command).run(args) or 0)
    except FxcError as e:
        from fxc.cli.said import say
        say(args, e.diagnostics.render(getattr(args, "diagnostics_format", "caret")))
        return 1
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `fxc ... | head`: the reader left; not an error of ours
        _silence_stdout()
        return 0
    except Exception as e:  # an internal error: say so, never a bare traceback
        if os.environ.get("FXC_DEBUG"):
            raise
        from fxc.cli.said import say
        say(args, f"fxc: internal error: {type(e).__name__}: {e} (set FXC_DEBUG=1 for a "
                  "traceback)")
        return 3


if __name__ == "__main__":
    run()
