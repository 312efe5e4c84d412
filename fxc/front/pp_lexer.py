"""The preprocessor's lexer: preprocessing tokens and how they are spelled back.

Input:  source text and its file name (and optionally a ``Diagnostics`` sink).
Output: ``Tok`` lists (newlines kept as NL tokens, comment newlines as VNL, comments dropped);
        helpers that spell tokens back as text (``_spell``, ``_stringize``, ``_needs_space``).
Invariants:
- Every token carries the file/line/column where it was written and its exact spelling;
  ``ws`` says whether whitespace preceded it, so spacing can be reproduced.
- Line structure is kept: one NL per source newline, one VNL per newline inside a comment.
- ``_needs_space(a, b)`` is True wherever writing ``a`` and ``b`` side by side could lex as
  something else, so a lexer of the output sees exactly these tokens.
- A file's tokens are never changed once lexed (macro expansion and ``#line`` make new
  ones), so ``lex_file`` shares one list per (name, text) within a process: a header every
  effect of a batch includes is lexed once, and an edited file (other text) again.
"""
from __future__ import annotations

import re

from fxc.codecache import regex
from fxc.diagnostics import Diagnostics
from fxc.source import Origin

# Token kinds.
ID, NUM, STR, CHR, PUNCT, OTHER, NL, VNL, BAD = (
    "id", "num", "str", "chr", "punct", "other", "nl", "vnl", "bad")

_PUNCT = (r">>=|<<=|\.\.\.|->|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\+=|-=|\*=|/=|%=|&=|\^=|\|=|"
          r"##|::|[-+*/%&|^~!=<>?:;,.(){}\[\]#]")
# Each match is the whitespace and comments before a token (group 1), then the token.
_TOKEN_RE = regex(
    r"((?:[ \t\f\v\r\ufeff]|\\\r?\n|//[^\n]*|/\*.*?\*/)*)(?:"
    r"(?P<nl>\n)"
    r"|(?P<id>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<num>\.?[0-9](?:[eEpP][+-]|[0-9A-Za-z_.])*)"
    r"|(?P<ubc>/\*)"
    r"|(?P<punct>" + _PUNCT + r")"
    # Unrolled loops, not (a|b)*: Python's re keeps a frame per repetition of an alternation.
    r'|(?P<str>"[^"\\\n]*(?:\\(?:\r?\n|.)[^"\\\n]*)*")'
    r"|(?P<chr>'[^'\\\n]*(?:\\.[^'\\\n]*)*')"
    r"|(?P<bad>[\"'][^\n]*)"
    r"|(?P<other>.))",
    re.S)
_EMPTY: frozenset[str] = frozenset()


class Tok:
    """One preprocessing token; ``hs`` is its hide set, ``ws`` whether whitespace preceded it."""

    __slots__ = ("kind", "text", "file", "line", "col", "hs", "exp", "macro", "ws", "made")

    def __init__(self, kind: str, text: str, file: str, line: int, col: int,
                 hs: frozenset[str] = _EMPTY, exp: Origin | None = None,
                 macro: str | None = None, ws: bool = False, made: bool = False) -> None:
        # one store a field (a tuple assignment of five builds and unpacks a tuple): every
        # token of every file is made here
        self.kind = kind
        self.text = text
        self.file = file
        self.line = line
        self.col = col
        self.hs = hs
        self.exp = exp
        self.macro = macro
        self.ws = ws
        self.made = made  # spelled by # or ## (not as written in the source)

    def origin(self) -> Origin:
        return Origin(self.file, self.line, self.col, self.exp, self.macro)

    def copy(self, **kw: object) -> "Tok":
        t = Tok(self.kind, self.text, self.file, self.line, self.col, self.hs, self.exp,
                self.macro, self.ws, self.made)
        for k, v in kw.items():
            setattr(t, k, v)
        return t

    def __repr__(self) -> str:  # for test failures
        return f"Tok({self.kind}, {self.text!r}, {self.file}:{self.line}:{self.col})"


def lex(text: str, file: str, diags: Diagnostics | None = None) -> list[Tok]:
    """Split ``text`` into tokens (newlines kept as NL tokens, comments dropped)."""
    out: list[Tok] = []
    append = out.append
    line, line_start, bol = 1, 0, True
    find = text.find
    for m in _TOKEN_RE.finditer(text):
        kind = m.lastgroup
        s0, p = m.span(1)
        ws = bol or p > s0
        if p > s0 and find("\n", s0, p) >= 0:
            pre = text[s0:p]
            k = pre.count("\n")
            # Newlines inside block comments keep the line structure (VNL tokens).
            for j in range(k - pre.count("\\\n") - pre.count("\\\r\n")):
                append(Tok(VNL, "\n", file, line + j, 1))
            line += k
            line_start = s0 + pre.rfind("\n") + 1
        col = p - line_start + 1
        if kind == "nl":
            append(Tok(NL, "\n", file, line, col))
            line += 1
            line_start = p + 1
            bol = True
            continue
        if kind == "ubc":
            if diags is not None:
                diags.error("E0101", "unterminated /* comment", Origin(file, line, col))
            break
        s = m[kind]  # type: ignore[index]
        append(Tok(kind, s, file, line, col, _EMPTY, None, None, ws))  # type: ignore[arg-type]
        bol = False
        if kind == "str" and "\n" in s:  # a string continued with backslash-newline
            line += s.count("\n")
            line_start = p + s.rfind("\n") + 1
    return out


# lex_file's lists by (file name, text); a few dozen files: the oldest goes first.
_FILES: dict[tuple[str, str], list[Tok]] = {}
_FILES_MAX = 64


def lex_file(text: str, file: str, diags: Diagnostics) -> list[Tok]:
    """``lex(text, file, diags)`` of a source file, remembered (see the module docstring); a
    file whose lexing reported something is not remembered, so each run reports it."""
    key = (file, text)
    toks = _FILES.get(key)
    if toks is None:
        reported = len(diags.items)
        toks = lex(text, file, diags)
        if len(diags.items) == reported:
            if len(_FILES) >= _FILES_MAX:
                # the oldest goes; forgiving: a host may compile from two threads at once
                try:
                    del _FILES[next(iter(_FILES))]
                except (KeyError, RuntimeError, StopIteration):
                    pass
            _FILES[key] = toks
    return toks


def _lex_one(text: str) -> Tok | None:
    """The single token ``text`` spells, or None (used to check ## results)."""
    toks = lex(text, "")
    if len(toks) != 1 or toks[0].kind == BAD or len(toks[0].text) != len(text):
        return None
    return toks[0]


def _needs_space(a: Tok, b: Tok) -> bool:
    """Whether writing ``a`` and ``b`` side by side could lex differently."""
    a_punct = a.kind in (PUNCT, OTHER)
    b_punct = b.kind in (PUNCT, OTHER)
    if a_punct:
        return b_punct or (a.text == "." and b.kind == NUM)
    return not b_punct or (a.kind == NUM and b.text[0] in ".+-")


def _spell(toks: list[Tok]) -> str:
    return "".join((" " if t.ws and k else "") + t.text for k, t in enumerate(toks))


def _stringize(toks: list[Tok]) -> str:
    """C99 6.10.3.2: spell the argument, one space for any whitespace, escape in literals."""
    parts = []
    for k, t in enumerate(toks):
        s = t.text
        if t.kind in (STR, CHR, BAD):
            s = s.replace("\\", "\\\\").replace('"', '\\"')
        parts.append((" " if t.ws and k else "") + s)
    return '"' + "".join(parts) + '"'

