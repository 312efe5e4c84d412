"""The FX abstract syntax tree: the parser's output and the checker's input.

Input:  built only by ``fxc.front.parse`` from the preprocessed text.
Output: a ``Module`` whose ``items`` are the top-level declarations in source order.

Invariants (what later stages may rely on):
- Every node is a frozen, slotted dataclass-like ``Node`` whose first field is ``span``
  (offsets into the expanded text; ``Module.source_map`` turns them into file/line/column).
  The node classes are declared once, in ``ast.cfg``, and generated into ``ast_nodes.py``
  (``python -m fxc.front.ast_gen``); they behave as ``@dataclass(frozen=True, slots=True)``
  (``dataclasses.fields``/``replace`` work) without that decorator's cost at import.
- Child sequences are tuples. Names are plain ``str`` as written (case kept).
- One ``Variable`` per declarator: ``float a, b = 1;`` becomes two Variables.
- Types are syntax here (``TypeRef``); ``vector<float,4>`` is normalised by the parser to
  ``TypeRef('float4')`` and ``matrix<float,4,4>`` to ``TypeRef('float4x4')``; bare ``vector`` and
  ``matrix`` mean float4 / float4x4. Template objects keep their argument: ``Texture2D<float4>``
  is ``TypeRef('Texture2D', (TypeRef('float4'),))``.
- Adjacent string literals are already concatenated into one ``StringLit``.
- ``<tex>`` in a state value (``Texture = <tex>;``) is an ``Ident`` with ``angle=True``.
- State names keep their spelling; the effect model matches them case-insensitively.
- Nothing outside the front end ever sees a ``lark.Tree``.
"""
from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from itertools import compress
from operator import attrgetter
from typing import Any

from fxc.front.ast_nodes import *  # noqa: F401,F403  (every node class and Expr/Stmt/Decl)
from fxc.front.ast_nodes import Function, Node
from fxc.source import SourceMap, Span  # noqa: F401  (re-exported: the nodes' span types)


def children(node: object) -> tuple[object, ...]:
    """Every child node of ``node`` (generic walks and printing, pycparser-style)."""
    out: list[object] = []
    _append_children(node, out)
    return tuple(out)


# A function's nodes in walk order, kept for the next walk of the same function: the
# checker, the entry restrictions, reachability, object copies, the IR builder, registers and
# the profile check each walk every reached function, once per stage that reaches it, so a
# batch of the samples walked 214 roots 1,459 times (52,674 node visits for 4,629 nodes).
# The tree is immutable, so the list is the walk; the entry holds its node, so the id cannot
# be reused while the entry is there. Bounded (emptied when full): a long-running process
# (the runtime, the conformance runner) keeps at most this many functions alive.
_FLAT: dict[int, tuple[object, "Nodes"]] = {}
FLAT_MAX = 2048


class Nodes:
    """The nodes of one walk: ``all`` (in walk order) and ``of(classes)``, those of the given
    node classes in walk order. Each step of checking and lowering looks at a few kinds of
    node (calls, variables, assignments ...); asking the walk of a function for them means
    its nodes are not visited again, in Python, by every step of every stage that reaches
    it. The classes are final (generated from ast.cfg), so ``type(n) in classes`` is
    ``isinstance``. A subset is picked in C (``compress`` over the nodes' classes, listed
    once) and kept."""
    __slots__ = ("all", "_kinds", "_of")

    def __init__(self, nodes: tuple[Any, ...]) -> None:
        self.all = nodes
        self._kinds: list[type] | None = None           # type(n) of each node, in order
        self._of: dict[tuple[type, ...], tuple[Any, ...]] = {}

    def of(self, classes: tuple[type, ...]) -> tuple[Any, ...]:
        got = self._of.get(classes)
        if got is None:
            kinds = self._kinds
            if kinds is None:
                kinds = self._kinds = list(map(type, self.all))
            got = self._of[classes] = tuple(compress(self.all, map(
                frozenset(classes).__contains__, kinds)))
        return got


def nodes(node: object) -> Nodes:
    """``walk(node)`` as a ``Nodes``; a function's is kept with its walk (``_FLAT``)."""
    if type(node) is Function:
        hit = _FLAT.get(id(node))
        if hit is None or hit[0] is not node:
            if len(_FLAT) >= FLAT_MAX:
                _FLAT.clear()
            hit = _FLAT[id(node)] = (node, Nodes(tuple(_flatten(node))))
        return hit[1]
    return Nodes(tuple(_walk(node)))


