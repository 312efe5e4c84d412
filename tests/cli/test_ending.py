"""How an ``fxc`` process ends (fxc/cli/ending.py): CPython's visible exit without its teardown.

Each case runs a fresh interpreter whose ``main`` does one thing a process end must keep
(a thread still running, an atexit function, unflushed output, an exit code, an uncaught
exception) and checks what the process showed; a module-level object whose ``__del__`` runs
only when the interpreter tears its modules down tells whether the teardown was skipped.
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]

_HEAD = ("import atexit, os, sys, threading, time\n"
         "from fxc.cli import ending\n"
         "class Torn:\n"
         "    def __del__(self):\n"
         "        os.write(2, b'torn down\\n')\n"
         "TORN = Torn()\n")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONUNBUFFERED", None)       # stdout block-buffered on a pipe, as by default
    env.pop("PYTHONINSPECT", None)
    return env


def _run(body: str, *flags: str) -> subprocess.CompletedProcess[str]:
    code = _HEAD + body + "ending.exit_process(main)\n"
    return subprocess.run([sys.executable, *flags, "-c", code], cwd=ROOT, capture_output=True,
                          stdin=subprocess.DEVNULL, text=True, timeout=60, env=_env())


def test_threads_atexit_and_buffered_output_are_kept_the_teardown_is_not():
    r = _run("def late():\n"
             "    time.sleep(0.2)\n"
             "    print('thread done')\n"
             "def main():\n"
             "    threading.Thread(target=late).start()\n"
             "    atexit.register(lambda: print('atexit ran'))\n"
             "    print('buffered', end='')        # a pipe: block-buffered, never flushed\n"
             "    return 3\n")
    assert r.returncode == 3, r.stderr
    # the thread was joined before atexit, and stdout was flushed after both
    assert r.stdout == "bufferedthread done\natexit ran\n"
    assert "torn down" not in r.stderr


def test_a_developers_run_ends_through_cpythons_exit():
    body = "def main():\n    return 4\n"
    assert "torn down" not in _run(body).stderr
    r = _run(body, "-X", "dev")
    assert r.returncode == 4 and "torn down" in r.stderr, r.stderr
    # -i: sys.exit's SystemExit, then the prompt (EOF here), as `sys.exit(main())` always did
    r = _run(body, "-i")
    assert ">>>" in r.stderr and "torn down" in r.stderr, r.stderr


def test_system_exit_and_uncaught_exceptions_end_as_in_python():
    r = _run("def main():\n    sys.exit('no such effect')\n")
    assert r.returncode == 1 and r.stderr.startswith("no such effect\n"), r.stderr
    r = _run("def main():\n    raise SystemExit(2)\n")
    assert r.returncode == 2
    r = _run("def main():\n    raise ValueError('boom')\n")
    assert r.returncode == 1 and "Traceback" in r.stderr and "ValueError: boom" in r.stderr
    r = _run("def main():\n    raise KeyboardInterrupt\n")
    assert r.returncode == -signal.SIGINT and "KeyboardInterrupt" in r.stderr


def test_a_failed_flush_of_stdout_is_exit_120():
    # stdout to a full device: the flush at the end fails, as CPython reports it
    code = _HEAD + "def main():\n    print('x')\n    return 0\nending.exit_process(main)\n"
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, stdout=full,
                           stderr=subprocess.PIPE, timeout=60, env=_env())
    assert r.returncode == 120, r.stderr
