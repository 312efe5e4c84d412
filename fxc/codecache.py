"""A compiled-code cache for the ``fxc`` command: the methods ``dataclasses`` generates, and the
programs of the regular expressions fxc's modules compile as they are imported (``regex``).

Input:  ``install()`` (fxc/cli/__init__.py calls it before importing any module that declares a
        dataclass; it takes effect when ``dataclasses`` is imported, so a cache hit, which
        needs none, imports no ``dataclasses`` and reads no file), ``regex(pattern, flags)``
        (a module's ``re.compile`` of its own fixed patterns) and ``save()`` (at the end of a
        command).
Output: ``dataclasses`` builds each class's ``__init__``, ``__repr__``, ``__eq__``, ... by
        ``exec`` of generated source, and compiling that source was a quarter of a small
        compile's instructions (callgrind: 860 M -> 642 M for samples/squarewave.fx to
        glsl330, ~190 classes). Installed, that ``exec`` runs a code object compiled once and
        kept in ``user_cache_dir()/dataclass-code-<format>-<python>.marshal``, and ``regex``
        hands a kept program to ``_sre.compile`` (see ``regex`` for why and how it is the
        same pattern).
Invariants:
- The same behaviour: a code object is looked up by the exact source text ``dataclasses``
  generated and compiled the way its ``exec`` compiles it (filename ``<string>``, no inherited
  ``__future__`` flags); the class gets the same methods, bound to the same globals.
- Loaded by module, when needed: the file holds one marshalled chunk per module that declares
  dataclasses or compiles patterns (``dataclasses`` runs its ``exec`` with the module's
  globals, so ``__name__`` names it; ``regex`` reads its caller's), and a chunk is read,
  checked and unmarshalled only when that module builds its first class or pattern
  (fxc.sealed's parts: the file stays open for it). A compile, which imports a third of
  the modules that have chunks (~0.4 of ~1.1 MB), reads those only.
- Stale code drops out: a module that had to compile something in this process keeps only
  what it used (its classes are built when it is imported, so that is its current set);
  chunks of modules this process did not import are written back untouched.
- A chunk is used only when it is whole and ours: sealed parts (fxc/sealed.py) under a
  magic line naming the Python build, one part a module (its marshalled ``{source: code}``),
  each with its own check; a foreign file or a torn or corrupt index is ignored, a torn or
  corrupt chunk is compiled anew (and the file replaced at the next save), never executed.
- Writes are atomic (fxc.sealed.write_atomic), best effort (a read-only folder only costs
  the next process the compiles), and only when something was compiled.
- Only ``dataclasses``'s own ``exec`` is redirected, and only in a process that installed it
  (the ``fxc`` command, not ``import fxc``). Without the file nothing changes but the time.
- In that process ``dataclasses``'s own ``inspect`` is imported when it first reads it
  (``_LaterInspect``), not with ``dataclasses``: the same module then, so the same
  behaviour; other modules' ``import inspect`` is untouched.

Also here: ``user_cache_dir`` (re-exported by fxc.source), needed before any other fxc module.
"""
from __future__ import annotations

import builtins
import os
import sys

from fxc.sealed import Parts, open_parts, seal_parts, write_atomic

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    import re
    from typing import Any

_chunks: dict[str, bytes] = {}     # module -> its marshalled {source: code} handed in (tests)
_file: Parts | None = None         # the cache file, open: chunks read from it when used
_cache: dict[str, Any] = {}        # source text -> code object (loaded, then compiled ones)
_module_of: dict[str, str] = {}    # source text -> the module whose class it built
_loaded: set[str] = set()          # modules whose chunk was looked at
_dirty: set[str] = set()           # modules that compiled something in this process
_used: set[str] = set()
_new = 0                           # compiled since the last save
compiled = 0                       # compiled in this process (what the tests count)
_installed = False
_file_read = False


