"""The compile server's process (``fxc server start``): a warm zygote that forks one child per
``fxc compile`` a client hands over (fxc/cli/handover.py is the client).

Input:  the server folder, the key parts of the build it serves (``handover.key_parts()``,
        taken by ``fxc server start`` before the compiler was imported), the idle timeout, the
        lock it holds, and a pipe to report readiness on.
Output: a Unix socket ``<folder>/<digest>.sock``; per compile request a child process that ran
        the normal CLI ``main`` with the client's argv, environment, umask, current folder and
        standard file descriptors, and the way it ended sent back to the client; an ``.info``
        file for ``fxc server status``; its own messages in ``<digest>.log``.

Invariants:
- Warm before it listens: the whole compile pipeline imported, glslang's built-in tables
  built for every GLSL it checks or compiles (glsl450 = SPIR-V, glsl330, essl300), and a tiny
  effect compiled to spirv and glsl330 (cold, cached and uncached) so that the lazy imports,
  the parser's table and the dataclass code are in memory; then the per-process memos that a
  compile fills (tool runs, walk lists) are emptied (fxc/cli/warmup.py) and the heap is
  frozen (``gc.freeze``) so children neither copy it nor collect it.
- One thread only, at every fork: the server is a ``selectors`` loop over the listening
  socket, each client connection, each child's pidfd and a signal wake-up pipe; a request that
  finds another thread running (or 64 children already running, or the server stopping) is
  refused and the client compiles in process.
- The loop never waits for another process (it is every client's): a request is read as
  its bytes come (a client slow to send it, or stopped half-way, is dropped after
  ``REQUEST_TIMEOUT_S``), a child or spare is reaped (WNOHANG) once its pidfd, or a SIGCHLD,
  says it ended, and a request goes to a spare in one non-blocking send (fxc/cli/spare.py).
- A request is usually handed to a spare child forked ahead of it, which has already copied
  the pages a compile writes first (fxc/cli/spare.py); else a child is forked for it. Either
  way one process per request.
- A child runs nothing before its client's go byte (the server writes it to the child's go
  pipe, or a spare's socket); at EOF there (the client gave up waiting for the ack and
  compiles itself, or the server died) it exits quietly. After the go, before anything else,
  it sends ``{handover.BEGAN: True}`` on the client's own connection (kept for this, or
  handed to a spare with the request, and closed before the command runs): a client whose
  server went away before that message came knows nothing of its request ran, and
  compiles it itself (fxc/cli/handover.py). The server counts a request served at the go,
  and served by a spare at the same moment (``status``: a request whose client gave up is
  neither).
- A child is the client's command, nothing of the server's: its own process group (the
  server signals the group, so ``-j`` workers go too), killed by the kernel if the server dies
  (PR_SET_PDEATHSIG), default signal handlers (INT, TERM, HUP and CHLD are blocked from
  before the fork until the command runs: a spare keeps them blocked while it waits), no
  server descriptor open, the client's fds as 0/1/2 and new ``sys.std*`` objects over them
  made as Python makes them at start-up (the server's encoding and errors: the key fixes the
  locale and PYTHONIOENCODING; fxc/cli/takeover.py), ``SystemExit`` and uncaught exceptions
  ending it as they end a Python process, non-daemon threads joined and ``atexit`` run
  before ``os._exit``.
- A client that goes away (EOF) gets its child SIGINT (KeyboardInterrupt: fxc's atomic writes
  remove their temp files, nothing is half-written), then SIGKILL to the group after
  ``KILL_GRACE_S``. A signal byte from the client is sent to the group as that signal.
- Requests come only from this uid (SO_PEERCRED) and only for this build: the full key parts
  in the request must equal the server's.
- It exits, removing its socket (only its own, by inode) and info file: on ``stop`` (after its
  running children end), on SIGTERM or SIGINT, after ``idle_timeout`` seconds without a
  request, or when its own key no longer holds (the interpreter, the import path or the
  glslang library changed, or fxc's sources where the key lists them: checked every minute
  while no child runs).
- Where it watches fxc's sources (fxc/cli/watch.py; its key then does not list them), the
  watch is read before every answer, and at the first change it stops listening (the socket
  goes at once) and refuses: a client started after an edit is never served. It exits once
  its running children end, its log saying which file changed.
"""
from __future__ import annotations

