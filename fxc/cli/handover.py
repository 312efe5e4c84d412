"""The client side of ``fxc server``: hand a ``fxc compile`` over to a warm compile server.

Input:  the process's own ``sys.argv``, environment, current folder, umask and standard file
        descriptors (``handover``, which ``fxc.cli.main`` calls first for a compile line).
Output: the exit status the server's child returned for that command line, or None: no server
        for this build runs (or it could not take the request), and the caller runs the
        command in process, exactly as without a server.

How it works (fxc/cli/zygote.py is the other side): the server is a process that imported
the whole compiler and warmed glslang, listening on a Unix socket in a per-user 0700 folder.
The client connects, sends its argv, environment and umask, and passes its stdin, stdout,
stderr and an fd of its current folder (SCM_RIGHTS); the server forks a child from its warm
state and acknowledges; the client answers with one go byte; only then does the child take
all of them and run the normal CLI ``main``; the server sends back how it ended.
So the bytes written, tty detection, colours and progress bars are those of an in-process run.

Invariants:
- Cheap and stdlib only: of fxc this module imports only fxc.codecache (the user cache
  folder) and fxc.sealed (SHA-256), stdlib-only modules that fxc/cli/__init__.py has
  imported before this one can be (so they cost a hand-over nothing), and no module that
  imports ``enum`` (``_socket`` and ``_signal``, not ``socket`` and ``signal``). Without
  the server folder (no server ever started), or with no socket in it, the check is one
  ``listdir``; with one, a ``stat`` of the folder and the key (a ``stat`` of the
  interpreter, each import-path folder but an editable checkout's and the glslang library),
  then one ``connect`` only when this build's socket is there.
- A stale server cannot be used. The socket's name is a digest of ``key_parts()``: fxc's
  source files, the Python executable, version, flags, ``-X`` options and ``-W`` filters,
  the import path (each folder's mtime: a ``pip install`` changes site-packages; but an editable
  install's source checkout, which holds the package), the in-process glslang
  library's stat, and every environment variable the compiler or Python reads at start-up
  (``FXC_*`` but this module's own, ``PYTHON*``, the locale's). A server for other parts is
  another socket, never this one; the server compares the full parts again. fxc's sources
  (every file below the package, as an editable install changes them under a running
  server): a server on a local filesystem watches them (fxc/cli/watch.py: inotify) and
  reads the watch before it answers any request, so an edit made before the client started
  is always seen there (the server refuses, and stops); the client stats none of them. A
  server that cannot watch them (a network filesystem, ``FXC_SERVER_WATCH=0``) has them in
  its key instead (path, size and mtime of each) and its name starts with ``w``; the client
  walks the package only when such a socket is in the folder. Not in the key:
  ``sys.path[0]`` (the script's folder, or the current folder for ``python -m fxc``, which
  would make every folder another build), so a module in the current folder that shadows one
  of the compiler's dependencies under ``python -m`` is the one difference left.
- Only the same user: the folder must be owned by this uid with no group/other bits, and the
  peer's uid (SO_PEERCRED) must be ours, on both sides. Linux only (SO_PEERCRED, pidfds).
- Any failure before the client sent its go (no socket, a dead one, refused, no
  acknowledgement within ``ACK_TIMEOUT_S``, a closed std stream, an unknown reply) is None,
  silently: the command runs in process. The server's child waits for that go byte before
  it runs anything and exits quietly at EOF instead, so a late acknowledgement never runs the
  compile twice. ``--no-server`` on the command line or ``FXC_NO_SERVER=1`` is None at once.
- After the go the request is the server's: SIGINT, SIGTERM and SIGHUP received
  here are forwarded to the child (its Ctrl-C is this process's), a child that died of a
  signal makes this process die of it. A server that goes away (killed, crashed), or a child
  that ends, before the child said it began (``BEGAN``, its message before it runs
  anything) left the request unrun: nothing of it was printed or written, so it is None (compiled here,
  as a build wants), or, where a signal came meanwhile, that signal acted on here (a Ctrl-C
  is this process's then). Once the child began, a server that goes away is an internal
  error (exit 3), never a second run: the child may have printed diagnostics to this
  process's own stdout and stderr, which a second run would repeat.
- Never recursive: in a server's child ``SERVING`` is True and ``handover`` is None.
- Spelled twice: fxc/cli/native_client/client.c (what ``make setup`` builds as ``.venv/bin/fxc``)
  computes ``digest(key_parts())`` and speaks this protocol in C, and runs this module's
  Python for whatever it does not hand over; tests/cli/test_native_client.py checks that its
  key equals this one's and that its requests are served alike. A change to the key, the
  messages or ``PROTOCOL`` is a change there too (``make setup`` rebuilds it).
"""
from __future__ import annotations

