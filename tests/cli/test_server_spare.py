"""The compile server's spare child (fxc/cli/zygote.py): forked ahead of a request, it takes
the copy-on-write faults of a compile's first writes (fxc/cli/prefault.py) before any request
waits for them; a request it serves is the request a child forked for it would run.

Real servers in temporary folders (tests/serving.py); what is counted is the server's own
count of each child's minor page faults (``wait4``), never a time.
"""
from __future__ import annotations

import os
import pathlib
import shutil
import signal
import tempfile

import pytest
from serving import SAMPLES, Server, files_of, start_server, stop_servers, wait_for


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
            made.append(Server(folder / name, env))
            start_server(folder / name, env)
        yield made
    finally:
        for srv in made:
            stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _ready(srv: Server) -> None:
    wait_for(lambda: srv.status()["spare"] == "ready", "the spare is ready")


def _request_faults(srv: Server, out: pathlib.Path, *args: object) -> tuple[int, int]:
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
