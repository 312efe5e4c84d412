"""The content-addressed compile cache ``fxc compile`` uses (and ``fxc cache stats|clean``).

Input:  a key made by ``make_key`` from everything a compile's result depends on: the
        preprocessed text (so every include's content is in it, and nothing that only moved
        or was spelled differently), the defines, the target and options, the compiler's
        fingerprint and the external tools' fingerprints (path, size, mtime of glslang,
        spirv-tools, naga, spirv-cross: a tool upgrade invalidates what it made).
Output: ``Entry``: the output files (name -> bytes) and the path-free manifest of the
        programs, exactly what a cold compile with that key writes.

Invariants:
- Location: ``--cache-dir``, else ``$FXC_CACHE_DIR``, else the user cache folder
  (``$XDG_CACHE_HOME/fxc``, ``~/.cache/fxc``; ``%LOCALAPPDATA%\\fxc\\cache`` on Windows,
  ``~/Library/Caches/fxc`` on macOS).
- An entry is one file ``<root>/<k[:2]>/<k>.fxcc``: a magic line, the SHA-256 of the payload,
  then the payload (a header and the files' bytes; the header is ``marshal``'s form of plain
  data, dicts, lists, strings and numbers: unlike ``json`` it needs no ``re`` and ``enum``,
  ~25 M instructions of a cache hit's start-up). It is written to a temp file in the
  same folder and ``os.replace``d, so several builds writing the same key at once each leave a
  whole entry and a reader never sees a partial one; a writer killed (kill -9) before the
  rename leaves only a ``.tmp-*`` file, which ``clean`` removes and readers never look at.
- Every read verifies the checksum: a torn, truncated or corrupt entry (a disk that lost
  data, a hand edit) is deleted and reported as a miss, so it is rebuilt, never returned.
- Only compiles without an error are stored; their warnings are stored with them (file
  names as indices into the files read) and replayed, at the paths of the run that hits.
- No pickle: nothing in an entry can run code when read (``marshal.loads`` builds data; the
  header is checked to be a dict of the expected shape). marshal's format belongs to one
  Python version, and ``compiler_fingerprint`` names it: another Python uses its own entries.
- Direct-mode records (fxc/build/direct.py: which result a compile of these files named,
  and the include lookups to re-check) are files of the same format beside the entries,
  ``<k>.fxcd``; ``stats`` counts them apart, ``clean`` removes them too.
- A cache hit pays for little: no pathlib (``path`` makes one only when asked), no tempfile.
- Bounded: ``$FXC_CACHE_MAX_SIZE`` (``500M``, ``2G``, bytes; ``0``: no bound; default
  ``DEFAULT_MAX_SIZE``). A hit marks its file used (its mtime), and a write, at most once an
  hour a cache (the ``.trimmed`` stamp), trims it: the least recently used entries and
  records are removed until the cache holds 90 % of the bound, and temp files an hour old
  (writers that died) with them. Every fxc upgrade starts new entries (the fingerprint), so
  without this the old ones stayed for ever. Several builds may trim at once: each removal
  is one unlink, and a reader that loses its entry to one has a miss (it recompiles).
"""
from __future__ import annotations

import os
import sys

from fxc import __version__
from fxc.record import Record
from fxc.sealed import sha256  # CPython's own SHA-256, not OpenSSL's (a cache hit's cost)

TYPE_CHECKING = False
if TYPE_CHECKING:
    import pathlib
    from collections.abc import Iterable
    from typing import Any

SCHEMA = 3
MAGIC = b"FXC-CACHE 3\n"
SUFFIX = ".fxcc"
DIRECT_SUFFIX = ".fxcd"
_PACKAGE = os.path.dirname(os.path.abspath(__file__))
_FINGERPRINT: str | None = None
MAX_SIZE_ENV = "FXC_CACHE_MAX_SIZE"
DEFAULT_MAX_SIZE = 1 << 30          # 1 GiB: ~100,000 entries of a typical effect
TRIM_EVERY_S = 3600.0               # how often a cache is trimmed (by one of its writers)
TRIMMED = ".trimmed"                # the stamp of the last trim, in the cache's root
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def max_size() -> tuple[int, str | None]:
    """The cache's bound in bytes (0: none) from ``$FXC_CACHE_MAX_SIZE``, and why a value
    was not taken (None when it was, or none was given): a compile never fails for it, the
    default is used and ``fxc cache stats`` says so."""
    text = os.environ.get(MAX_SIZE_ENV, "").strip()
    if not text:
        return DEFAULT_MAX_SIZE, None
    number, unit = text.rstrip("BbiI"), ""
    if number and number[-1].upper() in _UNITS and not number[-1].isdigit():
        number, unit = number[:-1], number[-1].upper()
    try:
        value = float(number)
    except ValueError:
        value = -1.0
    if not (value == 0 or 1 <= value * _UNITS[unit] < float("inf")):
        # negative, NaN, infinite, or under a byte (0.5 would round to 0: no bound)
        return DEFAULT_MAX_SIZE, (f"{MAX_SIZE_ENV}={text!r} is not a size (500M, 2G, bytes; "
                                  f"0: no bound)")
    return int(value * _UNITS[unit]), None


