"""``fxc server`` (fxc/cli/server.py, zygote.py) and the client's hand-over (handover.py).

Every test runs real ``python -m fxc`` processes against a server in a temporary
FXC_SERVER_DIR, started and stopped by the ``server`` fixture (killed on teardown if it did
not stop). That a request went to the server is read from the server's own count of requests
(``status``), never from timing; each comparison is against the same command with
``--no-server``, whose count must not move. FIFOs stand in for slow compiles: an include that
is a FIFO blocks the child in its read until the test writes the effect into it.
"""
from __future__ import annotations

import marshal
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import needs
import pytest

from fxc.cli import handover
from fxc.cli.server import ask, held

ROOT = pathlib.Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"
WARNING_FX = '#warning "check this"\n' + (SAMPLES / "phong.fx").read_text()
ERROR_FX = "float4 main() : COLOR {\n    return float4(1, 2, 3, ;\n}\n" \
           "technique T { pass P { PixelShader = compile ps_3_0 main(); } }\n"


class Server:
    """A server folder and the environment its clients run with."""

    def __init__(self, folder: pathlib.Path, env: dict[str, str],
                 cwd: pathlib.Path = ROOT) -> None:
        self.folder = folder
        self.env = env
        self.cwd = cwd      # python -m fxc imports the fxc of its current folder first

    def fxc(self, *args: object, env: dict[str, str] | None = None, cwd: object = None,
            stdin: object = subprocess.DEVNULL) -> subprocess.CompletedProcess[bytes]:
        return subprocess.run([sys.executable, "-m", "fxc", *map(str, args)],
                              env=env or self.env, cwd=cwd or self.cwd, stdin=stdin,
                              capture_output=True, timeout=120)

    def popen(self, *args: object, **kw: object) -> subprocess.Popen[bytes]:
        return subprocess.Popen([sys.executable, "-m", "fxc", *map(str, args)], env=self.env,
                                cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, **kw)  # type: ignore[call-overload]

    def sockets(self) -> list[str]:
        return sorted(str(self.folder / n) for n in os.listdir(self.folder)
                      if n.endswith(".sock") and not n.startswith("."))

    def status(self) -> dict[str, object]:
        socks = self.sockets()
        assert len(socks) == 1, socks
        st = ask(socks[0], "status")
        assert st is not None, "the server does not answer"
        return st

    def served(self) -> int:
        return int(self.status()["served"])  # type: ignore[call-overload]

    def infos(self) -> list[tuple[str, int]]:
        """(info file name, pid) of each server whose info file is there."""
        out = []
        for n in sorted(os.listdir(self.folder)) if self.folder.is_dir() else []:
            if n.endswith(".info"):
                info = marshal.loads((self.folder / n).read_bytes())
                out.append((n, int(info["pid"])))
        return out

    def pids(self) -> list[int]:
        return [pid for _, pid in self.infos()]


def _start(folder: pathlib.Path, env: dict[str, str], cwd: pathlib.Path = ROOT) -> Server:
    srv = Server(folder, env, cwd)
    r = srv.fxc("server", "start", "--idle-timeout", "300")
    assert r.returncode == 0, r.stderr.decode()
    assert b"started (pid" in r.stdout, r.stdout
    return srv


def _teardown(srv: Server) -> None:
    if not srv.folder.is_dir():
        return
    live = [(pid, str(srv.folder / (n[:-len(".info")] + ".lock")))
            for n, pid in srv.infos()]
    srv.fxc("server", "stop", "--all")
    for pid, lock in live:        # one that did not stop (its lock still held): killed
        if held(lock):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


