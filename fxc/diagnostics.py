r"""One Diagnostic type for every stage, one table of codes, two renderings.

Input:  problems reported by every stage (a code from ``CODES``, a message, a ``Span`` or an
        ``Origin``), and a source map to turn spans into file:line:col.
Output: ``Diagnostics`` (the sink), ``Diagnostic`` records, ``FxcError``, and their renderings
        (caret, fxc.exe/MSVC style, JSON).
Invariants: every code is in ``CODES`` (a module adds its own with ``CODES.update``; each has
        a test naming it, tests/test_codes.py); the text below.

Every stage reports problems by adding ``Diagnostic`` objects to a ``Diagnostics`` sink and
carries on where recovery is sensible; a stage that cannot continue raises ``FxcError`` carrying
the sink. The CLI renders them as

    file:line:col: error[E0101]: message
        12 |     float4 x = foo(;
           |                    ^

or in fxc.exe style ``file(line,col): error X0101: message``, or as JSON. Nothing here ever
shows a Python traceback: an unexpected exception is reported by the CLI as an internal error.

Rendered text is always printable: a byte that was not UTF-8 (files are read with
``errors='surrogateescape'``, so it arrives as U+DC80..U+DCFF) shows as ``\xNN``, a control
character or a bidirectional-text control as ``\xNN``/``\uNNNN``, in messages, file names and
source lines alike; the caret line pads by each character's displayed width (its escape, two
columns for East Asian wide characters), so the caret stays under the column reported.
"""
from __future__ import annotations

from fxc.record import Frozen, Record

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import ClassVar, Iterable

    from fxc.source import Origin, SourceMap, Span


class Severity:
    """``Severity.ERROR``, ``WARNING`` or ``NOTE``: three constants, compared by identity, each
    with its ``value`` (the word in messages); ``Severity("warning")`` is that constant (a
    ValueError for another word), as with the ``enum.Enum`` this was: the enum module is
    ~17 M instructions of a cache hit's start-up, which needs none (issue 12)."""

    __slots__ = ("value",)
    value: str
    ERROR: ClassVar[Severity]
    WARNING: ClassVar[Severity]
    NOTE: ClassVar[Severity]
    _BY_VALUE: ClassVar[dict[str, Severity]] = {}

    def __new__(cls, value: str) -> Severity:
        try:
            return cls._BY_VALUE[value]
        except (KeyError, TypeError):
            raise ValueError(f"{value!r} is not a valid Severity") from None

    @property
    def name(self) -> str:
        return self.value.upper()

    def __repr__(self) -> str:
        return f"<Severity.{self.name}: {self.value!r}>"

    def __reduce__(self) -> tuple[type, tuple[str]]:
        return Severity, (self.value,)


def _severity(value: str) -> Severity:
    s = object.__new__(Severity)
    s.value = value
    Severity._BY_VALUE[value] = s
    return s


Severity.ERROR, Severity.WARNING, Severity.NOTE = map(_severity, ("error", "warning", "note"))