import marshal
import os
import sys

from fxc.codecache import user_cache_dir
from fxc.sealed import sha256

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any

PROTOCOL = 4
# After the ack, the client's commitment (it compiles nothing itself): only then does the
# child run. Not a signal number (the bytes after it are the signals forwarded).
GO = b"g"
# The key of the child's one message, ``{BEGAN: True}`` on the client's own connection after
# the go and before it runs anything: a server that goes away before it came cannot have
# printed anything of the request (_wait).
BEGAN = "began"
NO_SERVER_ENV = "FXC_NO_SERVER"
DIR_ENV = "FXC_SERVER_DIR"
WATCH_ENV = "FXC_SERVER_WATCH"      # 0: the server lists its sources in its key (watch.py)
SPARE_ENV = "FXC_SERVER_SPARE"      # 0 at ``fxc server start``: no spare children (spare.py)
# Variables of the server's own (where it is, whether to use it, how it knows its sources,
# whether it keeps a spare child), not the compiler's: not in the key, so FXC_NO_SERVER=0 or
# another FXC_SERVER_DIR do not make another build.
OWN_ENV = (NO_SERVER_ENV, DIR_ENV, WATCH_ENV, SPARE_ENV)
WATCHED = "watched by the server"   # the "fxc sources" part of one that watches them
LOCALE_ENV = ("LANG", "LANGUAGE", "LC_ALL", "LC_CTYPE", "LC_MESSAGES")
ACK_TIMEOUT_S = 10.0
SERVING = False             # True in a server's child: never hand over from there
_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_MAX_MESSAGE = 64 << 20


def server_dir() -> str:
    """The folder of the user's servers: ``$FXC_SERVER_DIR``, else ``$XDG_RUNTIME_DIR/fxc``,
    else ``server/`` in the user cache folder (``codecache.user_cache_dir``)."""
    env = os.environ.get(DIR_ENV)
    if env:
        return env
    run = os.environ.get("XDG_RUNTIME_DIR")
    if run and os.path.isabs(run):
        return os.path.join(run, "fxc")
    return os.path.join(user_cache_dir(), "server")


def private_dir(path: str) -> bool:
    """Whether ``path`` is a folder of this user that no one else may enter."""
    try:
        st = os.stat(path)
    except OSError:
        return False
    return (st.st_uid == os.getuid() and (st.st_mode & 0o077) == 0
            and (st.st_mode & 0o170000) == 0o040000)


def package() -> str:
    """The folder of the fxc package this process imported."""
    return _PACKAGE


def source_files() -> list[str]:
    """Every file below the fxc package but compiled caches, as ``rel:size:mtime_ns``, in name
    order."""
    out: list[str] = []
    _walk(_PACKAGE, "", out)
    return out


def _walk(folder: str, rel: str, out: list[str]) -> None:
    try:
        with os.scandir(folder) as it:
            entries = sorted(it, key=lambda e: e.name)
    except OSError:
        return
    for e in entries:
        if e.is_dir(follow_symlinks=False):
            if e.name != "__pycache__":
                _walk(e.path, f"{rel}{e.name}/", out)
        elif not e.name.endswith((".pyc", ".pyo")):
            try:
                st = e.stat()
            except OSError:
                continue
            out.append(f"{rel}{e.name}:{st.st_size}:{st.st_mtime_ns}")


def _stat_line(path: str) -> str:
    try:
        st = os.stat(path)
    except OSError:
        return f"{path}=none"
    return f"{path}={st.st_size}:{st.st_mtime_ns}:{st.st_ino}"


def _import_folder_line(path: str) -> str:
    # An editable install puts the source checkout on the path, and whatever a build or a
    # test run creates beside the package there (.mypy_cache, out/, build/) changes that
    # folder's mtime without changing what is imported: the package itself is "fxc sources".
    # So does a checkout holding another fxc, one an earlier entry shadows (PYTHONPATH naming
    # a copy, as tests/cli/test_server_builds.py does): a fresh clone's first test run made
    # .mypy_cache and .hypothesis there while that test's server ran, and its client was
    # another build ("import path"). A site-packages folder keeps its mtime: a pip install
    # there is another build.
    if os.path.basename(path) not in ("site-packages", "dist-packages") and (
            os.path.abspath(path) == os.path.dirname(_PACKAGE)
            or os.path.isfile(os.path.join(path, "fxc", "__init__.py"))):
        return f"{path}=holds the package"
    return _stat_line(path)


def _sha256(text: str) -> str:
    out: str = sha256(text.encode("utf-8", "surrogateescape")).hexdigest()
    return out