@pytest.fixture
def server():
    # a short folder: a Unix socket's path is at most 107 bytes
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"),
               FXC_CACHE_DIR=str(folder / "cache"))
    env.pop("FXC_NO_SERVER", None)
    env.pop("PYTHONUNBUFFERED", None)    # buffered unless a test says -u (see the -u test)
    srv = Server(folder / "srv", env)
    try:                    # a failed start too leaves no folder behind
        yield _start(folder / "srv", env)
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _tree(root: pathlib.Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def _both(srv: Server, out: pathlib.Path, *args: object) -> tuple[tuple[int, bytes, bytes,
                                                                          dict[str, bytes]], ...]:
    """The command served, then in process (``--no-server``), each into a fresh ``out``: exit
    status, stdout, stderr, files; and that only the first was served."""
    runs = []
    for extra in ((), ("--no-server",)):
        shutil.rmtree(out, ignore_errors=True)
        before = srv.served()
        r = srv.fxc(*args, *extra)
        assert srv.served() == before + (0 if extra else 1), (extra, r.stderr.decode())
        runs.append((r.returncode, r.stdout, r.stderr, _tree(out) if out.exists() else {}))
    return tuple(runs)


@pytest.mark.parametrize("target", ["spirv", "glsl330"])
def test_served_outputs_are_byte_identical(server, tmp_path, target):
    out = tmp_path / "out"
    served, here = _both(server, out, "compile", SAMPLES / "bloom.fx", "--all", "-T", target,
                         "-o", out, "--no-cache")
    assert served == here
    assert served[0] == 0 and len(served[3]) >= 3 and "manifest.json" in served[3]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_served_batch_is_byte_identical(server, tmp_path, jobs):
    """One process, and -j 2 (the served child forks its own workers)."""
    out = tmp_path / "out"
    served, here = _both(server, out, "compile", SAMPLES / "phong.fx", SAMPLES / "blur.fx",
                         SAMPLES / "squarewave.fx", "-T", "spirv", "-o", out, "--no-cache",
                         "-j", jobs)
    assert served == here
    assert {k.split("/")[0] for k in served[3]} == {"phong", "blur", "squarewave"}


def test_warnings_and_errors_are_the_same_bytes(server, tmp_path):
    (tmp_path / "warn.fx").write_text(WARNING_FX)
    (tmp_path / "bad.fx").write_text(ERROR_FX)
    out = tmp_path / "out"
    served, here = _both(server, out, "compile", tmp_path / "warn.fx", "--all", "-T", "glsl330",
                         "-o", out, "--no-cache")
    assert served == here
    assert served[0] == 0 and b"warning[W0101]" in served[2]
    served, here = _both(server, out, "compile", tmp_path / "bad.fx", "--all", "-o", out,
                         "--no-cache")
    assert served == here
    assert served[0] == 1 and served[3] == {}
    assert f"{tmp_path / 'bad.fx'}:2:".encode() in served[2] and b"error[" in served[2]
    assert b"^" in served[2]                      # the caret under the location


def test_usage_errors_and_the_cache_path_are_served_the_same(server, tmp_path):
    out = tmp_path / "out"
    served, here = _both(server, out, "compile", SAMPLES / "phong.fx", "-T", "nosuch")
    assert served == here and served[0] != 0
    served, here = _both(server, out, "compile", SAMPLES / "phong.fx", "--bogus-option")
    assert served == here and served[0] == 2 and b"unrecognized arguments" in served[2]
    # the cache (the fixture's FXC_CACHE_DIR): a miss, then hits, served and not
    server.fxc("compile", SAMPLES / "phong.fx", "--all", "-T", "spirv", "-o", out, "--no-server")
    served, here = _both(server, out, "compile", SAMPLES / "phong.fx", "--all", "-T", "spirv",
                         "-o", out)
    assert served == here and served[0] == 0


def test_the_child_runs_in_the_clients_folder_with_its_umask(server, tmp_path):
    shutil.copy(SAMPLES / "phong.fx", tmp_path / "p.fx")
    env = dict(server.env)
    before = server.served()
    r = subprocess.run(f"umask 077 && exec {sys.executable} -m fxc compile p.fx --all -o rel",
                       shell=True, cwd=tmp_path, env=env, capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr.decode()
    assert server.served() == before + 1
    files = list((tmp_path / "rel").iterdir())
    assert files and all(f.stat().st_mode & 0o777 == 0o600 for f in files)


def test_another_build_is_not_served(server, tmp_path):
    out = tmp_path / "out"
    before = server.served()
    env = dict(server.env, FXC_SOMETHING_ELSE="1")    # an FXC_* variable: another build
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out, env=env)
    assert r.returncode == 0 and (out / "manifest.json").exists()
    assert server.served() == before
    st = server.fxc("server", "status", env=env)
    assert st.returncode == 1 and b"none for this build" in st.stdout
    assert b"FXC_SOMETHING_ELSE ('1' here, unset there)" in st.stdout, st.stdout
    # an interpreter option is another build too (-X importtime prints the imports)
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "fxc", "compile",
                        SAMPLES / "phong.fx", "--all", "-o", out, "--no-cache"],
                       env=server.env, cwd=ROOT,
                       capture_output=True, timeout=120)
    assert r.returncode == 0 and b"import time:" in r.stderr and b"fxc.sema" in r.stderr
    assert server.served() == before
    # its own variables are not the build's: FXC_NO_SERVER=0 is still served
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out,
                   env=dict(server.env, FXC_NO_SERVER="0"))
    assert r.returncode == 0 and server.served() == before + 1


