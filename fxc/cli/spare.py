"""The compile server's spare child (fxc/cli/zygote.py): one child forked ahead of any request,
that has already copied the pages a compile writes first, to which the next request is handed.

Input:  the server (its selector, its children, its counts, and how a child becomes the
        client's command: ``Server.become_child``, ``Server.run_request``); at start-up the
        warm-up effect, which a probe child compiles (``find_written``).
Output: ``Spares``: the server's side (fork one, hand it a request, its events, drop it);
        ``serve`` is the spare's own side.

Why: a child forked from the server shares the server's memory copy-on-write, and a
compile's first write to each of ~2,000 of its pages (reference counts, the interpreter's
inline caches, the allocator's lists) copies that page: ~7 ms of the smallest sample's ~15
ms request on the samples' machine. A spare takes those copies (fxc/cli/prefault.py) before
a request waits for them. It moves the CPU ahead of the request; it does not save it.

Invariants:
- Still one request per process: a spare serves one request and ends. Before its request
  it runs nothing of the compiler: it is a fork of the server with some pages copied, its
  state as a request's child makes it (its own group, killed with the server, the server's
  descriptors closed, signals blocked), waiting on its socket.
- The server forks a spare after start-up, at each go (so one warms while a request runs)
  and when a child ends (a spare taken by a request whose client gave up before its go is
  replaced); a request finds it ready (READY came) or gets a child forked for it, as without
  spares: a request never waits for a spare.
- A request is handed over the spare's socket: the request's message, the client's four
  descriptors and its connection with it (SCM_RIGHTS), later the go byte; EOF at any point
  before the go means exit quietly, as a request's own child does at EOF on its go pipe.
- The server never waits for a spare (its loop is every client's): the request goes in one
  send on the non-blocking socket, and a spare that does not take it whole at once (it does
  not read: stopped; the request is larger than the socket holds) is killed and the request
  gets a child forked for it; a killed spare is reaped when its pidfd (or, without one, a
  SIGCHLD) says it ended, never by a wait.
- Off with ``FXC_SERVER_SPARE=0`` at ``fxc server start``, where the probe finds nothing (no
  /proc), on a kernel without pidfds, and for the server's life once a spare ends before its
  request (logged: no loop of failing forks).
- What a spare spent before its request, CPU and minor page faults, is counted apart
  (``status``'s ``cpu_ahead_s`` and ``faults_ahead``), so a request's own cost stays
  readable.
"""
from __future__ import annotations

import os
import select
import selectors
import signal
import socket
import threading
import time

from fxc.cli import handover
from fxc.cli.fdpass import close_quietly, recv_with_fds, send_once

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

    from fxc.cli.zygote import Server

READY = b"r"                    # a spare's first byte on its socket, then its CPU and faults
REAP_AT_EXIT_S = 5.0            # how long an exiting server waits for its killed spares


def wait_ended(pid: int) -> "tuple[int | None, Any] | None":
    """The wait status and resource usage of child ``pid`` if it ended (reaped: WNOHANG, the
    server's loop never waits for a process), else None; (None, None) for a pid that is not
    a child to wait for (never, in the server: its status is unknown)."""
    try:
        got, status, usage = os.wait4(pid, os.WNOHANG)
    except ChildProcessError:
        return None, None
    return (status, usage) if got else None


class Spare:
    """One spare: warming up until READY came on ``ctl`` with ``ahead``, the CPU seconds and
    minor page faults it took, then waiting for a request."""

    __slots__ = ("pid", "pidfd", "ctl", "ready", "ahead", "ended")

    def __init__(self, pid: int, pidfd: int, ctl: socket.socket) -> None:
        self.pid = pid
        self.pidfd = pidfd
        self.ctl = ctl
        self.ready = False
        self.ahead = (0.0, 0)
        self.ended = False              # reaped, or handed a request: the spares' part is done


