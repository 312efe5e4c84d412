"""The native client (fxc/cli/native_client/, built by fxc/cli/native.py into .venv/bin/fxc).

Real processes against a real server in a temporary FXC_SERVER_DIR, as tests/cli/test_server.py
(tests/serving.py's helpers): that a request was served is the server's own count, never a
timing. Each served run is compared with the Python client (``python -m fxc``) and with the
same command in process (FXC_NO_SERVER=1): exit status, stdout, stderr and output files.
The environment has no PYTHON* variable (the native client hands none such over: it runs
Python for them) and a UTF-8 locale.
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

import needs
import pytest
from serving import ROOT, SAMPLES, ERROR_FX, WARNING_FX, Server, blocked_batch, children_of, \
    start_server, stop_servers, files_of, wait_for, run_on_a_tty

from fxc.cli import handover, native
from fxc.cli.server import held

VENV = pathlib.Path(sys.prefix)
NATIVE = VENV / "bin" / "fxc"
SCRIPT = VENV / native.CLIENT_SCRIPT
REFERENCE = ("import marshal, sys; from fxc.cli import handover as h; p = h.key_parts(); "
             "sys.stdout.buffer.write(marshal.dumps((h.digest(p), h.server_dir(), p)))")


def _built() -> None:
    if not NATIVE.exists() or NATIVE.read_bytes()[:4] != native.ELF or not SCRIPT.exists():
        needs.missing(f"the native client {NATIVE} is not built (make setup builds it: gcc)")


def _clean(env: dict[str, str]) -> dict[str, str]:
    out = {k: v for k, v in env.items()
           if not k.startswith("PYTHON") and k not in handover.LOCALE_ENV
           and k != handover.NO_SERVER_ENV}
    out["LANG"] = "C.UTF-8"
    return out


def _python() -> str:
    """The interpreter of the console script (what the native client embeds)."""
    return native.shebang(SCRIPT.read_text(encoding="utf-8"))


class Clients(Server):
    """A server's folder and environment, and its commands run by either client."""

    def run(self, client: str, *args: object, env: dict[str, str] | None = None,
            cwd: object = None) -> subprocess.CompletedProcess[bytes]:
        cmd = [str(NATIVE)] if client == "native" else [_python(), "-m", "fxc"]
        return subprocess.run([*cmd, *map(str, args)], env=env or self.env,
                              cwd=cwd or ROOT, stdin=subprocess.DEVNULL, capture_output=True,
                              timeout=120)

    def popen(self, *args: object, client: str = "native", **kw: object
              ) -> subprocess.Popen[bytes]:
        cmd = [str(NATIVE)] if client == "native" else [_python(), "-m", "fxc"]
        return subprocess.Popen([*cmd, *map(str, args)], env=self.env, cwd=ROOT,
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, **kw)  # type: ignore[call-overload]


@pytest.fixture
def clients():
    _built()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcn-", dir="/tmp"))
    env = _clean(dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"),
                      FXC_CACHE_DIR=str(folder / "cache")))
    srv = Clients(folder / "srv", env)
    try:
        started = start_server(folder / "srv", env)
        assert started.sockets()
        yield srv
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