def key_parts(sources: list[str] | None = None) -> dict[str, str]:
    """What a server's warm state depends on, by name (``fxc server status`` says which part
    differs). ``sources``: None for a server that watches fxc's sources (``WATCHED``), else
    ``source_files()``, the key of one that does not. See the module docstring for why each
    part is there."""
    env = sorted((k, v) for k, v in os.environ.items()
                 if (k.startswith("FXC_") and k not in OWN_ENV)
                 or k.startswith("PYTHON") or k in LOCALE_ENV)
    # fxc.back.tools.locate.glslang_lib_candidates()'s rule, spelled here (a hand-over
    # imports no module of the compiler; tests/cli/test_server.py checks they agree): a set
    # but empty variable is "no library", not the default one
    lib = os.environ.get("FXC_GLSLANG_LIB")
    if lib is None:
        lib = os.path.join(sys.prefix, "lib", "fxc", "libfxcglslang.so")
    return {
        "fxc sources": WATCHED if sources is None else _sha256("\n".join(sources)),
        "fxc package": _PACKAGE,
        # -X options (importtime, ...) and -W filters are the interpreter's too
        "python": f"{sys.executable} {_stat_line(sys.executable)} {sys.version} "
                  f"{sys.implementation.cache_tag} {sys.flags!r} "
                  f"{sorted(sys._xoptions.items())!r} {sys.warnoptions!r}",
        # sys.path[0] is the script's folder (or the current one for -m): not the compiler's
        "import path": "\n".join(_import_folder_line(p) for p in sys.path[1:]),
        "glslang library": _stat_line(lib),
        "environment": "\n".join(f"{k}={v}" for k, v in env),
        "protocol": str(PROTOCOL),
    }


def digest(parts: dict[str, str]) -> str:
    """The server's name for ``parts``: a server whose key lists its sources (it does not
    watch them) starts with ``w``, so a client walks the package only when one is there."""
    d = _sha256("\0".join(f"{k}\0{v}" for k, v in sorted(parts.items())))
    return d[:24] if parts.get("fxc sources") == WATCHED else "w" + d[:23]


def paths(folder: str, name: str) -> dict[str, str]:
    """The files of the server named ``name`` (a digest) in ``folder``."""
    base = os.path.join(folder, name)
    return {"socket": base + ".sock", "lock": base + ".lock", "info": base + ".info",
            "log": base + ".log"}


# ---- messages: a 4-byte little-endian length, then ``marshal`` of plain data ----------------

def encode(message: Any) -> bytes:
    body = marshal.dumps(message)
    return len(body).to_bytes(4, "little") + body


def recv_exact(sock: Any, n: int) -> bytes:
    """``n`` bytes from ``sock``; fewer only at EOF."""
    chunks: list[bytes] = []
    while n > 0:
        b = sock.recv(min(n, 1 << 20))
        if not b:
            break
        chunks.append(b)
        n -= len(b)
    return b"".join(chunks)


def decode_rest(sock: Any, head: bytes) -> Any:
    """The message whose first bytes ``head`` are (at least the length), read to its end;
    None at EOF or for a malformed one."""
    if len(head) < 4:
        head += recv_exact(sock, 4 - len(head))
        if len(head) < 4:
            return None
    n = int.from_bytes(head[:4], "little")
    if n > _MAX_MESSAGE:
        return None
    body = head[4:]
    if len(body) < n:
        body += recv_exact(sock, n - len(body))
    if len(body) != n:
        return None
    try:
        return marshal.loads(body)
    except (EOFError, ValueError, TypeError):
        return None


def recv_message(sock: Any) -> Any:
    return decode_rest(sock, b"")


def peer_uid(sock: Any) -> int:
    """The uid of the process at the other end of a connected Unix socket."""
    import _socket
    cred = sock.getsockopt(_socket.SOL_SOCKET, _socket.SO_PEERCRED, 12)
    return int.from_bytes(cred[4:8], sys.byteorder)


def connect(socket_path: str, timeout: float) -> Any:
    """A connected socket to ``socket_path`` whose peer is this user, or None."""
    import _socket
    s = _socket.socket(_socket.AF_UNIX, _socket.SOCK_STREAM)
    try:
        s.settimeout(timeout)
        s.connect(socket_path)
        if peer_uid(s) != os.getuid():
            s.close()
            return None
    except OSError:
        s.close()
        return None
    return s


# ---- the client ----------------------------------------------------------------------------

def wanted(argv: list[str]) -> bool:
    """Whether this command line may go to a server at all (not ``--no-server``,
    ``FXC_NO_SERVER``, nor a server's own child)."""
    if SERVING or "--no-server" in argv:
        return False
    off = os.environ.get(NO_SERVER_ENV, "")
    return off in ("", "0")


