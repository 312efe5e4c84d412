"""Evaluation of ``#if`` / ``#elif`` constant expressions (C99 6.10.1).

Input:  the directive's tokens after macro expansion and ``defined`` replacement (``Tok`` list)
        and the directive's name token (where an empty expression is reported).
Output: the expression's integer value (``_Expr(...).value()``), or ``_ExprError`` carrying a
        code (E0111 syntax, E0112 division by zero) and the token to point at.
Invariants:
- Precedence climbing over C's binary operators, ``?:`` and unary ``+ - ! ~``; division
  truncates toward zero as in C; identifiers left after expansion are 0 (``true`` is 1).
- Operands not evaluated (the untaken side of ``&&``, ``||``, ``?:``) never raise division
  errors, as C requires.
"""
from __future__ import annotations

import re

from fxc.codecache import regex
from fxc.front.pp_lexer import CHR, ID, NUM, PUNCT, Tok


class _ExprError(Exception):
    def __init__(self, code: str, msg: str, tok: Tok | None) -> None:
        super().__init__(msg)
        self.code, self.msg, self.tok = code, msg, tok


_INT_RE = regex(r"(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)([uUlL]*)$")


class _Expr:
    """Evaluates a #if constant expression (C99 6.10.1) by precedence climbing."""

    _BIN = {"||": 1, "&&": 2, "|": 3, "^": 4, "&": 5, "==": 6, "!=": 6, "<": 7, ">": 7,
            "<=": 7, ">=": 7, "<<": 8, ">>": 8, "+": 9, "-": 9, "*": 10, "/": 10, "%": 10}

    def __init__(self, toks: list[Tok], where: Tok) -> None:
        self.toks = toks
        self.i = 0
        self.where = where

    def peek(self) -> Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self) -> Tok:
        t = self.peek()
        if t is None:
            last = self.toks[-1] if self.toks else self.where
            raise _ExprError("E0111", "unexpected end of #if expression", last)
        self.i += 1
        return t

    def value(self) -> int:
        v = self.cond(True)
        t = self.peek()
        if t is not None:
            raise _ExprError("E0111", f"unexpected '{t.text}' in #if expression", t)
        return v

    def cond(self, ev: bool) -> int:
        c = self.binary(1, ev)
        t = self.peek()
        if t is None or t.text != "?":
            return c
        self.i += 1
        a = self.cond(ev and c != 0)
        t = self.take()
        if t.text != ":":
            raise _ExprError("E0111", "expected ':' in #if expression", t)
        b = self.cond(ev and c == 0)
        return a if c else b

    def binary(self, level: int, ev: bool) -> int:
        lhs = self.unary(ev)
        while True:
            t = self.peek()
            prec = self._BIN.get(t.text) if t is not None and t.kind == PUNCT else None
            if t is None or prec is None or prec < level:
                return lhs
            self.i += 1
            op = t.text
            if op == "&&":
                rhs = self.binary(prec + 1, ev and lhs != 0)
                lhs = int(bool(lhs) and bool(rhs))
            elif op == "||":
                rhs = self.binary(prec + 1, ev and lhs == 0)
                lhs = int(bool(lhs) or bool(rhs))
            else:
                rhs = self.binary(prec + 1, ev)
                lhs = self.apply(op, lhs, rhs, ev, t)

    @staticmethod
    def apply(op: str, a: int, b: int, ev: bool, t: Tok) -> int:
        if op in ("/", "%"):
            if b == 0:
                if ev:
                    raise _ExprError("E0112", "division by zero in #if expression", t)
                return 0
            q = abs(a) // abs(b) * (1 if (a >= 0) == (b >= 0) else -1)  # C truncates
            return q if op == "/" else a - q * b
        if op in ("<<", ">>"):
            if b < 0 or b > 63:
                return 0
            return a << b if op == "<<" else a >> b
        return {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b,
                "<": lambda: int(a < b), ">": lambda: int(a > b), "<=": lambda: int(a <= b),
                ">=": lambda: int(a >= b), "==": lambda: int(a == b),
                "!=": lambda: int(a != b), "&": lambda: a & b, "|": lambda: a | b,
                "^": lambda: a ^ b}[op]()

    def unary(self, ev: bool) -> int:
        t = self.take()
        if t.kind == PUNCT:
            if t.text == "(":
                v = self.cond(ev)
                c = self.take()
                if c.text != ")":
                    raise _ExprError("E0111", "expected ')' in #if expression", c)
                return v
            if t.text in ("+", "-", "!", "~"):
                v = self.unary(ev)
                return {"+": v, "-": -v, "!": int(not v), "~": ~v}[t.text]
        if t.kind == NUM:
            m = _INT_RE.match(t.text)
            if m is None:
                raise _ExprError("E0111", f"'{t.text}' is not an integer constant", t)
            return int(m.group(1), 0) if not re.fullmatch(r"0[0-7]+", m.group(1)) \
                else int(m.group(1), 8)
        if t.kind == ID:
            return 1 if t.text == "true" else 0  # C99 6.10.1p4: other identifiers are 0
        if t.kind == CHR:
            body = t.text[1:-1]
            try:
                s = body.encode("latin-1").decode("unicode_escape")
            except (UnicodeDecodeError, UnicodeEncodeError):
                s = body
            return ord(s[0]) if s else 0
        raise _ExprError("E0111", f"unexpected '{t.text}' in #if expression", t)

