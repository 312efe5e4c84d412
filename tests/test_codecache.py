"""fxc/codecache.py: dataclasses' generated methods compiled once and kept in the user cache
folder. Classes built from the cache behave as those built without it; a torn, corrupt or
foreign file is never executed; a second ``fxc`` process compiles nothing new."""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import types

import pytest

from fxc import codecache as C


@pytest.fixture
def cache(monkeypatch, tmp_path):
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path))
    _new_process(monkeypatch, {})
    monkeypatch.setattr(C, "_new", 0)
    monkeypatch.setattr(dataclasses, "exec", C._exec, raising=False)
    yield tmp_path


def _new_process(monkeypatch, chunks) -> None:
    """The module's state as a new process that installed ``chunks`` (the file's) has it."""
    monkeypatch.setattr(C, "_chunks", dict(chunks))
    for name, empty in (("_cache", {}), ("_module_of", {}), ("_loaded", set()),
                        ("_dirty", set()), ("_used", set())):
        monkeypatch.setattr(C, name, empty)


def _entries() -> int:
    """How many code objects the file holds, over all its chunks."""
    return sum(len(C._chunk(b)) for b in C._load().values())


def _declare_in(monkeypatch, module: str, fields: str) -> type:
    """A dataclass declared at the top of a module named ``module``."""
    mod = types.ModuleType(module)
    monkeypatch.setitem(sys.modules, module, mod)
    exec(f"import dataclasses\n@dataclasses.dataclass\nclass Q:\n{fields}", mod.__dict__)
    return mod.Q


def _declare() -> type:
    @dataclasses.dataclass(frozen=True, slots=True)
    class P:
        x: int
        tags: tuple[str, ...] = ()
        seen: list[int] = dataclasses.field(default_factory=list, compare=False, repr=False)
    return P


def _behaviour(P: type) -> list[object]:
    a, b = P(1, ("t",)), P(1, ("t",), [5])
    try:
        a.x = 2                                       # type: ignore[misc]
        frozen = False
    except dataclasses.FrozenInstanceError:
        frozen = True
    return [repr(a), a == b, hash(a) == hash(b), a == P(2), frozen, a.seen, b.seen,
            P.__match_args__, [f.name for f in dataclasses.fields(P)],
            dataclasses.replace(a, x=7).x, P.__slots__]


def test_classes_from_the_cache_behave_and_compile_as_without_it(cache, monkeypatch):
    plain = _declare()
    with monkeypatch.context() as m:
        m.delattr(dataclasses, "exec")                 # the real builtin exec
        reference = _declare()
    assert C._new > 0 and C._used
    C.save()
    assert C._new == 0 and C.cache_path().startswith(str(cache))
    _new_process(monkeypatch, C._load())              # a new process: all from the file
    assert _entries() > 0
    cached = _declare()
    assert C._new == 0                                 # nothing compiled again
    assert _behaviour(cached) == _behaviour(reference) == _behaviour(plain)
    for name in ("__init__", "__eq__", "__hash__", "__setattr__", "__delattr__"):
        got, want = getattr(cached, name).__code__, getattr(reference, name).__code__
        assert (got.co_code, got.co_consts, got.co_names, got.co_filename) == \
            (want.co_code, want.co_consts, want.co_names, want.co_filename), name
    assert cached.__init__.__code__.co_filename == "<string>"