import _signal
import gc
import os
import selectors
import signal
import socket
import sys
import threading
import time
from typing import Any, Callable

from fxc.cli import handover, takeover, warmup
from fxc.cli.ending import outlives_its_command, run_main
from fxc.cli.fdpass import close_quietly, recv_with_fds
from fxc.cli.spare import Spares, wait_ended
from fxc.cli.watch import SourceWatch
from fxc.sealed import write_atomic

MAX_CHILDREN = 64
KILL_GRACE_S = 5.0
# A client that connected and sent no whole request within this is dropped: it waits as long
# for the acknowledgement, then compiles itself.
REQUEST_TIMEOUT_S = handover.ACK_TIMEOUT_S
SELF_CHECK_S = 60.0
# The signals a child takes over from the server: blocked across the fork, so that none
# reaches the server's wake-up pipe or no-op handlers in the child before it set its own.
FORK_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGCHLD)
FORWARDED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
# the same as plain ints for a child's _signal calls (see Server._child)
_FORWARDED = tuple(int(s) for s in FORWARDED)
_SIGINT, _SIGKILL = int(signal.SIGINT), int(signal.SIGKILL)
_DEFAULTED = (int(signal.SIGTERM), int(signal.SIGHUP), int(signal.SIGCHLD))
_SIG_DFL, _SIG_IGN = int(signal.SIG_DFL), int(signal.SIG_IGN)
ACK_DELAY_S = 0.0               # tests only: a server slower to acknowledge than the client waits

class _Child:
    """One request being served: its child process and the client's connection."""

    __slots__ = ("pid", "conn", "pidfd", "go_w", "gone", "kill_at", "ahead", "spared")

    def __init__(self, pid: int, conn: socket.socket, pidfd: int, go_w: int,
                 ahead: tuple[float, int] | None = None) -> None:
        self.pid = pid
        self.conn = conn
        self.pidfd = pidfd
        self.go_w = go_w                # where the client's go is passed on, until it is
        self.gone = False               # the client left: no one to answer
        self.kill_at: float | None = None
        self.spared = ahead is not None     # a spare took the request (spare.py)
        self.ahead = ahead or (0.0, 0)  # (CPU s, minor faults) as a spare, before the request


class _Incoming:
    """A connection whose request is still coming: its bytes and descriptors so far."""

    __slots__ = ("conn", "data", "fds", "until")

    def __init__(self, conn: socket.socket, until: float) -> None:
        self.conn = conn
        self.data = bytearray()         # grown in place: a long request comes in many reads
        self.fds: list[int] = []
        self.until = until              # when a client that sent no whole request is dropped


