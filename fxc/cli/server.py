"""``fxc server start|stop|status``: a warm compile server for builds (sccache's model: used
only once the user started one).

Input:  the action; ``--idle-timeout SECONDS`` (start; default 900), ``--all`` (stop, status:
        every server of this user, not only this build's), ``-q`` (start, stop: no line).
Output: ``start`` forks a detached server (fxc/cli/zygote.py) for this build and returns
        once it listens; ``stop`` stops it and returns once it exited; ``status`` prints
        whether one runs for this build (pid, socket, requests served, running, refused) and
        why any other server of the folder is not this build's. Exit 0, or 1 when ``status``
        finds no server for this build or a start/stop failed (the message says why).

Invariants:
- Idempotent: ``start`` with a server already running for this build says so and starts
  none (the server's ``.lock`` file is flock-ed for its whole life, so two starts at once
  start one server); ``stop`` with none running is not an error.
- A dead server (crashed, killed -9) blocks nothing: its lock is free, so ``start`` and
  ``status`` remove its socket and info file; clients meanwhile get a refused connect and
  compile in process.
- The folder (``handover.server_dir()``) is created 0700 and must be this user's with no
  group or other access, else nothing is started or stopped there.
- ``fxc compile`` uses the server only when its key (``handover.key_parts()``) is this
  build's: fxc's sources, Python, import path, glslang library and environment. Another
  ``FXC_GLSLANG_LIB`` or an edited fxc file is another build, which ``status`` names.
"""
from __future__ import annotations

import fcntl
import marshal
import os
import select
import signal
import sys
import time
from typing import Any

from fxc.cli import handover
from fxc.cli.watch import SourceWatch

START_TIMEOUT_S = 120.0         # warming up imports and compiles: seconds on a loaded machine
STOP_TIMEOUT_S = 60.0
PID_DIGITS = 7                  # the kernel's largest pid_max, 4194304: the longest a pid is
SOCKET_PATH_MAX = 107           # sockaddr_un's sun_path, less its terminating NUL


def _say(args: Any, text: str) -> None:
    if not getattr(args, "quiet", False):
        print(f"fxc server: {text}")


def _fail(text: str) -> int:
    print(f"fxc server: {text}", file=sys.stderr)
    return 1


def run(args: Any) -> int:
    if not sys.platform.startswith("linux"):
        return _fail("the compile server needs Linux (SO_PEERCRED, pidfds); fxc compiles in "
                     "process here")
    folder = handover.server_dir()
    try:
        if args.action == "start":
            return start(args, folder)
        if args.action == "stop":
            return stop(args, folder)
        return status(args, folder)
    except BrokenPipeError:
        # `fxc server status | head -1`: stdout's reader left, which says nothing of the
        # folder; raised on to fxc.cli._run, which ends quietly, as every command does
        raise
    except OSError as e:        # a folder we may read but not write, a lock that is a folder
        where = f" {e.filename}:" if e.filename else ""
        return _fail(f"cannot use the server folder {folder}:{where} {e.strerror or e}")


def ensure_folder(folder: str) -> str | None:
    """Make ``folder`` (0700); why it cannot be used, or None."""
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
    except OSError as e:
        return f"cannot create {folder}: {e.strerror}"
    if not handover.private_dir(folder):
        return (f"{folder} is not a folder of this user closed to others (mode 0700): refusing "
                "to use it (set FXC_SERVER_DIR to another)")
    return None


def ask(socket_path: str, op: str, timeout: float = 10.0) -> dict[str, Any] | None:
    """The server's answer to ``op`` ('status', 'stop'), or None when none answers."""
    sock = handover.connect(socket_path, timeout)
    if sock is None:
        return None
    try:
        sock.sendall(handover.encode({"op": op}))
        reply = handover.recv_message(sock)
    except OSError:
        return None
    finally:
        sock.close()
    return reply if isinstance(reply, dict) else None


