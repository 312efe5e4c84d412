"""The FX lexer behind lark's lexer interface, for building the parse table only.

Input:  lark's lexer configuration (the grammar's terminals) when ``fxc.front.lalr`` builds the
        Lark object; parsing itself runs ``fxc.front.lexer._lex`` directly, without lark.
Output: the keyword and punctuation terminal maps the table keeps (``words``, ``punct``).
Invariants:
- This is the only front-end module that imports lark at import time, and only
  ``lalr.get_parser`` imports it (a class at module level: lark's cache pickles it by name).
"""
from __future__ import annotations

from typing import Any, Iterator

from lark.lexer import Lexer

from fxc.front.lexer import _lex


class _FxLexer(Lexer):
    """A one-regex lexer that asks the LALR parser which terminals its state accepts, the way
    lark's contextual lexer does, at a fraction of the cost:

    - a keyword is a keyword only where the parser accepts it, otherwise a name;
    - a name that is a built-in type or a pre-scanned struct/typedef name is a TYPENAME;
    - '>>', '>=' and '>>=' are split where only '>' can follow (`>>` closing two template
      lists, `>= 0.8` after an annotation list);
    - `asm { ... }` is one ASM_BLOCK token where a shader value can start.
    """
    __future_interface__ = 1

    def __init__(self, conf: Any) -> None:
        words: dict[str, str] = {}
        punct: dict[str, str] = {}
        for t in conf.terminals:
            if t.pattern.type == "str":
                (words if t.pattern.value[:1].isalpha() or t.pattern.value[:1] == "_"
                 else punct)[t.pattern.value] = t.name
        self.words = words
        self.punct = punct
        self.ignore = set(conf.ignore)

    def lex(self, lexer_state: Any, parser_state: Any) -> Iterator[Any]:
        # Our Token, not lark's: lark only builds the table with this lexer, it never parses.
        text = lexer_state.text.text if hasattr(lexer_state.text, "text") \
            else lexer_state.text
        return _lex(text, self.words, self.punct, parser_state.parse_conf.states,
                    parser_state.state_stack)
