"""How an ``fxc`` process ends: the visible part of CPython's exit, without its teardown.

Input:  the command's ``main`` (``fxc.cli.main``): called by ``fxc.cli.run`` (the ``fxc``
        console script and ``python -m fxc``) and by a compile server's child
        (fxc/cli/zygote.py).
Output: the exit status Python would give the process, and (``exit_process``) the process
        ended with it by ``os._exit``.

Why: after ``main`` returns, ``Py_FinalizeEx`` tears down every module, collects the heap and
runs C++ static destructors (glslang's); none of it can change what the command wrote. That
was ~7.5 M instructions for a bare ``python -c pass`` (~2 ms of the ~12 ms it costs) and
~20 M (~6 ms) after a cold compile, which imported the whole compiler.

Invariants:
- What a process's end shows is kept, in CPython's order (Python/pylifecycle.c): non-daemon
  threads joined (threading's ``_shutdown``, which also runs what ``concurrent.futures``
  registered there), ``atexit`` functions run (coverage's, ``weakref.finalize``'s), stdout and
  stderr flushed (a failed stdout flush is exit 120, as CPython's). ``SystemExit`` gives its
  code (a non-int code is printed, exit 1); an uncaught ``KeyboardInterrupt`` prints its
  traceback and ends the process by SIGINT; any other uncaught exception prints its
  traceback and is exit 1.
- Not kept: the flush of any other buffered file left open, which only a collected heap
  would close. fxc writes its files with ``with`` blocks or fxc.sealed.write_atomic, so none
  is open here; a new writer must close its file too.
- A run someone is inspecting ends normally: ``python -i`` / ``PYTHONINSPECT`` (the prompt
  after the run) and ``-X dev`` (its warnings of resources left open come at teardown).
- Stdlib only, and no module that imports ``enum`` (``_signal``, not ``signal``): a compile
  handed to a server (fxc/cli/handover.py) ends through here too.
"""
from __future__ import annotations

import os
import sys

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any, Callable, NoReturn

# The process whose command ``run_main`` runs (None: none does, e.g. a test calling main).
_ENDING_PID: int | None = None


def process_ends() -> bool:
    """Whether this process ends when the command that runs now returns: ``run_main`` runs
    it (the ``fxc`` process, a server's child), so what the command leaves to the cycle
    collector can be left to the exit (fxc/build/batch.py ``process_ends``). By process id:
    a process forked inside a command (the compile server, which warms up with a compile of
    its own and then serves for hours) is not the one that ends."""
    return _ENDING_PID is not None and _ENDING_PID == os.getpid()


def outlives_its_command() -> None:
    """This process is a daemon forked from a command's process (``fxc server start``): the
    pid ``run_main`` recorded is its parent's, which ends, and a later process of the
    daemon's that is given that pid again must not read ``process_ends()`` as True."""
    global _ENDING_PID
    _ENDING_PID = None


def exit_code(code: object) -> int:
    """The exit status Python gives ``sys.exit(code)``."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def run_main(main: Callable[[], int | None], mask: Any = None) -> int:
    """Run ``main()`` and end the way a Python process running it ends (the module
    docstring); the exit status. ``mask``: the signal mask to restore first, inside the same
    handling (a server's child: a SIGINT that came while its signals were blocked is a
    KeyboardInterrupt of the command's, as at any later moment)."""
    import _signal
    global _ENDING_PID
    _ENDING_PID = os.getpid()
    try:
        if mask is not None:
            _signal.pthread_sigmask(_signal.SIG_SETMASK, mask)
        code = exit_code(main())
    except SystemExit as e:
        code = exit_code(e.code)
    except KeyboardInterrupt:
        # CPython's uncaught KeyboardInterrupt: the traceback, then death by SIGINT
        sys.excepthook(*sys.exc_info())
        finish(130)
        _signal.signal(_signal.SIGINT, _signal.SIG_DFL)
        os.kill(os.getpid(), _signal.SIGINT)
        return 130
    except BaseException:
        sys.excepthook(*sys.exc_info())
        code = 1
    return finish(code)


def finish(code: int) -> int:
    """Py_FinalizeEx's visible part: join non-daemon threads, run atexit, flush stdout (a
    failed flush is exit 120, as CPython's) and stderr; the exit status."""
    threading = sys.modules.get("threading")    # not imported: no Python thread to join
    shutdown = getattr(threading, "_shutdown", None)
    if shutdown is not None:
        try:
            shutdown()
        except BaseException:
            pass
    import atexit
    atexit._run_exitfuncs()
    if sys.stdout is not None:          # None: the process started without an fd 1
        try:
            sys.stdout.flush()
        except (OSError, ValueError):
            code = 120
    if sys.stderr is not None:
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
    return code


def inspected() -> bool:
    """Whether this process should end through CPython's own exit (the module docstring)."""
    return bool(sys.flags.inspect or sys.flags.dev_mode or os.environ.get("PYTHONINSPECT"))


def exit_process(main: Callable[[], int | None]) -> NoReturn:
    """Run ``main()`` and end this process with its exit status, skipping the teardown."""
    if inspected():
        sys.exit(main())
    os._exit(run_main(main))
