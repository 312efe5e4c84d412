"""The one constant evaluator: HLSL's int32/float32 folding for the checker, the effect model,
lowering and (through ``fxc.sema.rules``) the reference interpreter.

Input:  an ``ast`` expression and either
        - the checker's types (``Folder``: ``type_of``/``value_of``/``call_of`` callbacks), or
        - nothing but a name resolver (``evaluate(expr, lookup)``: the effect model's initial
          values, annotations and state values, and lowering's loop bounds, where identifiers
          such as ``Linear`` or ``TRUE`` are state symbols and no types are known).
Output: ``Folder.fold`` -> ``Const`` (the type and the flat components, row by row) or None;
        ``evaluate`` -> a Python value: ``bool``, ``int``, ``float``, ``str`` (string
        literals), ``Sym`` (a bare identifier the resolver does not know), or a flat ``list``
        of those for vectors, constructors and ``{ }`` lists (HLSL initialisers are flat).

Invariants:
- Every operator, conversion and intrinsic folds through the same code in both entry points:
  ``fxc.sema.rules`` (operators and conversions) and the ``ref`` of the intrinsic's row in
  ``fxc.sema.intrinsics.TABLE``, evaluated in float32 (double stays float64). So ``int K = 1
  << 33;`` is 2 everywhere, and ``7 / 2`` is 3.
- ``LegacyFolder`` is the same folder for a shader compiled at SM1-3, where integers are
  floats (its docstring has the rules); the per-entry constant propagation
  (``fxc.sema.entry_restrictions``) uses it there, and the GLSL writer emits its values.
- ``evaluate`` types what it folds the way the checker does: integer literals are int (uint
  with a ``u`` suffix, wrapped to 32 bits), float literals float (double with ``l``), mixed
  operands take the common base (bool < int < uint < half < float < double). Its floats are
  float32 values, written as the shortest decimal that reads back as the same float32
  (``0.1`` stays ``0.1``; ``1.0 / 3`` is ``0.33333334``).
- Pure: raises ``NotConstant(node, reason)`` for what it cannot fold (user function calls,
  assignments, integer division by zero, ...), so the caller decides how to report it.
  ``TRUE``/``FALSE`` in any case read as booleans (D3DX states).
"""
from __future__ import annotations

import contextlib
import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

from fxc.codecache import regex
from fxc.front import ast
from fxc.lazy import lazy
from fxc.sema import intrinsics as I
from fxc.sema import rules as R
from fxc.sema import scalar as S
from fxc.sema import types as T
from fxc.sema.rules import wrap_int
from fxc.sema.scalar import f32_plain
from fxc.sema.types import BOOL, DOUBLE, FLOAT, INT, UINT, Numeric, Type
from fxc.source import slot_setters

if TYPE_CHECKING:
    import numpy as np
else:
    np = lazy("numpy")  # imported on first use (fxc/lazy.py)

__all__ = ["Const", "NotConstant", "Sym", "Folder", "LegacyFolder", "legacy_value", "evaluate",
           "const_of", "convert_const", "make_const",
           "const_array", "wrap_int", "np_dtype", "type_shape", "shape_value", "to_base"]


@dataclass(frozen=True, slots=True)
class Sym:
    """A bare identifier in a state value (``Linear``, ``TRUE``, ``D3DCULL_NONE``)."""
    name: str


@dataclass(frozen=True, slots=True)
class Const:
    """A folded constant: its type and the flat components (row by row for matrices)."""
    type: Type
    values: tuple[Any, ...]

    def __init__(self, type: Type, values: tuple[Any, ...]) -> None:
        _k_type(self, type)     # written out, as fxc/source.py's _FAST_INIT: one a fold
        _k_values(self, values)


_k_type, _k_values = slot_setters(Const)
Lookup = Callable[[str], Any]


class NotConstant(Exception):
    def __init__(self, node: object, reason: str):
        super().__init__(reason)
        self.node = node
        self.reason = reason


def _quiet() -> Any:
    """numpy's floating-point warnings off while folding, once numpy is in use: the common
    folds (``fxc.sema.scalar``) do not import it, and the numpy paths (``rules``, intrinsic
    references) silence their own."""
    if "numpy" in sys.modules:
        return np.errstate(all="ignore")
    return contextlib.nullcontext()