def _key(env: dict[str, str]) -> tuple[str, str, dict[str, str]]:
    """The native client's server name, server folder and key parts in ``env``."""
    r = subprocess.run([str(NATIVE), "--native-client-key"], env=env, cwd="/",
                       capture_output=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    name, _, rest = r.stdout.partition(b"\n")
    folder, _, parts = rest.partition(b"\n")
    return name.decode(), folder.decode(), marshal.loads(parts)


def _reference(env: dict[str, str]) -> tuple[str, str, dict[str, str]]:
    """Python's own name, server folder and parts in ``env`` (handover, the console script's
    interpreter; in /, as sys.path[0] is not in the key)."""
    r = subprocess.run([_python(), "-c", REFERENCE], env=env, cwd="/", capture_output=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr.decode()
    name, folder, parts = marshal.loads(r.stdout)
    return name, folder, parts


LIB = str(VENV / "lib" / "fxc" / "libfxcglslang.so")
_NO_FOLDERS: dict[str, str | None] = {k: None for k in (
    "FXC_SERVER_DIR", "XDG_RUNTIME_DIR", "FXC_CACHE_DIR", "XDG_CACHE_HOME")}
KEY_ENVS: dict[str, dict[str, str | None]] = {
    "plain": {},
    "fxc variables, sorted": {"FXC_ZETA": "1", "FXC_A": "x=y", "FXC_A_B": "", "FXC_É": "é ü"},
    "the server's own variables are not in it": {"FXC_NO_SERVER": "0", "FXC_SERVER_DIR": "/x",
                                                 "FXC_SERVER_WATCH": "0"},
    "locale variables": {"LANG": None, "LC_ALL": "C.UTF-8", "LC_MESSAGES": "C.UTF-8",
                         "LANGUAGE": "fr:en", "LC_CTYPE": "C.UTF-8"},
    "no glslang library (empty)": {"FXC_GLSLANG_LIB": ""},
    "a missing glslang library": {"FXC_GLSLANG_LIB": "/nonexistent/lib.so"},
    "the glslang library named": {"FXC_GLSLANG_LIB": LIB},
    "a cache folder": {"FXC_CACHE_DIR": "/tmp/elsewhere", "HOME": "/nonexistent"},
    # where the servers live (handover.server_dir, codecache.user_cache_dir), spelled in C too
    "the server folder named": {"FXC_SERVER_DIR": "/tmp/fxc-servers"},
    "the runtime folder": {**_NO_FOLDERS, "XDG_RUNTIME_DIR": "/run/user/1000"},
    "a relative runtime folder": {**_NO_FOLDERS, "XDG_RUNTIME_DIR": "run",
                                  "XDG_CACHE_HOME": "/var/cache/u"},
    "a relative cache home": {**_NO_FOLDERS, "XDG_CACHE_HOME": "cache", "HOME": "/home/u//"},
    "the home folder /": {**_NO_FOLDERS, "HOME": "/"},
    "an empty server folder variable": {**_NO_FOLDERS, "FXC_SERVER_DIR": "",
                                        "FXC_CACHE_DIR": "/tmp/c/"},
}


@pytest.mark.parametrize("case", sorted(KEY_ENVS))
def test_the_native_key_is_pythons(case):
    _built()
    env = _clean(dict(os.environ))
    for k, v in KEY_ENVS[case].items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = v
    name, folder, parts = _key(env)
    want_name, want_folder, want = _reference(env)
    assert parts == want
    assert name == want_name and len(name) == 24
    assert folder == want_folder


@pytest.mark.parametrize("extra, why", [
    ({"PYTHONFOO": "1"}, "a PYTHON* variable is set"),
    ({"LC_ALL": "C"}, "the C locale"),
    ({"LC_ALL": "POSIX"}, "the C locale"),
    ({"LANG": "xx_YY.UTF-8"}, "the C locale"),          # not installed: Python coerces too
    ({"FXC_X": "\udcff"}, "an environment entry is not UTF-8"),
])
def test_what_only_python_can_tell_runs_python(extra, why):
    _built()
    r = subprocess.run([str(NATIVE), "--native-client-key"], env={**_clean(dict(os.environ)),
                                                                  **extra},
                       capture_output=True, timeout=60)
    assert r.returncode == 1 and r.stdout.decode().startswith(f"fallback: {why}"), r.stdout


def _three(srv: Clients, out: pathlib.Path, *args: object
           ) -> list[tuple[int, bytes, bytes, dict[str, bytes]]]:
    """The command by the native client (served), by the Python client (served) and in
    process (FXC_NO_SERVER=1), each into a fresh ``out``."""
    runs = []
    for client, env, served in (("native", None, 1), ("python", None, 1),
                                ("native", dict(srv.env, FXC_NO_SERVER="1"), 0)):
        shutil.rmtree(out, ignore_errors=True)
        before = srv.served()
        r = srv.run(client, *args, env=env)
        assert srv.served() == before + served, (client, env is None, r.stderr.decode())
        runs.append((r.returncode, r.stdout, r.stderr, files_of(out) if out.exists() else {}))
    return runs


@pytest.mark.parametrize("target", ["spirv", "glsl330"])
def test_served_by_the_native_client_is_byte_identical(clients, tmp_path, target):
    out = tmp_path / "out"
    native_run, python_run, here = _three(clients, out, "compile", SAMPLES / "phong.fx", "--all",
                                          "-T", target, "-o", out, "--no-cache")
    assert native_run == python_run == here
    assert native_run[0] == 0 and "manifest.json" in native_run[3] and len(native_run[3]) == 3


def test_an_error_and_a_usage_error_are_the_same_bytes(clients, tmp_path):
    (tmp_path / "bad.fx").write_text(ERROR_FX)
    out = tmp_path / "out"
    runs = _three(clients, out, "compile", tmp_path / "bad.fx", "--all", "-o", out, "--no-cache")
    assert runs[0] == runs[1] == runs[2]
    assert runs[0][0] == 1 and runs[0][3] == {}
    assert f"{tmp_path / 'bad.fx'}:2:".encode() in runs[0][2] and b"^" in runs[0][2]
    runs = _three(clients, out, "compile", SAMPLES / "phong.fx", "--bogus-option")
    assert runs[0] == runs[1] == runs[2]
    assert runs[0][0] == 2 and b"unrecognized arguments" in runs[0][2]
    # fxc.exe's spelling is a compile line too (fxc.cli.is_compile)
    runs = _three(clients, out, "/T", "ps_3_0", "/E", "ps", "/Fo", out / "ps.glsl",
                  tmp_path / "bad.fx")
    assert runs[0] == runs[1] == runs[2] and runs[0][0] == 1


def test_a_relative_path_and_the_umask_are_the_clients(clients, tmp_path):
    shutil.copy(SAMPLES / "phong.fx", tmp_path / "p.fx")
    before = clients.served()
    r = subprocess.run(f"umask 077 && exec {NATIVE} compile p.fx --all -o rel", shell=True,
                       cwd=tmp_path, env=clients.env, capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr.decode()
    assert clients.served() == before + 1
    files = list((tmp_path / "rel").iterdir())
    assert files and all(f.stat().st_mode & 0o777 == 0o600 for f in files)


FALLBACKS = {
    "not a compile line": (["check", SAMPLES / "phong.fx"], {}, 0),
    "--no-server": (["compile", SAMPLES / "phong.fx", "--all", "-o", "{out}", "--no-server"],
                    {}, 0),
    "a PYTHON* variable (another build for Python too)":
        (["compile", SAMPLES / "phong.fx", "--all", "-o", "{out}"], {"PYTHONFOO": "1"}, 0),
    "no server folder": (["compile", SAMPLES / "phong.fx", "--all", "-o", "{out}"],
                         {"FXC_SERVER_DIR": "{tmp}/none"}, 0),
    # Python's client serves these: the native one leaves them to it
    "an argument that is not UTF-8": (["compile", SAMPLES / "phong.fx", "--all", "-o", "{out}",
                                       "-D", "X=\udcff"], {}, 1),
    # another build for Python (LC_ALL is in the key): in process by both
    "a C locale": (["compile", SAMPLES / "phong.fx", "--all", "-o", "{out}"], {"LC_ALL": "C"},
                   0),
}


@pytest.mark.parametrize("case", sorted(FALLBACKS))
def test_what_the_native_client_leaves_to_python_is_pythons(clients, tmp_path, case):
    args, extra, served = FALLBACKS[case]
    out = tmp_path / "out"
    fill = {"out": str(out), "tmp": str(tmp_path)}
    args = [str(a).format(**fill) for a in args]
    env = dict(clients.env, **{k: v.format(**fill) for k, v in extra.items()})
    runs = []
    for client in ("native", "python"):
        shutil.rmtree(out, ignore_errors=True)
        before = clients.served()
        r = clients.run(client, *args, env=env)
        assert clients.served() == before + served, (client, r.stderr.decode())
        runs.append((r.returncode, r.stdout, r.stderr, files_of(out) if out.exists() else {}))
    assert runs[0] == runs[1]
    assert runs[0][0] == 0, runs[0][2].decode()


def test_a_server_that_lists_its_sources_is_pythons_to_find():
    """A "w" server (FXC_SERVER_WATCH=0: no watch on fxc's sources) is not one the native
    client names: it runs Python, whose client walks the package and is served."""
    _built()
    tmp_path = pathlib.Path(tempfile.mkdtemp(prefix="fxcn-", dir="/tmp"))  # a short folder
    env = _clean(dict(os.environ, FXC_SERVER_DIR=str(tmp_path / "srv"), FXC_SERVER_WATCH="0",
                      FXC_CACHE_DIR=str(tmp_path / "cache")))
    srv = Clients(tmp_path / "srv", env)
    try:
        start_server(tmp_path / "srv", env)
        assert [os.path.basename(s)[0] for s in srv.sockets()] == ["w"]
        before = srv.served()
        r = srv.run("native", "compile", SAMPLES / "phong.fx", "--all", "-o", tmp_path / "o")
        assert r.returncode == 0, r.stderr.decode()
        assert srv.served() == before + 1
    finally:
        stop_servers(srv)
        shutil.rmtree(tmp_path, ignore_errors=True)


@pytest.mark.parametrize("client", ["native", "python"])
def test_ctrl_c_and_sigterm_reach_the_child(clients, tmp_path, client):
    """SIGINT: the child's KeyboardInterrupt, as in process; SIGTERM: the child dies of it,
    and so does the client."""
    fifo, out = blocked_batch(tmp_path)
    ends = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        shutil.rmtree(out, ignore_errors=True)
        p = clients.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out,
                          "--no-cache", client=client)
        wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
        assert clients.status()["running"] == 1
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
        wait_for(lambda: clients.status()["running"] == 0, "the child ended")
        ends[sig] = (p.returncode, err)
    q = subprocess.Popen([_python(), "-m", "fxc", "compile", tmp_path / "a.fx",
                          tmp_path / "b.fx", "-o", tmp_path / "out2", "--no-cache"],
                         env=dict(clients.env, FXC_NO_SERVER="1"), cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    wait_for(lambda: (tmp_path / "out2" / "a" / "manifest.json").exists(), "in process")
    q.send_signal(signal.SIGINT)
    _, err2 = q.communicate(timeout=60)
    assert ends[signal.SIGINT] == (q.returncode, err2) and q.returncode == 130
    assert ends[signal.SIGTERM][0] == -signal.SIGTERM


@pytest.mark.parametrize("client", ["native", "python"])
def test_a_server_gone_after_the_go_is_exit_3(clients, tmp_path, client):
    fifo, out = blocked_batch(tmp_path)
    p = clients.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-o", out, "--no-cache",
                      client=client)
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    os.kill(int(clients.status()["pid"]), signal.SIGKILL)  # type: ignore[call-overload]
    _, err = p.communicate(timeout=60)
    assert p.returncode == 3
    assert err.endswith(b"fxc: internal error: the compile server went away during the "
                        b"request (`fxc server status`; FXC_NO_SERVER=1 compiles in this "
                        b"process)\n")


def _patched_server(spare: bool, patch: str) -> Clients:
    """A started server in a fresh folder whose zygote.Server is patched by ``patch`` (code
    run before it starts); spares on or off, the spare ready."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcn-", dir="/tmp"))
    env = _clean(dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"),
                      FXC_CACHE_DIR=str(folder / "cache"), FXC_SERVER_SPARE=str(int(spare))))
    srv = Clients(folder / "srv", env)
    r = subprocess.run([_python(), "-c", "import os, signal, sys; from fxc.cli import zygote; "
                        f"{patch}; from fxc.cli import main; "
                        "sys.exit(main(['server', 'start']))"],
                       env=env, cwd=ROOT, capture_output=True, timeout=120)
    assert r.returncode == 0 and b"started" in r.stdout, r.stderr.decode()
    if spare:
        wait_for(lambda: srv.status()["spare"] == "ready", "the spare is ready")
    return srv


def _lock_of(srv: Clients) -> str:
    return srv.sockets()[0][:-len(".sock")] + ".lock"


def _has_signal(pid: int, field: str, sig: int) -> bool:
    """Whether ``sig`` is in the /proc status mask ``field`` (SigCgt, ShdPnd, ...) of ``pid``."""
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return bool(int(line.split()[1], 16) & (1 << (sig - 1)))
    return False


@pytest.mark.parametrize("spare", ["spare", "forked"])
@pytest.mark.parametrize("client", ["native", "python"])
def test_a_server_gone_before_the_child_began_is_compiled_here(tmp_path, client, spare):
    """The server killed after the client's go but before the request's child began (here it
    dies as the go comes): nothing can have been printed (the child tells the client it
    begins, on the client's own connection, before it runs anything), so the client compiles
    in process: one run's diagnostics and files, exit 0. It was exit 3 (the internal error)
    for a build that could simply have gone on."""
    _built()
    srv = _patched_server(spare == "spare",
                          "zygote.Server._go = lambda self, child: "
                          "os.kill(os.getpid(), signal.SIGKILL)")
    try:
        lock = _lock_of(srv)
        (tmp_path / "warn.fx").write_text(WARNING_FX)
        out = tmp_path / "out"
        r = srv.run(client, "compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o",
                    out, "--no-cache")
        wait_for(lambda: not held(lock), "the server died")     # the go came
        files = files_of(out)
        shutil.rmtree(out)
        here = srv.run(client, "compile", tmp_path / "warn.fx", "--all", "-T", "glsl330", "-o",
                       out, "--no-cache", env=dict(srv.env, FXC_NO_SERVER="1"))
        assert (r.returncode, r.stdout, r.stderr) == (0, here.stdout, here.stderr), \
            r.stderr.decode()
        assert r.stderr.count(b"warning[W0101]") == 1
        assert files == files_of(out) and files
    finally:
        stop_servers(srv)
        shutil.rmtree(srv.folder.parent, ignore_errors=True)


@pytest.mark.parametrize("spare", ["spare", "forked"])
@pytest.mark.parametrize("client", ["native", "python"])
def test_a_child_killed_before_it_began_is_compiled_here(tmp_path, client, spare):
    """The request's child killed (the OOM killer, a stray kill -9) after the client's go but
    before it began: the server reports the child's end (SIGKILL), but nothing of the
    request ran, so the client compiles in process, as when the server went away. It died
    of SIGKILL, failing a build for a compile that never ran."""
    _built()
    srv = _patched_server(spare == "spare",
                          "zygote.Server._go = lambda self, child: "
                          "os.killpg(child.pid, signal.SIGKILL)")
    try:
        out = tmp_path / "out"
        r = srv.run(client, "compile", SAMPLES / "phong.fx", "--all", "-T", "glsl330", "-o",
                    out, "--no-cache")
        files = files_of(out)
        shutil.rmtree(out)
        here = srv.run(client, "compile", SAMPLES / "phong.fx", "--all", "-T", "glsl330",
                       "-o", out, "--no-cache", env=dict(srv.env, FXC_NO_SERVER="1"))
        assert (r.returncode, r.stdout, r.stderr) == (0, here.stdout, here.stderr), \
            r.stderr.decode()
        assert files == files_of(out) and files
        assert srv.status()["pid"]                      # the server itself lives on
    finally:
        stop_servers(srv)
        shutil.rmtree(srv.folder.parent, ignore_errors=True)


@pytest.mark.parametrize("client", ["native", "python"])
def test_a_ctrl_c_before_the_child_began_is_the_clients_own(tmp_path, client):
    """A Ctrl-C forwarded while the child has not begun (it waits for its go, which this
    server never passes on), then the server killed: the client compiles nothing in process
    but ends as an interrupted fxc does (SIGINT), since the Ctrl-C was never the child's."""
    _built()
    srv = _patched_server(False, "zygote.Server._go = lambda self, child: "
                                 "setattr(self, 'served', self.served + 1)")
    try:
        out = tmp_path / "out"
        p = srv.popen("compile", SAMPLES / "phong.fx", "--all", "-o", out, "--no-cache",
                      client=client)
        wait_for(lambda: srv.served() == 1, "the go came")
        # the client forwards from here (it catches SIGTERM only then, SIGINT with it)
        wait_for(lambda: _has_signal(p.pid, "SigCgt", signal.SIGTERM), "the client forwards")
        pid = int(srv.status()["pid"])  # type: ignore[call-overload]
        (child,) = children_of(pid)
        p.send_signal(signal.SIGINT)
        # the forwarded SIGINT waits in the child, blocked there until its command runs
        wait_for(lambda: _has_signal(child, "ShdPnd", signal.SIGINT)
                 or _has_signal(child, "SigPnd", signal.SIGINT), "the Ctrl-C reached the child")
        os.kill(pid, signal.SIGKILL)
        _, err = p.communicate(timeout=120)
        assert p.returncode == -signal.SIGINT, err.decode()
        assert not out.exists() and b"internal error" not in err
    finally:
        stop_servers(srv)
        shutil.rmtree(srv.folder.parent, ignore_errors=True)


def test_the_client_script_is_pips_with_one_line():
    pip = ("#!/v/bin/python\nimport sys\nfrom fxc.cli import run\nif __name__ == '__main__':\n"
           "    sys.argv[0] = sys.argv[0].removesuffix('.exe')\n    sys.exit(run())\n")
    script = native.client_script(pip)
    assert script == pip.replace("'__main__':\n", "'__main__':\n" + native.DROP_LINE)
    assert native.client_script(script) == script
    assert native.shebang(script) == "/v/bin/python"
    with pytest.raises(RuntimeError):
        native.client_script("#!/v/bin/python\nprint(1)\n")
    assert native.c_string('a"b\\c\n\u00e9?') == '"a\\"b\\\\c\\012\\303\\251\\?"'


def _fake_venv(tmp_path: pathlib.Path) -> tuple[pathlib.Path, str]:
    """A venv folder whose bin/fxc is pip's console script for this interpreter."""
    venv = tmp_path / "venv"
    (venv / "bin").mkdir(parents=True)
    pip = (f"#!{_python()}\nimport sys\nfrom fxc.cli import run\nif __name__ == '__main__':\n"
           "    sys.argv[0] = sys.argv[0].removesuffix('.exe')\n    sys.exit(run())\n")
    (venv / "bin" / "fxc").write_text(pip)
    (venv / "bin" / "fxc").chmod(0o755)
    return venv, pip


def test_without_a_compiler_pips_script_stays(tmp_path, monkeypatch):
    venv, pip = _fake_venv(tmp_path)
    monkeypatch.setenv("PATH", str(tmp_path / "nothing"))
    monkeypatch.delenv("CC", raising=False)
    assert native.main(["build", str(venv)]) == 1
    assert (venv / "bin" / "fxc").read_text() == pip
    assert not (venv / native.CLIENT_SCRIPT).exists()


def test_the_build_installs_the_client_and_keeps_pips_script(tmp_path):
    """The build (make setup's step) into a venv: the client in bin/, pip's script with its
    one line beside it, which the client runs for what it does not hand over; built again
    from its kept script, and after pip rewrote bin/fxc."""
    _built()                # the suite's own venv has one: a compiler is there
    venv, pip = _fake_venv(tmp_path)
    bin_fxc, kept = venv / "bin" / "fxc", venv / native.CLIENT_SCRIPT
    env = _clean(dict(os.environ))
    want = subprocess.run([_python(), "-m", "fxc", "--version"], env=env, capture_output=True,
                          timeout=60)
    for rewrite in (False, False, True):
        if rewrite:
            bin_fxc.write_text(pip)             # pip install -e . again
        assert native.main(["build", str(venv)]) == 0
        assert bin_fxc.read_bytes()[:4] == native.ELF
        assert kept.read_text() == native.client_script(pip)
        r = subprocess.run([bin_fxc, "--version"], env=env, capture_output=True, timeout=60)
        assert (r.returncode, r.stdout, r.stderr) == (0, want.stdout, want.stderr)


def test_stdout_buffering_is_pythons(clients, tmp_path):
    """The request's stdio (stdout buffered off a terminal, stderr line-buffered): code on
    stdout and a warning on stderr, merged, come in the order an in-process run writes them."""
    (tmp_path / "warn.fx").write_text(WARNING_FX)
    merged = []
    for env, served in ((clients.env, 1), (dict(clients.env, FXC_NO_SERVER="1"), 0)):
        before = clients.served()
        r = subprocess.run([str(NATIVE), "compile", SAMPLES / "squarewave.fx",
                            tmp_path / "warn.fx", "-T", "glsl330", "--all", "--no-cache", "-q"],
                           env=env, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=120)
        assert r.returncode == 0, r.stdout.decode()
        assert clients.served() == before + served
        merged.append(r.stdout)
    assert merged[0] == merged[1]
    assert merged[0].startswith(b"%s:1:2: warning" % bytes(tmp_path / "warn.fx"))


def test_a_terminal_is_the_native_clients_terminal(clients, tmp_path):
    """On a pty the served child draws rich's coloured summary as wide as that terminal."""
    runs = []
    for extra in ((), ("--no-server",)):
        env = dict(clients.env, TERM="xterm-256color")
        for k in ("NO_COLOR", "FORCE_COLOR", "COLUMNS", "LINES"):
            env.pop(k, None)
        before = clients.served()
        got = run_on_a_tty([str(NATIVE), "compile", str(SAMPLES / "phong.fx"),
                            str(SAMPLES / "blur.fx"), "-o", str(tmp_path / str(len(extra))),
                            "--no-cache", *extra], env)
        assert clients.served() == before + (0 if extra else 1)
        assert b"\x1b[" in got
        runs.append(got[got.index("┏".encode()):])
    assert max(len(line) for line in runs[0].decode().splitlines() if "\x1b" not in line) <= 64
    assert runs[0] == runs[1]


@pytest.mark.parametrize("client", ["native", "python"])
def test_a_signal_the_client_ignores_is_ignored_when_served(clients, tmp_path, client):
    """``nohup fxc compile ... &``: SIGHUP ignored in the client (the request's "ignored"
    list) is ignored by its child too, and not forwarded; the compile completes."""
    fifo, out = blocked_batch(tmp_path)
    before = clients.served()
    p = clients.popen("compile", tmp_path / "a.fx", tmp_path / "b.fx", "-T", "spirv", "-o", out,
                      "--no-cache", client=client,
                      preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    wait_for(lambda: (out / "a" / "manifest.json").exists(), "a.fx compiled")
    assert clients.served() == before + 1
    st = clients.status()
    # the request's child, not the spare forked at its go (fxc/cli/zygote.py)
    (child,) = set(children_of(int(st["pid"]))) - {st["spare_pid"]}  # type: ignore[call-overload]
    ignored = int(next(line for line in pathlib.Path(f"/proc/{child}/status").read_text()
                       .splitlines() if line.startswith("SigIgn:")).split()[1], 16)
    assert ignored & (1 << (signal.SIGHUP - 1))
    p.send_signal(signal.SIGHUP)                # the client's hangup
    os.killpg(child, signal.SIGHUP)             # and one straight at the child's group
    fifo.write_text((SAMPLES / "squarewave.fx").read_text())
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0, err.decode()
    assert (out / "b" / "manifest.json").exists()


def test_a_server_that_does_not_take_the_request_is_asked_once(tmp_path):
    """A server of this build that does not take the request (here it refuses at once; a hung
    one lets the acknowledgement time out): the Python run the native client falls back to
    compiles in process without asking that server again (which, hung, would cost a second
    ACK_TIMEOUT_S). The server is a stand-in that counts its connections."""
    import socket
    import threading
    _built()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcq-", dir="/tmp"))
    try:
        folder.chmod(0o700)
        env = _clean(dict(os.environ, FXC_SERVER_DIR=str(folder),
                          FXC_CACHE_DIR=str(tmp_path / "cache")))
        name = _key(env)[0]
        listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        listener.bind(str(folder / f"{name}.sock"))
        listener.listen(8)
        asked: list[int] = []

        def refuse() -> None:
            while True:
                try:
                    conn, _ = listener.accept()
                except OSError:
                    return
                with conn:
                    asked.append(1)
                    handover.recv_message(conn)
                    conn.sendall(handover.encode({"ok": False, "why": "a test"}))

        threading.Thread(target=refuse, daemon=True).start()
        (tmp_path / "warn.fx").write_text(WARNING_FX)
        r = subprocess.run([str(NATIVE), "compile", str(tmp_path / "warn.fx"), "--all", "-T",
                            "glsl330", "-o", str(tmp_path / "out"), "--no-cache"], env=env,
                           cwd=ROOT, stdin=subprocess.DEVNULL, capture_output=True, timeout=120)
        listener.close()
        assert r.returncode == 0, r.stderr.decode()
        assert r.stderr.count(b"warning[W0101]") == 1
        assert asked == [1]
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def test_every_file_of_the_client_is_built_and_in_the_package_data():
    """The build compiles every .c file of fxc/cli/native_client/ and a wheel carries every
    file there (pyproject's package data), so a wheel's ``python -m fxc.cli.native build``
    finds them all."""
    import fnmatch
    import tomllib
    files = sorted(os.listdir(native.SOURCE_DIR))
    assert "client.c" in files and "marshal.h" in files
    assert native.sources() == [os.path.join(native.SOURCE_DIR, f) for f in files
                                if f.endswith(".c")]
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = data["tool"]["setuptools"]["package-data"]["fxc.cli"]
    for f in files:
        assert any(fnmatch.fnmatch(f"native_client/{f}", p) for p in patterns), f
