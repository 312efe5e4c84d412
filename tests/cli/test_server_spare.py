"""The compile server's spare child (fxc/cli/zygote.py): forked ahead of a request, it takes
the copy-on-write faults of a compile's first writes (fxc/cli/prefault.py) before any request
waits for them; a request it serves is the request a child forked for it would run.

Real servers in temporary folders (tests/serving.py); what is counted is the server's own
count of each child's minor page faults (``wait4``), never a time.
"""
from __future__ import annotations

import os
import pathlib
import selectors
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
from typing import Any

import needs
import pytest
from serving import SAMPLES, Server as Served, children_of, files_of, start_server, stop_servers, \
    wait_for

from fxc.cli.spare import Spare
from fxc.cli.zygote import Server


@pytest.fixture
def servers():
    """Two servers of this build, spares on and off (FXC_SERVER_SPARE=0)."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    made = []
    try:
        for name, spare in (("on", "1"), ("off", "0")):
            env = dict(os.environ, FXC_SERVER_DIR=str(folder / name),
                       FXC_CACHE_DIR=str(folder / "cache"), FXC_SERVER_SPARE=spare)
            env.pop("FXC_NO_SERVER", None)
            made.append(Served(folder / name, env))
            start_server(folder / name, env)
        yield made
    finally:
        for srv in made:
            stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _ready(srv: Served) -> None:
    wait_for(lambda: srv.status()["spare"] == "ready", "the spare is ready")


def _request_faults(srv: Served, out: pathlib.Path, *args: object) -> tuple[int, int]:
    """(minor faults on the request's path, faults its spare took ahead) of one served
    compile; the server reaps the child before it answers the client, so its counts hold
    the request when the client returns."""
    before = srv.status()
    r = srv.fxc("compile", *args, "-o", out, "-q", "--no-cache")
    assert r.returncode == 0, r.stderr.decode()
    after = srv.status()

    def grew(key: str) -> int:
        return int(after[key]) - int(before[key])  # type: ignore[call-overload]
    assert grew("served") == 1
    return grew("faults") - grew("faults_ahead"), grew("faults_ahead")


def test_a_request_served_by_the_spare_takes_its_faults_ahead(servers, tmp_path):
    on, off = servers
    assert off.status()["spare"] == "off"
    effect = SAMPLES / "squarewave.fx"
    _ready(on)
    spared, ahead = _request_faults(on, tmp_path / "on", effect, "--all", "-T", "spirv")
    assert on.status()["from_spare"] == 1
    forked, none_ahead = _request_faults(off, tmp_path / "off", effect, "--all", "-T", "spirv")
    assert off.status()["from_spare"] == 0 and none_ahead == 0
    # a child forked for the request copies ~2,000 of the server's pages as it first writes
    # them; the spare copied most of those before the request came
    assert ahead > 1000 and forked > 1000
    assert spared < forked / 3, (spared, forked)
    assert float(on.status()["cpu_ahead_s"]) > 0.0      # type: ignore[arg-type]
    # and the request's outputs are a child's forked for it, and an in-process compile's
    assert files_of(tmp_path / "on") == files_of(tmp_path / "off")
    r = on.fxc("compile", effect, "--all", "-T", "spirv", "-o", tmp_path / "local", "-q",
               "--no-cache", "--no-server")
    assert r.returncode == 0
    assert files_of(tmp_path / "local") == files_of(tmp_path / "on")


def test_spares_off_is_the_servers_own_setting_not_the_builds(servers, tmp_path):
    """FXC_SERVER_SPARE=0 at `fxc server start` does not make the server another build's:
    a client without it is served (it was "serves another build: environment")."""
    _, off = servers
    env = {k: v for k, v in off.env.items() if k != "FXC_SERVER_SPARE"}
    before = off.served()
    r = off.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "out", "-q",
                "--no-cache", env=env)
    assert r.returncode == 0, r.stderr.decode()
    assert off.served() == before + 1


def test_each_request_is_a_process_of_its_own(spare_server, tmp_path):
    """A spare serves one request and ends: the next is another process (the server's
    acknowledgement names each request's pid; the spare forked at a go is a new one)."""
    pids = set()
    for i in range(3):
        _ready(spare_server)
        spare = spare_server.status()["spare_pid"]
        r = spare_server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o",
                             tmp_path / str(i), "-q", "--no-cache")
        assert r.returncode == 0, r.stderr.decode()
        pids.add(spare)
        wait_for(lambda: not os.path.exists(f"/proc/{spare}"), "the spare's request ended")
    assert len(pids) == 3 and spare_server.status()["from_spare"] == 3
    assert files_of(tmp_path / "0") == files_of(tmp_path / "2")


def test_a_spare_that_dies_turns_spares_off(spare_server, tmp_path):
    _ready(spare_server)
    spare = int(spare_server.status()["spare_pid"])  # type: ignore[call-overload]
    os.kill(spare, signal.SIGKILL)
    wait_for(lambda: spare_server.status()["spare"] == "off", "spares off")
    assert not os.path.exists(f"/proc/{spare}")         # reaped, not a zombie
    r = spare_server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "out",
                         "-q", "--no-cache")
    assert r.returncode == 0, r.stderr.decode()
    st = spare_server.status()
    assert st["served"] == 1 and st["from_spare"] == 0 and st["spare"] == "off"
    log = next(spare_server.folder.glob("*.log")).read_text()
    assert f"spare child {spare} ended before a request" in log