# --------------------------------------------------------------------------------------------
# Constants as numpy arrays


def np_dtype(base: str) -> Any:
    return R.dtype(base)


def const_array(c: Const) -> np.ndarray:
    base = c.type.base if isinstance(c.type, Numeric) else "float"
    return np.array(c.values, dtype=np_dtype(base))


def make_const(t: Type, arr: np.ndarray) -> Const:
    return Const(t, tuple(x.item() for x in np.asarray(arr).ravel()))


def convert_const(c: Const, dst: Type) -> Const | None:
    """``c`` converted to ``dst``: a scalar splats, vectors and matrices truncate, the base
    converts by ``rules.convert`` (``fxc.sema.scalar``, its numpy-free twin); None when the
    shapes do not convert."""
    if not isinstance(dst, Numeric) or not isinstance(c.type, Numeric):
        return None
    src, vals = c.type.base, c.values
    if len(vals) == 1 and dst.size > 1:
        vals = vals * dst.size
    elif c.type.is_matrix and dst.is_matrix:
        cols = c.type.cols
        if len(vals) != c.type.rows * cols:
            return _convert_const_np(c, dst)            # numpy's reshape error, as before
        vals = tuple(vals[r * cols + k] for r in range(min(dst.rows, c.type.rows))
                     for k in range(min(dst.cols, cols)))
    elif len(vals) >= dst.size:
        vals = vals[:dst.size]
    else:
        return None
    return Const(dst, tuple(S.convert(v, src, dst.base) for v in vals))


def _convert_const_np(c: Const, dst: Numeric) -> Const | None:
    assert isinstance(c.type, Numeric)
    arr = const_array(c)
    if arr.size == 1 and dst.size > 1:
        arr = np.repeat(arr, dst.size)
    elif c.type.is_matrix and dst.is_matrix:
        arr = arr.reshape(c.type.rows, c.type.cols)[:dst.rows, :dst.cols].ravel()
    elif arr.size >= dst.size:
        arr = arr[:dst.size]
    else:
        return None
    return make_const(dst, R.convert(arr, dst.base))


def _lanes(c: Const, t: Numeric) -> np.ndarray:
    """A constant as the one-lane array an intrinsic's ``ref`` takes: (1, k) or (1, r, c)."""
    a = const_array(c)
    return a.reshape(1, t.rows, t.cols) if t.is_matrix else a.reshape(1, -1)


def fold_call(row: I.Intrinsic, sig: I.Sig, args: list[Const]) -> Const | None:
    """An intrinsic of constant arguments through its row's reference, in float32."""
    if not row.fold or row.ref is None or sig.outs or not isinstance(sig.result, Numeric):
        return None
    vals: list[Any] = []
    for c, pt in zip(args, sig.params):
        if not isinstance(pt, Numeric):
            return None
        cc = convert_const(c, pt)
        if cc is None:
            return None
        vals.append(_lanes(cc, pt))
    with np.errstate(all="ignore"):
        r = np.asarray(row.ref(vals, sig, ""))
    return make_const(sig.result, R.convert(r.ravel()[:sig.result.size], sig.result.base))


def unary_const(op: str, c: Const, t: Numeric) -> Const:
    base = c.type.base if isinstance(c.type, Numeric) else "float"
    out: list[Any] = []
    for v in c.values:
        r, rbase = S.unary(op, v, base)
        out.append(S.convert(r, rbase, t.base))
    return Const(t, tuple(out))


def binary_const(op: str, ca: Const, cb: Const, t: Numeric) -> Const | None:
    """``ca op cb`` as HLSL computes it, converted to the result type ``t``."""
    ta, tb = ca.type, cb.type
    if not isinstance(ta, Numeric) or not isinstance(tb, Numeric):
        return None
    common, _ = T.common_type(ta, tb)
    if common is None:
        return None
    ctype = common.with_base(R.operand_base(op, common.base))
    xa, xb = convert_const(ca, ctype), convert_const(cb, ctype)
    if xa is None or xb is None:
        return None
    if ctype.is_scalar and isinstance(t, Numeric) and t.is_scalar:
        # The common integer folds without numpy (the compile path does not import it).
        r0 = S.int_fold(op, int(xa.values[0]), int(xb.values[0]), ctype.base)
        if r0 is not None:
            return Const(t, (S.convert(r0, ctype.base, t.base),))
    r = R.binary(op, const_array(xa), const_array(xb), ctype.base, fold=True)
    return make_const(t, R.convert(r, t.base))


