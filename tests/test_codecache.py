"""fxc/codecache.py: dataclasses' generated methods compiled once and kept in the user cache
folder. Classes built from the cache behave as those built without it; a torn, corrupt or
foreign file is never executed; a second ``fxc`` process compiles nothing new."""
from __future__ import annotations

import dataclasses
import json
import marshal
import os
import re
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


def _new_process(monkeypatch, chunks=None) -> None:
    """The module's state as a new process has it: ``chunks`` None, one that opens the cache
    file and reads the chunks of what it imports from it (``_read_file``, as a real process);
    else one that was handed ``chunks`` (module -> marshalled chunk) instead of a file."""
    monkeypatch.setattr(C, "_chunks", dict(chunks or {}))
    monkeypatch.setattr(C, "_file", None)
    if chunks is None:
        monkeypatch.setattr(C, "_file_read", False)
        C._read_file()                  # what install's _patch does before the first class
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
    _new_process(monkeypatch)              # a new process: all from the file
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
    _new_process(monkeypatch)
    Q = _declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")
    assert "fxc_t_b" not in C._loaded and C._file is not None
    assert "fxc_t_b" in C._file.names()
    assert C._new > 0 and repr(Q(1)) == "Q(x=1, z='k')"
    C.save()
    second = C._load()
    assert second["fxc_t_b"] == first["fxc_t_b"]       # written back untouched
    a = C._chunk(second["fxc_t_a"])
    assert a and all("z" in src for src in a if "__init__" in src)  # the old __init__ is gone
    assert len(a) == len([s for s in C._used if C._module_of[s] == "fxc_t_a"])
    # A third process: module a's class comes from its chunk, nothing compiled.
    _new_process(monkeypatch)
    before = C.compiled
    assert repr(_declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")(2)) == \
        "Q(x=2, z='k')"
    assert C.compiled == before and C._loaded == {"fxc_t_a"}


def test_a_process_reads_only_the_chunks_of_its_modules(cache, monkeypatch):
    """The file is opened, not read: a chunk is read (and checked) when its module builds a
    class; a save writes the chunks it did not read back as they were, read then."""
    _declare_in(monkeypatch, "fxc_t_a", "    x: int\n")
    _declare_in(monkeypatch, "fxc_t_b", "    y: float\n")
    C.save()
    first = C._load()
    _new_process(monkeypatch, {})
    monkeypatch.setattr(C, "_file_read", False)
    C._read_file()
    assert C._file is not None
    read: list[str] = []
    get = C._file.get
    monkeypatch.setattr(C._file, "get", lambda m: read.append(m) or get(m))
    before = C.compiled
    _declare_in(monkeypatch, "fxc_t_a", "    x: int\n")
    assert read == ["fxc_t_a"] and C.compiled == before        # from the file, b not read
    _declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")  # a new class
    C.save()
    assert C._load()["fxc_t_b"] == first["fxc_t_b"]             # written back untouched
    # A chunk whose bytes are damaged is compiled anew, the others still come from the file.
    path = C.cache_path()
    parts = C._open()
    assert parts is not None
    offset, length, _check = parts._index["fxc_t_b"]
    at = parts._base + offset + length // 2                     # inside b's chunk
    parts.close()
    whole = bytearray(open(path, "rb").read())
    whole[at] ^= 0x01
    open(path, "wb").write(bytes(whole))
    assert set(C._load()) == {"fxc_t_a"}
    _new_process(monkeypatch, {})
    monkeypatch.setattr(C, "_file_read", False)
    C._read_file()
    before = C.compiled
    _declare_in(monkeypatch, "fxc_t_a", "    x: int\n    z: str = 'k'\n")
    assert C.compiled == before
    assert repr(_declare_in(monkeypatch, "fxc_t_b", "    y: float\n")(1.5)) == "Q(y=1.5)"
    assert C.compiled > before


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
          "print(json.dumps({'rc': rc, 'compiled': codecache.compiled, 'used': len(["
          "k for k in codecache._used if not k.startswith(codecache._REGEX)])}))\n")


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
    return os.path.join(str(folder), f"dataclass-code-5-{tag}.marshal")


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


def _same_pattern(got: re.Pattern[str], want: re.Pattern[str]) -> bool:
    """Equal as ``re`` compares patterns (pattern, flags, program), with the same groups."""
    return got == want and got.groups == want.groups and \
        dict(got.groupindex) == dict(want.groupindex)


