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
    n = len(text)
    pos = 0
    while pos < n:
        m = match(text, pos)
        if m is None:
            raise _bad_char(text, pos)
        kind: str = m.lastgroup or ""
        end = m.end()
        if kind == "WS" or kind == "COMMENT":
            pos = end
            continue
        value = m.group()
        if kind == "IDENT":
            accepted = states[state_stack[-1]]
            kw = words.get(value)
            if kw is None and value.lower() in _FX_KEYWORDS and words.get(value.lower()) in accepted:
                kw, value = words.get(value.lower()), value.lower()
            if kw is not None and kw in accepted:
                kind = kw
            elif value.lower() == "asm" and "ASM_BLOCK" in accepted and \
                    (am := _ASM.match(text, pos)) is not None:
                kind, value, end = "ASM_BLOCK", am.group(), am.end()
            elif value in user or is_builtin_type(value):
                kind = "TYPENAME"
        elif kind == "OP":
            kind = punct[value]
            if value[0] == ">" and len(value) > 1:
                accepted = states[state_stack[-1]]
                if kind not in accepted and "MORETHAN" in accepted:
                    kind, value, end = "MORETHAN", ">", pos + 1
        elif kind == "DIRECTIVE":
            if pos == 0 or text[pos - 1] in " \t\n":   # a line no preprocessor removed
                pos = end
                continue
            raise _bad_char(text, pos)
        yield Token(kind, value, pos, end)
        pos = end


def _bad_char(text: str, pos: int) -> UnexpectedCharacters:
    return UnexpectedCharacters(text, pos)


# One alternative per token class, most specific first (FLOAT before INT, as in the grammar).
_MASTER = re.compile(r"""
  (?P<WS>[ \t\r\n\f\v]+)
| (?P<COMMENT>//[^\n]*|/\*.*?\*/)
| (?P<FLOAT>(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?[fFhHlL]?(?![A-Za-z_0-9])
          |\d+[eE][+-]?\d+[fFhHlL]?(?![A-Za-z_0-9]))
| (?P<INT>0[xX][0-9a-fA-F]+[uUlL]*|\d+[uUlL]*)
| (?P<STRING>"[^"\\\n]*(?:\\.[^"\\\n]*)*")
| (?P<IDENT>[A-Za-z_][A-Za-z0-9_]*)
| (?P<OP>>>=|<<=|\+\+|--|&&|\|\||==|!=|<=|>=|<<|>>|\+=|-=|\*=|/=|%=|&=|\|=|\^=
       |[-+*/%<>=!~&|^?:;,.(){}\[\]])
| (?P<DIRECTIVE>\#[^\n]*)
""", re.S | re.X)
_ASM = re.compile(r"asm\s*\{[^}]*\}", re.I)
# D3DX read the effect framework's own words in any case (`Technique`, `Pass`, `Compile`,
# `Sampler_State`); the HLSL keywords proper stay case-sensitive.
_FX_KEYWORDS = frozenset(("technique", "technique10", "technique11", "pass", "compile",
                          "sampler_state", "stateblock_state", "fxgroup"))