def compiler_fingerprint() -> str:
    """Version + (path, size, mtime) of the compiler's sources; computed once per process,
    so editing fxc itself invalidates every entry."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        h = sha256(f"{__version__}/{SCHEMA}/{sys.implementation.cache_tag}/{sys.version}"
                   .encode())
        _hash_sources(_PACKAGE, "", h)
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


def _hash_sources(folder: str, rel: str, h: Any) -> None:
    """The sources below ``folder`` in name order, each as ``rel/name:size:mtime``. scandir,
    not os.walk + relpath: this runs on every cache hit, over ~150 files."""
    with os.scandir(folder) as it:
        entries = sorted(it, key=lambda e: e.name)
    for e in entries:
        if e.is_dir(follow_symlinks=False):
            if e.name not in ("__pycache__", "runtime"):
                _hash_sources(e.path, f"{rel}{e.name}/", h)
        elif e.name.endswith((".py", ".lark")):
            st = e.stat()
            h.update(f"{rel}{e.name}:{st.st_size}:{st.st_mtime_ns};".encode())


def tool_fingerprint(names: Iterable[str]) -> str:
    """(name, path, size, mtime) of each external tool; 'none' for a missing one. A few stat
    calls: running ``--version`` would cost more than a cache hit may take. The name
    ``libfxcglslang`` is the in-process glslang (fxc/back/tools/glslang_lib.py), found, not
    loaded: a rebuilt or upgraded library invalidates what it made, as a new glslangValidator
    does."""
    from fxc.back.tools.locate import GLSLANG_LIB, find_glslang_lib, find_tool
    parts = []
    for name in names:
        path = find_glslang_lib() if name == GLSLANG_LIB else find_tool(name)
        if path is None:
            parts.append(f"{name}=none")
            continue
        st = os.stat(path)
        parts.append(f"{name}={path}:{st.st_size}:{st.st_mtime_ns}")
    return ";".join(parts)


def make_key(*parts: str) -> str:
    h = sha256()
    for p in parts:
        b = p.encode("utf-8", "surrogateescape")
        h.update(len(b).to_bytes(8, "little") + b)      # length-prefixed: no ambiguity
    return h.hexdigest()


def default_root() -> "pathlib.Path":
    import pathlib
    from fxc.codecache import user_cache_dir
    return pathlib.Path(user_cache_dir())


# Plain records (fxc/record.py): a cache hit builds these and imports no ``dataclasses``.
class Entry(Record):
    __slots__ = ("files", "meta")
    files: dict[str, bytes]        # output name -> contents, in order
    meta: dict[str, Any]           # JSON: the programs' manifest, ...

    def __init__(self, files: dict[str, bytes], meta: dict[str, Any] | None = None) -> None:
        self.files = files
        self.meta = {} if meta is None else meta


class CacheStats(Record):
    __slots__ = ("root", "entries", "bytes", "temp_files", "direct", "limit", "limit_note")
    root: str
    entries: int
    bytes: int
    temp_files: int                # left by writers killed before their rename
    direct: int                    # direct-mode records (their bytes are in ``bytes``)
    limit: int                     # the bound (``max_size``; 0: none)
    limit_note: str | None         # why $FXC_CACHE_MAX_SIZE was not taken

    def __init__(self, root: str, entries: int = 0, bytes: int = 0, temp_files: int = 0,
                 direct: int = 0) -> None:
        self.root = root
        self.entries = entries
        self.bytes = bytes
        self.temp_files = temp_files
        self.direct = direct
        self.limit, self.limit_note = max_size()


class EffectCache(Record):
    __slots__ = ("root",)
    root: "str | os.PathLike[str]"

    def __init__(self, root: "str | os.PathLike[str]") -> None:
        self.root = root

    @staticmethod
    def default() -> "EffectCache":
        from fxc.codecache import user_cache_dir
        return EffectCache(user_cache_dir())

    def path(self, key: str, direct: bool = False) -> "pathlib.Path":
        import pathlib
        return pathlib.Path(self._file(key, direct))

    def _file(self, key: str, direct: bool = False) -> str:
        return os.path.join(os.fspath(self.root), key[:2],
                            key + (DIRECT_SUFFIX if direct else SUFFIX))

    def get(self, key: str, direct: bool = False) -> Entry | None:
        """The entry (a direct-mode record with ``direct``) of ``key``, None on a miss; a
        hit's file is marked used (its mtime: what ``trim`` keeps longest)."""
        path = self._file(key, direct)
        try:
            with open(path, "rb") as f:
                data = f.read()
        except OSError:
            return None
        entry = _decode(data)
        if entry is None:            # torn or corrupt: never returned, removed for a rebuild
            try:
                os.unlink(path)
            except OSError:
                pass
        else:
            try:
                os.utime(path)
            except OSError:
                pass
        return entry

    def put(self, key: str, entry: Entry, direct: bool = False) -> None:
        """Store ``entry`` (best effort: a cache that cannot be written is no error)."""
        path = self._file(key, direct)
        from fxc.sealed import write_atomic
        try:
            write_atomic(path, _encode(entry), prefix=".tmp-", suffix=SUFFIX)
        except OSError:
            return
        self._trim_now_and_then(path)

    def _trim_now_and_then(self, written: str) -> None:
        """``trim`` when the last was ``TRIM_EVERY_S`` ago (or never), the stamp renewed
        first, so the other builds writing meanwhile do not trim too."""
        limit, _ = max_size()
        if not limit:
            return
        import time
        stamp = os.path.join(os.fspath(self.root), TRIMMED)
        try:
            # a stamp from the future (a cache copied from a machine whose clock is ahead)
            # is as old as one from the past
            if abs(time.time() - os.stat(stamp).st_mtime) < TRIM_EVERY_S:
                return
        except OSError:
            pass
        try:
            with open(stamp, "ab"):
                pass
            os.utime(stamp)
        except OSError:
            return
        self.trim(limit, keep=written)

    def trim(self, limit: int, keep: str | None = None) -> int:
        """Remove the least recently used entries and records until the cache holds at most
        90 % of ``limit`` bytes (none when it holds ``limit`` or less), and temp files an
        hour old; returns how many files were removed. ``keep`` (the entry just written) is
        never removed: with a coarse mtime it could tie with the oldest."""
        import time
        files: list[tuple[float, int, str]] = []
        removed = 0
        old = time.time() - TRIM_EVERY_S
        for e in self._walk():
            try:
                st = e.stat(follow_symlinks=False)
            except OSError:
                continue
            if e.name.startswith(".tmp-"):
                if st.st_mtime < old and _unlink(e.path):
                    removed += 1
            elif e.name.endswith((SUFFIX, DIRECT_SUFFIX)):
                files.append((st.st_mtime, st.st_size, e.path))
        total = sum(size for _, size, _ in files)
        if total <= limit:
            return removed
        files.sort()
        for _, size, path in files:
            if total <= limit * 0.9:
                break
            if path == keep:
                continue
            if _unlink(path):
                removed += 1
            total -= size
        return removed

    def _walk(self) -> Iterable[os.DirEntry]:
        try:
            subdirs = list(os.scandir(self.root))
        except OSError:
            return
        for d in subdirs:
            if d.is_dir(follow_symlinks=False) and len(d.name) == 2:
                try:
                    yield from os.scandir(d.path)
                except OSError:
                    continue

    def stats(self) -> CacheStats:
        st = CacheStats(str(self.root))
        for e in self._walk():
            if e.name.startswith(".tmp-"):
                st.temp_files += 1
            elif e.name.endswith((SUFFIX, DIRECT_SUFFIX)):
                if e.name.endswith(SUFFIX):
                    st.entries += 1
                else:
                    st.direct += 1
                st.bytes += e.stat(follow_symlinks=False).st_size
        return st

    def clean(self) -> int:
        """Remove every entry and leftover temp file; returns how many files were removed.
        Only files this cache names (``*.fxcc``, ``*.fxcd``, ``.tmp-*``) in its two-letter
        folders."""
        removed = 0
        for e in list(self._walk()):
            if e.name.endswith((SUFFIX, DIRECT_SUFFIX)) or e.name.startswith(".tmp-"):
                if _unlink(e.path):
                    removed += 1
        _unlink(os.path.join(os.fspath(self.root), TRIMMED))
        for d in list(os.scandir(self.root)) if os.path.isdir(self.root) else []:
            if d.is_dir(follow_symlinks=False) and len(d.name) == 2:
                try:
                    os.rmdir(d.path)
                except OSError:
                    pass
        return removed


