"""fxc/cache.py and the cache in ``fxc compile``: hits, misses on every input that matters,
corrupt and torn entries rebuilt, concurrent writers, writers killed with SIGKILL."""
from __future__ import annotations

import multiprocessing
import os
import pathlib
import signal

import pytest

from fxc import cache as C
from fxc.cache import EffectCache, Entry
from fxc.cli import main

FX = """float4 Tint;
#include "lib.fxh"
float4 PS() : COLOR { return Tint * K; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
"""


def entry(n: int = 1) -> Entry:
    return Entry({"a.frag.spv": b"\x03\x02\x23\x07" + bytes(range(256)) * n,
                  "b.txt": b"text"}, {"programs": [{"technique": "T"}]})


def test_roundtrip_and_no_temp_files_left(tmp_path):
    c = EffectCache(tmp_path)
    k = C.make_key("x")
    assert c.get(k) is None
    c.put(k, entry())
    assert c.get(k) == entry()
    assert [p.name for p in c.path(k).parent.iterdir()] == [c.path(k).name]
    assert C.make_key("ab", "c") != C.make_key("a", "bc")     # parts are length-prefixed


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "empty"])
def test_torn_or_corrupt_entry_is_a_miss_and_removed(tmp_path, damage):
    c = EffectCache(tmp_path)
    k = C.make_key("x")
    c.put(k, entry())
    p = c.path(k)
    data = p.read_bytes()
    if damage == "truncate":
        p.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        p.write_bytes(data[:-10] + bytes([data[-10] ^ 1]) + data[-9:])
    elif damage == "garbage":
        p.write_bytes(b"\x80not an entry" * 10)
    else:
        p.write_bytes(b"")
    assert c.get(k) is None and not p.exists()


def _writer(root: str, n: int) -> None:
    c = EffectCache(pathlib.Path(root))
    for i in range(40):
        c.put(C.make_key("same"), entry(n))


def test_concurrent_writers_of_one_key_leave_a_whole_entry(tmp_path):
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_writer, args=(str(tmp_path), n)) for n in (1, 2, 3)]
    for p in procs:
        p.start()
    c = EffectCache(tmp_path)
    seen = 0
    while any(p.is_alive() for p in procs):
        got = c.get(C.make_key("same"))
        if got is not None:
            assert got in (entry(1), entry(2), entry(3))
            seen += 1
    for p in procs:
        p.join()
        assert p.exitcode == 0
    assert c.get(C.make_key("same")) in (entry(1), entry(2), entry(3))
    assert c.stats().temp_files == 0 and c.stats().entries == 1