def construct_const(t: Numeric, parts: list[Const]) -> Const:
    """``floatN(a, b, ...)``: the components of the parts in order, each converted to the base."""
    vals = _converted(parts, t.base)
    if len(vals) == 1 and t.size > 1:
        vals = vals * t.size
    if len(vals) != t.size:
        raise ValueError(f"'{t}' needs {t.size} components, got {len(vals)}")
    return Const(t, tuple(vals))


def _converted(parts: list[Const], base: str) -> list[Any]:
    """The components of ``parts`` in order, each converted to ``base``."""
    return [S.convert(v, c.type.base if isinstance(c.type, Numeric) else "float", base)
            for c in parts for v in c.values]


def flat_const(t: Type, parts: list[Const]) -> Const | None:
    """A ``{ ... }`` initialiser of a numeric type or an array of one: flattened, converted."""
    base = t.base if isinstance(t, Numeric) else (
        t.elem.base if isinstance(t, T.ArrayType) and isinstance(t.elem, Numeric) else None)
    if base is None:
        return None
    vals = _converted(parts, base)
    if isinstance(t, Numeric) and len(vals) != t.size:
        return None
    return Const(t, tuple(vals))


# --------------------------------------------------------------------------------------------
# The typed folder (the checker's)


# What a fold that fails raises: the expression does not fold (None).
_NOT_FOLDED = (R.DivisionByZero, ValueError, TypeError, IndexError, OverflowError)