# Codes: E01xx preprocessor, E02xx syntax, E03xx declarations/effect model, E04xx types,
# E05xx lowering/back ends, E06xx SAS scripts/runtime, E07xx external tools. W for warnings.
# Each stage adds its codes here so the whole catalogue is in one place.
CODES: dict[str, str] = {
    "E0000": "internal compiler error",
    "E0001": "cannot read file",
    # preprocessor (fxc/front/preprocess.py and its pp_*.py modules)
    "E0101": "unterminated comment",
    "E0102": "unterminated string or character literal",
    "E0103": "include file not found",
    "E0104": "#include nested too deeply (include cycle?)",
    "E0105": "conditional directive without #if",
    "E0106": "unterminated #if",
    "E0107": "#else or #elif after #else",
    "E0108": "malformed directive",
    "E0109": "wrong number of macro arguments",
    "E0110": "unterminated macro argument list",
    "E0111": "bad #if expression",
    "E0112": "division by zero in #if",
    "E0113": "unknown preprocessor directive",
    "E0114": "#error",
    "E0115": "invalid token paste",
    "E0116": "runaway macro expansion",
    "E0117": "include file outside the allowed folders",
    "E0118": "not an effect source",
    "E0119": "effect source too large",
    "W0101": "#warning",
    "W0102": "unknown #pragma ignored",
    "W0103": "macro redefined",
    "W0104": "#pragma message",
    "W0105": "extra tokens at end of a directive (ignored)",
    "W0106": "include file found by its base name only",
    "W0107": "malformed #pragma warning ignored",
    "W0108": "#pragma warning names a number fxc has no warning for (ignored)",
    # syntax (fxc/front/fx.lark, fxc/front/parse.py)
    "E0201": "unexpected character or unterminated string literal",
    "E0202": "expected ';'",
    "E0203": "unexpected end of file or unterminated block",
    "E0204": "unexpected token",
    "E0205": "reserved word used as a name",
    "E0206": "bad state assignment",
    "E0207": "state setter call without an argument",
    "E0208": "too many syntax errors",
    "E0209": "technique or pass without a body",
    "E0210": "source nests too deeply",
    "E0219": "vector or matrix with only some of its template arguments",
    "W0201": "missing ';' after the last annotation",
    # effect model (fxc/effect/build.py, fxc/effect/states.py)
    "E0301": "unknown render, sampler or state-object state",
    "E0302": "bad state value",
    "E0303": "technique defined twice",
    "E0304": "pass defined twice in a technique",
    "E0305": "shader entry point not found",
    "E0306": "bad shader assignment",
    "E0307": "bad texture or sampler reference in a state",
    "E0309": "state index not allowed or out of range",
    "E0310": "state-object setter needs a state object",
    "E0312": "shader profile does not match the stage",
    "E0313": "array size is not a constant",
    "E0314": "sampler initialiser is not sampler_state { }",
    "W0301": "fixed-function state not supported or without effect in this pass",
    "W0302": "state value uses a parameter's initial value",
    "W0303": "unknown STANDARDSGLOBAL ScriptClass/ScriptOrder value",
    "W0304": "shader stage assigned twice in a pass",
    "W0308": "annotation value is not a constant",
    "W0311": "parameter initialiser is not a constant",
    "W0312": "texture Dimensions/Width/Height malformed",
    "W0314": "texture ResourceName names no file the runtime can load",
    "W0315": "effect has no technique (nothing to compile or render)",
    "W0580": "asm shader not supported (pass cannot be compiled)",
    # SAS scripts, compile time (fxc/sas.py)
    "E0640": "unknown script command",
    "E0641": "script command without '='",
    "E0642": "script command with an empty name",
    "E0643": "LoopEnd without LoopByCount",
    "E0644": "script loop without LoopEnd",
    "E0648": "bad script command value",
    "E0649": "script command not allowed in this script",
    "E0650": "Technique= names no technique",
    "E0651": "Script annotation is not a string",
    "W0640": "non-standard script command alias (ClearColor)",
    "W0641": "missing ';' between script commands",
    "W0642": "script loop command accepted, runs once",
    "W0643": "script target texture lacks its RenderColorTarget/RenderDepthStencilTarget semantic",
    "W0645": "script names an unknown pass: command skipped",
    "W0646": "script names an unknown texture: frame buffer stays bound",
    "W0647": "script names an unknown parameter: command skipped (a loop runs once)",
    "W0648": "Clear=Depth0/Stencil0 read as Clear=Depth/Stencil",
    # runtime (fxc/runtime/*, fxc/cli/render.py)
    "E0601": "cannot create an OpenGL context",
    "E0602": "GPU renderer required but not available",
    "E0603": "unknown texture format",
    "E0604": "cannot load texture image",
    "E0605": "bad render target",
    "E0606": "script: unknown or unsuitable render target",
    "E0607": "script: unknown parameter",
    "E0608": "script: unknown pass or technique",
    "E0609": "script: loop error",
    "E0610": "script: unknown command or value",
    "E0611": "GL shader compile or link failure",
    "E0612": "no usable technique",
    "E0613": "bad scene file",
    "E0614": "cannot set parameter",
    "E0615": "bad mesh",
    "E0616": "cannot write image",
    "E0617": "pass cannot run (no shader program)",
    "E0618": "procedural texture: the fill function cannot run",
    "W0601": "texture missing: checker fallback used",
    "W0602": "vertex attribute missing from the mesh: zeros bound",
    "W0603": "script command accepted but not implemented",
    "W0604": "render or sampler state not supported: ignored",
    "W0605": "technique skipped",
    "W0606": "geometry tests depth but the host framebuffer has no depth buffer",
    # external tools (fxc/back/tools/*.py, fxc/back/targets.py)
    "E0701": "external tool not found",
    "E0702": "external tool could not be run (timeout or OS error)",
    "E0703": "glslang rejected the emitted GLSL (back-end error)",
    "E0704": "spirv-val rejected the SPIR-V (back-end error)",
    "E0705": "naga or spirv-cross rejected the SPIR-V, naga's WGSL does not validate, or WGSL "
             "cannot lay out the uniform block as std140 does (back-end error)",
    "E0706": "vertex outputs do not match fragment inputs (back-end error)",
    "E0707": "unknown compile target",
    "E0708": "the pass binds more resources than the target's tables hold",
    "W0703": "glslang warning on the emitted GLSL",
}


