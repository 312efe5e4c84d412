"""What a compile server's child takes over from its client before the client's command runs
(fxc/cli/zygote.py ``Server.run_request``; the client is fxc/cli/handover.py).

Input:  the request's message (the client's environment, its stdio's buffering) and the
        client's connection, in a child forked from the server (or a spare).
Output: ``began``: the client told, on its connection, that its request runs now;
        ``set_environ``: ``os.environ`` (and the C environment) the client's;
        ``new_stdio``: ``sys.std*`` over fds 0, 1, 2 as Python's start-up makes them.

Invariants: run in the child only, before any of the command runs: ``began`` first of all
        (before the client's descriptors are taken), ``new_stdio`` once fds 0, 1, 2 are the
        client's; nothing here prints.
"""
from __future__ import annotations

import os
import select
import sys
from typing import Any

from fxc.cli import handover

_BEGAN = handover.encode({handover.BEGAN: True})


def began(conn: int) -> bool:
    """Tell the client, on its connection, that its request runs now (``handover.BEGAN``,
    before anything of it is printed: a server that went away before the client read this
    cannot have printed anything of the request); False when the client is gone. The
    connection is non-blocking (the server's loop shares it): a full one is waited for
    here, in the child."""
    data = _BEGAN
    while data:
        try:
            data = data[os.write(conn, data):]
        except BlockingIOError:
            select.select([], [conn], [])
        except OSError:
            return False
    return True


def set_environ(env: dict[str, str]) -> None:
    """Make ``os.environ`` (and the C environment under it) ``env``, in ``env``'s order, as
    ``os.environ.clear(); os.environ.update(env)`` does, without its cost: ``clear`` (a
    MutableMapping's: one ``popitem`` a variable, each listing every key) was most of a
    served request's own Python work (~0.2 of ~0.3 ms for 36 variables). A client whose
    variables are the server's, in the same order (one shell started both), gets only the
    values that differ set: a set keeps a variable's place."""
    environ = os.environ
    if list(environ) == list(env):
        for k, v in env.items():
            if environ[k] != v:
                environ[k] = v
        return
    for k in list(environ):
        del environ[k]
    environ.update(env)


def new_stdio(stdio: Any = None) -> None:
    """``sys.stdin``/``stdout``/``stderr`` over fds 0, 1, 2 as Python's start-up makes them
    (Python/pylifecycle.c ``create_stdio``), newline "\\n", the encoding and errors the server's
    own streams got from the same locale. ``stdio`` is the client's ``[write_through,
    line_buffering]`` of its stdout and stderr (``-u`` is in neither ``sys.flags`` nor the
    environment): write-through is an unbuffered raw file, as -u makes it. Without it (or
    for stdin): buffered, line-buffered on a tty (stderr always)."""
    import io
    made = []
    for fd, mode, name, template in ((0, "r", "<stdin>", sys.__stdin__),
                                     (1, "w", "<stdout>", sys.__stdout__),
                                     (2, "w", "<stderr>", sys.__stderr__)):
        encoding = getattr(template, "encoding", None) or "utf-8"
        errors = getattr(template, "errors", None) or "strict"
        try:
            tty = os.isatty(fd)
        except OSError:
            tty = False
        unbuffered, line = False, tty or fd == 2
        if fd and isinstance(stdio, (list, tuple)) and len(stdio) == 2:
            given = stdio[fd - 1]
            if isinstance(given, (list, tuple)) and len(given) == 2:
                unbuffered, line = bool(given[0]), bool(given[1])
        buf: Any = io.open(fd, mode + "b", buffering=0 if unbuffered else -1, closefd=False)
        raw = buf if unbuffered else buf.raw
        try:
            raw.name = name
        except AttributeError:
            pass
        made.append(io.TextIOWrapper(buf, encoding=encoding, errors=errors, newline="\n",
                                     line_buffering=line, write_through=unbuffered))
    sys.stdin, sys.stdout, sys.stderr = made
    sys.__stdin__, sys.__stdout__, sys.__stderr__ = made   # type: ignore[misc]
