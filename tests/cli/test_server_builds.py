"""Which build a server serves: handover's key (fxc/cli/handover.py key_parts, digest) names
what a compile's result depends on (fxc's sources, the interpreter and its options, the import
path, the glslang library, the FXC_* environment), so another build is never served.

Real processes against a server in a temporary FXC_SERVER_DIR (tests/serving.py), and the key
computed in this process.
"""
from __future__ import annotations

import marshal
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import needs
import pytest
from serving import ROOT, SAMPLES, Server, start_server, stop_servers

from fxc.cli import handover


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
    # `python -m fxc` puts its current folder (here `folder`) on the import path, whose mtime
    # is in the key: the cache folder made inside it after the server took its key (by the
    # start command's code cache at its exit) made the client's key another build's, now
    # and then (seen twice in session 12). Made first, the folder stays as the key saw it.
    (folder / "cache").mkdir()
    try:
        start_server(folder / "srv", env, cwd=folder)
        (sock,) = srv.sockets()
        assert pathlib.Path(sock).name.startswith("w") == (watch == "0")
        out = tmp_path / "out"
        r = srv.fxc("compile", SAMPLES / "phong.fx", "--all", "-o", out)
        assert r.returncode == 0, r.stderr.decode()
        # not served: the status says what the client's key differs in, or why it refused
        assert srv.served() == 1, (srv.fxc("server", "status").stdout.decode(),
                                   next(srv.folder.glob("*.log")).read_text())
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
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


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
    # a checkout holding another fxc, which an earlier entry shadows (a copy on PYTHONPATH):
    # what a test run creates in it (.hypothesis) is the same build too
    copy = tmp_path / "copy"
    (copy / "fxc").mkdir(parents=True)
    (checkout / "fxc" / "__init__.py").write_text("")
    monkeypatch.setattr(sys, "path", ["", str(copy), str(checkout)])
    monkeypatch.setattr(handover, "_PACKAGE", str(copy / "fxc"))
    before = handover.key_parts()["import path"]
    (checkout / ".hypothesis").mkdir()
    _later(checkout)
    assert handover.key_parts()["import path"] == before
    monkeypatch.setattr(sys, "path", ["", str(site), str(checkout), str(other)])
    monkeypatch.setattr(handover, "_PACKAGE", str(checkout / "fxc"))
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
