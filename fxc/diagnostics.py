"""One Diagnostic type for every stage, one table of codes, two renderings.

Every stage reports problems by adding ``Diagnostic`` objects to a ``Diagnostics`` sink and
carries on where recovery is sensible; a stage that cannot continue raises ``FxcError`` carrying
the sink. The CLI renders them as

    file:line:col: error[E0101]: message
        12 |     float4 x = foo(;
           |                    ^

or in fxc.exe style ``file(line,col): error X0101: message``, or as JSON. Nothing here ever
shows a Python traceback: an unexpected exception is reported by the CLI as an internal error.
"""
from __future__ import annotations

import enum
import json
from dataclasses import dataclass, field

from .source import Origin, SourceMap, Span


class Severity(enum.Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


# Codes: E01xx preprocessor, E02xx syntax, E03xx declarations/effect model, E04xx types,
# E05xx lowering/back ends, E06xx SAS scripts/runtime, E07xx external tools. W for warnings.
# Each stage adds its codes here so the whole catalogue is in one place.
CODES: dict[str, str] = {
    "E0000": "internal compiler error",
    "E0001": "cannot read file",
}


@dataclass(frozen=True, slots=True)
class Diagnostic:
    severity: Severity
    code: str
    message: str
    origin: Origin | None = None
    end_col: int | None = None  # for a caret range on the same line
    notes: tuple[tuple[str, Origin | None], ...] = ()

    def to_json(self) -> dict:
        def loc(o: Origin | None) -> dict | None:
            return None if o is None else {"file": o.file, "line": o.line, "column": o.col}
        return {
            "severity": self.severity.value,
            "code": self.code,
            "message": self.message,
            "location": loc(self.origin),
            "notes": [{"message": m, "location": loc(o)} for m, o in self.notes],
        }


@dataclass(slots=True)
class Diagnostics:
    """A sink: stages append, the CLI renders. ``source_map`` resolves spans lazily."""

    source_map: SourceMap | None = None
    items: list[Diagnostic] = field(default_factory=list)
    files: dict[str, str] = field(default_factory=dict)  # file text for caret lines

    def add(self, severity: Severity, code: str, message: str,
            where: Span | Origin | None = None, notes: tuple = ()) -> Diagnostic:
        origin, end_col = self._resolve(where)
        if origin is not None and origin.expanded_from is not None:
            notes = tuple(notes) + ((f"in expansion of macro '{origin.macro}'",
                                     origin.expanded_from),)
        d = Diagnostic(severity, code, message, origin, end_col, tuple(notes))
        self.items.append(d)
        return d

    def error(self, code: str, message: str, where: Span | Origin | None = None,
              notes: tuple = ()) -> Diagnostic:
        return self.add(Severity.ERROR, code, message, where, notes)

    def warning(self, code: str, message: str, where: Span | Origin | None = None,
                notes: tuple = ()) -> Diagnostic:
        return self.add(Severity.WARNING, code, message, where, notes)

    def _resolve(self, where: Span | Origin | None) -> tuple[Origin | None, int | None]:
        if where is None or isinstance(where, Origin):
            return where, None
        if self.source_map is None:
            return None, None
        start = self.source_map.origin(where.start)
        if where.end > where.start:
            end = self.source_map.origin(where.end - 1)
            if end.file == start.file and end.line == start.line:
                return start, end.col + 1
        return start, None

    @property
    def has_errors(self) -> bool:
        return any(d.severity is Severity.ERROR for d in self.items)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity is Severity.ERROR]

    def extend(self, other: "Diagnostics") -> None:
        self.items.extend(other.items)
        self.files.update(other.files)

    # --- rendering -------------------------------------------------------------------------

    def _line(self, o: Origin) -> str | None:
        text = self.files.get(o.file)
        if text is None and self.source_map is not None:
            text = self.source_map.files.get(o.file)
        if text is None:
            return None
        lines = text.splitlines()
        return lines[o.line - 1] if 0 < o.line <= len(lines) else None

    def render(self, style: str = "caret") -> str:
        """``caret`` (default), ``msvc`` (fxc.exe form) or ``json``."""
        if style == "json":
            return json.dumps([d.to_json() for d in self.items], indent=2)
        return "\n".join(self.render_one(d, style) for d in self.items)

    def render_one(self, d: Diagnostic, style: str = "caret") -> str:
        sev = d.severity.value
        if style == "msvc":
            head = f"{d.origin.file}({d.origin.line},{d.origin.col})" if d.origin else "fxc"
            out = [f"{head}: {sev} X{d.code[1:]}: {d.message}"]
            out += [f"{o.file}({o.line},{o.col}): note: {m}" if o else f"note: {m}"
                    for m, o in d.notes]
            return "\n".join(out)
        head = f"{d.origin}: " if d.origin else "fxc: "
        out = [f"{head}{sev}[{d.code}]: {d.message}"]
        if d.origin is not None:
            out += self._caret(d.origin, d.end_col)
        for m, o in d.notes:
            out.append(f"{o}: note: {m}" if o else f"note: {m}")
            if o is not None:
                out += self._caret(o, None)
        return "\n".join(out)

    def _caret(self, o: Origin, end_col: int | None) -> list[str]:
        line = self._line(o)
        if line is None:
            return []
        num = str(o.line)
        pad = " " * len(num)
        width = max(1, (end_col - o.col) if end_col else 1)
        # Keep tabs in the caret line so the caret lands under the right character.
        lead = "".join(c if c == "\t" else " " for c in line[: o.col - 1])
        return [f" {num} | {line}", f" {pad} | {lead}{'^' * width}"]


class FxcError(Exception):
    """Raised when a stage cannot go on; carries every diagnostic collected so far."""

    def __init__(self, diagnostics: Diagnostics):
        self.diagnostics = diagnostics
        first = diagnostics.errors[0] if diagnostics.errors else None
        super().__init__(diagnostics.render_one(first) if first else "fxc error")
