"""The one table of standard numerically stable rewrites, used by ``fxc stability``.

Input:  a source expression (``fxc.front.ast`` node) where float32 lost precision, a function
        giving the source text of a sub-expression, and how the loss showed (``kind``).
Output: ``suggest`` -> the stable form as HLSL text, or None where no standard form exists;
        ``domain(name)`` -> the row of an intrinsic with a domain (pow, sqrt, log, acos, ...),
        whose float32-only NaN/Inf is reported at the call even when rounding upstream pushed
        the argument out of the domain (the rewrite belongs at the call);
        ``overflow_guard(name)``: an intrinsic whose float32 overflow has a standard guard
        (exp, exp2: the result does not fit float32, but a clamp of the argument is the fix).
Invariants: this is the only table of rewrites (``fxc stability``'s suggestions and
        ``fxc.analysis.precision``'s exemptions both read it); ``suggest`` builds its text from
        the source's own sub-expressions, or gives None.

Kinds (``fxc.analysis.precision.Finding.kind``): 'rounding' (both values finite, float32 lost
bits), 'collapse' (float32 gave 0 where float64 did not: an intermediate over/underflowed, e.g.
normalize of a huge vector), 'Inf' / 'NaN' (float32 gave Inf/NaN where float64 is finite).

Each row names the unstable shape, the rewrite, and why it is stable:
- ``1 - cos(x)`` -> ``2*sin(x/2)^2``: no subtraction of nearly equal numbers for small x;
- ``a*a - b*b`` -> ``(a-b)*(a+b)``: ``a-b`` is exact for close a, b (Sterbenz), so only one
  rounding is amplified instead of two products' roundings;
- ``length``/``distance``/``normalize`` of huge or tiny vectors: ``dot(v, v)`` over/underflows
  (|v| > 1.8e19 or < 1e-19 in float32); dividing by the largest |component| first keeps the
  squares near 1;
- ``acos``/``asin`` near +-1 are ill-conditioned: the angle between unit vectors a, b is
  ``2*atan2(length(a-b), length(a+b))`` (Kahan), accurate for every angle; suggested with the
  clamp for an unclamped argument, while ``acos``/``asin`` of an argument clamped into [-1, 1]
  (``clamp(x, -1, 1)``, ``saturate(x)``, ``min``/``max`` with constants:
  ``clamped_to_domain``) is the table's stable form and is not reported (it returns the angle
  of the rounded argument exactly as well as float32 can: the rounding came from upstream);
- ``pow``/``sqrt``/``log`` of an argument that rounding made slightly negative (zero): clamp
  it to the domain; ``acos``/``asin`` of 1 + epsilon (a dot of unit vectors): clamp to [-1, 1];
- ``exp``/``exp2`` overflow: clamp the argument to float32's range (88.72 / 128).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from fxc.front import ast

Text = Callable[[Any], str]

# ``m`` in the scaled forms: the largest absolute component of the vector (``{m}`` in the
# templates, spelt for the vector's size by ``max_abs``; a float3 where the size is unknown)
_MAX_ABS = "{m}"


def max_abs(size: int | None) -> str:
    """``m = ...``: the largest absolute component of an n-component ``v`` in HLSL (only
    components v has: ``v.z`` of a float2 does not compile)."""
    comps = [f"abs(v.{c})" for c in "xyzw"[:max(1, min(size or 3, 4))]]
    expr = comps[-1]
    for c in reversed(comps[:-1]):
        expr = f"max({c}, {expr})"
    return "m = " + (expr if len(comps) > 1 else "abs(v)")


@dataclass(frozen=True, slots=True)
class Row:
    name: str                       # the intrinsic
    template: str                   # the stable form; {x} first argument, {y} second
    kinds: tuple[str, ...]          # the kinds of loss the form fixes
    domain: str | None = None       # the argument's domain, for a float32-only NaN there
    overflow_guard: bool = False    # its overflow is fixed by clamping the argument


TABLE: dict[str, Row] = {r.name: r for r in (
    Row("acos", "acos(clamp({x}, -1, 1))", ("NaN",), domain="[-1, 1]"),
    Row("asin", "asin(clamp({x}, -1, 1))", ("NaN",), domain="[-1, 1]"),
    Row("sqrt", "sqrt(max({x}, 0))", ("NaN",), domain=">= 0"),
    Row("rsqrt", "rsqrt(max({x}, 1e-30))", ("NaN", "Inf"), domain="> 0"),
    Row("log", "log(max({x}, 1e-30))", ("NaN", "Inf"), domain="> 0"),
    Row("log2", "log2(max({x}, 1e-30))", ("NaN", "Inf"), domain="> 0"),
    Row("log10", "log10(max({x}, 1e-30))", ("NaN", "Inf"), domain="> 0"),
    Row("pow", "pow(max({x}, 0), {y})  (or pow(abs({x}), {y}) for a signed base)", ("NaN",),
        domain=">= 0"),
    Row("exp", "exp(min({x}, 88))", ("Inf",), overflow_guard=True),
    Row("exp2", "exp2(min({x}, 127))", ("Inf",), overflow_guard=True),
    Row("length", "m * length(v / m) with v = {x}, " + _MAX_ABS, ("Inf", "collapse", "rounding")),
    Row("distance", "m * length(v / m) with v = {x} - {y}, " + _MAX_ABS,
        ("Inf", "collapse", "rounding")),
    Row("normalize", "normalize(v / m) with v = {x}, " + _MAX_ABS + " (m > 0)",
        ("NaN", "Inf", "collapse")),
)}


# acos/asin are ill-conditioned near +-1 (a 1-ulp rounding of the argument moves the angle by
# 2^-12): for the angle between unit vectors a and b the standard accurate form is atan2's.
ANGLE = "for an angle between unit vectors a, b: 2 * atan2(length(a - b), length(a + b))"
SEVERITY = ("NaN", "Inf", "collapse", "rounding")


Const = Callable[[Any], "float | None"]

# The interval an argument already clamped to it cannot leave: acos/asin of such an argument is
# the table's own stable form (their row), so it is never reported, whatever rounding the
# argument carried in (that loss belongs to the expression that computed it).
_DOMAIN_INTERVAL = {"acos": (-1.0, 1.0), "asin": (-1.0, 1.0)}
_FULL = (float("-inf"), float("inf"))


def bounds(e: Any, const: Const) -> tuple[float, float]:
    """The interval ``e``'s value is clamped to by its own form: ``saturate(x)`` (0, 1),
    ``clamp(x, lo, hi)`` with constant bounds, ``min``/``max`` with a constant (nested:
    ``min(max(x, -1), 1)``); (-inf, inf) for anything else."""
    if not isinstance(e, ast.Call):
        return _FULL
    if e.name == "saturate" and len(e.args) == 1:
        return (0.0, 1.0)
    if e.name == "clamp" and len(e.args) == 3:
        lo, hi = const(e.args[1]), const(e.args[2])
        inner = bounds(e.args[0], const)
        return (max(inner[0], lo if lo is not None else -float("inf")),
                min(inner[1], hi if hi is not None else float("inf")))
    if e.name in ("min", "max") and len(e.args) == 2:
        for x, b in ((e.args[0], e.args[1]), (e.args[1], e.args[0])):
            c = const(b)
            if c is None:
                continue
            lo, hi = bounds(x, const)
            return (lo, min(hi, c)) if e.name == "min" else (max(lo, c), hi)
    return _FULL


def clamped_to_domain(e: Any, const: Const) -> bool:
    """``acos``/``asin`` whose argument is clamped into [-1, 1] by its own form (``acos(clamp(c,
    -1, 1))``, ``asin(saturate(c))``): the stable form of their row, not to be reported."""
    if not isinstance(e, ast.Call) or e.name not in _DOMAIN_INTERVAL or len(e.args) != 1:
        return False
    lo, hi = bounds(e.args[0], const)
    dlo, dhi = _DOMAIN_INTERVAL[e.name]
    return dlo <= lo and hi <= dhi


def domain(name: str) -> Row | None:
    r = TABLE.get(name)
    return r if r is not None and r.domain is not None else None


def overflow_guard(name: str) -> bool:
    r = TABLE.get(name)
    return r is not None and r.overflow_guard


def _is_one(e: Any) -> bool:
    return isinstance(e, (ast.FloatLit, ast.IntLit)) and e.value == 1


def _square_of(e: Any, text: Text) -> str | None:
    """``a`` when ``e`` is ``a * a`` (or ``pow(a, 2)``), else None."""
    if isinstance(e, ast.Binary) and e.op == "*" and text(e.left) == text(e.right):
        return text(e.left)
    if isinstance(e, ast.Call) and e.name == "pow" and len(e.args) == 2 and \
            isinstance(e.args[1], (ast.FloatLit, ast.IntLit)) and e.args[1].value == 2:
        return text(e.args[0])
    return None


def _paren(s: str) -> str:
    return s if s.replace("_", "").replace(".", "").isalnum() else f"({s})"


_PI_2 = "1.5707963"


def suggest_all(e: Any, text: Text, kinds: list[str],
                size_of: Callable[[Any], int | None] | None = None) -> str | None:
    """The stable forms for every kind of loss seen at ``e``, most severe first, joined."""
    out: list[str] = []
    for k in sorted(set(kinds), key=SEVERITY.index):
        s = suggest(e, text, k, size_of)
        if s is not None and s not in out:
            out.append(s)
    return "; ".join(out) or None


def suggest(e: Any, text: Text, kind: str = "rounding",
            size_of: Callable[[Any], int | None] | None = None) -> str | None:
    """The standard stable form of ``e`` for a loss of ``kind`` (module doc), or None;
    ``size_of(expr)`` gives an argument's component count (the scaled forms name only the
    components the vector has)."""
    if isinstance(e, ast.Binary) and e.op == "-":
        lt, rt = e.left, e.right
        if _is_one(lt) and isinstance(rt, ast.Call) and rt.name == "cos" and len(rt.args) == 1:
            h = f"{_paren(text(rt.args[0]))} / 2"
            return f"2 * sin({h}) * sin({h})"
        a, b = _square_of(lt, text), _square_of(rt, text)
        if a is not None and b is not None:
            return f"({a} - {b}) * ({a} + {b})"
        return None
    if not isinstance(e, ast.Call) or not e.args:
        return None
    if e.name in ("acos", "asin") and kind in ("rounding", "collapse"):
        arg = e.args[0]
        if isinstance(arg, ast.Call) and arg.name == "dot" and len(arg.args) == 2:
            x, y = text(arg.args[0]), text(arg.args[1])
            angle = f"2 * atan2(length({x} - {y}), length({x} + {y}))"
            return angle if e.name == "acos" else f"{_PI_2} - {angle}"
        return ANGLE if e.name == "acos" else f"{_PI_2} - (the acos form: {ANGLE})"
    row = TABLE.get(e.name)
    if row is None or kind not in row.kinds:
        return None
    args = [text(a) for a in e.args]
    size = size_of(e.args[0]) if size_of is not None else None
    return row.template.format(x=args[0], y=args[1] if len(args) > 1 else "", m=max_abs(size))