def test_torn_corrupt_or_foreign_file_is_never_used(cache):
    _declare()
    C.save()
    path = C.cache_path()
    whole = open(path, "rb").read()
    assert _entries() == len(C._cache)
    flipped = bytearray(whole)
    flipped[-40] ^= 0x01                                # one bit inside a code object
    foreign = whole.replace(b"fxc-dataclass-code", b"fxc-dataclass-cod3", 1)
    for bad in (whole[:len(whole) // 2], b"", b"\x00garbage", bytes(flipped), foreign):
        with open(path, "wb") as f:
            f.write(bad)
        assert C._load() == {}
    _declare()                                          # compiles again, then saves whole
    C._new = 1
    C.save()
    assert _entries() == len(C._cache)


def test_chunks_load_by_module_and_stale_code_drops_out(cache, monkeypatch):
    _declare_in(monkeypatch, "fxc_t_a", "    x: int\n")
    _declare_in(monkeypatch, "fxc_t_b", "    y: float\n")
    C.save()
    first = C._load()
    assert {"fxc_t_a", "fxc_t_b"} <= set(first)
    # A new process imports only module a, whose class changed: b's chunk stays unread.
    _new_process(monkeypatch, first)
    Q = _declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")
    assert "fxc_t_b" not in C._loaded and "fxc_t_b" in C._chunks
    assert C._new > 0 and repr(Q(1)) == "Q(x=1, z='k')"
    C.save()
    second = C._load()
    assert second["fxc_t_b"] == first["fxc_t_b"]       # written back untouched
    a = C._chunk(second["fxc_t_a"])
    assert a and all("z" in src for src in a if "__init__" in src)  # the old __init__ is gone
    assert len(a) == len([s for s in C._used if C._module_of[s] == "fxc_t_a"])
    # A third process: module a's class comes from its chunk, nothing compiled.
    _new_process(monkeypatch, second)
    before = C.compiled
    assert repr(_declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")(2)) == \
        "Q(x=2, z='k')"
    assert C.compiled == before and C._loaded == {"fxc_t_a"}


def test_save_is_atomic_and_best_effort(cache, monkeypatch):
    _declare()
    monkeypatch.setenv("FXC_CACHE_DIR", str(cache / "file"))
    (cache / "file").write_text("not a folder")
    C.save()                                            # no exception: the next process pays
    assert C._new > 0
    monkeypatch.setenv("FXC_CACHE_DIR", str(cache))
    C.save()
    assert C._new == 0
    assert [p.name for p in cache.iterdir() if p.name.endswith(".tmp")] == []


_PROBE = ("import json, sys\n"
          "from fxc import codecache\n"
          "from fxc.cli import main\n"
          "rc = main(sys.argv[1:])\n"
          "print(json.dumps({'rc': rc, 'compiled': codecache.compiled,"
          " 'used': len(codecache._used)}))\n")


def test_a_second_fxc_process_compiles_no_dataclass_method(tmp_path):
    env = dict(os.environ, FXC_CACHE_DIR=str(tmp_path))
    phong = os.path.join(os.path.dirname(__file__), "..", "samples", "phong.fx")

    def run() -> dict[str, int]:
        r = subprocess.run([sys.executable, "-c", _PROBE, "check", phong], env=env,
                           capture_output=True, text=True, timeout=300)
        out: dict[str, int] = json.loads(r.stdout.strip().splitlines()[-1])
        assert out["rc"] == 0, r.stderr
        return out

    first = run()
    assert first["compiled"] == first["used"] > 100       # the checker's classes, compiled
    mtime = os.stat(_path_in(tmp_path)).st_mtime_ns
    second = run()
    # (the first also built the parser table, through lark: a few classes more)
    assert second["compiled"] == 0 and second["used"] > 100
    assert os.stat(_path_in(tmp_path)).st_mtime_ns == mtime   # nothing new: not rewritten


def _path_in(folder: object) -> str:
    tag = sys.implementation.cache_tag or "python"
    return os.path.join(str(folder), f"dataclass-code-3-{tag}.marshal")


# A class without a docstring (dataclasses invents one with inspect.signature), declared in a
# fresh process with and without the cache installed.
_DOCLESS = """\
import json, sys
if sys.argv[1] == "installed":
    from fxc import codecache
    codecache.install()
import dataclasses
before = "inspect" in sys.modules
@dataclasses.dataclass
class P:
    x: int
    y: str = "a"
import inspect
print(json.dumps({"before": before, "doc": P.__doc__,
                  "same": dataclasses.inspect.signature is inspect.signature,
                  "real": type(sys.modules["inspect"]).__name__}))
"""


def test_dataclasses_imports_inspect_only_when_it_reads_it():
    def run(mode: str) -> dict[str, object]:
        r = subprocess.run([sys.executable, "-c", _DOCLESS, mode], capture_output=True,
                           text=True, timeout=60, env=dict(os.environ, FXC_CACHE_DIR=os.devnull))
        assert r.returncode == 0, r.stderr
        out: dict[str, object] = json.loads(r.stdout)
        return out

    installed, plain = run("installed"), run("plain")
    assert installed["before"] is False and plain["before"] is True
    # the invented docstring is the same, and ``import inspect`` elsewhere is the real module
    assert installed["doc"] == plain["doc"] == "P(x: int, y: str = 'a')"
    assert installed["same"] is True and installed["real"] == "module"
