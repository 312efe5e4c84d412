"""Source positions shared by every stage.

Input:  the preprocessor's expanded text and, for each token it emitted, where that token came
        from (file, line, column, and the macro expansion it came through).
Output: ``SourceMap.origin(offset)`` turns an offset in the expanded text back into an ``Origin``.

Invariants:
- A ``Span`` is two offsets into the *expanded* text (cheap to store on every AST node); it is
  turned into file/line/column only when a diagnostic is shown (naga's approach).
- Lines and columns are 1-based; columns count characters, tabs count as one.
- ``SourceMap.files`` holds the text of every file read, so diagnostics can print the line.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field, fields
from typing import Any, Callable

from fxc.codecache import user_cache_dir  # noqa: F401  (re-exported: where fxc caches)


@dataclass(frozen=True, slots=True)
class Origin:
    """Where one character of expanded text was written by the user."""

    file: str
    line: int
    col: int
    # The macro invocation this token was produced by (outermost last), for "in expansion of" notes.
    expanded_from: "Origin | None" = None
    macro: str | None = None

    def __init__(self, file: str, line: int, col: int, expanded_from: "Origin | None" = None,
                 macro: str | None = None) -> None:
        # each field's slot set directly (_FAST_INIT below): the preprocessor makes one
        # per run of tokens, diagnostics one per position shown
        _o_file(self, file)
        _o_line(self, line)
        _o_col(self, col)
        _o_exp(self, expanded_from)
        _o_macro(self, macro)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(frozen=True, slots=True)
class Span:
    """Half-open range [start, end) of offsets into the expanded text."""

    start: int
    end: int

    def __init__(self, start: int, end: int) -> None:
        # as Origin's (_FAST_INIT): every AST node has one
        _s_start(self, start)
        _s_end(self, end)

    def join(self, other: "Span") -> "Span":
        return Span(min(self.start, other.start), max(self.end, other.end))


# _FAST_INIT: Origin's and Span's own __init__ (dataclass keeps a class's own) store each
# field with its slot's descriptor, which a frozen dataclass's generated __init__ reaches
# through object.__setattr__ (a lookup of the descriptor by name each time): ~40 % less
# (callgrind, a four-field record: 7,200 -> 4,500 instructions a construction).
# Equality, hashing, repr, replace() and pickling stay the dataclass's. The hot frozen
# records of the later stages (fxc.sema's Convert, Const, ...) do the same through
# slot_setters; tests/test_written_inits.py checks every such __init__ against its fields.
def slot_setters(cls: type) -> tuple[Callable[[Any, Any], None], ...]:
    """The ``__set__`` of each field's slot descriptor of the slotted dataclass ``cls``, in
    field order: ``setter(obj, value)`` stores a field of a frozen instance (in its own
    ``__init__`` only; afterwards the fields stay frozen). ``fields()``: not a ClassVar's."""
    return tuple(getattr(cls, f.name).__set__ for f in fields(cls))


_o_file, _o_line, _o_col, _o_exp, _o_macro = slot_setters(Origin)
_s_start, _s_end = slot_setters(Span)

NO_SPAN = Span(0, 0)


@dataclass(slots=True)
class SourceMap:
    """Maps offsets of the expanded text back to origins in the user's files.

    ``add(offset, origin)`` records that the expanded text from ``offset`` on (until the next
    recorded offset) was written at ``origin``; offsets are added in increasing order. Within a
    run, the column advances with the offset, so a token need only be recorded once.
    ``included_from``: each included file's first ``#include`` (the file name's origin), for
    the "included from here" notes of a diagnostic in it (fxc/diagnostics.py).
    """

    text: str = ""
    files: dict[str, str] = field(default_factory=dict)
    included_from: dict[str, Origin] = field(default_factory=dict)
    # #pragma warning's rules, (offset in the text, (action, codes)), in text order: every
    # sink of the compile reads them here (fxc/warning_pragma.py, Diagnostics.add).
    warning_rules: list = field(default_factory=list)
    _offsets: list[int] = field(default_factory=list)
    _origins: list[Origin] = field(default_factory=list)

    def add(self, offset: int, origin: Origin) -> None:
        if self._offsets and offset < self._offsets[-1]:
            raise ValueError("SourceMap offsets must be added in increasing order")
        if self._offsets and offset == self._offsets[-1]:
            self._origins[-1] = origin
            return
        self._offsets.append(offset)
        self._origins.append(origin)

    def origin(self, offset: int) -> Origin:
        if not self._offsets:
            return Origin("<input>", 1, 1)
        i = bisect.bisect_right(self._offsets, offset) - 1
        if i < 0:
            return self._origins[0]
        base = self._origins[i]
        delta = offset - self._offsets[i]
        if delta == 0:
            return base
        # Columns advance within a recorded run unless the run spans a newline.
        chunk = self.text[self._offsets[i]:offset]
        nl = chunk.rfind("\n")
        if nl < 0:
            return Origin(base.file, base.line, base.col + delta, base.expanded_from, base.macro)
        return Origin(base.file, base.line + chunk.count("\n"), len(chunk) - nl,
                      base.expanded_from, base.macro)

    def line_text(self, file: str, line: int) -> str | None:
        text = self.files.get(file)
        if text is None:
            return None
        lines = text.splitlines()
        return lines[line - 1] if 0 < line <= len(lines) else None

    @staticmethod
    def identity(text: str, file: str = "<input>") -> "SourceMap":
        """A map for text that was not preprocessed (each offset is its own origin)."""
        sm = SourceMap(text=text, files={file: text})
        sm.add(0, Origin(file, 1, 1))
        return sm


@dataclass(slots=True)
class Preprocessed:
    """The preprocessor's output and the parser's input.

    ``text`` is the expanded source (comments removed, macros expanded, includes inlined, line
    structure kept where possible); ``source_map`` maps its offsets back to user files;
    ``pragmas`` are the ``#pragma`` directives the compiler acts on, as (name, rest-of-line,
    offset in ``text`` where they took effect), e.g. ('pack_matrix', 'row_major', 1234);
    ``includes`` lists every file read, the main file first; ``work`` counts what it cost;
    ``tokens`` are the tokens the preprocessor wrote, as (their offsets in ``text``, their
    spellings), in order, with nothing but spaces and newlines between them, so the parser
    reads them instead of lexing ``text`` again; None for text that did not come from the
    preprocessor.
    """

    text: str
    source_map: SourceMap
    pragmas: list[tuple[str, str, int]] = field(default_factory=list)
    includes: list[str] = field(default_factory=list)
    # The work done, by the preprocessor's own counters (macro invocations expanded, tokens
    # substitution produced, source bytes read): tests bound work by these, never by a clock.
    work: dict[str, int] = field(default_factory=dict)
    tokens: tuple[list[int], list[str]] | None = None