def _unlink(path: str) -> bool:
    try:
        os.unlink(path)
        return True
    except OSError:
        return False


def _encode(entry: Entry) -> bytes:
    import marshal
    header = marshal.dumps({"meta": entry.meta,
                            "files": [[n, len(b)] for n, b in entry.files.items()]})
    payload = len(header).to_bytes(8, "little") + header + b"".join(entry.files.values())
    return MAGIC + sha256(payload).hexdigest().encode() + b"\n" + payload


def _decode(data: bytes) -> Entry | None:
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 65 + 8:
        return None
    digest = data[len(MAGIC):len(MAGIC) + 64]
    payload = data[len(MAGIC) + 65:]
    if data[len(MAGIC) + 64:len(MAGIC) + 65] != b"\n" or \
            sha256(payload).hexdigest().encode() != digest:
        return None
    import marshal
    try:
        n = int.from_bytes(payload[:8], "little")
        header = marshal.loads(payload[8:8 + n])
        if not isinstance(header, dict) or not isinstance(header.get("meta"), dict):
            return None
        pos = 8 + n
        files: dict[str, bytes] = {}
        for name, size in header["files"]:
            if not isinstance(name, str) or type(size) is not int or size < 0:
                return None
            files[name] = payload[pos:pos + size]
            pos += size
        if pos != len(payload):
            return None
        return Entry(files, header["meta"])
    except (ValueError, KeyError, TypeError, EOFError):
        return None