class Folder:
    """Folds checked expressions. ``type_of(e)``: the checker's type of ``e``; ``value_of(e)``:
    the folded value of a constant the ``Ident`` names; ``call_of(e)``: the ``(Intrinsic,
    Sig)`` a ``Call`` resolved to. ``cache`` (keyed by ``id(e)``) keeps every fold."""

    def __init__(self, type_of: Callable[[object], Type | None],
                 value_of: Callable[[ast.Ident], Const | None],
                 call_of: Callable[[ast.Call], tuple[Any, Any] | None],
                 cache: dict[int, Const]):
        self.type_of = type_of
        self.value_of = value_of
        self.call_of = call_of
        self.cache = cache
        # Whether an outer ``fold`` has numpy's warnings off already: the folds of the
        # operands run inside it, and entering numpy's errstate again for each of them was
        # a third of a fold.
        self._silenced = False

    def fold(self, e: ast.Expr) -> Const | None:
        c = self.cache.get(id(e))
        if c is not None:
            return c
        # (The two arms repeat the try: a helper would be one more frame per nesting level,
        # and how deep an expression may nest before E0422 must not change.)
        if self._silenced or "numpy" not in sys.modules:
            try:
                c = self._fold(e)
            except _NOT_FOLDED:
                c = None
        else:
            self._silenced = True
            try:
                with np.errstate(all="ignore"):
                    try:
                        c = self._fold(e)
                    except _NOT_FOLDED:
                        c = None
            finally:
                self._silenced = False
        if c is not None:
            self.cache[id(e)] = c
        return c

    def fold_init(self, init: ast.Expr, t: Type) -> Const | None:
        if isinstance(init, ast.InitList):
            parts: list[Const] = []
            if not self._fold_flat(init, parts):
                return None
            return flat_const(t, parts)
        c = self.fold(init)
        if c is None:
            return None
        return convert_const(c, t) if isinstance(t, Numeric) else None

    def _fold_flat(self, e: ast.Expr, out: list[Const]) -> bool:
        if isinstance(e, ast.InitList):
            return all(self._fold_flat(x, out) for x in e.items)
        c = self.fold(e)
        if c is None:
            return False
        out.append(c)
        return True

    def _fold(self, e: ast.Expr) -> Const | None:
        t = self.type_of(e)
        if isinstance(e, ast.IntLit):
            tt = t or INT
            return Const(tt, (wrap_int(e.value, isinstance(tt, Numeric) and tt.base == "uint"),))
        if isinstance(e, ast.FloatLit):
            tt = t or FLOAT
            return Const(tt, (float(S.convert(e.value, "double", tt.base
                                              if isinstance(tt, Numeric) else "float")),))
        if isinstance(e, ast.BoolLit):
            return Const(BOOL, (e.value,))
        if isinstance(e, ast.Ident):
            return self.value_of(e)
        if not isinstance(t, Numeric):
            return None
        if isinstance(e, ast.Unary) and e.op in ("-", "+", "!", "~"):
            c = self.fold(e.operand)
            return None if c is None else unary_const(e.op, c, t)
        if isinstance(e, ast.Binary):
            ca, cb = self.fold(e.left), self.fold(e.right)
            return None if ca is None or cb is None else binary_const(e.op, ca, cb, t)
        if isinstance(e, ast.Cast):
            src = self.fold(e.operand)
            return convert_const(src, t) if src is not None else None
        if isinstance(e, ast.Constructor):
            parts = [self.fold(a) for a in e.args]
            if any(p is None for p in parts):
                return None
            return construct_const(t, parts)  # type: ignore[arg-type]
        if isinstance(e, ast.Member):
            ot = self.type_of(e.object)
            c = self.fold(e.object)
            if c is None or not isinstance(ot, Numeric) or ot.is_matrix:
                return None
            idx = T.parse_swizzle(e.name, ot.size)
            return None if idx is None else Const(t, tuple(c.values[i] for i in idx))
        if isinstance(e, ast.Conditional):
            c = self.fold(e.cond)
            if c is None or len(c.values) != 1:
                return None
            v = self.fold(e.then if c.values[0] else e.else_)
            return convert_const(v, t) if v is not None else None
        if isinstance(e, ast.Call):
            target = self.call_of(e)
            if target is None or not isinstance(target[0], I.Intrinsic):
                return None
            args = [self.fold(a) for a in e.args]
            if any(a is None for a in args):
                return None
            return fold_call(target[0], target[1], args)  # type: ignore[arg-type]
        return None


# --------------------------------------------------------------------------------------------
# SM1-3: integers are floats (the folder a shader compiled for ps_2_0/ps_3_0 uses)


def legacy_value(c: Const) -> Const:
    """A constant as SM1-3 holds an integer: its numbers as float64 (``double``), so a value
    out of the int range or with a fraction (``3000000000``, ``-INT_MIN``) survives."""
    t = c.type
    if not isinstance(t, Numeric) or t.base == "double":
        return c
    return Const(t.with_base("double"), tuple(float(v) for v in c.values))


def _legacy_int(c: Const, t: Numeric) -> Const | None:
    """``c`` converted to the integer type ``t`` at SM1-3: a float truncates toward zero (no
    saturation: there is no integer register to saturate into), an integer or bool keeps its
    value; the result stays a float64 ``legacy_value`` of ``t``'s shape."""
    src = c.type
    if not isinstance(src, Numeric):
        return None
    # Plain Python, no numpy: this runs on the compile path of every SM1-3 shader.
    vals = [float(v) for v in c.values]
    if src.base in R.FLOAT_BASES:
        vals = [_trunc(x if src.base == "double" else S.f32(x)) for x in vals]
    if len(vals) == 1 and t.size > 1:
        vals = vals * t.size
    elif src.is_matrix and t.is_matrix:
        vals = [vals[r * src.cols + k] for r in range(t.rows) for k in range(t.cols)]
    elif len(vals) >= t.size:
        vals = vals[:t.size]
    else:
        return None
    return Const(t.with_base("double"), tuple(vals))


def _trunc(x: float) -> float:
    """``x`` truncated toward zero as a float (inf and nan stay what they are)."""
    return x if math.isinf(x) or math.isnan(x) else float(math.trunc(x))