def test_a_request_racing_its_spares_death_is_served(spare_server, tmp_path):
    """The ready spare killed just as a request comes: whichever the server sees first (the
    spare's end, or the request, whose hand-over then fails), the request is served by a
    child forked for it and the server lives on (it died of an event left from the spare in
    the same select batch, found by review)."""
    for i in range(3):
        _ready(spare_server)
        os.kill(int(spare_server.status()["spare_pid"]), signal.SIGKILL)  # type: ignore[call-overload]
        r = spare_server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / str(i),
                             "-q", "--no-cache")
        assert r.returncode == 0, r.stderr.decode()
        if spare_server.status()["spare"] == "off":
            break               # the spare's end was seen: spares off, as that test says
    st = spare_server.status()
    assert st["served"] >= 1 and st["from_spare"] == 0
    log = next(spare_server.folder.glob("*.log")).read_text()
    assert "Traceback" not in log, log


def _more_than_a_socket_holds() -> int:
    """A size no Unix socket's send buffer takes at once (twice the default, which a new
    socket gets, and room over)."""
    return 2 * int(pathlib.Path("/proc/sys/net/core/wmem_default").read_text()) + (64 << 10)


def _states(pids: list[int]) -> list[str]:
    """The process state letter of each pid (Z: a zombie, not reaped), as /proc tells it."""
    out = []
    for pid in pids:
        try:
            stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
        except FileNotFoundError:
            continue
        out.append(stat.rsplit(")", 1)[1].split()[0])
    return out


