"""fxc/sealed.py: the one checksummed layout of fxc's own cache files. A sealed blob gives its
payload back; a torn, flipped or foreign one gives None; the parser's table and the dataclass
code cache are both written in it (one rule, no second copy to drift)."""
from __future__ import annotations

import os
import zlib

from fxc import codecache
from fxc import sealed as S
from fxc.front import lalr as L


def test_a_sealed_blob_gives_its_payload_back():
    blob = S.seal(b"magic\n", b"payload")
    # the layout: magic, CRC-32 of the payload (zlib's, computed independently), payload
    assert blob == b"magic\n" + zlib.crc32(b"payload").to_bytes(4, "big") + b"payload"
    assert S.unseal(b"magic\n", blob) == b"payload"
    assert S.unseal(b"m\n", S.seal(b"m\n", b"")) == b""


def test_a_torn_corrupt_or_foreign_blob_is_refused():
    blob = S.seal(b"magic\n", b"some payload bytes")
    flipped = bytearray(blob)
    flipped[-3] ^= 0x01
    check_flipped = bytearray(blob)
    check_flipped[len(b"magic\n") + 2] ^= 0x80
    for bad in (blob[:-1], blob[:10], b"", bytes(flipped), bytes(check_flipped),
                b"other\n" + blob[len(b"magic\n"):], blob + b"x"):
        assert S.unseal(b"magic\n", bad) is None, bad


def test_sealed_parts_give_each_whole_part_and_never_a_damaged_one(tmp_path):
    path = tmp_path / "p.bin"
    blob = S.seal_parts(b"magic\n", {"a": b"first part", "b": b"", "c": b"third" * 100})
    path.write_bytes(blob)
    parts = S.open_parts(str(path), b"magic\n")
    assert parts is not None and parts.names() == ["a", "b", "c"]
    assert [parts.get(n) for n in ("a", "b", "c", "d")] == [b"first part", b"", b"third" * 100,
                                                           None]
    parts.close()
    flipped = bytearray(blob)
    flipped[-3] ^= 0x01                                  # inside c
    for bad, whole in ((blob[:-10], {"a", "b"}), (bytes(flipped), {"a", "b"}),
                       (blob + b"x", {"a", "b", "c"})):
        path.write_bytes(bad)
        parts = S.open_parts(str(path), b"magic\n")
        assert parts is not None
        assert {n for n in parts.names() if parts.get(n) is not None} == whole, bad[-12:]
        parts.close()
    head = bytearray(blob)
    head[len(b"magic\n") + 6] ^= 0x01                    # inside the index
    for bad in (bytes(head), blob[:12], b"", b"other\n" + blob[len(b"magic\n"):]):
        path.write_bytes(bad)
        assert S.open_parts(str(path), b"magic\n") is None
    assert S.open_parts(str(tmp_path / "missing"), b"magic\n") is None
    # the file that was opened is the one read, whatever replaces the path meanwhile
    path.write_bytes(blob)
    parts = S.open_parts(str(path), b"magic\n")
    S.write_atomic(str(path), S.seal_parts(b"magic\n", {"a": b"other"}))
    assert parts is not None and parts.get("a") == b"first part"
    parts.close()


def test_a_damaged_index_length_reads_nothing_beyond_the_file(tmp_path, monkeypatch):
    """The index length is read before its check: a flipped high bit asked os.pread for up
    to 4 GiB, a MemoryError (uncaught) at the first import of dataclasses of every fxc
    command while the file stayed. A length the file cannot hold is a damaged file."""
    path = tmp_path / "p.bin"
    blob = bytearray(S.seal_parts(b"magic\n", {"a": b"first part"}))
    at = len(b"magic\n") + S.CHECK_SIZE
    blob[at:at + 4] = (0xFFFFFF00).to_bytes(4, "big")
    path.write_bytes(bytes(blob))
    asked = []
    real = os.pread
    monkeypatch.setattr(os, "pread", lambda fd, n, off: asked.append(n) or real(fd, n, off))
    assert S.open_parts(str(path), b"magic\n") is None
    assert asked and max(asked) <= S._HEAD_READ            # the first read only, no 4 GiB one