class Server:
    """The listening loop; ``run`` returns when the server should exit."""

    def __init__(self, folder: str, parts: dict[str, str], idle_timeout: float,
                 lock_fd: int, watch: SourceWatch | None = None) -> None:
        self.folder = folder
        self.parts = parts
        self.watch = watch              # on fxc's sources, when the key does not list them
        self.name = handover.digest(parts)
        self.files = handover.paths(folder, self.name)
        self.idle_timeout = idle_timeout
        self.lock_fd = lock_fd
        self.started = time.time()
        self.last = time.monotonic()
        self.served = 0                 # requests that went (the client's go), ...
        self.from_spare = 0             # ... of them the ones a spare took: counted together
        self.refused = 0
        self.cpu_s = 0.0                # CPU seconds of the children that ended
        self.cpu_ahead_s = 0.0          # ... the part of it spares spent before a request
        self.faults = 0                 # the minor page faults of the children that ended
        self.faults_ahead = 0           # ... the part of them spares took before a request
        self.spares = Spares(self)
        self.stopping = False
        self.why_stopping = "stopped"
        self.children: dict[int, _Child] = {}
        self.incoming: set[_Incoming] = set()   # connections whose request is still coming
        self.sel = selectors.DefaultSelector()
        self.listener: socket.socket | None = None
        self.socket_ino = 0
        self.wake_r, self.wake_w = os.pipe()
        self._prctl: Any = None
        self.environ: list[tuple[str, str]] = []

    # ---- start-up ---------------------------------------------------------------------

    def warm(self, scratch: str) -> None:
        """Import and run the compiler once (see the module docstring, fxc/cli/warmup.py);
        then find the pages a compile writes first, for the spares (fxc/cli/spare.py)."""
        fx = warmup.warm(scratch)
        if sys.platform.startswith("linux"):
            import ctypes
            self._prctl = ctypes.CDLL(None, use_errno=True).prctl
        gc.collect()
        gc.freeze()
        self.spares.find_written(fx, os.path.join(scratch, "probe"), warmup.WARM_TARGETS)

    def listen(self) -> None:
        """Bind under a temporary name and rename into place, so a client never finds the
        socket before it listens (a refused connect then always means a dead server)."""
        tmp = os.path.join(self.folder, f".{self.name}.{os.getpid()}.sock")
        if os.path.exists(tmp):
            os.unlink(tmp)
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        s.bind(tmp)
        os.chmod(tmp, 0o600)
        s.listen(128)
        os.replace(tmp, self.files["socket"])
        self.socket_ino = os.stat(self.files["socket"]).st_ino
        s.setblocking(False)
        self.listener = s
        self.sel.register(s, selectors.EVENT_READ, ("listen", None))
        os.set_blocking(self.wake_w, False)
        signal.set_wakeup_fd(self.wake_w)
        self.sel.register(self.wake_r, selectors.EVENT_READ, ("wake", None))
        if self.watch is not None:
            self.sel.register(self.watch.fileno(), selectors.EVENT_READ, ("watch", None))
        signal.signal(signal.SIGTERM, lambda *a: None)     # the wake-up byte tells
        signal.signal(signal.SIGINT, lambda *a: None)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        signal.signal(signal.SIGCHLD, lambda *a: None)     # for children without a pidfd
        # what a child compares its client's environment with (nothing here sets any now)
        self.environ = list(os.environ.items())

    def info(self) -> dict[str, Any]:
        return {"pid": os.getpid(), "started": self.started, "parts": self.parts,
                "sources": handover.source_files(), "idle_timeout": self.idle_timeout,
                "socket": self.files["socket"]}

    # ---- the loop ---------------------------------------------------------------------

    def run(self) -> str:
        """Serve until a reason to exit; that reason, in words."""
        next_check = time.monotonic() + SELF_CHECK_S
        while True:
            now = time.monotonic()
            if self.stopping and not self.children:
                return self.why_stopping
            if not self.children and now - self.last >= self.idle_timeout:
                return f"idle for {self.idle_timeout:g} s"
            if now >= next_check:
                next_check = now + SELF_CHECK_S
                if not self.children and handover.digest(self.current_parts()) != self.name:
                    return "its build changed (an fxc source file, the import path or the library)"
            waits = [self.idle_timeout - (now - self.last), next_check - now]
            waits += [c.kill_at - now for c in self.children.values() if c.kill_at is not None]
            waits += [c.until - now for c in self.incoming]
            for key, _ in self.sel.select(max(0.0, min(waits))):
                self.handle(key)
            now = time.monotonic()
            for c in list(self.children.values()):
                if c.kill_at is not None and now >= c.kill_at:
                    self._signal(c, signal.SIGKILL)
                    c.kill_at = None
            for coming in [c for c in self.incoming if now >= c.until]:
                self._drop_incoming(coming)

    def handle(self, key: selectors.SelectorKey) -> None:
        """One event of the loop's selector."""
        if self.sel.get_map().get(key.fd) is not key:
            return      # unregistered by an earlier event of this batch (its number perhaps
            #             another's since): a spare dropped, a child reaped
        kind, child = key.data
        if kind == "listen":
            self._accept()
        elif kind == "incoming":
            self._request_data(child)
        elif kind == "conn":
            self._client_event(child)
        elif kind == "child":
            self._reap(child)
        elif kind == "wake":
            self._wake()
        elif kind == "watch":
            self._sources_unchanged()
        elif kind == "spare":
            self.spares.said(child)
        elif kind == "spare-end":
            self.spares.ended(child)

    def _wake(self) -> None:
        try:
            got = os.read(self.wake_r, 512)
        except OSError:
            return
        if signal.SIGCHLD in got:
            self._reap_ended()
        if signal.SIGTERM in got or signal.SIGINT in got:
            self._stop_listening()

    def current_parts(self) -> dict[str, str]:
        """The key parts of the build on disk now, as this server spells them (its sources
        watched, or listed)."""
        return handover.key_parts(None if self.watch is not None else handover.source_files())

    def _sources_unchanged(self) -> bool:
        """Whether no fxc source changed since the watch began; at the first change the
        server stops listening (fxc/cli/watch.py: read before every answer, so a client
        started after an edit is never served by this, now stale, server)."""
        why = self.watch.changed() if self.watch is not None else None
        if why is None:
            return True
        if not self.stopping:
            self._stop_listening(f"fxc sources changed: {why}")
        return False

    def _stop_listening(self, why: str = "stopped") -> None:
        if not self.stopping:
            self.why_stopping = why
        self.stopping = True
        self.spares.drop()
        if self.listener is not None:
            self.sel.unregister(self.listener)
            self.listener.close()
            self.listener = None
            self.remove_socket()

    def remove_socket(self) -> None:
        path = self.files["socket"]
        try:
            if os.stat(path).st_ino == self.socket_ino:
                os.unlink(path)
        except OSError:
            pass

    def _accept(self) -> None:
        assert self.listener is not None
        try:
            conn, _ = self.listener.accept()
        except OSError:
            return
        try:
            mine = handover.peer_uid(conn) == os.getuid()
        except OSError:
            mine = False
        if not mine:
            conn.close()
            return
        conn.setblocking(False)
        coming = _Incoming(conn, time.monotonic() + REQUEST_TIMEOUT_S)
        self.incoming.add(coming)
        self.sel.register(conn, selectors.EVENT_READ, ("incoming", coming))
        self._request_data(coming)          # most requests are all there at once

    def _request_data(self, coming: _Incoming) -> None:
        """A request's connection is readable: its bytes (and descriptors) so far; once the
        message is whole (or the client went away, or sent a malformed length), answered.
        Read as it comes: a client slow to send its request (or stopped half-way) holds up
        no other."""
        try:
            data, fds = recv_with_fds(coming.conn)
        except BlockingIOError:
            return
        except OSError:
            data, fds = b"", []
        coming.fds += fds
        coming.data += data
        head = bytes(coming.data[:4])
        size = int.from_bytes(head, "little") if len(head) == 4 else 0
        whole = len(head) == 4 and len(coming.data) >= 4 + size
        if data and not whole and size <= handover._MAX_MESSAGE:
            return                          # more to come
        self._drop_incoming(coming, close=False)
        try:
            msg = handover.decode_rest(coming.conn, bytes(coming.data)) if whole else None
            self._answer(coming.conn, msg, coming.fds)
        except OSError:
            coming.conn.close()
        finally:
            for fd in coming.fds:
                close_quietly(fd)

    def _drop_incoming(self, coming: _Incoming, *, close: bool = True) -> None:
        """A request's connection no longer read (and, with ``close``, closed: its client
        sent no whole request within REQUEST_TIMEOUT_S)."""
        self.incoming.discard(coming)
        try:
            self.sel.unregister(coming.conn)
        except (KeyError, ValueError):
            pass
        if close:
            coming.conn.close()
            for fd in coming.fds:
                close_quietly(fd)

    def _answer(self, conn: socket.socket, msg: Any, fds: list[int]) -> None:
        op = msg.get("op") if isinstance(msg, dict) else None
        self._sources_unchanged()           # stops listening at an edit: refused below
        if op == "status":
            conn.sendall(handover.encode(self.status()))
            conn.close()
        elif op == "stop":
            conn.sendall(handover.encode({"ok": True, "pid": os.getpid()}))
            conn.close()
            self._stop_listening()
        elif op == "compile":
            why = self._refusal(msg, fds)
            if why is not None:
                self.refused += 1
                conn.sendall(handover.encode({"ok": False, "why": why}))
                conn.close()
                return
            self._fork(conn, msg, fds)
        else:
            conn.close()

    def _refusal(self, msg: dict[str, Any], fds: list[int]) -> str | None:
        if msg.get("parts") != self.parts:
            return "another build"
        if len(fds) != 4 or not isinstance(msg.get("argv"), list) \
                or not isinstance(msg.get("env"), dict) or not isinstance(msg.get("umask"), int):
            return "malformed request"
        if self.stopping:
            return "stopping" if self.why_stopping == "stopped" else self.why_stopping
        if self.full():
            return "busy"
        if threading.active_count() != 1:
            return "a thread is running"
        return None

    def full(self) -> bool:
        return len(self.children) >= MAX_CHILDREN

    def status(self) -> dict[str, Any]:
        return {"ok": True, "pid": os.getpid(), "started": self.started, "served": self.served,
                "running": len(self.children), "refused": self.refused, "cpu_s": self.cpu_s,
                "cpu_ahead_s": self.cpu_ahead_s, "faults": self.faults,
                "faults_ahead": self.faults_ahead, "from_spare": self.from_spare,
                **self.spares.status(),
                "idle_timeout": self.idle_timeout, "name": self.name,
                "socket": self.files["socket"], "stopping": self.stopping}

    def _fork(self, conn: socket.socket, msg: dict[str, Any], fds: list[int]) -> None:
        self.last = time.monotonic()
        # the spare gets the client's connection too: to say there that the request began
        spare = self.spares.take(msg, [*fds[:4], conn.fileno()])
        if spare is not None:
            child = _Child(spare.pid, conn, spare.pidfd, spare.ctl.detach(), spare.ahead)
        else:
            child = self._fork_child(conn, msg, fds)
        pid, pidfd = child.pid, child.pidfd
        self.children[pid] = child
        if pidfd >= 0:
            self.sel.register(pidfd, selectors.EVENT_READ, ("child", child))
        else:
            self._reap_ended()
        if ACK_DELAY_S:
            time.sleep(ACK_DELAY_S)
        try:
            conn.sendall(handover.encode({"ok": True, "pid": pid}))
            conn.setblocking(False)
            self.sel.register(conn, selectors.EVENT_READ, ("conn", child))
        except OSError:
            self._client_left(child)

    def _fork_child(self, conn: socket.socket, msg: dict[str, Any], fds: list[int]) -> _Child:
        """A child forked for this request (no spare was ready)."""
        go_r, go_w = os.pipe()

        def body(mask: Any) -> int:
            os.close(go_w)
            return self._child(conn, msg, fds, go_r, mask)
        try:
            pid, pidfd = self.fork_with(body)
        except OSError:                     # the request is refused (_accept): no pipe kept
            os.close(go_w)
            raise
        finally:
            os.close(go_r)
        return _Child(pid, conn, pidfd, go_w)

    def fork_with(self, body: Callable[[Any], int]) -> tuple[int, int]:
        """Fork a child that runs ``body(mask)`` with FORK_SIGNALS blocked (``mask``: the mask
        from before) and exits with its status (3 and the traceback in the server's log if
        it raises); (pid, pidfd) of the child, its group its own."""
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, FORK_SIGNALS)
        try:
            pid = os.fork()
        except BaseException:               # EAGAIN, ENOMEM: the server's signals come back
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
            raise
        if pid == 0:
            code = 3
            try:
                code = body(mask)
            except BaseException:
                import traceback
                traceback.print_exc()
            finally:
                os._exit(code)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        return pid, self.own_group(pid)

    def own_group(self, pid: int) -> int:
        """A new child's group made its own (as the child does: no window before it has);
        its pidfd, or -1 on a kernel before 5.3 (then SIGCHLD wakes the loop)."""
        try:
            os.setpgid(pid, pid)
        except OSError:
            pass
        try:
            return os.pidfd_open(pid)
        except (AttributeError, OSError):
            return -1

    def log(self, line: str) -> None:
        print(f"fxc server {os.getpid()}: {line}", file=sys.stderr, flush=True)

    def _client_event(self, child: _Child) -> None:
        try:
            got = child.conn.recv(64)
        except BlockingIOError:
            return
        except OSError:
            got = b""
        if not got:
            self._client_left(child)
            return
        for byte in got:
            if byte == handover.GO[0]:
                self._go(child)
            elif byte in FORWARDED:
                self._signal(child, byte)

    def _go(self, child: _Child) -> None:
        """The client committed to this child (it will not compile in process): let it run."""
        if child.go_w < 0:
            return
        try:
            os.write(child.go_w, handover.GO)
        except OSError:
            pass
        self._close_go(child)
        self.served += 1
        self.from_spare += child.spared
        self.spares.fork()      # for the next request (while this one runs)

    def _close_go(self, child: _Child) -> None:
        if child.go_w >= 0:
            close_quietly(child.go_w)
            child.go_w = -1

    def _client_left(self, child: _Child) -> None:
        if child.gone:
            return
        child.gone = True
        try:
            self.sel.unregister(child.conn)
        except (KeyError, ValueError):
            pass
        child.conn.close()
        self._close_go(child)           # a child still waiting for its go exits quietly
        self._signal(child, signal.SIGINT)
        child.kill_at = time.monotonic() + KILL_GRACE_S

    def _signal(self, child: _Child, sig: int) -> None:
        try:
            os.killpg(child.pid, sig)
        except OSError:
            try:
                os.kill(child.pid, sig)
            except OSError:
                pass

    def _reap_ended(self) -> None:
        """Reap the children without a pidfd that have ended (after a SIGCHLD), and the
        spares killed without one."""
        for c in list(self.children.values()):
            if c.pidfd < 0:
                self._reap(c)
        self.spares.reap_ended()

    def _reap(self, child: _Child) -> None:
        """Reap a request's child if it ended (WNOHANG: the loop never waits for a process)
        and send its client how. One whose pidfd said it ended but that cannot be reaped
        yet (a tracer holds it) is left to SIGCHLD (``_reap_ended``), not to that pidfd,
        which the loop would find readable again and again."""
        ended = wait_ended(child.pid)
        if child.pidfd >= 0:
            self.sel.unregister(child.pidfd)
            os.close(child.pidfd)
            child.pidfd = -1
        if ended is None:
            return
        try:
            self._ended(child, *ended)
        finally:
            # a spare taken by a request that never went (no go) is replaced; only now: a
            # new spare could have the pid (and so the group) the kill in _ended names
            self.spares.fork()

    def _ended(self, child: _Child, status: int | None, usage: Any) -> None:
        """A reaped child: counted, and how it ended sent to its client."""
        if usage is not None:
            self.count(usage, child.ahead)
        del self.children[child.pid]
        self._close_go(child)
        self.last = time.monotonic()
        if child.gone:
            # workers it may have left behind: the group only (the pid itself is reaped and
            # may be another process's by now; the group lives while a worker is in it)
            try:
                os.killpg(child.pid, signal.SIGKILL)
            except OSError:
                pass
            return
        try:
            self.sel.unregister(child.conn)
        except (KeyError, ValueError):
            pass
        if status is not None:      # else unknown (not ours to wait for): the client says so
            end = ({"signal": os.WTERMSIG(status)} if os.WIFSIGNALED(status)
                   else {"exit": os.waitstatus_to_exitcode(status)})
            try:
                child.conn.setblocking(True)
                child.conn.settimeout(5.0)
                child.conn.sendall(handover.encode(end))
            except OSError:
                pass
        child.conn.close()

    def count(self, usage: Any, ahead: tuple[float, int]) -> None:
        """An ended child's CPU and minor faults (``wait4``'s; its waited-for children
        included), and what of them it spent as a spare before its request (``ahead``)."""
        self.cpu_s += usage.ru_utime + usage.ru_stime
        self.cpu_ahead_s += ahead[0]
        self.faults += usage.ru_minflt
        self.faults_ahead += ahead[1]

    # ---- the child --------------------------------------------------------------------

    def _child(self, conn: socket.socket, msg: dict[str, Any], fds: list[int], go_r: int,
               mask: Any) -> int:
        """The child forked for a request: its own state with FORK_SIGNALS still blocked (the
        client's connection kept, to say there that the request began), then wait for the
        client's go (EOF: the client gave up and compiles itself, or the server died: exit
        quietly, nothing run), then unblock and run the command."""
        self.become_child()
        self.ignore_as_client(msg)
        try:
            go = os.read(go_r, 1)
        except OSError:
            go = b""
        close_quietly(go_r)
        if go != handover.GO:
            return 0
        return self.run_request(msg, [*fds[:4], conn.detach()], mask)

    def become_child(self) -> None:
        """A child's own state, before any request runs: its own group, killed with the
        server, default signal dispositions (still blocked), none of the server's
        descriptors (but a forked child's own client connection, see ``_child``)."""
        os.setpgid(0, 0)
        # _signal and plain ints, not signal's wrappers: their enum conversions touch ~50
        # pages of the server's heap, each a copy-on-write fault (~4 us) in every child
        if self._prctl is not None:
            self._prctl(1, _SIGKILL)            # PR_SET_PDEATHSIG: the server died -> die
        _signal.set_wakeup_fd(-1)
        _signal.signal(_SIGINT, _signal.default_int_handler)
        for s in _DEFAULTED:
            _signal.signal(s, _SIG_DFL)
        self._close_server_state()

    @staticmethod
    def ignore_as_client(msg: dict[str, Any]) -> None:
        """Ignore what the client ignores (nohup: SIGHUP)."""
        for s in msg.get("ignored", ()):
            if s in _FORWARDED:
                _signal.signal(s, _SIG_IGN)

    def run_request(self, msg: dict[str, Any], fds: list[int], mask: Any) -> int:
        """The client's command, with its descriptors (``fds``: stdin, stdout, stderr, its
        folder, then its connection, where the child says it began), folder, environment,
        umask, argv and stdio; the exit status (0, nothing run, where the client is gone)."""
        began = takeover.began(fds[4])
        if began:
            for i in range(3):
                os.dup2(fds[i], i)
            os.fchdir(fds[3])
        for fd in fds:          # the received copies (above 2: the server's 0..2 are its own)
            close_quietly(fd)
        if not began:
            return 0
        if list(msg["env"].items()) != self.environ:    # else it is the client's already
            takeover.set_environ({str(k): str(v) for k, v in msg["env"].items()})
        os.umask(msg["umask"])
        sys.argv = [str(a) for a in msg["argv"]]
        takeover.new_stdio(msg.get("stdio"))
        handover.SERVING = True
        from fxc import cli
        return run_main(cli.main, mask)    # unblocked there: a Ctrl-C is main's

    def _close_server_state(self) -> None:
        """In a child: close every descriptor of the server's (through their objects, so
        none is closed twice later under a number reused meanwhile); the connection of the
        request it was forked for is not among them (not yet a child's)."""
        self.spares.close_in_child()        # a spare still warming when this one forked
        for coming in self.incoming:        # requests still coming: their clients' EOF
            coming.conn.close()
            for fd in coming.fds:
                close_quietly(fd)
        if self.listener is not None:
            self.listener.close()
        for c in self.children.values():
            if c.pidfd >= 0:
                close_quietly(c.pidfd)
            if c.go_w >= 0:                 # else the other child never sees its EOF
                close_quietly(c.go_w)
            if not c.gone:
                c.conn.close()
        self.sel.close()
        if self.watch is not None:
            self.watch.close()
        for fd in (self.wake_r, self.wake_w, self.lock_fd):
            close_quietly(fd)


