"""A served request's signals and ends: a killed client, Ctrl-C, concurrent requests, an
acknowledgement that comes too late, a SIGINT pending at the go (a signal the client ignores:
tests/cli/test_native_client.py, for both clients).

Real processes against a server in a temporary FXC_SERVER_DIR; FIFOs stand in for slow
compiles (tests/serving.py).
"""
from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import shutil
import tempfile

import pytest
from serving import ROOT, SAMPLES, WARNING_FX, Server, stop_servers, files_of, blocked_batch, \
    wait_for


def test_a_killed_client_leaves_no_partial_output(server, tmp_path):
    fifo, out = blocked_batch(tmp_path)
    p = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "spirv", "-o", out,
                     "--no-cache")
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    assert server.status()["running"] == 1
    p.kill()
    p.wait()
    wait_for(lambda: server.status()["running"] == 0, "the child ended")
    files = sorted(str(f.relative_to(out)) for f in out.rglob("*") if f.is_file())
    assert files == ["a/Lighting.p0.frag.spv", "a/Lighting.p0.vert.spv", "a/manifest.json"]
    assert not [f for f in tmp_path.rglob("*") if f.name.startswith(".fxc-")]   # no temp files
    ref = tmp_path / "ref" / "a"         # as deep as out/a: the same relative paths
    server.fxc("compile", tmp_path / "a.fx", "-T", "spirv", "-o", ref, "--no-cache",
               "--no-server")
    assert files_of(out / "a") == files_of(ref)               # whole files only
    # no reader is left on the FIFO (the child and its group are gone)
    with pytest.raises(OSError):
        os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)


def test_ctrl_c_reaches_the_child(server, tmp_path):
    fifo, out = blocked_batch(tmp_path)
    p = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out, "--no-cache")
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    q = subprocess.Popen([sys.executable, "-m", "fxc", "compile", tmp_path / "a.fx",
                          tmp_path / "b.fx", "-o", tmp_path / "out2", "--no-cache",
                          "--no-server"], env=server.env, cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    wait_for(lambda: (tmp_path / "out2" / "a" / "manifest.json").exists(), "in process")
    q.send_signal(signal.SIGINT)
    _, err2 = q.communicate(timeout=60)
    assert p.returncode == q.returncode == 130
    assert err == err2
    assert server.status()["running"] == 0


def test_concurrent_clients_are_concurrent_children(server, tmp_path):
    fifo, out = blocked_batch(tmp_path)
    before = server.served()
    slow = server.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "glsl330", "-o",
                        out, "--no-cache")
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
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
        assert files_of(tmp_path / n) == files_of(ref)
    assert (out / "b" / "manifest.json").exists()


def test_a_client_slow_to_send_its_request_holds_up_no_other(server):
    """A client that connected and sent part of its request (stopped, or slow): the server
    answers other clients meanwhile and reads the rest when it comes. It read each request
    whole at its connect, waiting up to 2 s for each read: every other client waited with it
    (and a client that sent a byte a second held the server for ever)."""
    import socket
    from fxc.cli import handover
    slow = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        slow.connect(server.sockets()[0])
        body = handover.encode({"op": "status"})
        slow.sendall(body[:3])                  # not even the whole length
        st = server.status()                    # another client, answered meanwhile
        slow.setblocking(False)
        with pytest.raises(BlockingIOError):    # still open: the rest is awaited
            slow.recv(1)
        slow.settimeout(60)
        slow.sendall(body[3:])
        reply = handover.recv_message(slow)
        assert isinstance(reply, dict) and reply["pid"] == st["pid"], reply
    finally:
        slow.close()


@pytest.mark.parametrize("spare", ["spare", "forked"])
def test_a_late_acknowledgement_runs_the_compile_once(tmp_path, spare):
    """A server that acknowledges after the client stopped waiting (a loaded machine): the
    client compiles in process and the child, never told to go, runs nothing: one output,
    no second run killed half-way (no KeyboardInterrupt, no temp files), nothing served, by
    a spare neither (``from_spare`` was counted at the hand-over, ``served`` at the go); the
    spare it took is replaced, and serves the next request."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder), FXC_CACHE_DIR=str(folder / "cache"),
               FXC_SERVER_SPARE="1" if spare == "spare" else "0")
    env.pop("FXC_NO_SERVER", None)
    srv = Server(folder, env)
    spares = spare == "spare"

    def ready() -> None:
        if spares:
            wait_for(lambda: srv.status()["spare"] == "ready", "the spare is ready")
    try:
        r = subprocess.run([sys.executable, "-c", "import sys; from fxc.cli import zygote; "
                            "zygote.ACK_DELAY_S = 3.0; from fxc.cli import main; "
                            "sys.exit(main(['server', 'start']))"],
                           env=env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 0 and b"started" in r.stdout, r.stderr.decode()
        ready()
        (tmp_path / "warn.fx").write_text(WARNING_FX)
        out = tmp_path / "out"
        argv = ["fxc", "compile", str(tmp_path / "warn.fx"), "--all", "-T", "glsl330", "-o",
                str(out), "--no-cache"]
        r = subprocess.run([sys.executable, "-c", "import sys; from fxc.cli import handover; "
                            "handover.ACK_TIMEOUT_S = 0.5; from fxc.cli import main; "
                            f"sys.argv = {argv!r}; sys.exit(main())"],
                           env=env, cwd=ROOT, capture_output=True, timeout=120)
        assert r.returncode == 0, r.stderr.decode()
        wait_for(lambda: srv.status()["running"] == 0, "the unused child ended")
        st = srv.status()
        assert (st["served"], st["from_spare"]) == (0, 0), st
        assert r.stderr.count(b"warning[W0101]") == 1, r.stderr.decode()
        assert b"Traceback" not in r.stderr and b"KeyboardInterrupt" not in r.stderr
        assert not [f for f in tmp_path.rglob("*") if f.name.startswith(".fxc-")]
        ref = tmp_path / "ref"
        srv.fxc("compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o", ref,
                "--no-cache", "--no-server")
        assert files_of(out) == files_of(ref)
        log = next(folder.glob("*.log")).read_text()
        assert "Traceback" not in log, log
        # the same server without the client's short patience: served (by a new spare)
        ready()
        r = srv.fxc("compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o", out)
        st = srv.status()
        assert r.returncode == 0 and (st["served"], st["from_spare"]) == (1, int(spares)), st
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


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