class Diagnostic(Frozen):
    """One problem found, where it was found (a plain record: a cache hit imports this module,
    and no ``dataclasses``, fxc/record.py)."""

    __slots__ = ("severity", "code", "message", "origin", "end_col", "notes")
    severity: Severity
    code: str
    message: str
    origin: Origin | None
    end_col: int | None             # for a caret range on the same line
    notes: tuple[tuple[str, Origin | None], ...]

    def __init__(self, severity: Severity, code: str, message: str,
                 origin: Origin | None = None, end_col: int | None = None,
                 notes: tuple[tuple[str, Origin | None], ...] = ()) -> None:
        set_ = object.__setattr__
        set_(self, "severity", severity)
        set_(self, "code", code)
        set_(self, "message", message)
        set_(self, "origin", origin)
        set_(self, "end_col", end_col)
        set_(self, "notes", notes)

    def to_json(self) -> dict:
        def loc(o: Origin | None) -> dict | None:
            return None if o is None else {"file": o.file, "line": o.line, "column": o.col}
        return {
            "severity": self.severity.value,
            "code": self.code,
            "message": printable(self.message),
            "location": loc(self.origin),
            "notes": [{"message": printable(m), "location": loc(o)} for m, o in self.notes],
        }


# A later stage's stronger message of the same fact, at the same place, replaces the earlier
# one in any sink (one message per fact): compiling an asm pass says E0501 where loading the
# effect warned W0580. code -> the code it replaces.
SUPERSEDES: dict[str, str] = {"E0501": "W0580"}
_SUPERSEDED = {old: new for new, old in SUPERSEDES.items()}