class LegacyFolder(Folder):
    """The folder of a shader compiled for SM1-3, where integers are floats (d3dcompiler after
    it has propagated constants; vkd3d's tests say so of it):

    - an ``int``/``uint`` value is a float64 number (``legacy_value``): ``int x = 3000000000u``
      is 3e9, ``-x`` of x = INT_MIN is +2147483648, a hex literal is unsigned
      (``0xfffffffe`` is 4294967294);
    - ``+ - *`` are exact, ``/`` is ``trunc(a / b)`` and ``%`` is C's ``fmod``, all in float64
      (``16782201 / 999 == 16799`` although 16782201 is not a float32);
    - negation is float32 arithmetic (``-16782201 == -16782200``);
    - conversions to int truncate toward zero without saturating; int <-> uint keep the value;
    - expressions of literals only are the checker's folds (``early``: int32 rules, the same
      at every model).
    Integer division or remainder by zero does not fold (the caller reports it)."""

    def __init__(self, type_of: Callable[[object], Type | None],
                 value_of: Callable[[ast.Ident], Const | None],
                 call_of: Callable[[ast.Call], tuple[Any, Any] | None],
                 cache: dict[int, Const], early: dict[int, Const], source: str = ""):
        super().__init__(type_of, value_of, call_of, cache)
        self.early = early
        self.source = source

    def to_int(self, c: Const, t: Numeric) -> Const | None:
        """``c`` converted to the integer type ``t`` by the SM1-3 rule (``_legacy_int``)."""
        return _legacy_int(c, t)

    def _unsigned_text(self, e: ast.IntLit) -> bool:
        """A hex or octal literal: its 32 bits read as an unsigned value (``0xfffffffe``)."""
        head = self.source[e.span.start:e.span.start + 2].lower()
        return head.startswith("0") and head != "0" and len(head) == 2 and head[1] in "x01234567"

    def _fold(self, e: ast.Expr) -> Const | None:
        t = self.type_of(e)
        if not isinstance(t, Numeric) or t.base not in R.INT_BASES:
            return self._as_float_parent(e, t)
        if id(e) in self.early:
            return legacy_value(self.early[id(e)])
        if isinstance(e, ast.IntLit):
            unsigned = t.base == "uint" or self._unsigned_text(e)
            return Const(t.with_base("double"), (float(wrap_int(e.value, unsigned)),))
        if isinstance(e, ast.Ident):
            v = self.value_of(e)
            return None if v is None else _legacy_int(v, t)
        if isinstance(e, ast.Unary) and e.op in ("-", "+"):
            c = self.fold(e.operand)
            c = None if c is None else _legacy_int(c, t)
            if c is None or e.op == "+":
                return c
            return Const(c.type, tuple(-S.f32(v) for v in c.values))
        if isinstance(e, ast.Binary) and e.op in ("+", "-", "*", "/", "%"):
            ca, cb = self.fold(e.left), self.fold(e.right)
            if ca is None or cb is None:
                return None
            xa, xb = _legacy_int(ca, t), _legacy_int(cb, t)
            if xa is None or xb is None:
                return None
            pairs = list(zip(xa.values, xb.values))
            if e.op in ("/", "%") and any(b == 0 for _, b in pairs):
                return None
            op = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b,
                  "/": lambda a, b: _trunc(a / b), "%": math.fmod}[e.op]
            return Const(t.with_base("double"), tuple(float(op(a, b)) for a, b in pairs))
        if isinstance(e, ast.Cast):
            c = self.fold(e.operand)
            return None if c is None else _legacy_int(c, t)
        if isinstance(e, ast.Constructor):
            vals: list[float] = []
            for arg in e.args:
                c = self.fold(arg)
                if c is None:
                    return None
                at = c.type
                n = at.size if isinstance(at, Numeric) else 0
                ci = _legacy_int(c, T.vec(t.base, n) if n > 1 else T.Numeric(t.base))
                if ci is None:
                    return None
                vals.extend(ci.values)
            if len(vals) == 1 and t.size > 1:
                vals = vals * t.size
            return Const(t.with_base("double"), tuple(vals)) if len(vals) == t.size else None
        if isinstance(e, ast.Member):
            return super()._fold(e)
        if isinstance(e, ast.Conditional):
            c = self.fold(e.cond)
            if c is None or len(c.values) != 1:
                return None
            v = self.fold(e.then if c.values[0] else e.else_)
            return None if v is None else _legacy_int(v, t)
        return None

    def _as_float_parent(self, e: ast.Expr, t: Type | None) -> Const | None:
        """A node that is not an integer: the ordinary rules (a conversion of an integer to
        float rounds its value to float32); an operator's integer operand is read as float32
        first, as the shader holds it."""
        if not isinstance(e, ast.Binary) or not isinstance(t, Numeric):
            return super()._fold(e)
        ca, cb = self.fold(e.left), self.fold(e.right)
        if ca is None or cb is None:
            return None
        return binary_const(e.op, self._f32(ca, e.left), self._f32(cb, e.right), t)

    def _f32(self, c: Const, e: ast.Expr) -> Const:
        t = self.type_of(e)
        if isinstance(t, Numeric) and t.base in R.INT_BASES and isinstance(c.type, Numeric) \
                and c.type.base == "double":
            return Const(t.with_base("float"), tuple(S.f32(v) for v in c.values))
        return c