def test_a_stopped_spare_is_dropped_and_its_request_served(spare_server, tmp_path):
    """A spare that does not read (stopped) and a request larger than its socket takes at
    once (here its environment): the request is served by a child forked for it, the
    spare is killed and reaped, spares stay on and the next request is a new spare's; no
    zombie is left among the server's children."""
    _ready(spare_server)
    spare = int(spare_server.status()["spare_pid"])  # type: ignore[call-overload]
    os.kill(spare, signal.SIGSTOP)
    big = _more_than_a_socket_holds()
    if big > os.sysconf("SC_ARG_MAX") // 2:
        needs.missing(f"an environment of {big} bytes cannot be passed to a process here")
    env = dict(spare_server.env, **{f"BIG{i}": "x" * 100_000 for i in range(big // 100_000 + 1)})
    r = spare_server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "big",
                         "-q", "--no-cache", env=env)
    assert r.returncode == 0, r.stderr.decode()
    st = spare_server.status()
    assert (st["served"], st["from_spare"]) == (1, 0), st
    wait_for(lambda: not os.path.exists(f"/proc/{spare}"), "the stopped spare is reaped")
    log = next(spare_server.folder.glob("*.log")).read_text()
    assert f"spare child {spare} did not take a request" in log, log
    _ready(spare_server)
    r = spare_server.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "small",
                         "-q", "--no-cache")
    assert r.returncode == 0, r.stderr.decode()
    st = spare_server.status()
    assert (st["served"], st["from_spare"], st["spare"] != "off") == (2, 1, True), st
    assert files_of(tmp_path / "big") == files_of(tmp_path / "small")
    assert st["running"] == 0 and "Z" not in _states(children_of(int(st["pid"]))), st


def test_no_spare_outlives_its_server(spare_server):
    _ready(spare_server)
    spare = int(spare_server.status()["spare_pid"])  # type: ignore[call-overload]
    r = spare_server.fxc("server", "stop")
    assert r.returncode == 0, r.stderr.decode()
    wait_for(lambda: not spare_server.sockets() and spare_server.pids() == [],
             "the server exited")
    assert not os.path.exists(f"/proc/{spare}")


def test_status_tells_the_spare(spare_server):
    _ready(spare_server)
    r = spare_server.fxc("server", "status")
    assert r.returncode == 0
    assert b"spare:    ready (0 requests served by a spare)" in r.stdout, r.stdout.decode()


# ---- the server's side of a spare, in this process: the loop must never wait on one --------

class _Watched(socket.socket):
    """A spare's socket that records, at each send, how long that send may wait for the
    spare to read (``gettimeout()``: None for ever, 0.0 not at all)."""
    waits: list[float | None]

    def send(self, *args: Any) -> int:
        self.waits.append(self.gettimeout())
        return super().send(*args)

    def sendall(self, *args: Any) -> None:
        self.waits.append(self.gettimeout())
        super().sendall(*args)

    def sendmsg(self, *args: Any) -> int:
        self.waits.append(self.gettimeout())
        return super().sendmsg(*args)


@pytest.fixture
def loop(tmp_path):
    """A server (fxc/cli/zygote.py) made in this process, not started: its spares and its
    selector, for a spare the test makes; its events handled as its loop handles them."""
    srv = Server(str(tmp_path), {"protocol": "test"}, 300.0, -1)
    made: list[subprocess.Popen[bytes]] = []
    try:
        yield srv, made
    finally:
        for p in made:
            p.kill()
            try:
                p.wait(timeout=60)
            except ChildProcessError:       # the server reaped it: as it should
                pass
        srv.sel.close()
        os.close(srv.wake_r)
        os.close(srv.wake_w)


def _a_spare(srv: Server, proc: subprocess.Popen[bytes]) -> tuple[Spare, _Watched,
                                                                    socket.socket]:
    """``proc`` as the server's ready spare, watched as ``Spares.fork`` watches one; its
    socket, and the spare's end of it (which the test never reads)."""
    ours, theirs = socket.socketpair()
    ctl = _Watched(fileno=ours.detach())
    ctl.waits = []
    ctl.setblocking(False)
    spare = Spare(proc.pid, os.pidfd_open(proc.pid), ctl)
    spare.ready = True
    srv.sel.register(ctl, selectors.EVENT_READ, ("spare", spare))
    srv.sel.register(spare.pidfd, selectors.EVENT_READ, ("spare-end", spare))
    srv.spares.spare = spare
    return spare, ctl, theirs


def _reaped(srv: Server, pid: int) -> None:
    """Handle the server's events as its loop does until ``pid`` (its child) is reaped."""
    def gone() -> bool:
        for key, _ in srv.sel.select(0.05):
            srv.handle(key)
        try:
            with open(f"/proc/{pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] == "X"
        except FileNotFoundError:
            return True
    wait_for(gone, f"the server reaped {pid}")


def test_handing_a_request_to_a_spare_that_does_not_read_never_waits(loop, tmp_path):
    """The hand-over is one send that cannot wait: a spare that does not read (stopped; here
    the test never reads its socket) and a request larger than its socket takes at once
    (a batch of many inputs) is dropped, and the request gets a child forked for it. It was
    a blocking send with a 2 s timeout inside the server's one loop: every other client
    waited meanwhile."""
    srv, made = loop
    made.append(subprocess.Popen(["sleep", "600"], start_new_session=True))
    spare, ctl, theirs = _a_spare(srv, made[-1])
    cwd = os.open(".", os.O_RDONLY)
    try:
        msg = {"op": "compile", "argv": ["x" * _more_than_a_socket_holds()]}
        assert srv.spares.take(msg, [0, 1, 2, cwd]) is None
    finally:
        os.close(cwd)
    assert ctl.waits and all(w == 0.0 for w in ctl.waits), ctl.waits
    assert srv.spares.spare is None and srv.spares.on     # dropped, but spares stay on
    _reaped(srv, spare.pid)                              # killed, and reaped: no zombie
    theirs.close()


def test_dropping_a_spare_does_not_wait_for_its_end(loop):
    """A spare killed (the server stops, a hand-over failed) is reaped when its pidfd says it
    ended, not by a wait in the loop: a process the kill does not end at once (in the kernel's
    uninterruptible sleep; here one outside the spare's group, which the kill misses) held the
    whole server in wait4 until it ended. Reaped then, its CPU and faults counted as a
    spare's, ahead of any request."""
    srv, made = loop
    made.append(subprocess.Popen(["sleep", "600"]))     # the test's group, not its own
    spare, _, theirs = _a_spare(srv, made[-1])
    t = threading.Thread(target=srv.spares.drop, daemon=True)
    t.start()
    t.join(30)                                          # a hang guard
    alive = t.is_alive()
    if alive:
        made[-1].kill()                                 # what the old wait4 waited for
        t.join(60)
    assert not alive, "dropping the spare waited for the process to end"
    assert srv.spares.spare is None and os.path.exists(f"/proc/{spare.pid}")
    made[-1].kill()                                     # it ends now
    _reaped(srv, spare.pid)
    assert srv.faults > 0 and srv.faults_ahead == srv.faults, (srv.faults, srv.faults_ahead)
    assert srv.spares.on
    theirs.close()