def user_cache_dir() -> str:
    """Where fxc keeps what it can rebuild (the compile cache, the parser's table, this
    module's code): ``$FXC_CACHE_DIR``, else the platform's user cache folder
    (``$XDG_CACHE_HOME/fxc``, ``~/.cache/fxc``; ``%LOCALAPPDATA%\\fxc\\cache`` on Windows,
    ``~/Library/Caches/fxc`` on macOS). Only a path: nothing is created here."""
    env = os.environ.get("FXC_CACHE_DIR")
    if env:
        return env
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or os.path.expanduser("~\\AppData\\Local")
        return os.path.join(base, "fxc", "cache")
    if sys.platform == "darwin":
        return os.path.join(os.path.expanduser("~"), "Library", "Caches", "fxc")
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = xdg if xdg and os.path.isabs(xdg) else os.path.expanduser("~/.cache")
    return os.path.join(base, "fxc")


def _magic() -> bytes:
    # Code objects are only valid for the interpreter build that marshalled them; -2: the
    # payload is chunked by module; -3: BLAKE2b checksum; -4: regex programs, CRC-32 check;
    # -5: sealed parts, each chunk checked when it is read.
    return f"fxc-dataclass-code-5 {sys.implementation.cache_tag} {sys.version}\n".encode()


def cache_path() -> str:
    # The format in the name too: fxc trees of other formats sharing the cache folder each
    # keep their own file instead of replacing each other's at every save.
    tag = sys.implementation.cache_tag or "python"
    return os.path.join(user_cache_dir(), f"dataclass-code-5-{tag}.marshal")


def _open() -> Parts | None:
    """The cache file, open for its chunks (None: missing, foreign, or its index damaged)."""
    return open_parts(cache_path(), _magic())


def _load() -> dict[str, bytes]:
    """Every whole chunk of the file by module; {} for a missing or foreign file (what a
    process that read them all would have: the tests look at the file through this)."""
    parts = _open()
    if parts is None:
        return {}
    try:
        return {m: blob for m in parts.names() if (blob := parts.get(m)) is not None}
    finally:
        parts.close()


_CODE = type((lambda: None).__code__)   # types.CodeType, without importing types


def _chunk(blob: bytes) -> dict[str, Any]:
    """One module's {source: code} and {regex key: program} (``regex``); {} if it does not
    unmarshal to that (the file's checksum was right, so only a file written by another fxc
    could do this)."""
    return _str_keyed(blob, (_CODE, tuple))


def _str_keyed(blob: bytes, value_types: tuple[type, ...]) -> dict[str, Any]:
    """The marshalled dict in ``blob``, its str keys with values of exactly one of
    ``value_types``; {} if ``blob`` is not a marshalled dict."""
    import marshal
    try:
        data = marshal.loads(blob)
    except (EOFError, ValueError, TypeError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: v for k, v in data.items() if isinstance(k, str) and type(v) in value_types}


def _load_module(module: str) -> None:
    _loaded.add(module)
    blob = _chunks.pop(module, None)
    if blob is None and _file is not None:
        blob = _file.get(module)
    if blob is None:
        return
    for source, code in _chunk(blob).items():
        _cache.setdefault(source, code)
        _module_of.setdefault(source, module)


def _exec(source: Any, globals: Any = None, locals: Any = None) -> None:
    """``exec`` as ``dataclasses`` calls it, with the compile looked up first."""
    global compiled
    if type(source) is not str:
        return builtins.exec(source, globals, locals)
    module = globals.get("__name__", "") if type(globals) is dict else ""
    if type(module) is not str:
        module = ""
    if module not in _loaded:
        _load_module(module)
    code = _cache.get(source)
    if type(code) is not _CODE:       # (a regex key never reaches here: see _REGEX)
        code = compile(source, "<string>", "exec", dont_inherit=True)
        _keep(source, code, module)
        compiled += 1
    _used_by(source, module)
    return builtins.exec(code, globals, locals)


def _keep(key: str, value: Any, module: str) -> None:
    """A new entry of ``module``'s chunk (written out by ``save``)."""
    global _new
    _cache[key] = value
    _dirty.add(module)
    _new += 1


def _used_by(key: str, module: str) -> None:
    """``key`` was read by ``module`` in this process: of a module that made something new,
    ``save`` keeps only such keys (the others are older versions)."""
    _module_of.setdefault(key, module)
    _used.add(key)