# --------------------------------------------------------------------------------------------
# The untyped evaluator (effect model, lowering): same rules, types inferred on the way


def _no_names(name: str) -> Any:
    return None


def evaluate(expr: object, lookup: Lookup = _no_names) -> Any:
    """Fold ``expr``; see the module docstring for what comes back."""
    return _plain(_Eval(lookup).eval(expr))


@dataclass(frozen=True, slots=True)
class _Flat:
    """A ``{ }`` list: its items flattened (numbers, strings, symbols)."""
    items: tuple[Any, ...]


def _from_python(v: Any) -> Any:
    """A resolver's value (a global's shaped initial value, a state symbol) as a Const."""
    if isinstance(v, (Const, Sym, str, _Flat)):
        return v
    if isinstance(v, bool):
        return Const(BOOL, (v,))
    if isinstance(v, int):
        return Const(UINT if v >= 2**31 else INT, (wrap_int(v, v >= 2**31),))
    if isinstance(v, float):
        return Const(FLOAT, (S.f32(v),))
    if isinstance(v, list):
        items = [_from_python(x) for x in v]
        if not items or not all(isinstance(x, Const) for x in items):
            return _Flat(tuple(items))
        base = "bool"
        for x in items:
            base = T.common_base(base, x.type.base)
        vals = [S.convert(x.values[0], x.type.base, base) if len(x.values) == 1
                and isinstance(x.type, Numeric) else R.convert(const_array(x), base).item()
                for x in items]
        return Const(Numeric(base, 1, len(vals), "vector"), tuple(vals))
    raise NotConstant(None, "not a number")


def const_of(value: Any, t: Type) -> Const | None:
    """An ``evaluate`` result (or a resolver's Python value) as a Const of type ``t``: a scalar
    splats, the base converts by ``rules.convert``; None when it is not a number of that shape
    (a string, a symbol, too few components)."""
    try:
        c = _from_python(value)
    except NotConstant:
        return None
    if not isinstance(c, Const):
        return None
    return convert_const(c, t)


def _plain(v: Any) -> Any:
    if isinstance(v, _Flat):
        out: list[Any] = []
        for x in v.items:
            p = _plain(x)
            out.extend(p if isinstance(p, list) else [p])
        return out
    if not isinstance(v, Const):
        return v
    t = v.type
    vals = [_py(x, t.base if isinstance(t, Numeric) else "float") for x in v.values]
    if isinstance(t, Numeric) and t.is_scalar:
        return vals[0]
    return vals


def _py(x: Any, base: str) -> Any:
    if base == "bool":
        return bool(x)
    if base in R.INT_BASES:
        return int(x)
    if base == "double":
        return float(x)
    return f32_plain(float(x))


def _num(v: Any, e: object) -> Const:
    if isinstance(v, Const):
        return v
    if isinstance(v, Sym):
        raise NotConstant(e, f"'{v.name}' is not a constant")
    raise NotConstant(e, "not a number")


_LITERALS = (ast.IntLit, ast.FloatLit, ast.BoolLit, ast.StringLit)


