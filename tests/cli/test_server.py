"""A served compile is the in-process one: ``fxc compile`` handed over to ``fxc server``
(fxc/cli/server.py, zygote.py, handover.py) gives the same exit status, stdout, stderr and
files as with ``--no-server``, in the client's folder, umask, environment and terminal.

Real ``python -m fxc`` processes against a server in a temporary FXC_SERVER_DIR (the
``server`` fixture, tests/serving.py); that a request was served is the server's own count.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
from serving import ROOT, SAMPLES, WARNING_FX, ERROR_FX, Server, served_and_in_process, \
    run_on_a_tty


@pytest.mark.parametrize("target", ["spirv", "glsl330"])
def test_served_outputs_are_byte_identical(server, tmp_path, target):
    out = tmp_path / "out"
    served, here = served_and_in_process(server, out, "compile", SAMPLES / "bloom.fx", "--all", "-T", target,
                         "-o", out, "--no-cache")
    assert served == here
    assert served[0] == 0 and len(served[3]) >= 3 and "manifest.json" in served[3]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_served_batch_is_byte_identical(server, tmp_path, jobs):
    """One process, and -j 2 (the served child forks its own workers)."""
    out = tmp_path / "out"
    served, here = served_and_in_process(server, out, "compile", SAMPLES / "phong.fx", SAMPLES / "blur.fx",
                         SAMPLES / "squarewave.fx", "-T", "spirv", "-o", out, "--no-cache",
                         "-j", jobs)
    assert served == here
    assert {k.split("/")[0] for k in served[3]} == {"phong", "blur", "squarewave"}


def test_warnings_and_errors_are_the_same_bytes(server, tmp_path):
    (tmp_path / "warn.fx").write_text(WARNING_FX)
    (tmp_path / "bad.fx").write_text(ERROR_FX)
    out = tmp_path / "out"
    served, here = served_and_in_process(server, out, "compile", tmp_path / "warn.fx", "--all", "-T", "glsl330",
                         "-o", out, "--no-cache")
    assert served == here
    assert served[0] == 0 and b"warning[W0101]" in served[2]
    served, here = served_and_in_process(server, out, "compile", tmp_path / "bad.fx", "--all", "-o", out,
                         "--no-cache")
    assert served == here
    assert served[0] == 1 and served[3] == {}
    assert f"{tmp_path / 'bad.fx'}:2:".encode() in served[2] and b"error[" in served[2]
    assert b"^" in served[2]                      # the caret under the location


def test_usage_errors_and_the_cache_path_are_served_the_same(server, tmp_path):
    out = tmp_path / "out"
    served, here = served_and_in_process(server, out, "compile", SAMPLES / "phong.fx", "-T", "nosuch")
    assert served == here and served[0] != 0
    served, here = served_and_in_process(server, out, "compile", SAMPLES / "phong.fx", "--bogus-option")
    assert served == here and served[0] == 2 and b"unrecognized arguments" in served[2]
    # the cache (the fixture's FXC_CACHE_DIR): a miss, then hits, served and not
    server.fxc("compile", SAMPLES / "phong.fx", "--all", "-T", "spirv", "-o", out, "--no-server")
    served, here = served_and_in_process(server, out, "compile", SAMPLES / "phong.fx", "--all", "-T", "spirv",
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


def test_a_childs_environment_is_the_clients_in_its_order():
    """takeover.set_environ (a served child's environment) leaves os.environ and the C
    environment a subprocess inherits as ``clear(); update(env)`` leaves them: the same
    variables and values, in ``env``'s order, whether the order differs from the current one
    (variables added, removed, reordered) or only values do."""
    import random
    from fxc.cli.takeover import set_environ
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
            set_environ(dict(env))
            assert list(os.environ.items()) == list(env.items())
            if trial % 10 < 2:
                out = subprocess.run(["env", "-0"], capture_output=True, check=True).stdout
                got = [tuple(x.decode().split("=", 1)) for x in out.split(b"\0")[:-1]]
                # (a variable put there behind os.environ's back stays, as after clear())
                assert [kv for kv in got if kv[0] in env] == list(env.items())
    finally:
        os.environ.clear()
        os.environ.update(saved)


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


def _on_a_tty(srv: Server, *args: object) -> bytes:
    """What ``fxc ARGS`` writes to a 64-column terminal (stdout and stderr both on a pty)."""
    env = dict(srv.env, TERM="xterm-256color", COLUMNS="", LINES="")
    for k in ("NO_COLOR", "FORCE_COLOR", "COLUMNS", "LINES"):
        env.pop(k, None)
    return run_on_a_tty([sys.executable, "-m", "fxc", *map(str, args)], env)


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