@pytest.mark.parametrize("watch", ["1", "0"])
def test_an_edited_fxc_source_is_another_build(tmp_path, watch):
    """A copy of the package (PYTHONPATH) serves until one of its files is touched: the
    server watching its sources refuses the next compile and stops; with FXC_SERVER_WATCH=0
    the key lists them, so the touched file makes the client's key another build's."""
    # on a filesystem the server can watch (/tmp: a short socket path too)
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir=needs.local_folder()))
    try:
        _edited_source(folder, tmp_path, watch)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def _edited_source(folder: pathlib.Path, tmp_path: pathlib.Path, watch: str) -> None:
    shutil.copytree(ROOT / "fxc", folder / "pkg" / "fxc",
                    ignore=shutil.ignore_patterns("__pycache__"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"), PYTHONPATH=str(folder / "pkg"),
               FXC_CACHE_DIR=str(folder / "cache"), FXC_SERVER_WATCH=watch)
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder / "srv", env, folder)
    try:
        _start(folder / "srv", env, cwd=folder)
        (sock,) = srv.sockets()
        assert pathlib.Path(sock).name.startswith("w") == (watch == "0")
        out = tmp_path / "out"
        r = srv.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
        assert r.returncode == 0 and srv.served() == 1
        compile_py = folder / "pkg" / "fxc" / "cli" / "compile.py"
        st = compile_py.stat()
        os.utime(compile_py, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
        r = srv.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
        assert r.returncode == 0 and (out / "manifest.json").exists()     # compiled in process
        s = srv.fxc("server", "status")
        assert s.returncode == 1 and b"fxc sources changed: cli/compile.py" in s.stdout, s.stdout
        if watch == "1":
            # it stopped at the edit (socket gone), after serving the first compile only
            assert srv.sockets() == []
            log = pathlib.Path(sock).with_suffix(".log").read_text()
            assert "exits (fxc sources changed: cli/compile.py); served 1" in log, log
            assert b"the last one exited: fxc sources changed: cli/compile.py" in s.stdout
        else:
            assert srv.served() == 1 and b"serves another build" in s.stdout
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_no_server_and_fxc_no_server_bypass(server, tmp_path):
    out = tmp_path / "out"
    before = server.served()
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out, "--no-server")
    assert r.returncode == 0 and (out / "manifest.json").exists()
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out,
                   env=dict(server.env, FXC_NO_SERVER="1"))
    assert r.returncode == 0
    r = server.fxc("check", SAMPLES / "phong.fx")       # only compile is handed over
    assert r.returncode == 0
    assert server.served() == before
    r = server.fxc("/T", "ps_3_0", "/E", "std_PS", SAMPLES / "squarewave.fx")  # fxc.exe's
    assert r.returncode == 0 and server.served() == before + 1


def test_start_twice_and_stop(server):
    pid = server.status()["pid"]
    r = server.fxc("server", "start")
    assert r.returncode == 0 and f"already running for this build (pid {pid}".encode() in r.stdout
    assert server.pids() == [pid]
    # the server's files are its user's alone, whatever the umask; no temporary is left
    names = sorted(os.listdir(server.folder))
    assert [n.rsplit(".", 1)[1] for n in names] == ["info", "lock", "log", "sock"], names
    assert all((server.folder / n).stat().st_mode & 0o777 == 0o600 for n in names)
    s = server.fxc("server", "status")
    assert s.returncode == 0 and f"running for this build, pid {pid}".encode() in s.stdout
    lock = server.sockets()[0][:-len(".sock")] + ".lock"
    r = server.fxc("server", "stop")
    assert r.returncode == 0 and f"stopped (pid {pid})".encode() in r.stdout
    assert not held(lock) and server.sockets() == [] and server.pids() == []
    r = server.fxc("server", "stop")
    assert r.returncode == 0 and b"none running" in r.stdout
    s = server.fxc("server", "status")
    assert s.returncode == 1 and b"none for this build" in s.stdout


def test_a_dead_servers_socket_blocks_nothing(server, tmp_path):
    pid = int(server.status()["pid"])  # type: ignore[call-overload]
    sock = server.sockets()[0]
    os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 30
    while held(sock[:-len(".sock")] + ".lock") and time.monotonic() < deadline:
        time.sleep(0.02)
    assert os.path.exists(sock)                         # left behind
    out = tmp_path / "out"
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)   # in process
    assert r.returncode == 0 and (out / "manifest.json").exists(), r.stderr.decode()
    s = server.fxc("server", "status")
    assert s.returncode == 1 and b"removed a dead server's socket" in s.stdout
    assert not os.path.exists(sock)
    # a socket file nobody listens on (a server killed before it removed it): start replaces
    import socket as socketlib
    s2 = socketlib.socket(socketlib.AF_UNIX, socketlib.SOCK_STREAM)
    s2.bind(sock)
    s2.close()
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
    assert r.returncode == 0
    _start(server.folder, server.env)
    assert server.served() == 0
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
    assert r.returncode == 0 and server.served() == 1


