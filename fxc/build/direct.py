"""The compile cache's direct mode (as ccache's): a cache hit without running the preprocessor.

Input:  an effect path as typed, the job's options and fingerprints (``direct_key``); on a
        miss, the preprocessor run that recorded every include lookup (``RecordingPreprocessor``).
Output: ``lookup``: a ``Found`` (the main cache key, fxc/cache.py: the preprocessed text's key;
        the files the compile read, for the depfile; the diagnostics it printed), or None;
        ``record`` stores that answer.

Invariants:
- ``lookup`` answers only when the direct key matches and every recorded include lookup gives
  the same answer now (``still_valid``); an entry of another kind or a malformed one is a
  miss (None), never an error.
- A hit replays the recorded diagnostics text unchanged, in the format asked for; a format
  the record lacks gives no text (``Found.replay``: None) and the caller takes the
  preprocessed key. ``record`` keeps the formats already recorded for the same main key
  and warning count.

How it stays safe: the direct key holds everything the preprocessor's result depends on
besides the included files: the compiler and tools, the options (defines, include folders,
limits and path policy, as typed), the current folder, the main file's path as typed and the
SHA-256 of its bytes. The entry records every include candidate the preprocessor considered, in
the order it looked: whether the path policy allowed it and, for an allowed one, the SHA-256 of
what it read (None: it could not be read, so the search went on). A hit re-checks each of them
now: the same policy answer and the same contents (None still unreadable), so

- an edited include misses (its hash changed);
- a new file that would now shadow an include found later in the search (a header created in
  the including file's folder, in front of a ``-I`` folder) misses: that candidate was
  recorded as unreadable and now reads;
- a symbolic link moved in or out of an allowed folder misses (the policy answer changed).

Lookups this cannot replay are never recorded: an include found by the case-insensitive
fallback (another spelling appearing could change the choice) or by base name (W0106, a
warning), a host's ``read_file``. Such compiles take the preprocessed key every time.

Warnings are replayed as ccache replays a compiler's stderr: the record keeps the text the
compile printed, per diagnostics format (``caret``, ``msvc``, ``json``), and the count; a hit
prints it unchanged. That text is a function of what the direct key and the re-checked lookups
pin down (the paths as typed, the current folder, every file's contents, the options), so it
is what a compile would print now, with no source map or preprocessor run. A hit in a format
the record lacks takes the preprocessed key (the main entry's packed warnings, rendered with
the source map) and adds that format to the record. A compile with an error is never
recorded (nor stored in the cache).

A record is a file beside the results (fxc/cache.py, ``<key>.fxcd``: checksummed, written
atomically, a torn one is a miss and removed, so the next compile preprocesses and rewrites it).
"""
from __future__ import annotations

import os

from fxc.cache import sha256
from fxc.record import Record

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from typing import Any

DIRECT = "fxc-direct-1"


def sha(text: str) -> str:
    return sha256(text.encode("utf-8", "surrogateescape")).hexdigest()


def direct_key(make_key: Any, path: str, main_text: str, parts: list[str]) -> str:
    """The direct key: ``parts`` (fingerprints, options) + cwd + the path as typed + the main
    file's text exactly as the compile read it (``api.read_source``)."""
    return make_key(DIRECT, *parts, os.getcwd(), path, sha(main_text))


def include_sha(path: str) -> str | None:
    """The hash of an include's text decoded as ``pp_includes.IncludeHandler.read`` decodes it
    (UTF-8 with an optional BOM, else Latin-1), None when it cannot be read: the hash of what
    the preprocessor saw, so a file edited while it ran cannot be recorded as its new text."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except (OSError, ValueError):
        return None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    return sha(text)


def still_valid(meta: dict[str, Any], limits: Any) -> bool:
    """Whether every recorded include lookup gives the same answer now."""
    from fxc.limits import path_allowed
    roots = [str(r) for r in meta.get("roots", [])]
    for p, allowed, digest in meta.get("lookups", []):
        if path_allowed(p, roots, limits) != bool(allowed):
            return False
        if allowed and include_sha(p) != digest:
            return False
    return True


class Found(Record):
    """A direct record that still holds: the main key, the files read, and the diagnostics the
    recorded compile printed (format -> text; empty for a compile without any) with their
    count."""

    __slots__ = ("key", "deps", "diagnostics", "warnings")
    key: str
    deps: list[str]
    diagnostics: dict[str, str]
    warnings: int

    def __init__(self, key: str, deps: list[str], diagnostics: dict[str, str],
                 warnings: int) -> None:
        self.key = key
        self.deps = deps
        self.diagnostics = diagnostics
        self.warnings = warnings

    def replay(self, fmt: str) -> str | None:
        """The text to print in ``fmt``; None when the record cannot say (a compile with
        warnings recorded in other formats only)."""
        if not self.warnings:
            return ""
        return self.diagnostics.get(fmt)


def lookup(cache: Any, key: str, limits: Any) -> Found | None:
    """The direct entry ``key`` when it exists and still holds."""
    entry = cache.get(key, direct=True)
    if entry is None:
        return None
    meta = entry.meta
    if meta.get("kind") != DIRECT or not isinstance(meta.get("key"), str):
        return None
    if not still_valid(meta, limits):
        return None
    diags = meta.get("diagnostics", {})
    count = meta.get("warnings", 0)
    if not isinstance(diags, dict) or not isinstance(count, int) \
            or not all(isinstance(v, str) for v in diags.values()):
        return None
    return Found(meta["key"], [str(d) for d in meta.get("deps", [])], diags, count)


def record(cache: Any, key: str, main_key: str, deps: list[str], roots: list[str],
           lookups: list[list[Any]], fmt: str = "caret", diagnostics: str = "",
           warnings: int = 0, known: Found | None = None) -> None:
    """Store the direct entry ``key``: the compile printed ``diagnostics`` (``warnings`` of
    them, in format ``fmt``); the formats ``known`` already recorded for the same result are
    kept."""
    from fxc.cache import Entry
    texts: dict[str, str] = {}
    if warnings:
        if known is not None and known.key == main_key and known.warnings == warnings:
            texts.update(known.diagnostics)
        texts[fmt] = diagnostics
    cache.put(key, Entry({}, {"kind": DIRECT, "key": main_key, "deps": deps,
                              "roots": list(roots), "lookups": lookups,
                              "diagnostics": texts, "warnings": warnings}), direct=True)