class Diagnostics(Record):
    """A sink: stages append, the CLI renders. ``source_map`` resolves spans lazily. One of
    each diagnostic, and none that a diagnostic at its place supersedes (``SUPERSEDES``)."""

    __slots__ = ("source_map", "items", "files", "_seen")
    source_map: SourceMap | None
    items: list[Diagnostic]
    files: dict[str, str]           # file text for caret lines
    _seen: set[Diagnostic]

    def __init__(self, source_map: SourceMap | None = None,
                 items: list[Diagnostic] | None = None,
                 files: dict[str, str] | None = None) -> None:
        self.source_map = source_map
        self.items = [] if items is None else items
        self.files = {} if files is None else files
        self._seen = set()

    def add(self, severity: Severity, code: str, message: str,
            where: Span | Origin | None = None, notes: tuple = ()) -> Diagnostic:
        origin, end_col = self._resolve(where)
        if severity is Severity.WARNING and self.source_map is not None \
                and self.source_map.warning_rules:
            shown = self._pragma(code, where, severity)
            if shown is None:
                return Diagnostic(Severity.WARNING, code, message, origin, end_col)
            severity = shown
        # One note per macro invocation the text came through, innermost first (as gcc does),
        # so the chain ends at the line the user wrote.
        o = origin
        chain: list[tuple[str, Origin | None]] = []
        while o is not None and o.expanded_from is not None and len(chain) < 32:
            chain.append((f"in expansion of macro '{o.macro}'", o.expanded_from))
            o = o.expanded_from
        # Then, for a line in an included file, one note per #include that brought it in,
        # innermost first (gcc's "In file included from"), so the chain ends in the effect.
        # (A site a note already points at, as an include cycle's entry, is not repeated.)
        sites = self.source_map.included_from if self.source_map is not None else None
        if sites and o is not None:
            named = {where for _, where in notes}
            site = sites.get(o.file)
            while site is not None and len(chain) < 64:
                if site not in named:
                    chain.append(("included from here", site))
                site = sites.get(site.file)
        notes = tuple(notes) + tuple(chain)
        d = Diagnostic(severity, code, message, origin, end_col, tuple(notes))
        # The same message at the same place once: a macro argument used twice (or a name used
        # twice in one expansion) would otherwise repeat an identical diagnostic.
        try:
            if d in self._seen:
                return d
            self._seen.add(d)
        except TypeError:  # a note that is not hashable: keep it, unchecked
            pass
        if self._admit(d):
            self.items.append(d)
        return d

    def _pragma(self, code: str, where: Span | Origin | None,
                severity: Severity) -> Severity | None:
        """The severity ``#pragma warning`` gives a warning at ``where`` (None: not shown)."""
        from fxc.source import Origin
        from fxc.warning_pragma import action_at
        rules = self.source_map.warning_rules if self.source_map is not None else []
        offset = None if where is None or isinstance(where, Origin) else where.start
        action = action_at(rules, code, offset)
        if action == "disable":
            return None
        if action == "error":
            return Severity.ERROR
        if action == "once" and any(d.code == code for d in self.items):
            return None
        return severity

    def _admit(self, d: Diagnostic) -> bool:
        """Whether ``d`` joins the items (SUPERSEDES): not when a diagnostic that replaces it
        is at its place; one that ``d`` replaces there leaves."""
        if d.origin is None:
            return True
        by = _SUPERSEDED.get(d.code)
        if by is not None:
            return not any(x.code == by and x.origin == d.origin for x in self.items)
        old = SUPERSEDES.get(d.code)
        if old is not None:
            self.items[:] = [x for x in self.items if not (x.code == old and x.origin == d.origin)]
        return True

    def error(self, code: str, message: str, where: Span | Origin | None = None,
              notes: tuple = ()) -> Diagnostic:
        return self.add(Severity.ERROR, code, message, where, notes)

    def warning(self, code: str, message: str, where: Span | Origin | None = None,
                notes: tuple = ()) -> Diagnostic:
        return self.add(Severity.WARNING, code, message, where, notes)

    def _resolve(self, where: Span | Origin | None) -> tuple[Origin | None, int | None]:
        if where is None:
            return None, None
        from fxc.source import Origin   # here: a cache hit imports no fxc.source (dataclasses)
        if isinstance(where, Origin):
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
        """Append ``other``'s diagnostics, keeping one of each (two passes that share a broken
        function report its error once)."""
        for d in other.items:
            if d not in self._seen:
                self._seen.add(d)
                if self._admit(d):
                    self.items.append(d)
        self.files.update(other.files)

    # --- rendering -------------------------------------------------------------------------

    def _line(self, o: Origin) -> str | None:
        text = self.files.get(o.file)
        if text is None and self.source_map is not None:
            text = self.source_map.files.get(o.file)
        if text is None:
            return None
        # Only '\n' ends a line, as in the preprocessor's line count: str.splitlines would also
        # split at form feeds and other separators and show the wrong line.
        lines = text.split("\n")
        return lines[o.line - 1].rstrip("\r") if 0 < o.line <= len(lines) else None

    def render(self, style: str = "caret") -> str:
        """``caret`` (default), ``msvc`` (fxc.exe form) or ``json``."""
        if style == "json":
            import json
            return json.dumps([d.to_json() for d in self.items], indent=2)
        return "\n".join(self.render_one(d, style) for d in self.items)

    def render_one(self, d: Diagnostic, style: str = "caret") -> str:
        sev = d.severity.value
        msg = printable(d.message)
        if style == "msvc":
            head = (f"{printable(d.origin.file)}({d.origin.line},{d.origin.col})"
                    if d.origin else "fxc")
            out = [f"{head}: {sev} X{d.code[1:]}: {msg}"]
            out += [f"{printable(o.file)}({o.line},{o.col}): note: {printable(m)}" if o
                    else f"note: {printable(m)}" for m, o in d.notes]
            return "\n".join(out)
        head = f"{printable(str(d.origin))}: " if d.origin else "fxc: "
        out = [f"{head}{sev}[{d.code}]: {msg}"]
        if d.origin is not None:
            out += self._caret(d.origin, d.end_col)
        for m, o in d.notes:
            out.append(f"{printable(str(o))}: note: {printable(m)}" if o
                       else f"note: {printable(m)}")
            if o is not None:
                out += self._caret(o, None)
        return "\n".join(out)

    def _caret(self, o: Origin, end_col: int | None) -> list[str]:
        line = self._line(o)
        if line is None:
            return []
        num = str(o.line)
        pad = " " * len(num)
        shown = [_show(c, in_source=True) for c in line]
        # Keep tabs in the caret line so the caret lands under the right character; every
        # other character before the column is as many spaces as it is shown wide.
        lead = "".join("\t" if c == "\t" else " " * _width(sh)
                       for c, sh in zip(line, shown[: o.col - 1]))
        lead += " " * (o.col - 1 - len(line[: o.col - 1]))  # past the end of the line (EOF)
        under = shown[o.col - 1: (end_col - 1) if end_col else o.col]
        width = max(1, sum(_width(sh) for sh in under) if under else
                    ((end_col - o.col) if end_col else 1))
        return [f" {num} | {''.join(shown)}", f" {pad} | {lead}{'^' * width}"]


