"""Assignments to casts and constructors: ``(float2)p = v``, ``(float2x3)m = a``,
``(float[2])arr = r``, ``float4(a, b) = v``.

Input:  an ``ExprWriter`` (fxc/back/glsl/expr.py) and an assignment whose target is an
        ``ast.Cast`` or ``ast.Constructor`` (the checker accepted it as an lvalue).
Output: one GLSL statement: the value converted to the target's type in a temporary, then one
        assignment per scalar component into the variable components it designates.

Invariants (HLSL): a cast target designates components of its operand in componentwise order
(``fxc.back.glsl.flatten``) as ``types.view_positions`` says (the first ``flat_size(T)``, the
upper-left block of a matrix, a scalar's one component repeated); casts nest;
a constructor designates its arguments' components one after another; a swizzle picks the
components it names. Each value component is converted as the checker recorded
(``cm.components`` of the assignment: to the type of the component it lands in; in SM2/SM3
an ``(int2)`` view of a float does not truncate: ints are floats there).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from fxc.back.glsl import flatten as F
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import parse_matrix_swizzle, parse_swizzle
from fxc.sema.types import Numeric

if TYPE_CHECKING:
    from fxc.back.glsl.expr import ExprWriter


def is_scatter_target(e: ast.Expr) -> bool:
    return isinstance(e, (ast.Cast, ast.Constructor)) or (
        isinstance(e, ast.Member) and is_scatter_target(e.object))


def targets(w: "ExprWriter", e: ast.Expr) -> list[tuple[str, Numeric]]:
    """The writable scalar components ``e`` designates, in componentwise order."""
    if isinstance(e, ast.Cast):
        inner = targets(w, e.operand)
        return [inner[i] for i in T.view_positions(w.ty(e.operand), w.ty(e))]
    if isinstance(e, ast.Constructor):
        return [x for a in e.args for x in targets(w, a)]
    if isinstance(e, ast.Member):
        ot = w.ty(e.object)
        if isinstance(ot, Numeric):
            inner = targets(w, e.object)
            if ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols) or ()
                return [inner[r * ot.cols + c] for r, c in comps]
            return [inner[i] for i in parse_swizzle(e.name, ot.size) or ()]
    return F.leaves(w, w.lvalue(e), w.ty(e))


def assign(w: "ExprWriter", e: ast.Assign) -> str:
    """The GLSL statement for ``target = value``: each value component converted as the
    checker recorded (``cm.components[id(e)]``: to the type of the component it lands in),
    then to the type GLSL stores that component as (a matrix element: float)."""
    target, value = e.target, e.value
    tt = w.ty(target)
    dst = targets(w, target)
    recs = w.cm.components[id(e)]
    tmp = w.tmp()
    src = F.leaves(w, tmp, tt)
    writes = " ".join(
        f"{code} = {w.convert(w.convert(v, vt, r.dst), r.dst, Numeric(ct.base))};"
        for (code, ct), (v, vt), r in zip(dst, src, recs))
    return f"{{ {w.decl(tt, tmp)} = {w.value(value)}; {writes} }}"