def _lock(path: str, create: bool = True) -> int | None:
    """An fd holding ``path``'s flock, or None when a live server holds it. Without
    ``create``, a missing lock file is -1: no server holds it (none ever ran under that name
    or its files were removed), and none is made just to be tested."""
    if not create and not os.path.exists(path):
        return -1
    fd = os.open(path, os.O_RDWR | (os.O_CREAT if create else 0), 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd


def held(lock_path: str) -> bool:
    """Whether a live server holds ``lock_path``."""
    fd = _lock(lock_path, create=False)
    if fd is None:
        return True
    if fd >= 0:
        os.close(fd)
    return False


def remove_dead(files: dict[str, str]) -> bool:
    """Remove a dead server's socket and info file (its lock is free); whether there were
    any."""
    fd = _lock(files["lock"], create=False)
    if fd is None:
        return False
    try:
        return _unlink_dead(files)
    finally:
        if fd >= 0:
            os.close(fd)


def _unlink_dead(files: dict[str, str]) -> bool:
    """Remove the socket and info file of the server whose lock the caller holds (so it is
    dead); whether there were any."""
    found = False
    for k in ("socket", "info"):
        if os.path.exists(files[k]):
            os.unlink(files[k])
            found = True
    return found


def start(args: Any, folder: str) -> int:
    why = ensure_folder(folder)
    if why is not None:
        return _fail(why)
    # The watch on fxc's sources is opened before the server imports anything of the
    # compiler, so an edit made while it warms up is a change too (fxc/cli/watch.py); where
    # none can be trusted, the key lists the sources instead.
    watch = SourceWatch.open(handover.package())
    parts = handover.key_parts(None if watch is not None else handover.source_files())
    name = handover.digest(parts)
    files = handover.paths(folder, name)
    try:
        return _start(args, folder, parts, name, files, watch)
    finally:
        if watch is not None:
            watch.close()                   # the server has its own copy


def _start(args: Any, folder: str, parts: dict[str, str], name: str, files: dict[str, str],
           watch: SourceWatch | None) -> int:
    # the longest name bound: the server binds .<digest>.<pid>.sock, then renames it
    longest = os.path.join(folder, f".{name}.{'9' * PID_DIGITS}.sock")
    if len(os.fsencode(longest)) > SOCKET_PATH_MAX:
        return _fail(f"the folder {folder} is too long for a Unix socket in it (at most "
                     f"{SOCKET_PATH_MAX} bytes, {longest} is {len(os.fsencode(longest))}): set "
                     "FXC_SERVER_DIR to a shorter folder")
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        lock = _lock(files["lock"])
        if lock is not None:
            break
        st = ask(files["socket"], "status")
        if st is not None and not st.get("stopping"):
            _say(args, f"already running for this build (pid {st['pid']}, {files['socket']})")
            return 0
        if time.monotonic() > deadline:     # another start still warming up, or stopping
            return _fail(f"a server holds {files['lock']} but does not answer")
        time.sleep(0.05)
    _unlink_dead(files)                     # a dead server's (we hold its lock now)
    idle = float(args.idle_timeout)
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:                            # the intermediate process: a new session
        os.close(r)
        code = 1
        try:
            os.setsid()
            if os.fork() == 0:
                code = _daemon(folder, parts, idle, lock, w, files["log"], watch)
            else:
                code = 0
        finally:
            os._exit(code)
    os.close(w)
    os.close(lock)                          # the server has its own copy of the lock
    os.waitpid(pid, 0)
    said = _read_until_ready(r, deadline)
    words = dict(line.split(" ", 1) for line in said.splitlines() if " " in line)
    if "ready" in words:
        _say(args, f"started (pid {words['ready']}) for this build, idle timeout {idle:g} s; "
                   f"socket {files['socket']}")
        return 0
    late = ""
    if "pid" in words and words["pid"].isdigit():    # still warming up: it is not ours now
        try:
            os.kill(int(words["pid"]), signal.SIGKILL)
            late = f" within {START_TIMEOUT_S:g} s (pid {words['pid']} killed)"
        except OSError:
            pass
    try:
        with open(files["log"], encoding="utf-8", errors="replace") as f:
            log = f.read()[-2000:]
    except OSError:
        log = ""
    return _fail(f"the server did not start{late}"
                 + (f"; its log ({files['log']}):\n{log}" if log else ""))


def _read_until_ready(fd: int, deadline: float) -> str:
    """What the server said on its ready pipe (``pid N``, then ``ready N``) until it said
    ready, closed it (it failed) or ``deadline`` passed."""
    chunks: list[bytes] = []
    try:
        while b"ready " not in b"".join(chunks):
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                break
            b = os.read(fd, 4096)
            if not b:
                break
            chunks.append(b)
    finally:
        os.close(fd)
    return b"".join(chunks).decode(errors="replace")


def _daemon(folder: str, parts: dict[str, str], idle: float, lock: int, ready: int,
            log: str, watch: SourceWatch | None) -> int:
    """The server process: stdio to /dev/null and the log, then fxc/cli/zygote.py."""
    try:
        keep = (lock, ready, watch.fileno() if watch is not None else -1)
        for name in os.listdir("/proc/self/fd"):     # a build's pipes, a jobserver: not ours
            fd = int(name)
            if fd > 2 and fd not in keep:
                try:
                    os.close(fd)
                except OSError:
                    pass
        devnull = os.open(os.devnull, os.O_RDONLY)
        out = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(devnull, 0)
        os.dup2(out, 1)
        os.dup2(out, 2)
        os.close(devnull)
        os.close(out)
        os.chdir("/")
        os.write(ready, f"pid {os.getpid()}\n".encode())   # to be killed if it hangs
        from fxc.cli import zygote
        return zygote.daemon(folder, parts, idle, lock, ready, watch)
    except BaseException:
        import traceback
        traceback.print_exc()
        sys.stderr.flush()
        return 1


def stop(args: Any, folder: str) -> int:
    if not os.path.isdir(folder):
        _say(args, "none running")
        return 0
    why = ensure_folder(folder)
    if why is not None:
        return _fail(why)
    if args.all:
        names = sorted({n.split(".")[0] for n in os.listdir(folder)
                        if n.endswith((".sock", ".info")) and not n.startswith(".")})
    else:
        names = [handover.digest(p) for p in _my_parts(handover.source_files())]
    code = 0
    stopped = 0
    for name in names:
        files = handover.paths(folder, name)
        reply = ask(files["socket"], "stop")
        if reply is None:
            if remove_dead(files):
                _say(args, f"removed a dead server's socket ({files['socket']})")
            continue
        deadline = time.monotonic() + STOP_TIMEOUT_S
        while held(files["lock"]) and time.monotonic() < deadline:
            time.sleep(0.02)
        if held(files["lock"]):
            code = _fail(f"pid {reply.get('pid')} did not exit within {STOP_TIMEOUT_S:g} s "
                         "(it waits for its running compiles)")
            continue
        stopped += 1
        _say(args, f"stopped (pid {reply.get('pid')})")
    if not stopped and code == 0:
        _say(args, "none running" + ("" if args.all else " for this build"))
    return code


def _infos(folder: str) -> list[tuple[str, dict[str, Any]]]:
    out = []
    for n in sorted(os.listdir(folder)):
        if n.endswith(".info") and not n.startswith("."):
            try:
                with open(os.path.join(folder, n), "rb") as f:
                    info = marshal.loads(f.read())
            except (OSError, EOFError, ValueError, TypeError):
                continue
            if isinstance(info, dict):
                out.append((n[:-len(".info")], info))
    return out


def differences(mine: dict[str, str], theirs: dict[str, Any], my_sources: list[str],
                their_sources: list[str]) -> list[str]:
    """What makes another server's build not this one, in words."""
    out = []
    for part in sorted(set(mine) | set(theirs)):
        a, b = mine.get(part), theirs.get(part)
        if a == b:
            continue
        if part == "environment":
            here = dict(x.split("=", 1) for x in (a or "").splitlines() if "=" in x)
            there = dict(x.split("=", 1) for x in (b or "").splitlines() if "=" in x)
            names = sorted(k for k in set(here) | set(there) if here.get(k) != there.get(k))
            out.append("environment: " + ", ".join(
                f"{k} ({_shown(here.get(k))} here, {_shown(there.get(k))} there)" for k in names))
        elif part == "fxc sources":
            changed = sorted({x.rsplit(":", 2)[0] for x in set(my_sources) ^ set(their_sources)})
            more = f" and {len(changed) - 5} more" if len(changed) > 5 else ""
            out.append("fxc sources changed: " + (", ".join(changed[:5]) + more
                                                  if changed else "(unknown files)"))
        else:
            out.append(part)
    return out


def _shown(v: str | None) -> str:
    return "unset" if v is None else repr(v)


def _my_parts(sources: list[str]) -> tuple[dict[str, str], dict[str, str]]:
    """This build's key as a server that watches its sources has it, and as one that lists
    them (``sources``) has it (handover.key_parts)."""
    return handover.key_parts(), handover.key_parts(sources)


def _last_exit(log: str) -> str | None:
    """Why the last server of a name exited, from its log (``exits (WHY); served N``)."""
    try:
        with open(log, encoding="utf-8", errors="replace") as f:
            last = f.read()[-4000:].splitlines()[-1:]
    except OSError:
        return None
    if last and ": exits (" in last[0]:
        return last[0].split(": exits (", 1)[1].rsplit("); served", 1)[0]
    return None


def status(args: Any, folder: str) -> int:
    mine = handover.source_files()      # the package walked once: for the key, and the diff
    watched, listed = _my_parts(mine)
    if os.path.isdir(folder) and not handover.private_dir(folder):
        return _fail(f"{folder} is open to other users: no server may be used from there")
    st = None
    for parts in (watched, listed):     # this build's: the watching server, else a listing one
        name = handover.digest(parts)
        files = handover.paths(folder, name)
        st = ask(files["socket"], "status") if os.path.isdir(folder) else None
        if st is not None:
            break
    if st is None:
        parts = watched
        name = handover.digest(parts)
        files = handover.paths(folder, name)
    code = 1
    if st is not None:
        from fxc.cli.options import counted
        code = 0
        up = time.time() - float(st.get("started", time.time()))
        print(f"fxc server: running for this build, pid {st['pid']}"
              + (" (stopping)" if st.get("stopping") else ""))
        print(f"  socket:   {st['socket']}")
        print(f"  key:      {name}")
        print(f"  up:       {up:.1f} s (idle timeout {float(st['idle_timeout']):g} s)")
        print(f"  requests: {st['served']} served, {st['running']} running, "
              f"{st['refused']} refused; children's CPU {float(st.get('cpu_s', 0)):.3f} s "
              f"and {int(st.get('faults', 0))} page faults ({float(st.get('cpu_ahead_s', 0)):.3f}"
              f" s and {int(st.get('faults_ahead', 0))} of them in spares, before a request)")
        print(f"  spare:    {st.get('spare', 'off')} "
              f"({counted(int(st.get('from_spare', 0)), 'request')} served by a spare)")
    else:
        print(f"fxc server: none for this build (folder {folder}, key {name})")
        if os.path.isdir(folder) and remove_dead(files):
            print(f"  removed a dead server's socket ({files['socket']})")
        why = _last_exit(files["log"]) if os.path.isdir(folder) else None
        if why is not None:
            print(f"  the last one exited: {why}")
    if not os.path.isdir(folder):
        return code
    mine_names = {handover.digest(watched), handover.digest(listed)}
    for other, info in _infos(folder):
        if other in mine_names:
            continue
        ofiles = handover.paths(folder, other)
        if not held(ofiles["lock"]):
            if remove_dead(ofiles):
                print(f"  removed a dead server's socket ({ofiles['socket']})")
            continue
        theirs = info.get("parts", {})
        theirs = theirs if isinstance(theirs, dict) else {}
        ours = watched if theirs.get("fxc sources") == handover.WATCHED else listed
        diff = differences(ours, theirs, mine, list(info.get("sources", [])))
        print(f"  pid {info.get('pid')} serves another build: " + "; ".join(diff))
    return code
