"""The compile server's watch on fxc's sources (fxc/cli/watch.py), on a package-shaped folder.

What a change is (a write, a touch, a new or removed file, a removed folder), what is not (the
compiled caches), that a change is seen by the next read without waiting for anything, and
where no watch is opened (a filesystem other than a local one, FXC_SERVER_WATCH=0).
"""
from __future__ import annotations

import os
import pathlib
import shutil
import tempfile
from typing import Iterator

import needs
import pytest

from fxc.cli import watch
from fxc.cli.watch import SourceWatch


@pytest.fixture
def package(monkeypatch: pytest.MonkeyPatch) -> Iterator[pathlib.Path]:
    monkeypatch.delenv("FXC_SERVER_WATCH", raising=False)
    # pytest's tmp_path may be on a shared mount, where nothing is watched
    top = pathlib.Path(tempfile.mkdtemp(prefix="fxcw-", dir=needs.local_folder()))
    try:
        yield _package(top)
    finally:
        shutil.rmtree(top, ignore_errors=True)


def _package(top: pathlib.Path) -> pathlib.Path:
    pkg = top / "fxc"
    (pkg / "cli" / "__pycache__").mkdir(parents=True)
    (pkg / "front").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "cli" / "compile.py").write_text("x = 1\n")
    (pkg / "front" / "fx.lark").write_text("start: x\n")
    assert watch.filesystem_of(str(pkg)) in watch.LOCAL_FS
    return pkg


def _watch(pkg: pathlib.Path) -> SourceWatch:
    w = SourceWatch.open(str(pkg))
    assert w is not None
    return w


@pytest.mark.parametrize("change, name", [
    (lambda p: (p / "cli" / "compile.py").write_text("x = 2\n"), "cli/compile.py"),
    (lambda p: os.utime(p / "front" / "fx.lark"), "front/fx.lark"),
    (lambda p: (p / "cli" / "new.py").write_text(""), "cli/new.py"),
    (lambda p: (p / "__init__.py").unlink(), "__init__.py"),
    (lambda p: (p / "cli" / "compile.py").rename(p / "cli" / "other.py"), "cli/compile.py"),
    (lambda p: shutil.rmtree(p / "front"), "front"),
])
def test_a_change_below_the_package_is_seen_at_once(package, change, name):
    w = _watch(package)
    try:
        assert w.changed() is None
        change(package)
        # no wait: the event was queued by the system call that made the change
        got = w.changed()
        assert got is not None and got.startswith(name), got
        assert w.changed() == got               # a change stays a change
    finally:
        w.close()


def test_events_after_the_change_are_read_too(package):
    """A server that stopped at an edit waits on the watch's fd for its last children: the
    events after the first change (an editor's close after its write, the rest of a
    checkout) are read and dropped, so the fd is not left readable (a busy loop)."""
    import select
    w = _watch(package)
    try:
        (package / "cli" / "compile.py").write_text("x = 2\n")
        assert w.changed() == "cli/compile.py"
        (package / "front" / "fx.lark").write_text("start: y\n")
        os.utime(package / "__init__.py")
        assert w.changed() == "cli/compile.py"
        assert select.select([w.fileno()], [], [], 0)[0] == []
    finally:
        w.close()


def test_a_touch_of_the_package_folder_itself_is_named(package):
    w = _watch(package)
    try:
        os.utime(package)
        assert w.changed() == "(the package folder)"
    finally:
        w.close()


def test_compiled_caches_are_not_changes(package):
    w = _watch(package)
    try:
        (package / "cli" / "__pycache__" / "compile.cpython-311.pyc").write_bytes(b"pyc")
        (package / "front" / "__pycache__").mkdir()
        (package / "front" / "stale.pyc").write_bytes(b"pyc")
        assert w.changed() is None
        (package / "front" / "parse.py").write_text("")
        assert w.changed() == "front/parse.py"
    finally:
        w.close()


def test_no_watch_where_one_cannot_be_trusted(package, monkeypatch):
    monkeypatch.setattr(watch, "filesystem_of", lambda path: "nfs")
    assert SourceWatch.open(str(package)) is None
    monkeypatch.undo()
    monkeypatch.setenv("FXC_SERVER_WATCH", "0")
    assert SourceWatch.open(str(package)) is None
    monkeypatch.undo()
    # a link: its target's edits raise no event on it (the key's stat follows it)
    (package / "cli" / "linked.py").symlink_to(package / "cli" / "compile.py")
    assert SourceWatch.open(str(package)) is None


def test_every_folder_is_watched(package):
    (package / "front" / "deep" / "deeper").mkdir(parents=True)
    w = _watch(package)
    try:
        assert sorted(w.folders.values()) == ["", "cli/", "front/", "front/deep/",
                                              "front/deep/deeper/"]
        (package / "front" / "deep" / "deeper" / "x.py").write_text("")
        assert w.changed() == "front/deep/deeper/x.py"
    finally:
        w.close()


def test_filesystem_of_takes_the_longest_mount_point():
    assert watch.filesystem_of("/proc/self") == "proc"
    assert watch.filesystem_of("/") is not None
    assert watch._unescaped(r"/mnt/a\040b\134c") == "/mnt/a b\\c"