class _Eval:
    def __init__(self, lookup: Lookup):
        self.lookup = lookup

    def eval(self, e: object) -> Any:
        if isinstance(e, _LITERALS):
            # No arithmetic, so no numpy warning to silence: most annotation and state values
            # are one literal, and numpy's errstate costs more than reading one.
            return self._eval(e)
        try:
            with _quiet():
                return self._eval(e)
        except R.DivisionByZero as err:
            raise NotConstant(e, str(err)) from None

    def _eval(self, e: object) -> Any:
        if isinstance(e, ast.IntLit):
            u = "u" in e.suffix.lower()
            return Const(UINT if u else INT, (wrap_int(e.value, u),))
        if isinstance(e, ast.FloatLit):
            t = DOUBLE if e.suffix.lower() == "l" else FLOAT
            return Const(t, (float(S.convert(e.value, "double", t.base)),))
        if isinstance(e, ast.BoolLit):
            return Const(BOOL, (e.value,))
        if isinstance(e, ast.StringLit):
            return e.value
        if isinstance(e, ast.Ident):
            v = self.lookup(e.name)
            if v is not None:
                try:
                    return _from_python(v)
                except NotConstant:
                    raise NotConstant(e, f"'{e.name}' is not a constant") from None
            if e.name.upper() in ("TRUE", "FALSE"):
                return Const(BOOL, (e.name.upper() == "TRUE",))
            return Sym(e.name)
        if isinstance(e, ast.Unary) and e.op in ("-", "+", "!", "~"):
            c = _num(self._eval(e.operand), e)
            ct = c.type
            assert isinstance(ct, Numeric)
            if e.op == "~" and ct.base not in R.INT_BASES + ("bool",):
                raise NotConstant(e, "'~' needs an integer")
            t = ct.with_base("bool" if e.op == "!" else R.operand_base(e.op, ct.base))
            return unary_const(e.op, c, t)
        if isinstance(e, ast.Binary):
            return self.binary(e)
        if isinstance(e, ast.Conditional):
            c = _num(self._eval(e.cond), e)
            return self._eval(e.then if any(c.values) else e.else_)
        if isinstance(e, ast.InitList):
            return _Flat(tuple(self._eval(x) for x in e.items))
        if isinstance(e, ast.Constructor):
            return self.construct(e)
        if isinstance(e, ast.Cast):
            return self.cast(e)
        if isinstance(e, ast.Comma):
            return self._eval(e.exprs[-1])
        if isinstance(e, ast.Member):
            return self.swizzle(e)
        if isinstance(e, ast.Call) and I.lookup(e.name) is not None:
            return self.call(e)
        raise NotConstant(e, f"not a constant expression ({type(e).__name__})")

    def binary(self, e: ast.Binary) -> Const:
        a, b = _num(self._eval(e.left), e), _num(self._eval(e.right), e)
        ta, tb = a.type, b.type
        assert isinstance(ta, Numeric) and isinstance(tb, Numeric)
        if ta.size > 1 and tb.size > 1 and ta.size != tb.size:
            raise NotConstant(e, "mismatched vector sizes")
        common, _ = T.common_type(ta, tb)
        if common is None:
            raise NotConstant(e, "mismatched vector sizes")
        if e.op in ("|", "&", "^", "<<", ">>") and common.base not in R.INT_BASES + ("bool",):
            raise NotConstant(e, f"'{e.op}' needs integers")
        if e.op in ("<", ">", "<=", ">=", "==", "!=", "&&", "||"):
            t = common.with_base("bool")
        else:
            t = common.with_base(R.operand_base(e.op, common.base))
        r = binary_const(e.op, a, b, t)
        if r is None:
            raise NotConstant(e, f"'{e.op}' is not constant")
        return r

    def _target(self, e: ast.Constructor | ast.Cast) -> Numeric:
        t = T.parse_builtin(e.type.name)
        if not isinstance(t, Numeric):
            what = "constructor" if isinstance(e, ast.Constructor) else "cast to"
            raise NotConstant(e, f"cannot fold a {what} '{e.type.name}'"
                              if what == "cast to" else f"cannot fold a '{e.type.name}' "
                              "constructor")
        return t

    def construct(self, e: ast.Constructor) -> Const:
        t = self._target(e)
        parts = [_num(self._eval(a), e) for a in e.args]
        try:
            return construct_const(t, parts)
        except ValueError as err:
            raise NotConstant(e, str(err)) from None

    def cast(self, e: ast.Cast) -> Const:
        t = self._target(e)
        c = _num(self._eval(e.operand), e)
        r = convert_const(c, t)
        if r is None:
            raise NotConstant(e, "cast to a larger type")
        return r

    def swizzle(self, e: ast.Member) -> Const:
        c = _num(self._eval(e.object), e)
        t = c.type
        assert isinstance(t, Numeric)
        idx = T.parse_swizzle(e.name, t.size) if t.size <= 4 else None
        if idx is None:
            raise NotConstant(e, f"cannot fold '.{e.name}'")
        rt = T.Numeric(t.base) if len(idx) == 1 else T.vec(t.base, len(idx))
        return Const(rt, tuple(c.values[i] for i in idx))

    def call(self, e: ast.Call) -> Const:
        row = I.lookup(e.name)
        assert row is not None
        if len(e.args) not in row.arity:
            raise NotConstant(e, f"'{e.name}' takes {row.arity[0]} arguments")
        args = [_num(self._eval(a), e) for a in e.args]
        sig = row.resolve([a.type for a in args])
        if isinstance(sig, str):
            raise NotConstant(e, f"'{e.name}': {sig}")
        r = fold_call(row, sig, args)
        if r is None:
            raise NotConstant(e, f"'{e.name}' does not fold")
        return r


