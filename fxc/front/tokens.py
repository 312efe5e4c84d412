"""The parser's tokens and syntax-error exceptions, without lark.

Input:  nothing at import (no lark: a compile whose parser table is cached never imports it).
Output: ``Token`` (what the lexer yields and the AST builder reads) and the exceptions the
        driver raises on a syntax error (``UnexpectedInput`` and its two kinds), which
        fxc/front/syntax_errors.py turns into located diagnostics.
Invariants:
- ``Token`` has the fields of lark's ``Token`` that the builder and the error reporting read:
  ``type``, ``value`` (the text), ``start_pos``, ``end_pos`` (offsets into the preprocessed
  text); ``str(token)`` is its text. It is a slotted object, not a ``str`` subclass as lark's
  is: the parser makes one per token, and a ``str`` subclass (a ``__dict__`` per token) cost
  a third of the lexer's time. Compare ``token.value``, never the token, with a string.
  None reaches the AST: the builder turns them into plain ``str``.
- ``UnexpectedToken.state`` is the driver's state (its rows and the state number), so the
  expected terminals come from the parse table itself.
"""
from __future__ import annotations

from typing import Any


class Token:
    """A terminal: its terminal name, the text as written and its offsets."""

    __slots__ = ("type", "value", "start_pos", "end_pos")

    def __init__(self, type: str, value: str, start_pos: int, end_pos: int) -> None:
        self.type = type
        self.value = value
        self.start_pos = start_pos
        self.end_pos = end_pos

    def __str__(self) -> str:
        return self.value

    def __repr__(self) -> str:
        return f"Token({self.type!r}, {self.value!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (Token, (self.type, self.value, self.start_pos, self.end_pos))


class UnexpectedInput(Exception):
    """A syntax error the driver stopped at (lark's name for the same idea)."""

    pos_in_stream: int | None = None


class UnexpectedCharacters(UnexpectedInput):
    """No token starts at ``pos_in_stream``."""

    def __init__(self, text: str, pos: int) -> None:
        super().__init__(f"no token at offset {pos}")
        self.pos_in_stream = pos
        self.line = text.count("\n", 0, pos) + 1
        self.column = pos - text.rfind("\n", 0, pos)


class UnexpectedToken(UnexpectedInput):
    """The parser's state accepts none of ``token``'s kind; ``expected`` is what it accepts."""

    def __init__(self, token: Token, expected: set[str], state: Any = None) -> None:
        super().__init__(f"unexpected {token.type} at offset {token.start_pos}")
        self.token = token
        self.expected = expected
        self.state = state
        self.pos_in_stream = token.start_pos
