"""Real ``fxc server`` processes for the tests of the server and its clients
(tests/cli/test_server*.py, tests/cli/test_native_client.py; the ``server`` fixture is in
tests/cli/conftest.py).

Input:  a temporary server folder (FXC_SERVER_DIR, short: a Unix socket's path is at most 107
        bytes) and the environment the clients run with.
Output: ``Server`` (run ``python -m fxc`` there, read the server's own status), the start and
        the teardown (a server that did not stop is killed), and the pieces the tests share.
Invariants: that a request went to the server is read from the server's own count of
        requests (``status``), never from timing; each comparison is against the same command
        with ``--no-server``, whose count must not move. FIFOs stand in for slow compiles: an
        include that is a FIFO blocks the child in its read until the test writes the effect
        into it (``blocked_batch``); ``wait_for`` is a hang guard, not a timing.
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

import pytest

from fxc.cli.server import ask, held

ROOT = pathlib.Path(__file__).resolve().parents[1]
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


def start_server(folder: pathlib.Path, env: dict[str, str], cwd: pathlib.Path = ROOT) -> Server:
    srv = Server(folder, env, cwd)
    r = srv.fxc("server", "start", "--idle-timeout", "300")
    assert r.returncode == 0, r.stderr.decode()
    assert b"started (pid" in r.stdout, r.stdout
    return srv


def stop_servers(srv: Server) -> None:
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


def files_of(root: pathlib.Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def served_and_in_process(srv: Server, out: pathlib.Path, *args: object) -> tuple[tuple[int, bytes, bytes,
                                                                          dict[str, bytes]], ...]:
    """The command served, then in process (``--no-server``), each into a fresh ``out``: exit
    status, stdout, stderr, files; and that only the first was served."""
    runs = []
    for extra in ((), ("--no-server",)):
        shutil.rmtree(out, ignore_errors=True)
        before = srv.served()
        r = srv.fxc(*args, *extra)
        assert srv.served() == before + (0 if extra else 1), (extra, r.stderr.decode())
        runs.append((r.returncode, r.stdout, r.stderr, files_of(out) if out.exists() else {}))
    return tuple(runs)


def blocked_batch(tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    """a.fx (phong) then b.fx, whose include is a FIFO: the compile blocks on b."""
    shutil.copy(SAMPLES / "phong.fx", tmp_path / "a.fx")
    os.mkfifo(tmp_path / "inc.fxh")
    (tmp_path / "b.fx").write_text('#include "inc.fxh"\n')
    return tmp_path / "inc.fxh", tmp_path / "out"


def wait_for(cond, what: str) -> None:
    deadline = time.monotonic() + 60
    while not cond():
        if time.monotonic() > deadline:      # a hang guard, not a timing
            pytest.fail(f"waited 60 s for: {what}")
        time.sleep(0.02)


def children_of(server_pid: int) -> list[int]:
    """The server's children (the requests' processes) by pid."""
    path = f"/proc/{server_pid}/task/{server_pid}/children"
    return [int(x) for x in pathlib.Path(path).read_text().split()]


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


def bare_folder(prefix: str = "fxcs-") -> tuple[pathlib.Path, Server]:
    """A fresh server folder (not started) and its clients' environment."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix=prefix, dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    return folder, Server(folder, env)