def _blocked_batch(tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """a.fx (phong) then b.fx, whose include is a FIFO: the compile blocks on b."""
    shutil.copy(SAMPLES / "phong.fx", tmp_path / "a.fx")
    os.mkfifo(tmp_path / "inc.fxh")
    (tmp_path / "b.fx").write_text('#include "inc.fxh"\n')
    return tmp_path / "inc.fxh", tmp_path / "out"


def _wait_for(cond, what: str) -> None:
    deadline = time.monotonic() + 60
    while not cond():
        if time.monotonic() > deadline:      # a hang guard, not a timing
            pytest.fail(f"waited 60 s for: {what}")
        time.sleep(0.02)


def test_a_killed_client_leaves_no_partial_output(server, tmp_path):
    fifo, out = _blocked_batch(tmp_path)
    p = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "spirv", "-o", out,
                     "--no-cache")
    _wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    assert server.status()["running"] == 1
    p.kill()
    p.wait()
    _wait_for(lambda: server.status()["running"] == 0, "the child ended")
    files = sorted(str(f.relative_to(out)) for f in out.rglob("*") if f.is_file())
    assert files == ["a/Lighting.p0.frag.spv", "a/Lighting.p0.vert.spv", "a/manifest.json"]
    assert not [f for f in tmp_path.rglob("*") if f.name.startswith(".fxc-")]   # no temp files
    ref = tmp_path / "ref" / "a"         # as deep as out/a: the same relative paths
    server.fxc("compile", tmp_path / "a.fx", "-T", "spirv", "-o", ref, "--no-cache",
               "--no-server")
    assert _tree(out / "a") == _tree(ref)               # whole files only
    # no reader is left on the FIFO (the child and its group are gone)
    with pytest.raises(OSError):
        os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)


def test_ctrl_c_reaches_the_child(server, tmp_path):
    fifo, out = _blocked_batch(tmp_path)
    p = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out, "--no-cache")
    _wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    q = subprocess.Popen([sys.executable, "-m", "fxc", "compile", tmp_path / "a.fx",
                          tmp_path / "b.fx", "-o", tmp_path / "out2", "--no-cache",
                          "--no-server"], env=server.env, cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    _wait_for(lambda: (tmp_path / "out2" / "a" / "manifest.json").exists(), "in process")
    q.send_signal(signal.SIGINT)
    _, err2 = q.communicate(timeout=60)
    assert p.returncode == q.returncode == 130
    assert err == err2
    assert server.status()["running"] == 0


def test_concurrent_clients_are_concurrent_children(server, tmp_path):
    fifo, out = _blocked_batch(tmp_path)
    before = server.served()
    slow = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "glsl330", "-o",
                        out, "--no-cache")
    _wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    fast = [server.popen("compile", SAMPLES / f"{n}.fx", "--all", "-T", "spirv", "-o",
                         tmp_path / n, "--no-cache")
            for n in ("phong", "blur", "pom")]
    for p in fast:                  # served while the first child still runs
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err.decode()
    st = server.status()
    assert st["running"] == 1 and st["served"] == before + 4
    fifo.write_text((SAMPLES / "squarewave.fx").read_text())
    _, err = slow.communicate(timeout=120)
    assert slow.returncode == 0, err.decode()
    for n in ("phong", "blur", "pom"):
        ref = tmp_path / f"ref-{n}"
        server.fxc("compile", SAMPLES / f"{n}.fx", "--all", "-T", "spirv", "-o", ref,
                   "--no-cache", "--no-server")
        assert _tree(tmp_path / n) == _tree(ref)
    assert (out / "b" / "manifest.json").exists()


def test_the_key_names_what_it_depends_on(monkeypatch):
    parts = handover.key_parts()
    assert set(parts) == {"fxc sources", "fxc package", "python", "import path",
                          "glslang library", "environment", "protocol"}
    monkeypatch.setenv("FXC_GLSLANG_LIB", os.environ.get("FXC_GLSLANG_LIB", "") + "-other")
    other = handover.key_parts()
    assert handover.digest(other) != handover.digest(parts)
    # the library's own part, not only the environment's (the file: the test below)
    assert other["glslang library"] != parts["glslang library"]
    monkeypatch.undo()
    monkeypatch.setenv("FXC_SERVER_DIR", "/elsewhere")       # where, not what: same build
    monkeypatch.setenv("FXC_NO_SERVER", "0")
    assert handover.key_parts() == parts
    assert any(line.startswith("cli/handover.py:") for line in handover.source_files())
    # the sources: watched by the server (not walked by the client), else listed in the key
    # of a server named apart (a client walks the package only when one is in the folder)
    assert parts["fxc sources"] == handover.WATCHED
    listed = handover.key_parts(handover.source_files())
    assert listed["fxc sources"] != handover.WATCHED
    assert handover.digest(listed).startswith("w") and not handover.digest(parts).startswith("w")