_PATTERNS = ((r"[ \t]*(?P<word>[A-Za-z_]\w*)|(?P<num>\d+)", 0), (r"asm\s*\{[^}]*\}", re.I),
             (r"//[^\n]*|/\*.*?\*/", re.S), (r"(?x) a  b # c", 0))


def _regexes_in(monkeypatch, module: str) -> list[re.Pattern[str]]:
    """Each of _PATTERNS through ``regex``, called from the top of a module named ``module``."""
    mod = types.ModuleType(module)
    monkeypatch.setitem(sys.modules, module, mod)
    mod.__dict__.update(regex=C.regex, PATTERNS=_PATTERNS)
    exec("got = [regex(p, f) for p, f in PATTERNS]", mod.__dict__)
    return list(mod.got)


def test_regex_programs_from_the_cache_are_the_patterns_re_compiles(cache, monkeypatch):
    monkeypatch.setattr(C, "_installed", True)
    monkeypatch.setattr(C, "_file_read", True)
    monkeypatch.setattr(C, "programs", 0)
    want = [re.compile(p, f) for p, f in _PATTERNS]
    first = _regexes_in(monkeypatch, "fxc_t_re")
    assert C.programs == len(_PATTERNS)
    C.save()
    assert set(C._load()) == {"fxc_t_re"}             # its chunk, by the calling module
    _new_process(monkeypatch)               # a new process: all from the file
    again = _regexes_in(monkeypatch, "fxc_t_re")
    assert C.programs == len(_PATTERNS) and C._new == 0   # none compiled again
    for got, ref in zip(first + again, want + want):
        assert _same_pattern(got, ref), got
    assert again[0].match("  fx").group("word") == "fx"
    # A program that is not ``re``'s (an edited file, another Python): compiled anew.
    chunk = C._chunk(C._load()["fxc_t_re"])
    key = next(k for k in chunk if k.endswith(" " + _PATTERNS[1][0]))
    flags, code, *rest = chunk[key]
    for bad in ((flags, [99999] + code, *rest), (flags, code), ("x",)):
        _new_process(monkeypatch, {"fxc_t_re": marshal.dumps({**chunk, key: bad})})
        assert _same_pattern(_regexes_in(monkeypatch, "fxc_t_re")[1], want[1])
    # Not installed (``import fxc`` in a host process), DEBUG, or bytes: re.compile itself.
    monkeypatch.setattr(C, "_installed", False)
    _new_process(monkeypatch, {})
    assert _same_pattern(_regexes_in(monkeypatch, "fxc_t_re")[0], want[0]) and not C._cache
    monkeypatch.setattr(C, "_installed", True)
    assert C.regex(rb"\d+") == re.compile(rb"\d+") and not C._cache  # type: ignore[arg-type]


# The compile path's modules imported by a process that installed the cache: every
# module-level pattern of fxc's, against re.compile of its text and flags.
_MODULE_PATTERNS = """\
import json, re, sys
from fxc import codecache
codecache.install()
import fxc.cli.batch, fxc.api, fxc.front.parse, fxc.sema.check, fxc.back.glsl.program
import fxc.effect.build, fxc.back.targets, fxc.build.writer, fxc.build.job, fxc.front.syntax_errors
seen = wrong = 0
for name, mod in sorted(sys.modules.items()):
    if name.startswith("fxc.") and getattr(mod, "regex", None) is codecache.regex:
        for value in vars(mod).values():
            if isinstance(value, re.Pattern):
                seen += 1
                want = re.compile(value.pattern, value.flags)
                wrong += not (value == want and value.groups == want.groups
                              and value.groupindex == want.groupindex)
codecache.save()
print(json.dumps({"seen": seen, "wrong": wrong, "programs": codecache.programs}))
"""


def test_the_compile_paths_patterns_from_the_cache_are_re_s(tmp_path):
    def run() -> dict[str, int]:
        r = subprocess.run([sys.executable, "-c", _MODULE_PATTERNS], capture_output=True,
                           text=True, timeout=120,
                           env=dict(os.environ, FXC_CACHE_DIR=str(tmp_path)))
        assert r.returncode == 0, r.stderr
        out: dict[str, int] = json.loads(r.stdout)
        return out

    first, second = run(), run()
    assert first["seen"] >= 30 and first["programs"] == first["seen"]
    assert second["seen"] == first["seen"] and second["programs"] == 0   # all from the file
    assert first["wrong"] == second["wrong"] == 0