# --------------------------------------------------------------------------------------------
# HLSL type shapes, and values in the Effect's form

_SHAPE = regex(r"^(bool|int|uint|dword|half|float|double|min16float|min10float|min16int|"
               r"min12int|min16uint)(?:([1-4])(?:x([1-4]))?)?$")


def type_shape(name: str) -> tuple[str, int, int] | None:
    """('float', rows, cols) for numeric types: float -> (float,1,1), float3 -> (float,1,3),
    float4x4 -> (float,4,4); None for anything else (structs, objects, strings)."""
    m = _SHAPE.match(name)
    if not m:
        return None
    base, a, b = m.group(1), m.group(2), m.group(3)
    if a is None:
        return base, 1, 1
    if b is None:
        return base, 1, int(a)
    return base, int(a), int(b)


def component_count(name: str) -> int | None:
    s = type_shape(name)
    return None if s is None else s[1] * s[2]


_BASE = {"dword": "uint", "min16uint": "uint", "min16int": "int", "min12int": "int",
         "min16float": "float", "min10float": "float", "half": "float"}


def to_base(base: str, v: Any) -> Any:
    """Convert one folded scalar to an HLSL base type (``rules.convert``). A non-finite float
    has no integer value here: ValueError (the effect model warns that it does not fit)."""
    if isinstance(v, (Sym, str, list)) or v is None:
        return v
    b = _BASE.get(base, base)
    if b in R.INT_BASES and isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"{v} does not fit '{base}'")
    src = "bool" if isinstance(v, bool) else ("float" if isinstance(v, float) else "int")
    if src == "float" or -2**53 <= v <= 2**53:      # exact as float64 and int64: no numpy
        return _py(S.convert(v if src == "float" else int(v),
                             "double" if src == "float" else "int", b), b)
    arr = np.array(v, dtype=np.int64)
    return _py(R.convert(arr, b).item(), b)


def shape_value(type_name: str, value: Any, array_size: int = 0) -> Any:
    """An initial value in the Effect's form: scalar -> number, vector/matrix/array -> flat list
    (matrices row by row as written), converted to the type's base. A scalar written for a
    vector or matrix is replicated (HLSL scalar promotion)."""
    s = type_shape(type_name)
    if s is None:
        return value
    base, rows, cols = s
    n = rows * cols
    if isinstance(value, list):
        return [to_base(base, x) for x in value]
    if array_size == 0 and n == 1:
        return to_base(base, value)
    count = n * max(array_size, 1)
    return [to_base(base, value)] * count