def test_a_childs_environment_is_the_clients_in_its_order():
    """zygote._set_environ (a served child's environment) leaves os.environ and the C
    environment a subprocess inherits as ``clear(); update(env)`` leaves them: the same
    variables and values, in ``env``'s order, whether the order differs from the current one
    (variables added, removed, reordered) or only values do."""
    import random
    from fxc.cli.zygote import _set_environ
    saved = dict(os.environ)
    rng = random.Random(12)
    try:
        for trial in range(40):
            if trial % 2:       # the server's variables in its order, some values changed
                env = {k: v + "x" if rng.random() < 0.3 else v for k, v in os.environ.items()}
            else:
                pool = list(saved.items()) + [(f"FXC_TEST_ENV_{i}", f"v{i}") for i in range(6)]
                rng.shuffle(pool)
                env = dict(pool[:rng.randint(1, len(pool))])
            _set_environ(dict(env))
            assert list(os.environ.items()) == list(env.items())
            if trial % 10 < 2:
                out = subprocess.run(["env", "-0"], capture_output=True, check=True).stdout
                got = [tuple(x.decode().split("=", 1)) for x in out.split(b"\0")[:-1]]
                # (a variable put there behind os.environ's back stays, as after clear())
                assert [kv for kv in got if kv[0] in env] == list(env.items())
    finally:
        os.environ.clear()
        os.environ.update(saved)


def test_status_walks_the_package_once(monkeypatch, tmp_path, capsys):
    # the key and the comparison with another build's sources need the same walk (about
    # 350 stats): once; a status with another server's info file beside this build's
    from fxc.cli import server as command
    folder = tmp_path / "srv"
    folder.mkdir(mode=0o700)
    (folder / "other.info").write_bytes(marshal.dumps({"pid": 1, "parts": {}, "sources": []}))
    walks = []
    real = handover.source_files
    monkeypatch.setattr(handover, "source_files", lambda: walks.append(1) or real())
    assert command.status(None, str(folder)) == 1
    assert "none for this build" in capsys.readouterr().out
    assert walks == [1]


def _on_a_tty(srv: Server, *args: object) -> bytes:
    """What ``fxc ARGS`` writes to a 64-column terminal (stdout and stderr both on a pty)."""
    env = dict(srv.env, TERM="xterm-256color", COLUMNS="", LINES="")
    for k in ("NO_COLOR", "FORCE_COLOR", "COLUMNS", "LINES"):
        env.pop(k, None)
    return run_on_a_tty([sys.executable, "-m", "fxc", *map(str, args)], env)


def run_on_a_tty(argv: list[str], env: dict[str, str]) -> bytes:
    """What ``argv`` (run in the checkout) writes to a 40x64 terminal, stdout and stderr both
    on one pty; it must exit 0."""
    import fcntl
    import pty
    import struct
    import termios
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 64, 0, 0))
    p = subprocess.Popen(argv, env=env, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=slave,
                         stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            b = os.read(master, 65536)
        except OSError:         # EIO: every writer closed the pty
            break
        if not b:
            break
        chunks.append(b)
    os.close(master)
    assert p.wait(timeout=120) == 0
    return b"".join(chunks)


def test_a_terminal_is_the_clients_terminal(server, tmp_path):
    """On a tty the batch draws a progress bar and a coloured summary as wide as the terminal:
    the child sees the client's terminal (its size too), not the server's /dev/null."""
    runs = []
    for extra in ((), ("--no-server",)):
        before = server.served()
        got = _on_a_tty(server, "compile", SAMPLES / "phong.fx", SAMPLES / "blur.fx", "-o",
                        tmp_path / str(len(extra)), "--no-cache", *extra)  # both write all
        assert server.served() == before + (0 if extra else 1)
        runs.append(got)
    for got in runs:
        assert b"\x1b[" in got                               # colour: rich saw a terminal
        table = got[got.index("┏".encode()):].decode()
        assert max(len(line) for line in table.splitlines()
                   if "\x1b" not in line) <= 64             # the terminal's width
    # the progress bar's frames depend on time; the summary after it is the same bytes
    assert runs[0][runs[0].index("┏".encode()):] == runs[1][runs[1].index("┏".encode()):]


def test_stop_waits_for_running_compiles_and_serves_no_new_one(server, tmp_path):
    fifo, out = _blocked_batch(tmp_path)
    slow = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out, "--no-cache")
    _wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    sock = server.sockets()[0]
    stop = server.popen("server", "stop")
    _wait_for(lambda: not os.path.exists(sock), "the socket removed at once")
    assert stop.poll() is None                          # it waits for the running compile
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "meanwhile")
    assert r.returncode == 0                            # in process: nothing listens
    fifo.write_text((SAMPLES / "squarewave.fx").read_text())
    _, err = slow.communicate(timeout=120)
    assert slow.returncode == 0, err.decode()
    assert (out / "b" / "manifest.json").exists()
    so, _ = stop.communicate(timeout=120)
    assert stop.returncode == 0 and b"stopped (pid" in so
    assert server.pids() == []


