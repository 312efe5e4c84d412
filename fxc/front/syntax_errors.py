"""Syntax error reporting: the driver's exceptions -> located E02xx diagnostics with a caret,
what was expected in words, and a note on an unclosed brace or parenthesis.

Input:  the text being parsed, the ``UnexpectedInput`` the driver raised, a structural
        ``_Scan`` of the text and the table's terminal patterns (for the expected terminals'
        names; ``_Table.terms``, so reporting needs no lark either).
Output: one diagnostic in the ``Diagnostics`` sink, and the offset the error is blamed on
        (``_report``); helpers give the top-level declaration around an offset, to blank it.
Invariants:
- Never raises: every message is located (a span into the text).
- Blanking keeps offsets: a region is replaced by spaces, newlines kept.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from fxc.codecache import regex
from fxc.diagnostics import Diagnostics, suggest
from fxc.front.ast_builder import RESERVED
from fxc.front.tokens import Token, UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from fxc.front.typenames import _names, is_builtin_type, type_name_candidates
from fxc.source import Span

# --------------------------------------------------------------------------------------------
# Syntax errors

_TERMINAL_NAMES = {
    "IDENT": "a name", "TYPENAME": "a type", "INT": "a number", "FLOAT": "a number",
    "STRING": "a string", "ASM_BLOCK": "an asm block", "$END": "end of file",
}
# Terminals that can start an expression: when one is expected we say "an expression".
_EXPR_START = frozenset(("INT", "FLOAT", "STRING", "TRUE", "FALSE", "BANG", "TILDE"))
_QUALIFIER_WORDS = frozenset("""uniform static const extern shared volatile groupshared inline
precise row_major column_major unorm snorm in out inout linear centroid nointerpolation
noperspective sample point line triangle lineadj triangleadj""".split())


def _describe_expected(terms: dict[str, tuple[str, str]], names: set[str]) -> list[str]:
    """Human names for the terminals the parser expected, grouped ('an expression', 'a type');
    ``terms``: each terminal's pattern kind ('str' or 're') and text."""
    if names & _EXPR_START:
        return ["an expression"]
    out: set[str] = set()
    for n in names:
        if n in _TERMINAL_NAMES:
            out.add(_TERMINAL_NAMES[n])
            continue
        kind, value = terms.get(n, ("", ""))
        if kind == "str":
            if "TYPENAME" in names and (value in _QUALIFIER_WORDS or value == "struct"):
                continue                        # "a type" covers `static const float`
            out.add(f"'{value}'")
    return sorted(out)


def _expected_suffix(terms: dict[str, tuple[str, str]], names: set[str],
                     limit: int = 4) -> str:
    words = _describe_expected(terms, names)
    if not words or len(words) > limit:
        return ""
    if len(words) == 1:
        return f", expected {words[0]}"
    return ", expected " + ", ".join(words[:-1]) + " or " + words[-1]