class Spares:
    """The server's side: at most one spare at a time."""

    def __init__(self, server: "Server") -> None:
        self.server = server
        self.on = os.environ.get(handover.SPARE_ENV, "1") != "0"
        self.spare: Spare | None = None
        self.dying: list[Spare] = []    # killed, not yet reaped (``_kill``)
        self.written: list[tuple[int, int]] = []    # the pages a compile writes first

    def find_written(self, fx: str, out: str, targets: tuple[str, ...]) -> None:
        """Which of the (warm, frozen) server's pages a compile writes: a probe child
        compiles ``fx`` to each of ``targets``, uncached, into ``out``, and sends the runs of
        pages it wrote (fxc/cli/prefault.py). None found (no /proc, the probe failed):
        spares off."""
        if not self.on:
            return
        from fxc.cli import prefault

        def probe() -> list[tuple[int, int]]:
            from fxc import cli
            handover.SERVING = True     # never handed to a server
            ranges = prefault.private_writable()
            for target in targets:
                cli.main(["compile", fx, "--all", "-T", target, "-o",
                          os.path.join(out, target), "-q", "--no-cache"])
            return prefault.written(ranges)
        runs = prefault.from_child(probe)
        try:
            self.written = [(int(a), int(n)) for a, n in runs] if isinstance(runs, list) else []
        except (TypeError, ValueError):
            self.written = []
        self.on = bool(self.written)

    def status(self) -> dict[str, Any]:
        spare = self.spare
        return {"spare_pid": spare.pid if spare else 0,
                "spare": ("off" if not self.on else "none" if spare is None else
                          "ready" if spare.ready else "warming")}

    def fork(self) -> None:
        """Fork a spare unless one is there, spares are off, the server is stopping or full,
        or a thread runs (no fork then)."""
        srv = self.server
        if not self.on or self.spare is not None or srv.stopping or srv.full() \
                or threading.active_count() != 1:
            return
        try:
            ctl, theirs = socket.socketpair()
        except OSError as e:
            self._off(f"no socket for a spare child ({e})")
            return

        def body(mask: Any) -> int:
            ctl.close()
            return serve(srv, self.written, theirs, mask)
        try:
            pid, pidfd = srv.fork_with(body)
        except OSError as e:
            ctl.close()
            theirs.close()
            self._off(f"no fork for a spare child ({e})")
            return
        theirs.close()
        self.spare = spare = Spare(pid, pidfd, ctl)
        if pidfd < 0:       # no pidfd to tell its end apart from a request's: no spares
            self._off("no pidfd (a kernel before 5.3)")
            self.drop()
            return
        ctl.setblocking(False)
        srv.sel.register(ctl, selectors.EVENT_READ, ("spare", spare))
        srv.sel.register(pidfd, selectors.EVENT_READ, ("spare-end", spare))

    def take(self, msg: dict[str, Any], fds: list[int]) -> Spare | None:
        """The ready spare, handed this request (the message and ``fds``, the client's
        descriptors, in one send); None when none is ready or it did not take the request
        whole at once (that spare is dropped, and the request gets a child of its own)."""
        spare = self.spare
        if spare is None or not spare.ready:
            return None
        self.spare = None
        body = handover.encode(msg)
        # One send, on the non-blocking socket: it cannot wait, where a blocking one waited
        # (in the server's one loop, every client with it) for a spare that does not read (a
        # stopped one) to take a request larger than its socket holds (a long batch)
        try:
            sent = send_once(spare.ctl, body, fds)
            why = f"{sent} of {len(body)} bytes at once"
        except OSError as e:
            sent, why = -1, str(e)
        if sent != len(body):
            self.server.log(f"spare child {spare.pid} did not take a request ({why}): dropped")
            self._kill(spare)
            return None
        self._unwatch(spare)
        spare.ended = True              # a request's child now: reaped as one (zygote._reap)
        return spare

    def said(self, spare: Spare) -> None:
        """The spare's socket is readable: READY with its CPU and faults, or EOF (it ended:
        its pidfd tells how)."""
        try:
            got = spare.ctl.recv(64)
        except BlockingIOError:
            return
        except OSError:
            got = b""
        if got.startswith(READY):
            spare.ready = True
            try:
                cpu, faults = got[len(READY):].decode().split()
                spare.ahead = (float(cpu), int(faults))
            except ValueError:
                pass
        else:
            spare.ready = False
            self._unwatch(spare, pidfd=False)

    def ended(self, spare: Spare) -> None:
        """A spare's pidfd is readable: one the server killed is reaped; one that ended of
        itself before any request (it failed, or someone killed it) too, and spares are off
        for the server's life."""
        if self.spare is spare:
            self.spare = None
        if spare.ended:
            return
        if spare in self.dying:
            self._reap(spare, told=True)
            return
        self._close_ctl(spare)
        status = self._reap(spare, told=True)
        self._off(f"spare child {spare.pid} ended before a request (wait status {status})")

    def drop(self) -> None:
        """Kill the spare, if any (the server stops or exits): reaped when it ended."""
        spare = self.spare
        if spare is not None:
            self.spare = None
            self._kill(spare)

    def reap_ended(self) -> None:
        """Reap the killed spares that have ended (after a SIGCHLD: one without a pidfd)."""
        for spare in list(self.dying):
            self._reap(spare)

    def finish(self, within: float = REAP_AT_EXIT_S) -> None:
        """The server exits: kill the spare, and reap every killed one, waiting ``within``
        seconds at most for them all (no zombie is left to an init that may not reap)."""
        self.drop()
        deadline = time.monotonic() + within
        while self.dying:
            self.reap_ended()
            left = deadline - time.monotonic()
            if not self.dying or left <= 0:
                return
            fds = [s.pidfd for s in self.dying if s.pidfd >= 0]
            if fds:
                select.select(fds, [], [], left)
            else:
                time.sleep(min(left, 0.01))

    def _unwatch(self, spare: Spare, *, pidfd: bool = True) -> None:
        """The spare's socket (and pidfd) out of the server's selector, if still there."""
        for f in (spare.ctl, spare.pidfd) if pidfd else (spare.ctl,):
            try:
                self.server.sel.unregister(f)
            except (KeyError, ValueError):
                pass

    def _off(self, why: str) -> None:
        """Spares off for the server's life (no loop of failing forks), and why, logged."""
        self.on = False
        self.server.log(f"{why}: spare children off, a child is forked for each request")

    def close_in_child(self) -> None:
        """In a child forked while a spare exists: its copies of the spare's descriptors (of
        the one waiting, and of those killed and not yet reaped)."""
        if self.spare is not None:
            self.spare.ctl.close()
        for spare in (self.spare, *self.dying):
            if spare is not None and spare.pidfd >= 0:
                close_quietly(spare.pidfd)

    def _close_ctl(self, spare: Spare) -> None:
        self._unwatch(spare, pidfd=False)
        spare.ctl.close()

    def _kill(self, spare: Spare) -> None:
        """SIGKILL to a spare's group (it has no child of its own to wait for), then reaped
        when it ended: its pidfd stays watched, and with none a SIGCHLD tells
        (``reap_ended``). No wait here: a process the kill does not end at once would hold
        the server's loop."""
        if spare.ended or spare in self.dying:
            return
        try:
            os.killpg(spare.pid, signal.SIGKILL)
        except OSError:
            pass
        self._close_ctl(spare)
        self.dying.append(spare)
        self._reap(spare)               # it may have ended already

    def _reap(self, spare: Spare, *, told: bool = False) -> int | None:
        """Reap a spare that takes no request if it ended (WNOHANG), all its CPU and faults
        counted ahead; its wait status, or None while it runs (it is then among the dying).
        ``told``: its pidfd said it ended; one that still cannot be reaped (a tracer holds
        it) is left to SIGCHLD (``reap_ended``), not to that pidfd, which the loop would find
        readable again and again."""
        ended = wait_ended(spare.pid)
        if ended is None:
            if spare not in self.dying:
                self.dying.append(spare)
            if told:
                self._close_pidfd(spare)
            return None
        status, usage = ended
        spare.ended = True
        if spare in self.dying:
            self.dying.remove(spare)
        self._close_pidfd(spare)
        if usage is not None:
            self.server.count(usage, (usage.ru_utime + usage.ru_stime, usage.ru_minflt))
        return status

    def _close_pidfd(self, spare: Spare) -> None:
        if spare.pidfd >= 0:
            try:
                self.server.sel.unregister(spare.pidfd)
            except (KeyError, ValueError):
                pass
            close_quietly(spare.pidfd)
            spare.pidfd = -1