def daemon(folder: str, parts: dict[str, str], idle_timeout: float, lock_fd: int,
           ready_fd: int, watch: SourceWatch | None = None) -> int:
    """The detached server process's body, after ``fxc server start`` forked it: warm up,
    listen, write the info file, say ``ready PID`` on ``ready_fd``, serve, clean up."""
    import marshal
    import shutil
    import tempfile
    outlives_its_command()
    server = Server(folder, parts, idle_timeout, lock_fd, watch)
    scratch = tempfile.mkdtemp(prefix=".warm-", dir=folder)
    try:
        server.warm(scratch)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    server.listen()
    info = server.files["info"]
    # 0600 like the server's other files (socket, lock, log): the temporary is made so
    write_atomic(info, marshal.dumps(server.info()))
    os.write(ready_fd, f"ready {os.getpid()}\n".encode())
    os.close(ready_fd)
    print(f"fxc server {os.getpid()}: listening on {server.files['socket']}", file=sys.stderr,
          flush=True)
    try:
        server.spares.fork()
        why = server.run()
    finally:
        server.spares.finish()
        server.remove_socket()
        try:
            os.unlink(info)
        except OSError:
            pass
    print(f"fxc server {os.getpid()}: exits ({why}); served {server.served}", file=sys.stderr,
          flush=True)
    return 0