def _describe_token(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "IDENT":
        return f"name '{tok.value}'"
    if tok.type == "TYPENAME":
        return f"type '{tok.value}'"
    if tok.type in ("INT", "FLOAT"):
        return f"number '{tok.value}'"
    if tok.type == "STRING":
        return f"string {tok.value}"
    return f"'{tok.value}'"


@dataclass(frozen=True, slots=True)
class _Scan:
    """Brace structure of the text: where each top-level declaration ends, unclosed braces."""
    boundaries: list[int]               # offsets just after a top-level ';' or '}'
    unclosed: list[int]                 # offsets of '{' never closed


_SCAN_TOKEN = regex(r'"(?:\\.|[^"\\\n])*"|//[^\n]*|/\*.*?\*/|[{};()]', re.S)
_AFTER_BRACE = regex(r"\s*([;,])")


def _scan(text: str) -> _Scan:
    bounds: list[int] = []
    stack: list[int] = []
    for m in _SCAN_TOKEN.finditer(text):
        c = m.group()
        if c == "{":
            stack.append(m.start())
        elif c == "}":
            if stack:
                stack.pop()
            # `float a[2] = {1, 2};` and `struct S {...};` end at the ';' that follows.
            if not stack and _AFTER_BRACE.match(text, m.end()) is None:
                bounds.append(m.end())
        elif c == ";" and not stack:
            bounds.append(m.end())
    return _Scan(bounds, stack)


def _open_braces(text: str, pos: int) -> list[int]:
    stack: list[int] = []
    for m in _SCAN_TOKEN.finditer(text, 0, pos):
        if m.group() == "{":
            stack.append(m.start())
        elif m.group() == "}" and stack:
            stack.pop()
    return stack


def _context(text: str, pos: int) -> str:
    """What the innermost open '{' before ``pos`` belongs to: 'pass', 'technique', 'state',
    'struct', 'init', 'code' or 'top'."""
    stack = _open_braces(text, pos)
    if not stack:
        return "top"
    head = text[max(0, stack[-1] - 300):stack[-1]]
    if re.search(r"\bpass\b[^;{}]*$", head):
        return "pass"
    if re.search(r"\b(technique1[01]?|technique|fxgroup)\b[^;{}]*$", head):
        return "technique"
    if re.search(r"\b(sampler_state|stateblock_state)\s*$", head) or re.search(
            r"\b[A-Z]\w*State\s+\w+\s*(\[[^\]]*\]\s*)*$", head):
        return "state"
    if re.search(r"\b(struct|cbuffer|tbuffer)\b[^;{}()]*$", head):
        return "struct"
    if re.search(r"=\s*$", head):
        return "init"
    if re.search(r"[,{]\s*$", head):       # `{ {1, 2}, {` nests an initialiser; `{ {` a block
        return "init" if _context(text, stack[-1]) == "init" else "code"
    return "code"


_AFTER = {"top": "declaration", "pass": "state assignment", "state": "state assignment",
          "struct": "member declaration", "code": "statement", "technique": "declaration",
          "init": "initialiser"}


def _prev_token_end(text: str, pos: int) -> int:
    i = pos
    while i > 0 and text[i - 1].isspace():
        i -= 1
    return i


def _origin(diags: Diagnostics, offset: int) -> Any:
    return diags.source_map.origin(offset) if diags.source_map is not None else None


def _unclosed_note(diags: Diagnostics, scan: _Scan, pos: int) -> tuple:
    """A note for the innermost '{' that is never closed and opened before ``pos``."""
    before = [o for o in scan.unclosed if o < pos]
    if not before:
        return ()
    return (("unterminated block: this '{' is never closed", _origin(diags, before[-1])),)


def _expected_terminals(err: UnexpectedInput) -> set[str]:
    """What the parser state accepts. (An error raised by the contextual lexer lists only the
    terminals its own lexer knew, with keywords folded into IDENT; the parse table is exact.)"""
    state = getattr(err, "state", None)
    if state is None:
        return set(getattr(err, "expected", ()) or ())
    try:
        # Terminal names are upper case; the table also holds goto entries (rule names).
        return {t for t in state.parse_conf.states[state.position] if t.isupper() or t == "$END"}
    except (AttributeError, KeyError, IndexError, TypeError):
        return set(getattr(err, "expected", ()) or ())


_PREV_WORD = regex(r"\b([A-Za-z_]\w*)\s*$")
_KEYWORD_HINT = {
    "else": " without a matching 'if'",
    "case": " outside a switch", "default": " outside a switch",
    "technique": " (is a '}' missing before it?)", "technique10": " (is a '}' missing before it?)",
    "technique11": " (is a '}' missing before it?)", "struct": " (is a '}' missing before it?)",
    "pass": " outside a technique",
}
_COMPILE_HEAD = regex(r"\bcompile\s+(\w+)\s*$")
_CAST_HEAD = regex(r"\(\s*([A-Za-z_]\w*)\s*$")


def _after_cast_type(text: str, pos: int) -> bool:
    m = _CAST_HEAD.search(text, max(0, pos - 80), pos)
    return m is not None and (is_builtin_type(m.group(1)) or m.group(1) in _names.user_types)


def _report(terms: dict[str, tuple[str, str]], text: str, err: UnexpectedInput, diags: Diagnostics,
            scan: _Scan) -> tuple[int, str]:
    """Turn one parse error into a diagnostic; return the offset it is blamed on (the token,
    or just after the previous token for a missing ';') and its code."""
    if isinstance(err, UnexpectedCharacters):
        pos = err.pos_in_stream if err.pos_in_stream is not None else 0
        ch = text[pos] if pos < len(text) else ""
        if ch == '"':
            diags.error("E0201", "unterminated string literal", Span(pos, pos + 1))
        else:
            diags.error("E0201", f"unexpected character '{ch}'", Span(pos, pos + 1))
        return pos, "E0201"
    if isinstance(err, UnexpectedToken) and err.token.type == "$END":
        return _report_eof(terms, text, err, diags, scan), "E0203"
    assert isinstance(err, UnexpectedToken)
    tok = err.token
    pos = tok.start_pos if tok.start_pos is not None else 0
    expected = _expected_terminals(err)
    span = Span(pos, tok.end_pos if tok.end_pos is not None else pos + 1)
    prev = _prev_token_end(text, pos)
    ctx = _context(text, pos)
    notes = _unclosed_note(diags, scan, pos) if ctx in ("code", "struct", "state") else ()
    code, msg = "E0204", f"unexpected {_describe_token(tok)}"
    kw = _PREV_WORD.search(text, max(0, prev - 40), prev)
    if kw is not None and kw.group(1) in RESERVED and tok.type in ("IDENT", "TYPENAME"):
        # Contextual lexing read a keyword out of place as a name (`else` with no `if`,
        # `technique` inside a function whose '}' is missing): blame the keyword.
        word = kw.group(1)
        span = Span(kw.start(1), kw.end(1))
        msg = f"unexpected '{word}'" + _KEYWORD_HINT.get(word, "")
    elif tok.type == "EQUAL" and text[prev - 1:prev] == ">":
        # `< string UIName = "x" > = 1;`: the '>' was read as an operator.
        code, msg, span = "E0202", "expected ';' after annotation value", Span(prev - 1, prev)
    elif kw is not None and tok.type == "IDENT" and ctx == "code" and \
            text[_prev_token_end(text, kw.start(1)) - 1:][:1] in (";", "{", "}"):
        # `Foo x;` at the start of a statement: Foo is no type we know.
        span = Span(kw.start(1), kw.end(1))
        msg = f"unknown type name '{kw.group(1)}'" + suggest(kw.group(1), type_name_candidates(_names.user_types))
    elif "RPAR" in expected and tok.type != "RPAR" and text.count("\n", prev, pos) > 0 and \
            _open_paren_note(text, pos, diags):
        # `float4 x = foo(a` + newline: the ')' is missing, not a ';' (blaming the ';' first
        # gave two errors at one place, the wrong one first).
        msg, span = f"expected ')' before {_describe_token(tok)}", Span(prev, prev)
        notes = _open_paren_note(text, pos, diags) + notes
    elif "SEMICOLON" in expected and tok.type != "SEMICOLON" and "TYPENAME" not in expected and (
            text.count("\n", prev, pos) > 0 or tok.type in ("RBRACE", "IDENT", "TYPENAME")):
        # A missing ';' is noticed at the next token; point just after the previous one.
        code, msg, span = "E0202", f"expected ';' after {_AFTER[ctx]}", Span(prev, prev)
    elif ctx == "technique" and tok.type == "SEMICOLON" and "LBRACE" in expected:
        code, msg = "E0209", "a pass needs a body: expected '{' after the pass name"
    elif ctx == "technique" and "PASS" in expected and tok.type != "PASS":
        msg += " in technique, expected 'pass' or '}'"
    elif ctx == "top" and tok.type == "SEMICOLON" and expected == {"LBRACE", "LESSTHAN"}:
        code, msg = "E0209", "a technique needs a body: expected '{'"
    elif ctx in ("pass", "state") and "EQUAL" in expected:
        code, msg = "E0206", (f"bad state assignment: expected '=' after the state name, "
                              f"found {_describe_token(tok)}")
    elif ctx in ("pass", "state") and tok.type == "SEMICOLON" and text[prev - 1:prev] == "=":
        code, msg = "E0206", "bad state assignment: expected a value after '='"
    elif "RPAR" in expected and expected <= {"RPAR", "COMMA", "LSQB", "LPAR", "LESSTHAN", "DOT"}:
        msg = f"expected ')' before {_describe_token(tok)}"
        notes = _open_paren_note(text, pos, diags) + notes
    elif (cm := _COMPILE_HEAD.search(text, max(0, pos - 80), pos)) is not None:
        msg = (f"expected a function name after 'compile {cm.group(1)}', "
               f"found {_describe_token(tok)}")
    elif "RPAR" in expected and tok.type in ("LBRACE", "SEMICOLON", "RBRACE") and \
            _open_paren_note(text, pos, diags):
        msg = f"expected ')' before {_describe_token(tok)}"
        notes = _open_paren_note(text, pos, diags) + notes
    elif "RPAR" in expected and _after_cast_type(text, pos):
        msg = f"expected ')' after the type in a cast, found {_describe_token(tok)}"
    elif "TYPENAME" in expected and tok.type == "IDENT" and ctx != "code":
        if re.compile(r"\s*=").match(text, span.end):
            msg = f"missing type before '{tok.value}' (write e.g. 'string {tok.value} = ...')"
        else:
            msg = f"unknown type name '{tok.value}'" + suggest(tok.value, type_name_candidates(_names.user_types))
    elif ctx == "init" and {"COMMA", "RBRACE"} <= expected:
        msg += " in initialiser list, expected ',' or '}'"
    elif ctx == "top" and "TECHNIQUE" in expected and "TYPENAME" in expected:
        msg += ", expected a declaration"
    else:
        msg += _expected_suffix(terms, expected)
    diags.error(code, msg, span, notes=notes)
    return min(pos, span.start), code


def _report_eof(terms: dict[str, tuple[str, str]], text: str, err: UnexpectedInput, diags: Diagnostics,
                scan: _Scan) -> int:
    end = _prev_token_end(text, len(text))
    if scan.unclosed:
        diags.error("E0203", "unterminated block: end of file before its closing '}'",
                    Span(end, end), notes=(("'{' opened here", _origin(diags, scan.unclosed[-1])),))
        return len(text)
    expected = _expected_terminals(err)
    notes = _open_paren_note(text, end, diags) if "RPAR" in expected else ()
    msg = "unexpected end of file" + _expected_suffix(terms, expected)
    diags.error("E0203", msg, Span(end, end), notes=notes)
    return len(text)


def _open_paren_note(text: str, pos: int, diags: Diagnostics) -> tuple:
    depth = 0
    for i in range(pos - 1, -1, -1):
        c = text[i]
        if c == ")":
            depth += 1
        elif c == "(":
            if depth == 0:
                o = diags.source_map.origin(i) if diags.source_map else None
                return (("to match this '('", o),)
            depth -= 1
        elif c in ";{}":
            break
    return ()


def _blank(text: str, start: int, end: int) -> str:
    chunk = re.sub(r"[^\n]", " ", text[start:end])
    return text[:start] + chunk + text[end:]


def _error_pos(err: UnexpectedInput, n: int) -> int:
    if isinstance(err, UnexpectedToken):
        if err.token.type == "$END":
            return n
        return err.token.start_pos if err.token.start_pos is not None else 0
    pos = getattr(err, "pos_in_stream", None)
    return pos if pos is not None else 0


def _next_token_start(text: str, pos: int) -> int:
    n = len(text)
    while pos < n and text[pos].isspace():
        pos += 1
    return pos


def _enclosing_item(scan: _Scan, pos: int, n: int) -> tuple[int, int]:
    import bisect
    i = bisect.bisect_right(scan.boundaries, pos)
    start = scan.boundaries[i - 1] if i > 0 else 0
    end = scan.boundaries[i] if i < len(scan.boundaries) else n
    return start, end
