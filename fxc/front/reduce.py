"""What one LALR reduction does: the stack's values, and one function per grammar rule.

Input:  a grammar rule as the parse table stores it (``Spec``: origin, alias, lark's
        ``keep_all_tokens`` and ``expand1`` options, and the expansion's symbols as
        (name, is terminal, filtered out)), and at parse time the rule's children from the
        driver's value stack with the ``_ToAst`` of the parse in progress.
Output: ``reduction(spec, written)``, the function the driver (fxc/front/lalr.py) calls for
        that rule: ``fn(children, ast) -> _V``, from ``written`` (fxc/front/reductions.py, one
        function per rule of fx.lark written out by fxc/front/reduce_gen.py) where it has the
        rule, else the generic one.
Invariants:
- Every stack value is a ``Token`` (a terminal) or a ``_V`` (a rule's value); both carry
  ``start_pos``/``end_pos``, so a rule's span runs from its first child's start to its last
  child's end, filtered punctuation included (0, 0 for an empty rule).
- What a reduction keeps is lark's tree shaping, done in one step: filtered terminals
  (anonymous punctuation) are dropped unless the rule keeps all tokens (``!rule``); the
  children of an inlined rule (``_rule``) are spliced into its parent (a ``_V`` with
  ``flat``); a ``?rule`` with one kept child passes it through; any other rule calls its
  ``_ToAst`` method (the alias, else the rule's name; ``pass`` is ``pass_``) with the
  ``_V`` it returns as the span (``start_pos``/``end_pos``) and the kept values.
- The written-out functions and the generic one (``_generic``) do the same thing; the
  written-out one is found by the rule's ``spec_key``. A written-out function also depends
  on the shape of the rules below it, so fxc/front/lalr.py passes the written-out table only
  for the grammar it was generated from (``reductions.GRAMMAR``): a grammar edited without
  regenerating gets the generic reductions throughout, so parsing stays right (only slower)
  while tests/front/test_reductions.py fails until it is regenerated.
"""
from __future__ import annotations

from typing import Any, Callable, Mapping

from fxc.front.ast_builder import _ToAst

# (origin, alias, keep_all_tokens, expand1, ((symbol, is_terminal, filter_out), ...))
Spec = tuple[str, "str | None", bool, bool, tuple[tuple[str, bool, bool], ...]]
Reduction = Callable[[list, _ToAst], Any]


class _V:
    """A rule's value on the parser's stack, with the offsets its tokens cover."""
    __slots__ = ("value", "start_pos", "end_pos", "flat")

    def __init__(self, value: Any, start: int, end: int, flat: bool = False) -> None:
        self.value = value
        self.start_pos = start
        self.end_pos = end
        self.flat = flat          # an inlined rule's children, spliced into the parent


def _first_child(children: list, ast: _ToAst) -> Any:
    """``?unary: postfix`` and the like: the child's value, with its span, passes through.
    The driver tests for this function by identity and does the same without a call."""
    return children[0]


def spec_key(spec: Spec) -> Spec:
    """The rule's key in fxc/front/reductions.py's table: the spec itself, a tuple of strings,
    None and bools, hashed as it is (its repr, the key before, was ~7 M instructions of the
    parser table's load: one per rule of ~640, in every process)."""
    return tuple(spec)  # type: ignore[return-value]


def method_name(spec: Spec) -> str:
    name = spec[1] or spec[0]
    return "pass_" if name == "pass" else name


def is_inline(spec: Spec) -> bool:
    return spec[0].startswith("_") and not spec[1]


def passes_child(spec: Spec) -> bool:
    origin, alias, _keep_all, expand1, expansion = spec
    return bool(expand1) and not alias and len(expansion) == 1 and not expansion[0][1] \
        and not expansion[0][0].startswith("_")


def reduction(spec: Spec, written: Mapping[Spec, Reduction] | None = None) -> Reduction:
    """The function for ``spec``: the written-out one where ``written`` has it, else the
    generic one."""
    if passes_child(spec):
        return _first_child
    if written is not None:
        fn = written.get(spec_key(spec))
        if fn is not None:
            return fn
    return _generic(spec)


def _generic(spec: Spec) -> Reduction:
    origin, alias, keep_all, expand1, expansion = spec
    name = method_name(spec)
    keep = tuple(keep_all or not (is_term and filtered) for _s, is_term, filtered in expansion)
    inline = is_inline(spec)
    expand1 = bool(expand1) and not alias
    method: Any = getattr(_ToAst, name, None)
    if not inline and method is None:
        def method(_self: Any, _meta: Any, _vals: list) -> Any:
            raise RuntimeError(f"grammar rule '{name}' has no builder method")

    def generic(children: list, ast: _ToAst) -> _V:
        vals: list = []
        for c, k in zip(children, keep):
            if type(c) is _V:
                if not c.flat:
                    vals.append(c.value)
                elif vals or c is not children[0]:
                    vals.extend(c.value)
                else:
                    # Left-recursive `x*` helpers: grow the first child's list in place
                    # instead of copying it at every item (quadratic on long files).
                    vals = c.value
            elif k:
                vals.append(c)
        if children:
            v = _V(None, children[0].start_pos, children[-1].end_pos)
        else:
            v = _V(None, 0, 0)
        if inline:
            v.value, v.flat = vals, True
        elif expand1 and len(vals) == 1:
            v.value = vals[0]
        else:
            v.value = method(ast, v, vals)
        return v

    return generic
