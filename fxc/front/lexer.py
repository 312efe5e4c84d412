"""The FX lexer: one master regex, driven by the LALR parser's current state.

Input:  the preprocessed text, the grammar's keyword/punctuation terminal maps and the parser's
        state stack (``_lex``; lark's lexer interface around it is ``lexer_lark._FxLexer``,
        used only when lark builds the parse table).
Output: a stream of ``fxc.front.tokens.Token``s with offsets into the text; a bad character
        raises ``tokens.UnexpectedCharacters``.
Invariants:
- ``_MASTER`` implements the grammar's FLOAT/INT/STRING/IDENT terminals exactly (tested against
  lark's own regexps), most specific first.
- A name is a TYPENAME iff it is a built-in type or in ``typenames._names.user_types``.
- No lark at import: lark is imported only to build the table (fxc/front/lexer_lark.py).
"""
from __future__ import annotations

import re
from typing import Any, Iterator

from fxc.front.tokens import Token, UnexpectedCharacters
from fxc.front.typenames import _names, is_builtin_type


def _lex(text: str, words: dict[str, str], punct: dict[str, str], states: Any,
         state_stack: list) -> Iterator[Token]:
    """Tokens of ``text``; ``states[state_stack[-1]]`` is what the parser accepts now."""
    user = _names.user_types
    match = _MASTER.match
    idents = _IDENTS
    n = len(text)
    pos = 0
    while True:
        m = match(text, pos)
        if m is None:
            # only whitespace left, or a character no token starts with
            pos = _WS.match(text, pos).end()           # type: ignore[union-attr]
            if pos >= n:
                return
            raise _bad_char(text, pos)
        kind: str = m.lastgroup                         # type: ignore[assignment]
        end = m.end()
        value = m[kind]
        start = end - len(value)
        if kind == "IDENT":
            accepted = states[state_stack[-1]]
            kw = words.get(value)
            if kw is not None and kw in accepted:
                kind = kw
            else:
                info = idents.get(value)
                if info is None:
                    info = _ident_info(value)
                low, asm, builtin = info
                if kw is None and low is not None and (kw := words.get(low)) in accepted:
                    kind, value = kw, low               # type: ignore[assignment]
                elif asm and "ASM_BLOCK" in accepted and \
                        (am := _ASM.match(text, start)) is not None:
                    kind, value, end = "ASM_BLOCK", am.group(), am.end()
                elif builtin or value in user:
                    kind = "TYPENAME"
        elif kind == "OP":
            kind = punct[value]
            if value[0] == ">" and len(value) > 1:
                accepted = states[state_stack[-1]]
                if kind not in accepted and "MORETHAN" in accepted:
                    kind, value, end = "MORETHAN", ">", start + 1
        elif kind == "COMMENT":
            pos = end
            continue
        elif kind == "DIRECTIVE":
            if start == 0 or text[start - 1] in " \t\n":   # a line no preprocessor removed
                pos = end
                continue
            raise _bad_char(text, start)
        yield Token(kind, value, start, end)
        pos = end


# Per name the lexer has met: its lower case where that is an effect-framework keyword (read
# in any case), whether it is `asm` in any case, whether it is a built-in type; none of it
# depends on the parser's state, so each name is looked at once. Bounded: emptied when full.
_IDENTS: dict[str, tuple[str | None, bool, bool]] = {}
_IDENTS_MAX = 1 << 16


def _ident_info(value: str) -> tuple[str | None, bool, bool]:
    low = value.lower()
    info = (low if low in _FX_KEYWORDS else None, low == "asm", is_builtin_type(value))
    if len(_IDENTS) >= _IDENTS_MAX:
        _IDENTS.clear()
    _IDENTS[value] = info
    return info


def _bad_char(text: str, pos: int) -> UnexpectedCharacters:
    return UnexpectedCharacters(text, pos)


# One alternative per token class, most specific first (FLOAT before INT, as in the grammar),
# each after the whitespace before it (one match a token, not two).
_MASTER = re.compile(r"""[ \t\r\n\f\v]*(?:
  (?P<COMMENT>//[^\n]*|/\*.*?\*/)
| (?P<FLOAT>(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?[fFhHlL]?(?![A-Za-z_0-9])
          |\d+[eE][+-]?\d+[fFhHlL]?(?![A-Za-z_0-9]))
| (?P<INT>0[xX][0-9a-fA-F]+[uUlL]*|\d+[uUlL]*)
| (?P<STRING>"[^"\\\n]*(?:\\.[^"\\\n]*)*")
| (?P<IDENT>[A-Za-z_][A-Za-z0-9_]*)
| (?P<OP>>>=|<<=|\+\+|--|&&|\|\||==|!=|<=|>=|<<|>>|\+=|-=|\*=|/=|%=|&=|\|=|\^=
       |[-+*/%<>=!~&|^?:;,.(){}\[\]])
| (?P<DIRECTIVE>\#[^\n]*)
)""", re.S | re.X)
_WS = re.compile(r"[ \t\r\n\f\v]*")
_ASM = re.compile(r"asm\s*\{[^}]*\}", re.I)
# D3DX read the effect framework's own words in any case (`Technique`, `Pass`, `Compile`,
# `Sampler_State`); the HLSL keywords proper stay case-sensitive.
_FX_KEYWORDS = frozenset(("technique", "technique10", "technique11", "pass", "compile",
                          "sampler_state", "stateblock_state", "fxgroup"))