def test_idle_timeout_and_sigterm_end_the_server(tmp_path):
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder, env)
    try:
        r = srv.fxc("server", "start", "--idle-timeout", "0.2")
        assert r.returncode == 0, r.stderr.decode()
        lock = str(next(folder.glob("*.lock")))       # kept after an exit: flock is the test
        # The socket goes first, the lock and the process a moment later: wait for all three
        _wait_for(lambda: not srv.sockets() and not held(lock) and srv.pids() == [],
                  "the idle server exits")
        log = next(folder.glob("*.log")).read_text()
        assert "exits (idle for 0.2 s)" in log
        _start(folder, env)
        pid = srv.pids()[0]
        os.kill(pid, signal.SIGTERM)
        _wait_for(lambda: not srv.sockets() and not held(lock) and srv.pids() == [],
                  "SIGTERM: a clean exit")
        assert "exits (stopped)" in next(folder.glob("*.log")).read_text()
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_folder_open_to_others_is_not_used(server, tmp_path):
    before = server.served()
    os.chmod(server.folder, 0o755)
    try:
        r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "out")
        assert r.returncode == 0 and server.served() == before     # in process
        r = server.fxc("server", "start")
        assert r.returncode == 1 and b"is not a folder of this user closed to others" in r.stderr
        s = server.fxc("server", "status")
        assert s.returncode == 1 and b"is open to other users" in s.stderr
    finally:
        os.chmod(server.folder, 0o700)
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "out")
    assert r.returncode == 0 and server.served() == before + 1


