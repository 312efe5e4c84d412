"""Signatures of the HLSL intrinsics: from the argument types of a call to the ``Sig`` it
resolves to (``fxc.sema.intrinsics``' signature column, ``S.``).

Input:  the argument types of a call.
Output: ``Sig`` (the types each argument converts to, the result type, which arguments are
        ``out``, whether an argument is truncated), or a message saying why none applies.
Invariant: a ``Resolve`` reads types only (no code, no values): the checker calls it, the
lowering and the reference then work on arguments converted to ``Sig.params``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from fxc.sema import types as T
from fxc.sema.types import FLOAT, Numeric, ObjectType, Type
from fxc.source import slot_setters


@dataclass(frozen=True, slots=True)
class Sig:
    """An intrinsic overload resolved for its arguments: the parameter types they convert to,
    the result and the out arguments."""
    params: tuple[Type, ...]            # what each argument converts to (out args: their own type)
    result: Type
    outs: tuple[int, ...] = ()          # indices of out arguments (must be lvalues)
    truncates: bool = False             # an argument is implicitly truncated (warn)
    sampler_kind: str | None = None     # tex*: the dimension the sampler is used with

    def __init__(self, params: tuple[Type, ...], result: Type, outs: tuple[int, ...] = (),
                 truncates: bool = False, sampler_kind: str | None = None) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per intrinsic call resolved
        _g_params(self, params)
        _g_result(self, result)
        _g_outs(self, outs)
        _g_truncates(self, truncates)
        _g_sampler_kind(self, sampler_kind)


_g_params, _g_result, _g_outs, _g_truncates, _g_sampler_kind = slot_setters(Sig)


# Sig unquoted (a string here is a typing.ForwardRef: tests/cli/test_startup.py says why not)
Resolve = Callable[[Sequence[Type]], Sig | str]


def _shape(ts: Sequence[Type]) -> tuple[Numeric | None, bool]:
    """Common shape of component-wise arguments: size-1 arguments splat, longer vectors
    truncate to the shortest (flagged), matrices need matrices."""
    nums = [t for t in ts if isinstance(t, Numeric)]
    if len(nums) != len(ts):
        return None, False
    big = [t for t in nums if t.size > 1]
    if not big:
        if all(t.is_scalar for t in nums):
            return FLOAT, False
        return T.vec("float", 1), False
    if any(t.is_matrix for t in big):
        if not all(t.is_matrix for t in big):
            return None, False
        r, c = min(t.rows for t in big), min(t.cols for t in big)
        return T.mat("float", r, c), any((t.rows, t.cols) != (r, c) for t in big)
    n = min(t.size for t in big)
    return T.vec("float", n), any(t.size != n for t in big)


def _base_of(ts: Sequence[Type], keep_int: bool) -> str:
    bases = [t.base for t in ts if isinstance(t, Numeric)]
    if keep_int and bases and all(b in ("int", "uint", "bool") for b in bases):
        return "uint" if all(b == "uint" for b in bases) else "int"
    return "double" if "double" in bases else "float"


def cw(n: int, keep_int: bool = False, result_bool: bool = False) -> Resolve:
    """Component-wise over ``n`` arguments of one common shape."""
    def resolve(ts: Sequence[Type]) -> Sig | str:
        if len(ts) != n:
            return f"expects {n} argument{'s' if n != 1 else ''}"
        shape, trunc = _shape(ts)
        if shape is None:
            return "arguments must be numeric scalars, vectors or matrices of one shape"
        t = shape.with_base(_base_of(ts, keep_int))
        res = t.with_base("bool") if result_bool else t
        return Sig(tuple(t for _ in ts), res, truncates=trunc)
    resolve.componentwise = True  # type: ignore[attr-defined]
    return resolve


def fixed(params: Sequence[Type], result: Type, outs: tuple[int, ...] = ()) -> Resolve:
    def resolve(ts: Sequence[Type]) -> Sig | str:
        if len(ts) != len(params):
            return f"expects {len(params)} arguments"
        return Sig(tuple(params), result, outs)
    return resolve


def _vector_args(ts: Sequence[Type], n: int) -> tuple[Numeric, bool] | str:
    if len(ts) != n or not all(isinstance(t, Numeric) and not t.is_matrix for t in ts):
        return f"expects {n} vector arguments"
    sizes = [t.size for t in ts if isinstance(t, Numeric) and t.size > 1]
    size = min(sizes) if sizes else 1
    v = T.vec("float", size) if size > 1 else FLOAT
    return v, any(s != size for s in sizes)


def all_any(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric):
        return "expects one numeric argument"
    return Sig((ts[0],), T.BOOL)


def clip(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or ts[0].is_matrix:
        return "expects one float scalar or vector"
    t = ts[0].with_base("float")
    return Sig((t if t.size > 1 else FLOAT,), T.VOID)


def sincos(ts: Sequence[Type]) -> Sig | str:
    r = cw(1)(ts[:1]) if len(ts) == 3 else "expects 3 arguments (x, out s, out c)"
    if isinstance(r, str):
        return r
    return Sig((r.params[0], ts[1], ts[2]), T.VOID, outs=(1, 2))


def modf(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2:
        return "expects 2 arguments (x, out ip)"
    r = cw(1)(ts[:1])
    if isinstance(r, str):
        return r
    return Sig((r.params[0], ts[1]), r.result, outs=(1,))


def lit(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 3:
        return "expects 3 arguments (n_dot_l, n_dot_h, m)"
    return Sig((FLOAT, FLOAT, FLOAT), T.vec("float", 4))


def dot(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    v, trunc = r
    return Sig((v, v), FLOAT, truncates=trunc)


def length(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), FLOAT)


def distance(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    return Sig((r[0], r[0]), FLOAT, truncates=r[1])


def reflect(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    return Sig((r[0], r[0]), r[0], truncates=r[1])


def refract(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts[:2], 2) if len(ts) == 3 else "expects 3 arguments (i, n, eta)"
    if isinstance(r, str):
        return r
    if isinstance(ts[2], Numeric) and ts[2].is_matrix:    # eta is a scalar (fxc.exe refuses a
        return "eta must be a scalar, not a matrix"       # 1x4 or 4x1 matrix as well)
    if all(isinstance(t, Numeric) and t.base == "half" for t in ts):
        # all three half (eta too): the half overload, whose result is half (it picks a
        # user overload taking half4); any float argument makes the float one
        vh = r[0].with_base("half")
        return Sig((vh, vh, T.HALF), vh, truncates=r[1])
    return Sig((r[0], r[0], FLOAT), r[0], truncates=r[1])


def faceforward(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 3)
    if isinstance(r, str):
        return r
    return Sig((r[0],) * 3, r[0], truncates=r[1])


def cross(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2:
        return "expects 2 arguments"
    v3 = T.vec("float", 3)
    return Sig((v3, v3), v3)


def normalize(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), r[0])


def transpose(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or not ts[0].is_matrix:
        return "expects one matrix"
    m = ts[0].with_base("float")
    return Sig((m,), T.mat("float", m.cols, m.rows))


def determinant(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or not ts[0].is_matrix \
            or ts[0].rows != ts[0].cols:
        return "expects one square matrix"
    return Sig((ts[0].with_base("float"),), FLOAT)


def mul(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2 or not all(isinstance(t, Numeric) for t in ts):
        return "expects 2 numeric arguments"
    a, b = ts  # type: ignore[misc]
    assert isinstance(a, Numeric) and isinstance(b, Numeric)
    base = "float" if not (a.is_int and b.is_int) or True else "int"
    if a.is_scalar or b.is_scalar:
        o = b if a.is_scalar else a
        return Sig((T.Numeric(base) if a.is_scalar else o.with_base(base),
                    T.Numeric(base) if b.is_scalar else o.with_base(base)), o.with_base(base))
    if a.is_vector and b.is_vector:
        n = min(a.cols, b.cols)
        v = T.vec(base, n)
        return Sig((v, v), T.Numeric(base), truncates=a.cols != b.cols)
    if a.is_vector and b.is_matrix:           # row vector * matrix
        n = min(a.cols, b.rows)
        return Sig((T.vec(base, n), T.mat(base, n, b.cols)), T.numeric(base, 1, b.cols),
                   truncates=a.cols != b.rows)
    if a.is_matrix and b.is_vector:           # matrix * column vector
        n = min(a.cols, b.cols)
        return Sig((T.mat(base, a.rows, n), T.vec(base, n)), T.numeric(base, 1, a.rows),
                   truncates=a.cols != b.cols)
    k = min(a.cols, b.rows)
    return Sig((T.mat(base, a.rows, k), T.mat(base, k, b.cols)),
               T.numeric(base, a.rows, b.cols) if a.rows > 1 else T.vec(base, b.cols),
               truncates=a.cols != b.rows)


def float_to_bool(ts: Sequence[Type]) -> Sig | str:
    r = cw(1)(ts)
    if isinstance(r, str):
        return r
    return Sig(r.params, r.params[0].with_base("bool") if isinstance(r.params[0], Numeric) else T.BOOL)


def noise(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), FLOAT)


def bits(src_base: str, dst_base: str) -> Resolve:
    def resolve(ts: Sequence[Type]) -> Sig | str:
        if len(ts) != 1 or not isinstance(ts[0], Numeric):
            return "expects one numeric argument"
        t = ts[0]
        src = t.with_base(src_base if t.base not in ("int", "uint", "float") else t.base)
        return Sig((src,), t.with_base(dst_base))
    return resolve


def d3dcolor(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1:
        return "expects one float4"
    return Sig((T.vec("float", 4),), T.vec("int", 4))


COORD = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 3}


def tex(kind: str, form: str) -> Resolve:
    """``form``: '' (tex2D(s, t) or tex2D(s, t, ddx, ddy)), 'lod'/'bias'/'proj' (float4
    coordinate), 'grad' (s, t, ddx, ddy)."""
    n = COORD[kind]

    def resolve(ts: Sequence[Type]) -> Sig | str:
        if not ts or not isinstance(ts[0], ObjectType) or not ts[0].is_sampler:
            return "expects a sampler as its first argument"
        if ts[0].kind not in (None, kind):
            return f"expects a sampler{kind} (got {ts[0]})"
        s = ts[0]
        c = T.vec("float", n) if n > 1 else FLOAT
        if form in ("lod", "bias", "proj"):
            if len(ts) != 2:
                return "expects 2 arguments (sampler, float4 coordinate)"
            return Sig((s, T.vec("float", 4)), T.vec("float", 4), sampler_kind=kind)
        if form == "grad" or len(ts) == 4:
            if len(ts) != 4:
                return "expects 4 arguments (sampler, coordinate, ddx, ddy)"
            return Sig((s, c, c, c), T.vec("float", 4), sampler_kind=kind)
        if len(ts) != 2:
            return "expects 2 arguments (sampler, coordinate)"
        return Sig((s, c), T.vec("float", 4), sampler_kind=kind)
    return resolve


def frexp(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2:
        return "expects 2 arguments (x, out exp)"
    r = cw(1)(ts[:1])
    return r if isinstance(r, str) else Sig((r.params[0], r.params[0]), r.result, outs=(1,))