# Bidirectional-text controls reorder what a terminal shows ("Trojan Source",
# CVE-2021-42574): escaped like control characters so the line reads as written.
_BIDI = frozenset("\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e"
                  "\u2066\u2067\u2068\u2069")


def _show(c: str, in_source: bool = False) -> str:
    r"""How one character is shown: itself, or an escape (``\xNN`` for a byte that was not
    UTF-8 and for C0/C1 controls, ``\uNNNN`` otherwise). A tab stays a tab in source lines,
    tab and newline stay in messages (multi-line tool output)."""
    o = ord(c)
    if c == "\t" or (c == "\n" and not in_source):
        return c
    if 0xDC80 <= o <= 0xDCFF:  # surrogateescape's stand-in for the byte o - 0xDC00
        return f"\\x{o - 0xDC00:02x}"
    if o < 0x20 or 0x7F <= o < 0xA0:
        return f"\\x{o:02x}"
    if 0xD800 <= o <= 0xDFFF or c in _BIDI or c in "\u2028\u2029":
        return f"\\u{o:04x}"
    return c


def _width(shown: str) -> int:
    """Columns a terminal gives ``shown`` (one character or its escape)."""
    if len(shown) != 1:
        return len(shown)
    import unicodedata
    if unicodedata.combining(shown) or unicodedata.category(shown) in ("Mn", "Me", "Cf"):
        return 0
    return 2 if unicodedata.east_asian_width(shown) in ("W", "F") else 1


def printable(text: str) -> str:
    """``text`` with every character a terminal would not show as written escaped (see the
    module docstring); plain text comes back unchanged."""
    if text.isprintable() and not any(c in _BIDI for c in text):
        return text
    return "".join(_show(c) for c in text)


def suggest(name: str, candidates: "Iterable[str]") -> str:
    """The one "did you mean" hint: ``; did you mean 'x'?`` for the closest of
    ``candidates`` (difflib's ratio >= 0.6), or "" (here, a contract, so the front end's
    errors can give it too)."""
    import difflib      # here: only a misspelt name needs it (~5 M instructions to import)
    m = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{m[0]}'?" if m else ""


class FxcError(Exception):
    """Raised when a stage cannot go on; carries every diagnostic collected so far."""

    def __init__(self, diagnostics: Diagnostics):
        self.diagnostics = diagnostics
        first = diagnostics.errors[0] if diagnostics.errors else None
        super().__init__(diagnostics.render_one(first) if first else "fxc error")