def test_without_pidfds_sigchld_reaps_the_children(tmp_path):
    """A kernel without pidfd_open (before 5.3): the server started with it removed still
    answers each request with its child's exit status."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder, env)
    try:
        r = subprocess.run([sys.executable, "-c", "import os, sys; del os.pidfd_open; "
                            "from fxc.cli import main; sys.exit(main(['server', 'start']))"],
                           env=env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 0 and b"started" in r.stdout, r.stderr.decode()
        (tmp_path / "bad.fx").write_text(ERROR_FX)
        out = tmp_path / "out"
        served, here = _both(srv, out, "compile", SAMPLES / "phong.fx", "--all", "-o", out)
        assert served == here and served[0] == 0
        served, here = _both(srv, out, "compile", tmp_path / "bad.fx", "--all", "-o", out)
        assert served == here and served[0] == 1
        assert srv.status()["running"] == 0
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _children(server_pid: int) -> list[int]:
    """The server's children (the requests' processes) by pid."""
    path = f"/proc/{server_pid}/task/{server_pid}/children"
    return [int(x) for x in pathlib.Path(path).read_text().split()]


def test_a_late_acknowledgement_runs_the_compile_once(tmp_path):
    """A server that acknowledges after the client stopped waiting (a loaded machine): the
    client compiles in process and the child, never told to go, runs nothing: one output,
    no second run killed half-way (no KeyboardInterrupt, no temp files), nothing served."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder), FXC_CACHE_DIR=str(folder / "cache"))
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder, env)
    try:
        r = subprocess.run([sys.executable, "-c", "import sys; from fxc.cli import zygote; "
                            "zygote.ACK_DELAY_S = 3.0; from fxc.cli import main; "
                            "sys.exit(main(['server', 'start']))"],
                           env=env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 0 and b"started" in r.stdout, r.stderr.decode()
        (tmp_path / "warn.fx").write_text(WARNING_FX)
        out = tmp_path / "out"
        argv = ["fxc", "compile", str(tmp_path / "warn.fx"), "--all", "-T", "glsl330", "-o",
                str(out), "--no-cache"]
        r = subprocess.run([sys.executable, "-c", "import sys; from fxc.cli import handover; "
                            "handover.ACK_TIMEOUT_S = 0.5; from fxc.cli import main; "
                            f"sys.argv = {argv!r}; sys.exit(main())"],
                           env=env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 0, r.stderr.decode()
        _wait_for(lambda: srv.status()["running"] == 0, "the unused child ended")
        assert srv.status()["served"] == 0
        assert r.stderr.count(b"warning[W0101]") == 1, r.stderr.decode()
        assert b"Traceback" not in r.stderr and b"KeyboardInterrupt" not in r.stderr
        assert not [f for f in tmp_path.rglob("*") if f.name.startswith(".fxc-")]
        ref = tmp_path / "ref"
        srv.fxc("compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o", ref,
                "--no-cache", "--no-server")
        assert _tree(out) == _tree(ref)
        log = next(folder.glob("*.log")).read_text()
        assert "Traceback" not in log, log
        # the same server without the client's short patience: served
        r = srv.fxc("compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o", out)
        assert r.returncode == 0 and srv.served() == 1
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_signal_the_client_ignores_is_ignored_when_served(server, tmp_path):
    """``nohup fxc compile ... &``: SIGHUP ignored in the client is ignored by its child too,
    and not forwarded; the compile completes."""
    fifo, out = _blocked_batch(tmp_path)
    before = server.served()
    p = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "spirv", "-o", out,
                     "--no-cache",
                     preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    _wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    assert server.served() == before + 1
    (child,) = _children(int(server.status()["pid"]))  # type: ignore[call-overload]
    ignored = int(next(line for line in pathlib.Path(f"/proc/{child}/status").read_text()
                       .splitlines() if line.startswith("SigIgn:")).split()[1], 16)
    assert ignored & (1 << (signal.SIGHUP - 1))
    p.send_signal(signal.SIGHUP)                # the client's hangup
    os.killpg(child, signal.SIGHUP)             # and one straight at the child's group
    fifo.write_text((SAMPLES / "squarewave.fx").read_text())
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err.decode()
    assert (out / "b" / "manifest.json").exists()


def test_python_u_is_the_clients(server, tmp_path):
    """``python -u`` (in neither sys.flags nor the environment) makes stdout write-through:
    code on stdout and a warning on stderr interleave as written, served or not; without -u
    stdout is buffered and the warning comes first, served or not."""
    (tmp_path / "warn.fx").write_text(WARNING_FX)
    merged = {}
    for u in (["-u"], []):
        for extra in ([], ["--no-server"]):
            before = server.served()
            r = subprocess.run([sys.executable, *u, "-m", "fxc", "compile",
                                SAMPLES / "squarewave.fx", tmp_path / "warn.fx", "-T",
                                "glsl330", "--all", "--no-cache", "-q", *extra],
                               env=server.env, cwd=ROOT, stdin=subprocess.DEVNULL,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
            assert r.returncode == 0, r.stdout.decode()
            assert server.served() == before + (0 if extra else 1)
            merged[(bool(u), bool(extra))] = r.stdout
    assert merged[(True, False)] == merged[(True, True)]
    assert merged[(False, False)] == merged[(False, True)]
    assert merged[(True, True)].startswith(b"// ----")               # as written
    assert merged[(False, True)].startswith(b"%s:1:2: warning" % bytes(tmp_path / "warn.fx"))


def _bare(prefix: str = "fxcs-") -> tuple[pathlib.Path, Server]:
    """A fresh server folder (not started) and its clients' environment."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix=prefix, dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    return folder, Server(folder, env)


def test_idle_timeout_must_be_a_finite_number_above_zero():
    folder, srv = _bare()
    try:
        for bad in ("nan", "inf", "-1", "0", "soon"):
            r = srv.fxc("server", "start", "--idle-timeout", bad)
            assert r.returncode == 2, (bad, r.stderr.decode())
            assert b"--idle-timeout" in r.stderr and b"seconds" in r.stderr, r.stderr
            assert srv.sockets() == [] and srv.pids() == []
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _key_name(srv: Server) -> str:
    """This build's server name as ``fxc server status`` says it."""
    s = srv.fxc("server", "status")
    line = s.stdout.decode()
    return line[line.index(", key ") + len(", key "):].split(")")[0]


def test_a_folder_too_long_for_the_bound_socket_is_a_message():
    """``<digest>.sock`` fits in 107 bytes but ``.<digest>.<pid>.sock`` (bound first) does
    not: a clear message, not a traceback in the server's log."""
    base = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    folder = base / ("d" * (75 - len(str(base)) - 1))
    assert len(str(folder)) == 75 and len(str(folder)) + 1 + 24 + len(".sock") <= 107
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder, env)
    try:
        r = srv.fxc("server", "start")
        assert r.returncode == 1, r.stderr.decode()
        assert b"too long for a Unix socket" in r.stderr and b"FXC_SERVER_DIR" in r.stderr
        assert b"Traceback" not in r.stderr, r.stderr.decode()
        assert srv.pids() == []
    finally:
        _teardown(srv)
        shutil.rmtree(base, ignore_errors=True)


def test_an_unusable_lock_is_a_message_not_a_traceback():
    """The build's lock path is a folder (as unwritable as it gets, for root too): start, stop
    and status each say so."""
    folder, srv = _bare()
    try:
        os.chmod(folder, 0o700)
        (folder / (_key_name(srv) + ".lock")).mkdir()
        for action in ("start", "stop", "status"):
            r = srv.fxc("server", action)
            assert r.returncode == 1, (action, r.stdout, r.stderr)
            assert b"cannot use the server folder" in r.stderr, (action, r.stderr.decode())
            assert b"Traceback" not in r.stderr, (action, r.stderr.decode())
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_stray_socket_and_info_get_no_lock_file():
    """Files of a name without a lock (no server ever held one there): status and stop --all
    remove them, without making a lock file just to test it."""
    import socket as socketlib
    folder, srv = _bare()
    try:
        os.chmod(folder, 0o700)
        for action in (("status",), ("stop", "--all")):
            s = socketlib.socket(socketlib.AF_UNIX, socketlib.SOCK_STREAM)
            s.bind(str(folder / "stray.sock"))
            s.close()
            (folder / "stray.info").write_bytes(marshal.dumps({"pid": 1, "parts": {}}))
            r = srv.fxc("server", *action)
            assert b"Traceback" not in r.stderr, r.stderr.decode()
            assert not (folder / "stray.lock").exists(), action
            assert not (folder / "stray.sock").exists() and not (folder / "stray.info").exists()
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_start_that_never_gets_ready_gives_up_and_kills_it():
    """A server stuck warming up (here: its warm-up sleeps) is killed when START_TIMEOUT_S
    (here 3 s) runs out, and start says so, instead of waiting for ever."""
    folder, srv = _bare()
    try:
        r = subprocess.run([sys.executable, "-c", "import sys, time; "
                            "from fxc.cli import server, zygote; server.START_TIMEOUT_S = 3.0; "
                            "zygote.Server.warm = lambda self, scratch: time.sleep(600); "
                            "from fxc.cli import main; sys.exit(main(['server', 'start']))"],
                           env=srv.env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 1, r.stderr.decode()
        assert b"did not start within 3 s (pid " in r.stderr and b"killed)" in r.stderr
        locks = list(folder.glob("*.lock"))
        assert len(locks) == 1
        _wait_for(lambda: not held(str(locks[0])), "the stuck server is dead")
        assert srv.sockets() == []
    finally:
        _teardown(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_the_key_follows_the_glslang_library_file(monkeypatch, tmp_path):
    """The library's own file, not only the variable naming it: touching it is another
    build; and the path stat-ed is the one fxc.back.tools.locate loads ("" included)."""
    from fxc.back.tools import locate
    lib = tmp_path / "libfxcglslang.so"
    lib.write_bytes(b"one")
    monkeypatch.setenv("FXC_GLSLANG_LIB", str(lib))
    before = handover.key_parts()
    st = lib.stat()
    os.utime(lib, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    after = handover.key_parts()
    assert after["glslang library"] != before["glslang library"]
    assert {k for k in before if before[k] != after[k]} == {"glslang library"}
    for value in (str(lib), "", None):
        if value is None:
            monkeypatch.delenv("FXC_GLSLANG_LIB")
        else:
            monkeypatch.setenv("FXC_GLSLANG_LIB", value)
        line = handover.key_parts()["glslang library"]
        assert line.startswith(locate.glslang_lib_candidates()[0] + "="), (value, line)


def test_a_sigint_pending_at_the_go_is_the_commands_ctrl_c():
    """A SIGINT that reached the child while its signals were still blocked (just after the
    go) is delivered inside ``run_main``: CPython's KeyboardInterrupt ending (traceback, then
    death by SIGINT), not a traceback of the child's set-up and exit 3."""
    code = ("import os, signal, sys\n"
            "from fxc.cli import ending, zygote\n"
            "mask = signal.pthread_sigmask(signal.SIG_BLOCK, zygote.FORK_SIGNALS)\n"
            "os.kill(os.getpid(), signal.SIGINT)\n"
            "def main():\n"
            "    print('main ran', flush=True)\n"
            "    return 0\n"
            "os._exit(ending.run_main(main, mask))\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, timeout=120)
    assert r.returncode == -signal.SIGINT, (r.returncode, r.stderr.decode())
    assert b"KeyboardInterrupt" in r.stderr and b"main ran" not in r.stdout


def test_the_key_ignores_what_is_created_beside_an_editable_package(monkeypatch, tmp_path):
    """An editable install puts the checkout holding fxc/ on sys.path; a test run or a build
    creating .mypy_cache or out/ there is the same build (CI's fresh clone stopped being
    served when mypy made .mypy_cache). Any other import folder, site-packages included
    even when it holds the package, is still stat-ed: a pip install there is another build."""
    checkout, other, site = tmp_path / "checkout", tmp_path / "other", tmp_path / "site-packages"
    for folder in (checkout / "fxc", other, site / "fxc"):
        folder.mkdir(parents=True)
    monkeypatch.setattr(sys, "path", ["", str(site), str(checkout), str(other)])
    # the checkout holds the package
    monkeypatch.setattr(handover, "_PACKAGE", str(checkout / "fxc"))
    before = handover.key_parts()["import path"]
    (checkout / ".mypy_cache").mkdir()
    _later(checkout)
    assert handover.key_parts()["import path"] == before
    (other / "shadow.py").write_text("")
    _later(other)
    assert handover.key_parts()["import path"] != before
    # installed, not editable: the package's folder is site-packages and stays in the key
    monkeypatch.setattr(handover, "_PACKAGE", str(site / "fxc"))
    before = handover.key_parts()["import path"]
    (site / "numpy-9.0.dist-info").mkdir()
    _later(site)
    assert handover.key_parts()["import path"] != before


def _later(folder: pathlib.Path) -> None:
    # a kernel without fine-grained timestamps may leave a folder's mtime within the same
    # tick after an entry is made in it: move it on by a second, as a later change would
    st = folder.stat()
    os.utime(folder, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
