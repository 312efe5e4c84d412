"""``fxc server start|stop|status`` and a server's life: one per build, its private folder
and files, stale sockets, idle timeout and SIGTERM, a stop that waits for running compiles,
and the clear messages for a folder or lock it cannot use.

Real processes against servers in temporary folders (tests/serving.py).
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

from serving import ROOT, SAMPLES, ERROR_FX, Server, start_server, stop_servers, \
    served_and_in_process, blocked_batch, wait_for, bare_folder

from fxc.cli.server import held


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
    start_server(server.folder, server.env)
    assert server.served() == 0
    r = server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
    assert r.returncode == 0 and server.served() == 1


def test_stop_waits_for_running_compiles_and_serves_no_new_one(server, tmp_path):
    fifo, out = blocked_batch(tmp_path)
    slow = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out, "--no-cache")
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    sock = server.sockets()[0]
    stop = server.popen("server", "stop")
    wait_for(lambda: not os.path.exists(sock), "the socket removed at once")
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
        wait_for(lambda: not srv.sockets() and not held(lock) and srv.pids() == [],
                  "the idle server exits")
        log = next(folder.glob("*.log")).read_text()
        assert "exits (idle for 0.2 s)" in log
        start_server(folder, env)
        pid = srv.pids()[0]
        os.kill(pid, signal.SIGTERM)
        wait_for(lambda: not srv.sockets() and not held(lock) and srv.pids() == [],
                  "SIGTERM: a clean exit")
        assert "exits (stopped)" in next(folder.glob("*.log")).read_text()
    finally:
        stop_servers(srv)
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
        served, here = served_and_in_process(srv, out, "compile", SAMPLES / "phong.fx", "--all", "-o", out)
        assert served == here and served[0] == 0
        served, here = served_and_in_process(srv, out, "compile", tmp_path / "bad.fx", "--all", "-o", out)
        assert served == here and served[0] == 1
        assert srv.status()["running"] == 0
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_idle_timeout_must_be_a_finite_number_above_zero():
    folder, srv = bare_folder()
    try:
        for bad in ("nan", "inf", "-1", "0", "soon"):
            r = srv.fxc("server", "start", "--idle-timeout", bad)
            assert r.returncode == 2, (bad, r.stderr.decode())
            assert b"--idle-timeout" in r.stderr and b"seconds" in r.stderr, r.stderr
            assert srv.sockets() == [] and srv.pids() == []
    finally:
        stop_servers(srv)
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
        stop_servers(srv)
        shutil.rmtree(base, ignore_errors=True)


def test_an_unusable_lock_is_a_message_not_a_traceback():
    """The build's lock path is a folder (as unwritable as it gets, for root too): start, stop
    and status each say so."""
    folder, srv = bare_folder()
    try:
        os.chmod(folder, 0o700)
        (folder / (_key_name(srv) + ".lock")).mkdir()
        for action in ("start", "stop", "status"):
            r = srv.fxc("server", action)
            assert r.returncode == 1, (action, r.stdout, r.stderr)
            assert b"cannot use the server folder" in r.stderr, (action, r.stderr.decode())
            assert b"Traceback" not in r.stderr, (action, r.stderr.decode())
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_stray_socket_and_info_get_no_lock_file():
    """Files of a name without a lock (no server ever held one there): status and stop --all
    remove them, without making a lock file just to test it."""
    import socket as socketlib
    folder, srv = bare_folder()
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
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_start_that_never_gets_ready_gives_up_and_kills_it():
    """A server stuck warming up (here: its warm-up sleeps) is killed when START_TIMEOUT_S
    (here 3 s) runs out, and start says so, instead of waiting for ever."""
    folder, srv = bare_folder()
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
        wait_for(lambda: not held(str(locks[0])), "the stuck server is dead")
        assert srv.sockets() == []
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def test_a_closed_stdout_ends_status_quietly_and_blames_no_folder(capsys, monkeypatch):
    """`fxc server status | head -1` said "cannot use the server folder F:: Broken pipe":
    the server command took stdout's closed pipe for the folder's error (and, with no file
    named, wrote '::'). It ends quietly, exit 0, as every other command does; a folder error
    naming no file says the folder once."""
    folder, srv = bare_folder()
    try:
        # unbuffered: the first print writes inside the command (a status with several
        # servers' lines overflows the buffer the same way), and fails
        p = subprocess.Popen([sys.executable, "-u", "-m", "fxc", "server", "status"],
                             env=srv.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        assert p.stdout is not None and p.stderr is not None
        p.stdout.close()                # before it writes
        err = p.stderr.read().decode()
        assert p.wait(timeout=120) == 0, err
        assert err == ""
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    import errno
    import types
    from fxc.cli import server

    def refused(args, folder):
        raise PermissionError(errno.EACCES, "Permission denied")
    monkeypatch.setattr(server, "status", refused)
    assert server.run(types.SimpleNamespace(action="status")) == 1
    err = capsys.readouterr().err
    assert err.startswith("fxc server: cannot use the server folder ") and "::" not in err
    assert err.rstrip().endswith(": Permission denied"), err