def _read_file() -> None:
    """The file opened, once per process: when the first class is about to be built or the
    first pattern compiled (a cache hit, which does neither, never opens it)."""
    global _file_read, _file
    if not _file_read:
        _file_read = True
        _file = _open()


def _patch(dataclasses: Any) -> None:
    """Point ``dataclasses``'s ``exec`` at ``_exec``."""
    _read_file()
    setattr(dataclasses, "exec", _exec)


# A regex entry's key in the cache: never the start of a ``dataclasses`` source text.
_REGEX = "\0regex "
# Flags whose compiled program ``regex`` keeps: those that only shape it (not DEBUG, which
# prints, nor the deprecated TEMPLATE).
_PROGRAM_FLAGS = 2 | 4 | 8 | 16 | 32 | 64 | 256     # re.I L M S U X A, without importing re
programs = 0                       # regex programs compiled in this process (the tests count)


def regex(pattern: str, flags: int = 0) -> re.Pattern[str]:
    """``re.compile(pattern, flags)``, for the patterns fxc's modules compile as they are
    imported: in the ``fxc`` command (``install``) its program comes from the cache file
    when it is there. ``re`` parses and compiles a pattern in Python, and the compile path's
    ~30 patterns were ~27 M instructions of a cold compile's imports (callgrind); the cached
    program is handed to ``_sre.compile``, the C constructor that ``re`` itself ends with.

    The same pattern object: a program is kept only if the one rebuilt from it compares
    equal to ``re.compile``'s (pattern, flags, code) with the same groups; ``_sre`` checks a
    program it is given (a bad one raises, and is compiled anew). Kept by the module that
    calls this (its chunk, as its dataclasses' code). Without ``install``, for other
    flags or for bytes this is ``re.compile``. fxc's own patterns warn about nothing, which
    a program from the cache would not repeat."""
    global programs
    import re
    if not _installed or type(pattern) is not str or int(flags) & ~_PROGRAM_FLAGS:
        return re.compile(pattern, flags)
    flags = int(flags)
    module = sys._getframe(1).f_globals.get("__name__", "")
    _read_file()
    if module not in _loaded:
        _load_module(module)
    key = f"{_REGEX}{flags} {pattern}"
    program = _cache.get(key)
    compiled = None
    if type(program) is tuple:
        import _sre
        try:
            compiled = _sre.compile(pattern, *program)
        except (TypeError, ValueError, RuntimeError, OverflowError):
            compiled = None
    if compiled is None:
        compiled = re.compile(pattern, flags)
        program = _program(pattern, flags, compiled)
        if program is None:
            return compiled
        _keep(key, program, module)
        programs += 1
    _used_by(key, module)
    return compiled


def _program(pattern: str, flags: int, compiled: re.Pattern[str]) -> tuple[Any, ...] | None:
    """What ``re``'s compiler hands ``_sre.compile`` for ``pattern`` after the pattern itself
    (re/_compiler.py's ``compile``), or None unless it rebuilds ``compiled`` exactly (another
    Python whose ``re`` works otherwise)."""
    try:
        import _sre
        from re import _compiler, _parser     # type: ignore[attr-defined]
        parsed = _parser.parse(pattern, flags)
        code = _compiler._code(parsed, flags)
        groupindex = {str(name): int(i) for name, i in parsed.state.groupdict.items()}
        indexgroup: list[str | None] = [None] * parsed.state.groups
        for name, i in groupindex.items():
            indexgroup[i] = name
        # plain ints: the opcodes are an int subclass, which marshal does not write
        program = (int(flags | parsed.state.flags), [int(c) for c in code],
                   int(parsed.state.groups - 1), groupindex, tuple(indexgroup))
        again = _sre.compile(pattern, *program)
    except Exception:       # noqa: BLE001 (internals of another Python: just not kept)
        return None
    if again != compiled or again.groups != compiled.groups \
            or dict(again.groupindex) != dict(compiled.groupindex):
        return None
    return program


