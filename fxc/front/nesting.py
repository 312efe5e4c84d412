"""How deeply preprocessed FX text nests, measured on its tokens before it is parsed.

Input:  the preprocessor's output text and the ``nesting-depth`` limit (fxc/limits.py).
Output: ``None``, or the offset of the first token at which the syntax tree would nest deeper
        than the limit, with what nests there.

Why before parsing: the parser is iterative, but every later stage walks the tree recursively,
and a 150 KB ``else if`` chain 5000 deep took 4 s and 1 GB of stack there. Counting on tokens
is linear, cheap, and names the construct while nothing has been built.

What counts, per bracket level (``(``, ``[``, ``{``), as the tree it becomes:
- each open bracket: one level;
- each ``else if`` of one chain (the chain ends at a statement that is not ``else``);
- each ``?`` of one expression (``a ? b : c ? d : e`` nests to the right);
- a run of prefix operators (``- - - x``, ``!!!!x``);
- a run of binary operators in one expression counts one level per 32: a sum of 400 terms,
  as generated kernels write, is 12 deep, but 400,000 terms (a left-deep tree) is refused.
Invariant: for every input the answer depends only on the tokens (never on a clock or on
Python's recursion limit).
"""
from __future__ import annotations

import re

from fxc.codecache import regex

_TOKEN = regex(r"""
  [ \t\r\n\f\v]+
| //[^\n]*
| /\*.*?(?:\*/|\Z)
| "[^"\\\n]*(?:\\.[^"\\\n]*)*"?
| (?P<id>[A-Za-z_][A-Za-z0-9_]*)
| [0-9.][0-9A-Za-z_.]*(?:[eE][+-][0-9]+[A-Za-z]*)?
| (?P<op>>>=|<<=|\+\+|--|&&|\|\||==|!=|<=|>=|<<|>>|\+=|-=|\*=|/=|%=|&=|\|=|\^=|.)
""", re.S | re.X)
_OPEN = {"(": ")", "[": "]", "{": "}"}
_CLOSE = frozenset(_OPEN.values())
_PREFIX = frozenset(("-", "+", "!", "~", "++", "--"))
_BINARY = frozenset(("+", "-", "*", "/", "%", "<<", ">>", "<", ">", "<=", ">=", "==", "!=",
                     "&", "|", "^", "&&", "||", "="))
BINARY_PER_LEVEL = 32


class _Level:
    __slots__ = ("chain", "ternary", "binary", "after_stmt")

    def __init__(self) -> None:
        self.chain = 0          # else-if links of the current chain
        self.ternary = 0        # '?' in the current expression
        self.binary = 0         # binary operators in the current expression
        self.after_stmt = False  # a statement just ended: only 'else' continues a chain

    def depth(self) -> int:
        return 1 + self.chain + self.ternary + self.binary // BINARY_PER_LEVEL


def depth_bound(text: str) -> int:
    """An upper bound of every depth ``too_deep`` can reach in ``text``, from character counts
    (C speed, no token loop): the levels are at most the open brackets, a level's else-if
    chain at most the ``if``s, its ternaries at most the ``?``s, the prefix run at most the
    ``+ - ! ~`` characters, and the binary operators (each holding one of ``+-*/%<>=&|^``) at
    most those characters, 32 a level."""
    c = text.count
    binary = sum(c(ch) for ch in "+-*/%<>=&|^")
    return (1 + c("(") + c("[") + c("{") + c("if") + c("?")
            + c("+") + c("-") + c("!") + c("~") + binary // BINARY_PER_LEVEL + 1)


def too_deep(text: str, limit: int) -> tuple[int, str] | None:
    """(offset, what) of the first token nesting deeper than ``limit``, or None."""
    if depth_bound(text) <= limit:
        return None           # every effect a person writes: no need to count tokens
    return _count(text, limit)


def _count(text: str, limit: int) -> tuple[int, str] | None:
    """``too_deep`` by the tokens."""
    levels = [_Level()]
    total = 1             # sum of depth() over ``levels``, kept incrementally
    prefix_run = 0
    prev_op = True        # whether the previous token was an operator (or nothing)
    prev_else = False
    for m in _TOKEN.finditer(text):
        op, ident = m.group("op"), m.group("id")
        if op is None and ident is None:
            if m.group()[:1] not in " \t\r\n\f\v/":
                prev_op = prev_else = False   # a number or a string
                prefix_run = 0
                levels[-1].after_stmt = False
            continue
        top = levels[-1]
        before = top.depth()
        if ident is not None:
            if top.after_stmt and ident != "else":
                top.chain = 0
            top.after_stmt = False
            if ident == "if" and prev_else:
                top.chain += 1
            prev_else = ident == "else"
            prev_op = False
            prefix_run = 0
        else:
            if top.after_stmt and op != ";":
                top.chain = 0
                top.after_stmt = False
            prev_else = False
            if op in _OPEN:
                levels.append(_Level())
                total += 1
                prev_op = True
                prefix_run = 0
            elif op in _CLOSE:
                if len(levels) > 1:
                    total -= levels.pop().depth()
                    levels[-1].after_stmt = op == "}"
                prev_op = False
                prefix_run = 0
                continue
            elif op in (";", ","):
                top.ternary = top.binary = 0
                top.after_stmt = op == ";"
                prev_op = True
                prefix_run = 0
            elif prev_op and op in _PREFIX:
                prefix_run += 1
            else:
                if op == "?":
                    top.ternary += 1
                elif op in _BINARY:
                    top.binary += 1
                prev_op = True
                prefix_run = 0
        total += top.depth() - before if levels[-1] is top else 0
        if total + prefix_run > limit:
            return m.start(), _blame(levels, prefix_run)
    return None


def _blame(levels: list[_Level], prefix_run: int) -> str:
    """The construct that contributes most to the depth reached."""
    parts = {"brackets ('(', '[', '{')": len(levels) - 1,
             "an 'else if' chain": sum(lv.chain for lv in levels),
             "a '?:' chain": sum(lv.ternary for lv in levels),
             "a chain of binary operators": sum(lv.binary // BINARY_PER_LEVEL for lv in levels),
             "a run of prefix operators": prefix_run}
    return max(parts, key=lambda k: parts[k])
