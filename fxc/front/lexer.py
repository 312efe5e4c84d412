"""The FX lexer: one master regex, driven by the LALR parser's current state.

Input:  the preprocessed text and, where it came from the preprocessor, its tokens
        (``Preprocessed.tokens``), the grammar's keyword/punctuation terminal maps and the
        parser's state stack (``_lex``; lark's lexer interface around it is
        ``lexer_lark._FxLexer``, used only when lark builds the parse table).
Output: a stream of ``fxc.front.tokens.Token``s with offsets into the text; a bad character
        raises ``tokens.UnexpectedCharacters``.
Invariants:
- ``_MASTER`` implements the grammar's FLOAT/INT/STRING/IDENT terminals exactly (tested against
  lark's own regexps), most specific first.
- A name is a TYPENAME iff it is a built-in type or in ``typenames._names.user_types``.
- The preprocessor's tokens give exactly the tokens that matching its text gives: the text is
  not matched again where a token's spelling is one whole token of ``_MASTER``'s (the class
  comes from ``_MASTER`` itself, once a spelling), and is matched wherever it is not.
- No lark at import: lark is imported only to build the table (fxc/front/lexer_lark.py).
"""
from __future__ import annotations

import re
from typing import Any, Iterator

from fxc.codecache import regex
from fxc.front.tokens import Token, UnexpectedCharacters
from fxc.front.typenames import _names, is_builtin_type

# The preprocessor's tokens: their offsets in its text and their spellings.
Tokens = tuple[list[int], list[str]]


def _lex(text: str, words: dict[str, str], punct: dict[str, str], states: Any,
         state_stack: list, tokens: Tokens | None = None) -> Iterator[Token]:
    """Tokens of ``text``; ``states[state_stack[-1]]`` is what the parser accepts now.

    ``tokens``: the preprocessor's tokens of ``text`` (``Preprocessed.tokens``: offsets and
    spellings), or None. A spelling the master regex reads whole as one token (``_whole``) is
    that token without matching the text again; any other (``->``, ``#``, ``1.xx``, a stray
    character), and whatever a token matched in the text runs into, is matched in the text
    from there, so both ways give the same tokens (``_tokens_fit`` says where they could
    not). Without ``tokens`` the whole text is one spelling matched in the text."""
    user = _names.user_types
    match = _MASTER.match
    idents = _IDENTS
    whole = _WHOLE
    n = len(text)
    if tokens is None or not _tokens_fit(text):
        tokens, whole = ([0], [text]), {text: ""}
    pos = 0                 # the text before ``pos`` is lexed
    kind: str
    for p_start, piece in zip(*tokens):
        p_end = p_start + len(piece)
        if p_end <= pos:
            continue        # inside a token matched in the text
        if p_start >= pos:
            kind = whole.get(piece)                     # type: ignore[assignment]
            if kind is None:
                kind = _whole(piece)
        else:
            kind = ""
        if kind:
            start, value, end = p_start, piece, p_end
        while True:
            if not kind:
                m = match(text, pos)
                if m is None:
                    # only whitespace left, or a character no token starts with
                    pos = _WS.match(text, pos).end()       # type: ignore[union-attr]
                    if pos >= n:
                        return
                    raise _bad_char(text, pos)
                kind = m.lastgroup                          # type: ignore[assignment]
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
                        kind, value = kw, low           # type: ignore[assignment]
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
                kind = ""
            elif kind == "DIRECTIVE":
                if start and text[start - 1] not in " \t\n":
                    raise _bad_char(text, start)
                kind = ""                               # a line no preprocessor removed
            if kind:
                yield Token(kind, value, start, end)
            pos = end
            if pos >= p_end:
                break
            kind = ""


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


# Per spelling of a preprocessor token met: the master regex's class of it where that reads
# the whole spelling as one token (IDENT, OP, FLOAT, INT, STRING), else "" (the token is
# matched in the text). Bounded: emptied when full.
_WHOLE: dict[str, str] = {}
_WHOLE_MAX = 1 << 16
_WHOLE_KINDS = frozenset(("IDENT", "OP", "FLOAT", "INT", "STRING"))


def _whole(spelling: str) -> str:
    m = _MASTER.match(spelling)
    kind = ""
    if m is not None and m.end() == len(spelling) and m.lastgroup in _WHOLE_KINDS \
            and m.start(m.lastgroup) == 0:
        kind = m.lastgroup                          # type: ignore[assignment]
    if len(_WHOLE) >= _WHOLE_MAX:
        _WHOLE.clear()
    _WHOLE[spelling] = kind
    return kind


def _tokens_fit(text: str) -> bool:
    """Whether a token read whole reads so in the text too. The preprocessor separates
    its tokens wherever the text could read them differently (a space between ``1`` and
    ``e``), except before a character it does not know: there only a digit that is not ASCII
    (``\\d`` of FLOAT and INT: ``1`` then U+0663) could join a number in the text."""
    return text.isascii() or _ODD_DIGIT.search(text) is None


def _bad_char(text: str, pos: int) -> UnexpectedCharacters:
    return UnexpectedCharacters(text, pos)


# One alternative per token class, most specific first (FLOAT before INT, as in the grammar),
# each after the whitespace before it (one match a token, not two).
_MASTER = regex(r"""[ \t\r\n\f\v]*(?:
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
_WS = regex(r"[ \t\r\n\f\v]*")
_ODD_DIGIT = regex(r"(?![0-9])\d")
_ASM = regex(r"asm\s*\{[^}]*\}", re.I)
# D3DX read the effect framework's own words in any case (`Technique`, `Pass`, `Compile`,
# `Sampler_State`); the HLSL keywords proper stay case-sensitive.
_FX_KEYWORDS = frozenset(("technique", "technique10", "technique11", "pass", "compile",
                          "sampler_state", "stateblock_state", "fxgroup"))