class _LaterInspect(type(sys)):  # type: ignore[misc]
    """``dataclasses``'s own ``inspect``: the real module, imported at the first attribute
    read. ``dataclasses`` (3.11) reads it only to invent a docstring for a class without one
    (``inspect.signature``), which no class on fxc's compile path lacks
    (tests/test_dataclass_startup.py); importing it at once took ``ast``, ``dis``,
    ``tokenize``, ``linecache``... with it, ~30 M instructions of a cold compile's ~300 M
    of imports (callgrind)."""

    def __getattr__(self, attr: str) -> Any:
        # Only for names not (yet) in this module's namespace: after the import, all are.
        __import__("inspect")
        real = sys.modules["inspect"]
        self.__dict__.update({k: v for k, v in vars(real).items()
                              if k not in ("__name__", "__spec__", "__loader__")})
        return getattr(real, attr)


class _Loader:
    """``dataclasses``'s own loader, patching the module once it has run (then put back)."""

    def __init__(self, loader: Any) -> None:
        self.loader = loader

    def create_module(self, spec: Any) -> Any:
        return self.loader.create_module(spec)

    def exec_module(self, module: Any) -> None:
        # Its ``import inspect`` binds a _LaterInspect, which is in sys.modules only while
        # ``dataclasses`` runs: any other importer of ``inspect`` gets the real module.
        later = None
        if "inspect" not in sys.modules:
            later = sys.modules["inspect"] = _LaterInspect("inspect")
        try:
            self.loader.exec_module(module)
        finally:
            if later is not None and sys.modules.get("inspect") is later:
                del sys.modules["inspect"]
            module.__loader__ = self.loader
            if getattr(module, "__spec__", None) is not None:
                module.__spec__.loader = self.loader
        _patch(module)


class _Finder:
    """First on ``sys.meta_path`` until ``dataclasses`` is imported: its spec, found by the
    finders after this one, with ``_Loader`` around its loader. So ``install`` costs a process
    that never imports ``dataclasses`` (a cache hit) nothing, and any module that does import
    it later gets the cached code, whichever fxc module that is."""

    @staticmethod
    def find_spec(name: str, path: Any = None, target: Any = None) -> Any:
        if name != "dataclasses":
            return None
        _unhook()
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            spec = find(name, path, target) if find is not None else None
            if spec is not None:
                if spec.loader is not None and hasattr(spec.loader, "exec_module"):
                    spec.loader = _Loader(spec.loader)
                return spec
        return None


def _unhook() -> None:
    try:
        sys.meta_path.remove(_Finder)   # type: ignore[arg-type]
    except ValueError:
        pass


def install() -> None:
    """Point ``dataclasses``'s ``exec`` at the cache (once per process): now if it is imported
    already, else when it is (``_Finder``), so a process that needs no dataclass imports
    neither ``dataclasses`` nor ``inspect`` nor reads the file."""
    global _installed
    if _installed:
        return
    _installed = True
    dataclasses = sys.modules.get("dataclasses")
    if dataclasses is not None:
        _patch(dataclasses)
    else:
        sys.meta_path.insert(0, _Finder)   # type: ignore[arg-type]


def save() -> None:
    """Write the cache if this process compiled anything new (best effort, atomic)."""
    global _new
    if not _new:
        return
    import marshal
    by_module: dict[str, dict[str, Any]] = {m: {} for m in _loaded}
    for source, code in _cache.items():
        module = _module_of.get(source, "")
        if module in _dirty and source not in _used:
            continue                    # an older version of a class this process rebuilt
        by_module.setdefault(module, {})[source] = code
    chunks = dict(_chunks)              # modules this process did not import: as they were
    if _file is not None:
        for m in _file.names():
            if m not in _loaded and m not in chunks:
                blob = _file.get(m)
                if blob is not None:
                    chunks[m] = blob
    chunks.update({m: marshal.dumps(d) for m, d in by_module.items() if d})
    try:
        write_atomic(cache_path(), seal_parts(_magic(), chunks))
    except OSError:
        return
    _new = 0
    _dirty.clear()