def test_without_pread_the_file_is_read_whole_and_not_kept_open(tmp_path, monkeypatch):
    """(Windows has no os.pread) The parts come from the bytes read once, and no descriptor
    stays open: there an open file cannot be replaced, so a process holding the cache open
    kept every other from saving it."""
    path = tmp_path / "p.bin"
    path.write_bytes(S.seal_parts(b"magic\n", {"a": b"first part", "c": b"third"}))
    monkeypatch.delattr(os, "pread")
    closed = []
    real_close = os.close
    monkeypatch.setattr(os, "close", lambda fd: closed.append(fd) or real_close(fd))
    parts = S.open_parts(str(path), b"magic\n")
    assert parts is not None and parts.get("c") == b"third" and parts.get("a") == b"first part"
    assert parts._fd == -1
    S.write_atomic(str(path), S.seal_parts(b"magic\n", {"a": b"other"}))
    assert parts.get("a") == b"first part"             # the bytes read, not the new file
    parts.close()
    assert -1 not in closed


def test_write_atomic_replaces_the_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "sub" / "f.bin"
    S.write_atomic(str(path), b"one")
    S.write_atomic(str(path), b"two")
    assert path.read_bytes() == b"two"
    assert os.listdir(path.parent) == ["f.bin"]


def test_the_parser_table_and_the_code_cache_are_sealed_here(monkeypatch, tmp_path):
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(L, "_table", None)
    monkeypatch.setattr(L, "_parser", None)
    L.get_table()
    [table] = tmp_path.glob("parser-*.marshal")
    assert S.unseal(L._MAGIC, table.read_bytes()) is not None
    monkeypatch.setattr(codecache, "_new", 1)
    monkeypatch.setattr(codecache, "_chunks", {"m": b"chunk"})
    monkeypatch.setattr(codecache, "_file", None)
    for name, empty in (("_cache", {}), ("_module_of", {}), ("_loaded", set()),
                        ("_dirty", set()), ("_used", set())):
        monkeypatch.setattr(codecache, name, empty)     # as a new process that compiled nothing
    codecache.save()
    parts = S.open_parts(codecache.cache_path(), codecache._magic())
    assert parts is not None and parts.names() == ["m"] and parts.get("m") == b"chunk"
    parts.close()
    assert codecache._load() == {"m": b"chunk"}
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [table.name, os.path.basename(codecache.cache_path())])      # no temporary left


def test_write_atomic_is_the_one_atomic_write_of_outputs_and_the_cache(tmp_path, monkeypatch):
    """fxc/build/outputs.py (a compiler output: 0666 less the umask) writes through it, as the
    cache files do (0600); threads writing one file at once each get their own temporary."""
    import stat
    import threading

    from fxc.build import outputs
    old = os.umask(0o022)
    try:
        outputs.write_atomic(str(tmp_path / "o" / "x.glsl"), "text")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "o" / "x.glsl").stat().st_mode) == 0o644
    S.write_atomic(str(tmp_path / "c.bin"), b"x")
    assert stat.S_IMODE((tmp_path / "c.bin").stat().st_mode) == 0o600
    made: list[str] = []
    real = S.make_temp
    monkeypatch.setattr(S, "make_temp", lambda *a: made.append(a[1]) or real(*a))
    blobs = [bytes([i]) * 4096 for i in range(8)]
    threads = [threading.Thread(target=S.write_atomic, args=(str(tmp_path / "t.bin"), b))
               for b in blobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert (tmp_path / "t.bin").read_bytes() in blobs
    assert len(made) == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.bin", "o", "t.bin"]
    assert os.listdir(tmp_path / "o") == ["x.glsl"]


def test_write_atomic_makes_a_missing_folder_and_does_not_look_for_one_that_is_there(
        tmp_path, monkeypatch):
    made: list[str] = []
    real = os.makedirs

    def counted(name, *a, **k):  # type: ignore[no-untyped-def]
        made.append(str(name))
        return real(name, *a, **k)
    monkeypatch.setattr(os, "makedirs", counted)
    deep = tmp_path / "a" / "b" / "out.bin"
    S.write_atomic(str(deep), b"one")
    assert deep.read_bytes() == b"one" and made[0] == str(deep.parent)   # (and "a" within)
    first = list(made)
    S.write_atomic(str(deep), b"two")
    S.write_atomic(str(deep.parent / "other.bin"), b"three", mode=0o640)
    assert deep.read_bytes() == b"two" and (deep.parent / "other.bin").read_bytes() == b"three"
    assert (deep.parent / "other.bin").stat().st_mode & 0o777 == 0o640
    assert made == first                               # the folder was there: no look
    assert sorted(os.listdir(deep.parent)) == ["other.bin", "out.bin"]    # no temporary left