def serve(server: "Server", written: list[tuple[int, int]], ctl: socket.socket,
          mask: Any) -> int:
    """The spare's side: its state as a request's child makes it, the pages a compile writes
    first copied, READY and what that cost on ``ctl``; then the request (message and
    descriptors) and the go from there, each EOF meaning exit quietly (the server dropped it,
    or the client gave up), as a request's own child does. The exit status."""
    import resource
    from fxc.cli import prefault
    server.become_child()
    prefault.write_ahead(written)
    used = resource.getrusage(resource.RUSAGE_SELF)
    ctl.sendall(READY + f"{used.ru_utime + used.ru_stime:.6f} {used.ru_minflt}".encode())
    msg, fds, rest = _read_request(ctl)
    whole = isinstance(msg, dict) and len(fds) == 5     # the client's four, its connection
    try:
        go = (rest[:1] or ctl.recv(1)) if whole else b""
    except OSError:
        go = b""
    ctl.close()
    if go != handover.GO:
        for fd in fds:
            close_quietly(fd)
        # nothing came (the server dropped this spare) or the client gave up: quietly, as a
        # request's own child; a request cut short is the server's fault: not a success
        return 0 if whole or (msg is None and not fds and not rest) else 3
    server.ignore_as_client(msg)
    return server.run_request(msg, fds, mask)


def _read_request(ctl: socket.socket) -> tuple[Any, list[int], bytes]:
    """The request from the server: the message (None at EOF or malformed), the descriptors
    sent with it, and what came after it (the go byte, when it came at once)."""
    data, fds = recv_with_fds(ctl)
    if len(data) < 4:
        data += handover.recv_exact(ctl, 4 - len(data))
    end = 4 + int.from_bytes(data[:4], "little") if len(data) >= 4 else 0
    return handover.decode_rest(ctl, data[:end]), fds, data[end:]