def handover(argv: list[str]) -> int | None:
    """Run ``argv`` (the whole ``sys.argv``) in this build's server; its exit status, or None
    to run it here (see the module docstring)."""
    if not wanted(argv[1:]):
        return None
    folder = server_dir()
    try:
        names = os.listdir(folder)
    except OSError:
        return None
    if not any(n.endswith(".sock") for n in names) or not private_dir(folder):
        return None
    parts = key_parts()
    name = digest(parts)
    if name + ".sock" not in names:
        if not any(n.startswith("w") and n.endswith(".sock") for n in names):
            return None
        parts = key_parts(source_files())       # a server that does not watch its sources
        name = digest(parts)
        if name + ".sock" not in names:
            return None
    sock = connect(paths(folder, name)["socket"], ACK_TIMEOUT_S)
    if sock is None:
        return None
    try:
        return _request(sock, argv, parts)
    finally:
        sock.close()


def _request(sock: Any, argv: list[str], parts: dict[str, str]) -> int | None:
    import _socket
    try:
        cwd = os.open(".", os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return None
    try:
        mask = os.umask(0o022)
        os.umask(mask)
        data = encode({"op": "compile", "parts": parts, "argv": list(argv),
                       "env": dict(os.environ), "umask": mask, "pid": os.getpid(),
                       "ignored": _ignored(), "stdio": _stdio()})
        fds = (0, 1, 2, cwd)
        for fd in fds:
            os.fstat(fd)        # a closed std stream: run here, where Python reports it
        rights = b"".join(fd.to_bytes(4, sys.byteorder, signed=True) for fd in fds)
        sent = sock.sendmsg([data], [(_socket.SOL_SOCKET, _socket.SCM_RIGHTS, rights)])
        if sent < len(data):
            sock.sendall(data[sent:])
        ack = recv_message(sock)
    except OSError:
        return None
    finally:
        os.close(cwd)
    if not isinstance(ack, dict) or not ack.get("ok"):
        return None
    try:
        # the commitment: a child the ack came too late for (this process timed out and
        # compiles itself) sees EOF instead and exits without running anything
        sock.sendall(GO)
    except OSError:
        return None
    return _wait(sock)


def _forwarded() -> tuple[int, ...]:
    import _signal
    return (_signal.SIGINT, _signal.SIGTERM, _signal.SIGHUP)


def _ignored() -> list[int]:
    """The forwarded signals this process ignores (``nohup``: SIGHUP): the child ignores them
    too, and they are not forwarded."""
    import _signal
    return [s for s in _forwarded() if _signal.getsignal(s) == _signal.SIG_IGN]


def _stdio() -> list[list[bool]]:
    """``[write_through, line_buffering]`` of stdout and stderr (``python -u`` makes them
    write-through, and says so nowhere else)."""
    return [[bool(getattr(f, "write_through", False)), bool(getattr(f, "line_buffering", False))]
            for f in (sys.stdout, sys.stderr)]


def _wait(sock: Any) -> int | None:
    """The child's end, forwarding signals to it meanwhile; None when the server went away
    before the child began (the module docstring)."""
    import _signal
    sock.settimeout(None)
    came: list[int] = []

    def forward(signum: int, frame: Any) -> None:
        came.append(signum)
        try:
            sock.send(bytes([signum]))
        except OSError:
            pass

    ignored = _ignored()
    forwarded = [s for s in _forwarded() if s not in ignored]
    before = {s: _signal.signal(s, forward) for s in forwarded}
    began = False
    try:
        end = recv_message(sock)
        if isinstance(end, dict) and end.get(BEGAN):
            began = True
            end = recv_message(sock)
    except OSError:
        end = None
    finally:
        for s, h in before.items():
            _signal.signal(s, h)
    if not began:
        # Nothing of the request ran: the server went away, or the child ended (killed: the
        # OOM killer, a stray kill -9; or it could not take the client's descriptors) before
        # it began, whatever end the server reports for it. A Ctrl-C meant for the request
        # is this process's now; else it is compiled here.
        for sig in came[:1]:
            os.kill(os.getpid(), sig)
        return None
    if isinstance(end, dict) and isinstance(end.get("signal"), int):
        sig = end["signal"]
        sys.stdout.flush()
        _signal.signal(sig, _signal.SIG_DFL)
        os.kill(os.getpid(), sig)
        return 128 + sig
    if isinstance(end, dict) and isinstance(end.get("exit"), int):
        return int(end["exit"])
    print("fxc: internal error: the compile server went away during the request "
          "(`fxc server status`; FXC_NO_SERVER=1 compiles in this process)", file=sys.stderr)
    return 3