def _killed_while_writing(root: str) -> None:
    import faulthandler
    faulthandler.disable()
    real_write = os.write

    def half(fd, data):
        # the entry's temp file gets half of its bytes, then the writer is killed
        real_write(fd, bytes(data[: len(data) // 2]))
        os.kill(os.getpid(), signal.SIGKILL)

    os.write = half   # type: ignore[assignment]   (fxc.sealed.write_atomic writes by os.write)
    EffectCache(pathlib.Path(root)).put(C.make_key("k"), entry())


def test_writer_killed_mid_write_leaves_no_entry_and_clean_removes_its_temp(tmp_path):
    ctx = multiprocessing.get_context("fork")
    p = ctx.Process(target=_killed_while_writing, args=(str(tmp_path),))
    p.start()
    p.join()
    assert p.exitcode == -signal.SIGKILL
    c = EffectCache(tmp_path)
    assert c.get(C.make_key("k")) is None
    st = c.stats()
    assert (st.entries, st.temp_files) == (0, 1)
    c.put(C.make_key("k"), entry())              # the next build just writes it
    assert c.get(C.make_key("k")) == entry()
    assert c.clean() == 2 and c.stats().entries == 0 and c.stats().temp_files == 0


def test_default_root(monkeypatch, tmp_path):
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path / "here"))
    assert C.default_root() == tmp_path / "here"
    monkeypatch.delenv("FXC_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert C.default_root() == tmp_path / "xdg" / "fxc"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert C.default_root() == pathlib.Path.home() / ".cache" / "fxc"


# --- in the CLI -----------------------------------------------------------------------------

@pytest.fixture
def proj(tmp_path):
    (tmp_path / "lib.fxh").write_text("static const float K = 0.5;\n")
    (tmp_path / "e.fx").write_text(FX)
    return tmp_path


def compile_(proj, *extra):
    return main(["compile", str(proj / "e.fx"), "-T", "spirv", "-o", str(proj / "out"), "-q",
                 "--cache-dir", str(proj / "cache"), *extra])


def test_cli_hit_miss_and_invalidation(proj, monkeypatch):
    import fxc.build.job as J
    cold = []
    real = J._compile
    monkeypatch.setattr(J, "_compile", lambda *a: cold.append(1) or real(*a))
    assert compile_(proj) == 0 and len(cold) == 1
    first = (proj / "out" / "T.P.frag.spv").read_bytes()
    (proj / "out" / "T.P.frag.spv").unlink()
    assert compile_(proj) == 0 and len(cold) == 1                  # hit: outputs rewritten
    assert (proj / "out" / "T.P.frag.spv").read_bytes() == first
    (proj / "lib.fxh").write_text("static const float K = 0.25;\n")   # an include changed
    assert compile_(proj) == 0 and len(cold) == 2
    assert compile_(proj, "-DX=1") == 0 and len(cold) == 3           # a define
    assert compile_(proj, "--no-cache") == 0 and len(cold) == 4
    # the same effect text elsewhere, typed another way: content-addressed, a hit
    other = proj / "sub"
    other.mkdir()
    (other / "e.fx").write_text(FX)
    (other / "lib.fxh").write_text("static const float K = 0.25;\n")
    monkeypatch.chdir(other)
    assert main(["compile", "./e.fx", "-T", "spirv", "-o", "o", "-q",
                 "--cache-dir", str(proj / "cache")]) == 0 and len(cold) == 4
    assert (other / "o" / "T.P.frag.spv").read_bytes() == \
        (proj / "out" / "T.P.frag.spv").read_bytes()


def test_cli_corrupt_entry_is_rebuilt(proj):
    assert compile_(proj) == 0
    c = EffectCache(proj / "cache")
    [p] = [pathlib.Path(e.path) for e in c._walk() if e.name.endswith(C.SUFFIX)]
    good = p.read_bytes()
    p.write_bytes(good[:-7])                                        # torn
    (proj / "out" / "T.P.frag.spv").unlink()
    assert compile_(proj) == 0
    assert p.read_bytes() == good                                   # rebuilt, same bytes
    assert (proj / "out" / "T.P.frag.spv").exists()


def test_cache_command_stats_and_clean(proj, capsys):
    assert compile_(proj) == 0
    capsys.readouterr()
    assert main(["cache", "stats", "--cache-dir", str(proj / "cache")]) == 0
    out = capsys.readouterr().out
    assert "entries:      1" in out and "direct mode:  1 record" in out
    assert str(proj / "cache") in out
    assert main(["cache", "clean", "--cache-dir", str(proj / "cache")]) == 0
    assert "removed 2 files" in capsys.readouterr().out        # the entry and its record
    assert EffectCache(proj / "cache").stats().entries == 0


def test_warnings_are_replayed_from_the_cache_at_the_current_paths(proj, capsys,
                                                                  monkeypatch):
    import fxc.build.job as J
    (proj / "lib.fxh").write_text("static const float K = 0.5;\nfloat4 Unused(float4 v) "
                                  "{ float3 t = v; return t.xyzz; }\n")
    (proj / "e.fx").write_text(FX + "#warning look\n")
    assert compile_(proj) == 0
    cold = capsys.readouterr().err
    assert "warning[W0101]" in cold
    cold_runs = []
    real = J._compile
    monkeypatch.setattr(J, "_compile", lambda *a: cold_runs.append(1) or real(*a))
    monkeypatch.chdir(proj)
    assert main(["compile", "./e.fx", "-T", "spirv", "-o", "out", "-q",
                 "--cache-dir", str(proj / "cache")]) == 0
    hit = capsys.readouterr().err
    assert not cold_runs and EffectCache(proj / "cache").stats().entries == 1
    # the same warnings as a cold compile typed this way gives (its paths, not the first's)
    assert "./e.fx:5:2: warning[W0101]" in hit and str(proj) not in hit
    assert main(["compile", "./e.fx", "-T", "spirv", "-o", "out", "-q", "--no-cache"]) == 0
    assert capsys.readouterr().err == hit


def _keys(c: EffectCache) -> set[str]:
    return {e.name.split(".")[0] for e in c._walk() if e.name.endswith(C.SUFFIX)}


def test_a_full_cache_loses_its_least_recently_used_entries(tmp_path, monkeypatch):
    """Past $FXC_CACHE_MAX_SIZE a write trims the cache to 90 % of it, the entries used
    longest ago first (a hit marks its entry used); without a bound every fxc upgrade's
    entries stayed for ever."""
    c = EffectCache(tmp_path)
    keys = [C.make_key(str(i)) for i in range(10)]
    size = len(C._encode(entry()))
    monkeypatch.setenv(C.MAX_SIZE_ENV, str(10 * size))       # all 10 fit: nothing goes
    for i, k in enumerate(keys):
        c.put(k, entry())
        os.utime(c._file(k), (1000 + i, 1000 + i))           # written in this order
        (tmp_path / C.TRIMMED).unlink(missing_ok=True)       # let every write trim
    assert _keys(c) == set(keys)
    assert c.get(keys[0]) is not None                        # the oldest, used again now
    monkeypatch.setenv(C.MAX_SIZE_ENV, str(6 * size))
    extra = C.make_key("extra")
    c.put(extra, entry())
    # 11 entries over 6: trimmed to 90 % (5 entries), the least recently used going first
    assert _keys(c) == {keys[0], keys[8], keys[9], extra, keys[7]}
    assert c.stats().bytes <= 0.9 * 6 * size


def test_a_cache_is_trimmed_at_most_once_an_hour_and_never_without_a_bound(tmp_path,
                                                                            monkeypatch):
    c = EffectCache(tmp_path)
    size = len(C._encode(entry()))
    monkeypatch.setenv(C.MAX_SIZE_ENV, str(2 * size))
    for i in range(4):
        c.put(C.make_key(f"a{i}"), entry())
    # the first write trimmed (nothing to remove then) and stamped: no trim within the hour
    assert len(_keys(c)) == 4
    old = (tmp_path / C.TRIMMED).stat().st_mtime - C.TRIM_EVERY_S - 1
    os.utime(tmp_path / C.TRIMMED, (old, old))
    newest = C.make_key("c")
    for k in _keys(c):                       # every older entry used "now", as the new one
        os.utime(c._file(k), (old, old))
    c.put(newest, entry())
    os.utime(c._file(newest), (old, old))    # (a coarse clock: the same mtime as theirs)
    assert _keys(c) == {newest}              # 5 entries over 2: 90 % of 2 holds one, the new
    for i in range(3):                       # the stamp is fresh again: no trim
        c.put(C.make_key(f"e{i}"), entry())
    assert len(_keys(c)) == 4
    # a stamp from the future (a clock that was ahead) is stale too
    future = (tmp_path / C.TRIMMED).stat().st_mtime + 2 * C.TRIM_EVERY_S
    os.utime(tmp_path / C.TRIMMED, (future, future))
    c.put(C.make_key("f"), entry())
    assert _keys(c) == {C.make_key("f")}
    monkeypatch.setenv(C.MAX_SIZE_ENV, "0")  # no bound
    (tmp_path / C.TRIMMED).unlink()
    for i in range(4):
        c.put(C.make_key(f"d{i}"), entry())
    assert len(_keys(c)) == 5


@pytest.mark.parametrize("text, limit", [("500M", 500 << 20), ("2GiB", 2 << 30), ("1024", 1024),
                                         ("1.5G", 3 << 29), ("0", 0)])
def test_the_bound_is_read_in_the_usual_units(monkeypatch, text, limit):
    monkeypatch.setenv(C.MAX_SIZE_ENV, text)
    assert C.max_size() == (limit, None)


@pytest.mark.parametrize("text", ["abc", "-3", "inf", "nan", "G", "0.5"])
def test_a_bound_that_is_not_a_size_is_the_default_and_stats_say_so(tmp_path, monkeypatch,
                                                                    capsys, text):
    monkeypatch.setenv(C.MAX_SIZE_ENV, text)
    assert C.max_size()[0] == C.DEFAULT_MAX_SIZE
    assert main(["cache", "stats", "--cache-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"limit:        {C.DEFAULT_MAX_SIZE} bytes" in out
    assert f"{C.MAX_SIZE_ENV}={text!r} is not a size" in out
