"""Descriptors passed with a message over a Unix socket (SCM_RIGHTS): how a client hands its
stdin/stdout/stderr and folder to the compile server (fxc/cli/zygote.py), and the server hands
them on to a spare child (fxc/cli/spare.py).

Input:  a connected Unix socket; bytes and descriptors to send.
Output: sent, the bytes one send took with the descriptors; received, the first bytes and
        the descriptors that came with them.
Invariants: received descriptors are either all returned or, where the ancillary data was
        cut short, all closed (a reader never holds part of a set it cannot tell is part).
"""
from __future__ import annotations

import array
import os
import socket
import sys

# Descriptors a message has room for: more than any sends, so that an extra one is seen (and
# the message refused by its reader), not cut off.
_ROOM = 8


def send_once(sock: socket.socket, data: bytes, fds: list[int]) -> int:
    """``data`` with ``fds`` in one send; how many bytes went (on a non-blocking socket, what
    its buffer took at once: the descriptors went with the first of them)."""
    return sock.sendmsg([data], [(socket.SOL_SOCKET, socket.SCM_RIGHTS, array.array("i", fds))])


def recv_with_fds(conn: socket.socket) -> tuple[bytes, list[int]]:
    """The first bytes of a message and the descriptors sent with them (all closed and none
    returned when the ancillary data was cut short)."""
    data, anc, flags, _ = conn.recvmsg(1 << 16, socket.CMSG_SPACE(4 * _ROOM))
    fds: list[int] = []
    for level, kind, payload in anc:
        if level == socket.SOL_SOCKET and kind == socket.SCM_RIGHTS:
            usable = len(payload) - len(payload) % 4
            fds += [int.from_bytes(payload[i:i + 4], sys.byteorder, signed=True)
                    for i in range(0, usable, 4)]
    if flags & socket.MSG_CTRUNC:
        for fd in fds:
            close_quietly(fd)
        return data, []
    return data, fds


def close_quietly(fd: int) -> None:
    """Close ``fd``; one already closed (or never open) is no error."""
    try:
        os.close(fd)
    except OSError:
        pass