def walk(node: object) -> Iterator[Any]:
    """Pre-order iteration over ``node`` and all its descendants."""
    if type(node) is Function:
        return iter(nodes(node).all)
    return _walk(node)


# How deep ``_flatten`` recurses before it hands a subtree to ``_walk`` (whose stack is a
# list): a tree as deep as a long ``a + b + ... + z`` chain must not meet Python's recursion
# limit here.
_FLAT_DEPTH = 100


def _flatten(node: object) -> list[Any]:
    """``list(_walk(node))``, made by recursion: a function's tree is flattened once per
    compile (``nodes``), and a call per node costs less than the generator's stack work
    (a sixth fewer instructions over the samples' functions). Below ``_FLAT_DEPTH`` a
    subtree's nodes come from ``_walk``: the same pre-order."""
    out: list[Any] = []
    append = out.append
    getters = _CHILD_GET

    def visit(n: object, depth: int) -> None:
        append(n)
        try:
            getter = getters[type(n)]
        except KeyError:
            getter = _child_getter(type(n))
        if getter is None:
            return
        for v in getter(n):
            if isinstance(v, tuple):
                for x in v:
                    if isinstance(x, Node):
                        if depth < _FLAT_DEPTH:
                            visit(x, depth + 1)
                        else:
                            out.extend(_walk(x))
            elif isinstance(v, Node):
                if depth < _FLAT_DEPTH:
                    visit(v, depth + 1)
                else:
                    out.extend(_walk(v))
    visit(node, 0)
    return out


def _walk(node: object) -> Iterator[Any]:
    # ``_append_children`` written out: this loop visits every node of every walk.
    stack = [node]
    pop = stack.pop
    push = stack.append
    getters = _CHILD_GET
    while stack:
        n = pop()
        yield n
        try:
            getter = getters[type(n)]
        except KeyError:
            getter = _child_getter(type(n))
        if getter is None:
            continue
        kids: list[object] = []
        for v in getter(n):
            if isinstance(v, tuple):
                if v:
                    kids += [x for x in v if isinstance(x, Node)]
            elif isinstance(v, Node):
                kids.append(v)
        if len(kids) == 1:
            push(kids[0])
        elif kids:
            kids.reverse()
            stack += kids


# Per node class, the fields that can hold a child node: every field but the span and those
# whose declared type (ast.cfg) is a plain value (str, int, tuple[str, ...], ...). The walks
# above run over every tree several times per entry point, so they look a class up once
# instead of reading every field of every node, and read its child fields with one
# ``attrgetter`` call (a tuple of them; None for a class without child fields).
_VALUE_TYPES = frozenset(("str", "int", "float", "bool", "None"))
_CHILD_FIELDS: dict[type, tuple[str, ...]] = {}
_CHILD_GET: dict[type, "Callable[[object], tuple[Any, ...]] | None"] = {}


def _child_fields(cls: type) -> tuple[str, ...]:
    names = []
    hints = getattr(cls, "__annotations__", {}) if issubclass(cls, Node) else {}
    for name in getattr(cls, "__match_args__", ()):         # the fields in order
        if name in ("span", "source_map"):
            continue
        words = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", str(hints.get(name, "?"))))
        if words and words <= _VALUE_TYPES | {"tuple"}:
            continue
        names.append(name)
    fields = tuple(names)
    _CHILD_FIELDS[cls] = fields
    return fields


def _child_getter(cls: type) -> "Callable[[object], tuple[Any, ...]] | None":
    fields = _CHILD_FIELDS.get(cls)
    if fields is None:
        fields = _child_fields(cls)
    getter: Callable[[object], tuple[Any, ...]] | None = None
    if len(fields) == 1:
        one = attrgetter(fields[0])
        getter = lambda node: (one(node),)                    # noqa: E731
    elif fields:
        getter = attrgetter(*fields)
    _CHILD_GET[cls] = getter
    return getter


def _append_children(node: object, out: list[object]) -> None:
    cls = type(node)
    try:
        getter = _CHILD_GET[cls]
    except KeyError:
        getter = _child_getter(cls)
    if getter is None:
        return
    for v in getter(node):
        if isinstance(v, tuple):
            if v:
                out += [x for x in v if isinstance(x, Node)]
        elif isinstance(v, Node):
            out.append(v)
