"""The HLSL intrinsic functions: one row per intrinsic with its signature, its GLSL lowering,
its numpy reference and whether it folds, side by side (ReShade's intrinsics table).

Input:  the argument types of a call (``resolve``), later the GLSL code of the converted
        arguments (``lower``), or numpy values of the converted arguments (``ref``).
Output: ``Sig`` (the types each argument converts to, the result type, which arguments are
        ``out``); ``lower`` returns a GLSL expression and registers any helper function it needs
        with ``ctx.helper`` ("define once, emit when used": a program's GLSL contains only the
        helpers its code calls); ``ref`` returns the value (see ``Ref``).

Invariants:
- ``ref`` is what the intrinsic means; the float64 interpreter (fxc.analysis) runs it at float64
  and the constant evaluator (fxc.sema.consteval) folds with it at float32, so a folded constant,
  the reference and the emitted GLSL follow one definition. Where a GLSL spelling cannot follow
  it exactly, the row's GLSL is a helper written from the same formula (``fmod``, ``noise``).
- Rows with ``fold=True`` fold when every argument is constant; texture sampling, ``clip``
  (discard) and derivatives need a pixel and never fold (their ``ref`` is None or not folded).
- ``tests/sema/test_intrinsic_agreement.py`` checks, for every row with a ``ref``, that the
  fold, the interpreter and the GPU (llvmpipe) agree: adding a row adds its test.

Where HLSL and GLSL disagree (each has an execution test in tests/test_exec_intrinsics.py):
- ``fmod`` truncates toward zero (``x - y*trunc(x/y)``); GLSL ``mod`` floors.
- ``atan2(y, x)`` -> ``atan(y, x)``; ``frac`` -> ``fract``; ``rsqrt`` -> ``inversesqrt``;
  ``lerp`` -> ``mix``; ``saturate`` -> ``clamp(x, 0, 1)`` (saturate(NaN): D3D10 defines 0;
  GLSL's clamp is min(max(x,0),1), which gives 0 on llvmpipe and IEEE-maxNum hardware).
- ``round`` -> ``roundEven`` in every profile: the HLSL reference defines "halfway cases are
  rounded to the nearest even" (SM4 ``round_ne``); we do not imitate any SM2/3 expansion, and
  the reference (``np.rint``) and the fold follow the same definition.
- ``pow(x, y)`` -> GLSL ``pow``: NaN for x < 0 as SM4 (``exp(log(x)*y)``); the SM2/3 ``pow``
  instruction uses ``abs(x)``, which we do not emulate (documented difference).
- ``lit(nl, nh, m)`` = (1, max(nl,0), (nl<0 || nh<0) ? 0 : pow(nh,m), 1).
- ``log10`` -> ``log2(x) * log10(2)``; ``ldexp(x, e)`` -> ``x * exp2(e)``; ``frexp`` via GLSL
  ``frexp`` with an int exponent converted back to float.
- ``clip(x)`` -> ``if (any(x < 0)) discard;`` (a statement).
- ``mul`` follows program.py: ``mul(v,M)`` -> ``M*v``, ``mul(M,v)`` -> ``v*M``,
  ``mul(A,B)`` -> ``B*A``; scalars -> ``*``; two vectors -> ``dot``.
- ``noise(x)``: HLSL defines it only for texture-fill shaders (tx_1_0); we give a Perlin-style
  gradient noise in [-1, 1] (hash of the integer lattice, quintic fade) so effects that call it
  still compile; values do not match D3DX's table. The GLSL helper and ``_noise`` are the same
  formula; the hash is integer arithmetic on the lattice cell, so float32 and float64 agree.
- ``dst(a, b)`` = (1, a.y*b.y, a.z, b.w); ``D3DCOLORtoUBYTE4(c)`` = int4(c.zyxw * 255.001953).
- Component-wise intrinsics on matrices are written one row at a time (GLSL's take none).
- Not provided: countbits/reversebits/firstbit* (GLSL 4.00), f32tof16/f16tof32.
- ``tex2Dlod(s, t)`` = ``textureLod(s, t.xy, t.w)``; ``tex2Dbias`` = ``texture(s, t.xy, t.w)``;
  ``tex2Dproj(s, t)`` = ``textureProj(s, t)`` (divides by t.w).
Texture-object methods (``tex.Sample(...)``) are in ``fxc.sema.methods``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Protocol, Sequence

from fxc.lazy import lazy
from fxc.sema import types as T
from fxc.sema.types import FLOAT, INT, Numeric, ObjectType, Type

if TYPE_CHECKING:
    import numpy as np
else:
    np = lazy("numpy")  # imported on first use (fxc/lazy.py)


@dataclass(frozen=True, slots=True)
class Sig:
    params: tuple[Type, ...]            # what each argument converts to (out args: their own type)
    result: Type
    outs: tuple[int, ...] = ()          # indices of out arguments (must be lvalues)
    truncates: bool = False             # an argument is implicitly truncated (warn)
    sampler_kind: str | None = None     # tex*: the dimension the sampler is used with


class LowerCtx(Protocol):
    profile: str

    @property
    def glsl_version(self) -> int: ...  # 330, 450, 300 (ES)

    def helper(self, key: str, code: str) -> None: ...
    def convert(self, code: str, src: Type, dst: Type) -> str: ...
    def tmp(self) -> str: ...


Resolve = Callable[[Sequence[Type]], "Sig | str"]
Lower = Callable[[LowerCtx, list[str], Sig, Sequence[Type]], str]
# The reference: numpy values of the arguments already converted to ``sig.params`` (one row per
# lane: (N,) + the component shape, (N, k) for scalars and vectors, (N, rows, cols) for
# matrices; ``None`` for out arguments), the signature and the shader profile -> the result,
# or ``(result, [value of each out argument])`` for intrinsics with out arguments.
Ref = Callable[[list[Any], Sig, str], Any]


@dataclass(frozen=True, slots=True)
class Intrinsic:
    name: str
    arity: tuple[int, ...]
    resolve: Resolve
    lower: Lower
    statement: bool = False             # void: lowered as a statement (clip, sincos, ...)
    ref: Ref | None = None              # the numpy definition (None: needs the pipeline)
    fold: bool = False                  # constant arguments fold through ``ref``


# --------------------------------------------------------------------------------------------
# Signature helpers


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


# --------------------------------------------------------------------------------------------
# Lowering helpers


def call(glsl: str) -> Lower:
    return lambda ctx, a, sig, ts: f"{glsl}({', '.join(a)})"


def _tname(t: Type) -> str:
    return T.glsl_name(t)


def helper_call(name: str, template: str) -> Lower:
    """A helper overloaded per GLSL type: ``template`` uses {T} (the first parameter's type),
    {B} (the bool type of that shape), {N} (its scalar 'float')."""
    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        t = sig.params[0]
        tn = _tname(t)
        b = _tname(t.with_base("bool")) if isinstance(t, Numeric) else "bool"
        ctx.helper(f"{name}:{tn}", template.format(T=tn, B=b, N="float"))
        return f"{name}({', '.join(a)})"
    return lower


def _zero(t: Type) -> str:
    tn = _tname(t)
    return f"{tn}(0)" if tn != "float" else "0.0"


def _truth(code: str, t: Type) -> str:
    """A bool or bvec that says which components of ``code`` are non-zero."""
    if not isinstance(t, Numeric):
        return code
    if t.base == "bool":
        return code
    if t.size == 1:
        return f"({code} != {_zero(T.Numeric(t.base))})"
    return f"notEqual({code}, {_zero(t)})"


def _lower_all_any(fn: str) -> Lower:
    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        t = ts[0]
        if isinstance(t, Numeric) and t.size == 1:
            return _truth(a[0] if t.is_scalar else a[0], T.Numeric(t.base))
        if isinstance(t, Numeric) and T.glsl_is_mat(t):
            cols = [f"{fn}({_truth(f'{a[0]}[{i}]', T.vec(t.base, t.cols))})" for i in range(t.rows)]
            return "(" + (" && " if fn == "all" else " || ").join(cols) + ")"
        return f"{fn}({_truth(a[0], t)})"
    return lower


def _resolve_all_any(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric):
        return "expects one numeric argument"
    return Sig((ts[0],), T.BOOL)


def _lower_round(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    return f"roundEven({a[0]})"


def _lower_saturate(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    if isinstance(t, Numeric) and T.glsl_is_mat(t):
        tn = _tname(t)
        ctx.helper(f"fxc_saturate:{tn}", f"{tn} fxc_saturate({tn} m) {{ for (int i = 0; i < "
                   f"{t.rows}; ++i) m[i] = clamp(m[i], 0.0, 1.0); return m; }}")
        return f"fxc_saturate({a[0]})"
    return f"clamp({a[0]}, 0.0, 1.0)"


def _lower_clip(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    if isinstance(t, Numeric) and t.size > 1:
        return f"if (any(lessThan({a[0]}, {_zero(t)}))) discard;"
    return f"if ({a[0]} < 0.0) discard;"


def _resolve_clip(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or ts[0].is_matrix:
        return "expects one float scalar or vector"
    t = ts[0].with_base("float")
    return Sig((t if t.size > 1 else FLOAT,), T.VOID)


def _resolve_sincos(ts: Sequence[Type]) -> Sig | str:
    r = cw(1)(ts[:1]) if len(ts) == 3 else "expects 3 arguments (x, out s, out c)"
    if isinstance(r, str):
        return r
    return Sig((r.params[0], ts[1], ts[2]), T.VOID, outs=(1, 2))


def _lower_sincos(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    return (f"{a[1]} = {ctx.convert(f'sin({a[0]})', t, ts[1])}; "
            f"{a[2]} = {ctx.convert(f'cos({a[0]})', t, ts[2])};")


def _resolve_modf(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2:
        return "expects 2 arguments (x, out ip)"
    r = cw(1)(ts[:1])
    if isinstance(r, str):
        return r
    return Sig((r.params[0], ts[1]), r.result, outs=(1,))


def _lower_modf(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    tn = _tname(t)
    ctx.helper(f"fxc_modf:{tn}", f"{tn} fxc_modf({tn} x, out {tn} ip) {{ return modf(x, ip); }}")
    return f"fxc_modf({a[0]}, {a[1]})"


_FREXP1 = ("float fxc_frexp1(float x, out float e) { if (x == 0.0) { e = 0.0; return 0.0; } "
           "e = floor(log2(abs(x))) + 1.0; float m = x * exp2(-e); "
           "if (abs(m) >= 1.0) { m *= 0.5; e += 1.0; } if (abs(m) < 0.5) { m *= 2.0; e -= 1.0; } "
           "return m; }")


def _lower_frexp(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    # GLSL frexp needs 4.00; written out: x = m * 2^e with 0.5 <= |m| < 1 (C's frexp).
    t = sig.params[0]
    tn = _tname(t)
    ctx.helper("fxc_frexp1", _FREXP1)
    if isinstance(t, Numeric) and t.size > 1:
        ctx.helper(f"fxc_frexp:{tn}", f"{tn} fxc_frexp({tn} x, out {tn} e) {{ {tn} m; "
                   f"for (int i = 0; i < {t.size}; ++i) {{ float ei; m[i] = fxc_frexp1(x[i], ei); "
                   f"e[i] = ei; }} return m; }}")
        return f"fxc_frexp({a[0]}, {a[1]})"
    return f"fxc_frexp1({a[0]}, {a[1]})"


def _resolve_lit(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 3:
        return "expects 3 arguments (n_dot_l, n_dot_h, m)"
    return Sig((FLOAT, FLOAT, FLOAT), T.vec("float", 4))


_LIT = ("vec4 fxc_lit(float nl, float nh, float m) { return vec4(1.0, max(nl, 0.0), "
        "(nl < 0.0 || nh < 0.0) ? 0.0 : pow(nh, m), 1.0); }")


def _resolve_dot(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    v, trunc = r
    return Sig((v, v), FLOAT, truncates=trunc)


def _lower_dot(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    if sig.params[0] == FLOAT:
        return f"({a[0]} * {a[1]})"
    return f"dot({a[0]}, {a[1]})"


def _resolve_length(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), FLOAT)


def _resolve_distance(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    return Sig((r[0], r[0]), FLOAT, truncates=r[1])


def _resolve_reflect(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 2)
    if isinstance(r, str):
        return r
    return Sig((r[0], r[0]), r[0], truncates=r[1])


def _resolve_refract(ts: Sequence[Type]) -> Sig | str:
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


def _resolve_faceforward(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 3)
    if isinstance(r, str):
        return r
    return Sig((r[0],) * 3, r[0], truncates=r[1])


def _resolve_cross(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 2:
        return "expects 2 arguments"
    v3 = T.vec("float", 3)
    return Sig((v3, v3), v3)


def _resolve_normalize(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), r[0])


def _resolve_transpose(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or not ts[0].is_matrix:
        return "expects one matrix"
    m = ts[0].with_base("float")
    return Sig((m,), T.mat("float", m.cols, m.rows))


def _lower_transpose(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    # A 1xN and its Nx1 transpose are the same GLSL vector (types.glsl_name).
    return f"transpose({a[0]})" if T.glsl_is_mat(sig.params[0]) else a[0]


def _lower_determinant(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    return f"determinant({a[0]})" if T.glsl_is_mat(sig.params[0]) else a[0]     # 1x1


def _resolve_determinant(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1 or not isinstance(ts[0], Numeric) or not ts[0].is_matrix \
            or ts[0].rows != ts[0].cols:
        return "expects one square matrix"
    return Sig((ts[0].with_base("float"),), FLOAT)


def _resolve_mul(ts: Sequence[Type]) -> Sig | str:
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


def _lower_mul(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    p, q = sig.params
    assert isinstance(p, Numeric) and isinstance(q, Numeric)
    if p.is_scalar or q.is_scalar:
        return f"({a[0]} * {a[1]})"
    if p.is_vector and q.is_vector:
        return f"dot({a[0]}, {a[1]})" if p.cols > 1 else f"({a[0]} * {a[1]})"
    # An (r x k) by (k x c) product; a vector is a row on the left, a column on the right.
    # 1xN / Nx1 matrices are GLSL vectors (types.glsl_name), so the shapes GLSL's matrix
    # product cannot take are written out: k = 1 is an outer product, r = c = 1 a dot.
    r, k = (1, p.cols) if p.is_vector else (p.rows, p.cols)
    c = 1 if q.is_vector else q.cols
    if k == 1:
        return f"({a[0]} * {a[1]})" if r == 1 or c == 1 else f"outerProduct({a[1]}, {a[0]})"
    if r == 1 and c == 1:
        return f"dot({a[0]}, {a[1]})"
    if p.is_vector and q.is_matrix:
        return f"({a[1]} * {a[0]})"
    if p.is_matrix and q.is_vector:
        return f"({a[1]} * {a[0]})"
    return f"({a[1]} * {a[0]})"


def _resolve_float_to_bool(ts: Sequence[Type]) -> Sig | str:
    r = cw(1)(ts)
    if isinstance(r, str):
        return r
    return Sig(r.params, r.params[0].with_base("bool") if isinstance(r.params[0], Numeric) else T.BOOL)


def _lower_isfinite(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    tn = _tname(t)
    if isinstance(t, Numeric) and t.size > 1:
        return f"lessThanEqual(abs({a[0]}), {tn}(3.4028234663852886e38))"
    return f"(abs({a[0]}) <= 3.4028234663852886e38)"


# The lattice hash works on the integer cell (exact in float32 and float64 alike), so the
# reference and the GPU differ only by the rounding of the interpolation.
_NOISE = """uint fxc_noise_hash(ivec3 c) { uvec3 u = uvec3(c); uint h = u.x * 1664525u + u.y * 22695477u + u.z * 1103515245u;
  h ^= h >> 16; h *= 2246822519u; h ^= h >> 13; h *= 3266489917u; h ^= h >> 16; return h; }
vec3 fxc_noise_grad(vec3 i) { uint h = fxc_noise_hash(ivec3(i)); return normalize(vec3(float(h & 1023u), float((h >> 10) & 1023u), float((h >> 20) & 1023u)) / 511.5 - 1.0 + 1e-6); }
float fxc_noise(vec3 p) { vec3 i = floor(p); vec3 f = p - i; vec3 u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
  float n000 = dot(fxc_noise_grad(i + vec3(0,0,0)), f - vec3(0,0,0)); float n100 = dot(fxc_noise_grad(i + vec3(1,0,0)), f - vec3(1,0,0));
  float n010 = dot(fxc_noise_grad(i + vec3(0,1,0)), f - vec3(0,1,0)); float n110 = dot(fxc_noise_grad(i + vec3(1,1,0)), f - vec3(1,1,0));
  float n001 = dot(fxc_noise_grad(i + vec3(0,0,1)), f - vec3(0,0,1)); float n101 = dot(fxc_noise_grad(i + vec3(1,0,1)), f - vec3(1,0,1));
  float n011 = dot(fxc_noise_grad(i + vec3(0,1,1)), f - vec3(0,1,1)); float n111 = dot(fxc_noise_grad(i + vec3(1,1,1)), f - vec3(1,1,1));
  return clamp(mix(mix(mix(n000, n100, u.x), mix(n010, n110, u.x), u.y), mix(mix(n001, n101, u.x), mix(n011, n111, u.x), u.y), u.z) * 1.6, -1.0, 1.0); }"""


def _resolve_noise(ts: Sequence[Type]) -> Sig | str:
    r = _vector_args(ts, 1)
    if isinstance(r, str):
        return r
    return Sig((r[0],), FLOAT)


def _lower_noise(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    ctx.helper("fxc_noise", _NOISE)
    t = sig.params[0]
    n = t.size if isinstance(t, Numeric) else 1
    arg = {1: f"vec3({a[0]}, 0.0, 0.0)", 2: f"vec3({a[0]}, 0.0)", 3: a[0], 4: f"{a[0]}.xyz"}[n]
    return f"fxc_noise({arg})"


def _resolve_bits(src_base: str, dst_base: str) -> Resolve:
    def resolve(ts: Sequence[Type]) -> Sig | str:
        if len(ts) != 1 or not isinstance(ts[0], Numeric):
            return "expects one numeric argument"
        t = ts[0]
        src = t.with_base(src_base if t.base not in ("int", "uint", "float") else t.base)
        return Sig((src,), t.with_base(dst_base))
    return resolve


def _lower_bits(dst_base: str) -> Lower:
    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        src = sig.params[0]
        assert isinstance(src, Numeric)
        if src.base == dst_base:
            return a[0]
        fn = {("float", "int"): "floatBitsToInt", ("float", "uint"): "floatBitsToUint",
              ("int", "float"): "intBitsToFloat", ("uint", "float"): "uintBitsToFloat"}.get(
                  (src.base, dst_base))
        if fn is None:
            return f"{_tname(sig.result)}({a[0]})"
        return f"{fn}({a[0]})"
    return lower


def _resolve_d3dcolor(ts: Sequence[Type]) -> Sig | str:
    if len(ts) != 1:
        return "expects one float4"
    return Sig((T.vec("float", 4),), T.vec("int", 4))


# --------------------------------------------------------------------------------------------
# Texture sampling (SM2/SM3 tex* functions)

_COORD = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 3}


def _resolve_tex(kind: str, form: str) -> Resolve:
    """``form``: '' (tex2D(s, t) or tex2D(s, t, ddx, ddy)), 'lod'/'bias'/'proj' (float4
    coordinate), 'grad' (s, t, ddx, ddy)."""
    n = _COORD[kind]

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


def _lower_tex(kind: str, form: str) -> Lower:
    n = _COORD[kind]
    sw = {1: "x", 2: "xy", 3: "xyz"}[n]

    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        s = a[0]
        if form == "lod":
            return f"textureLod({s}, ({a[1]}).{sw}, ({a[1]}).w)"
        if form == "bias":
            return f"texture({s}, ({a[1]}).{sw}, ({a[1]}).w)"
        if form == "proj":
            if kind == "CUBE":
                return f"texture({s}, ({a[1]}).xyz)"
            if kind == "1D":
                return f"textureProj({s}, vec2(({a[1]}).x, ({a[1]}).w))"
            return f"textureProj({s}, {a[1]})"
        if len(a) == 4:
            return f"textureGrad({s}, {a[1]}, {a[2]}, {a[3]})"
        return f"texture({s}, {a[1]})"
    return lower


# --------------------------------------------------------------------------------------------
# References (numpy, vectorised over lanes: see ``Ref``). They compute at the precision of
# their arguments: float64 in the interpreter, float32 when folding.


def _sum(a: np.ndarray) -> np.ndarray:
    return a.sum(axis=1, keepdims=True)


def _pow(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    # D3D: pow(x, y) = exp(log(x) * y): NaN for x < 0 and for pow(0, 0), as GPUs compute it.
    return np.exp2(y * np.log2(x))


def _saturate(x: np.ndarray) -> np.ndarray:
    return np.where(np.isnan(x), 0, np.clip(x, 0, 1)).astype(x.dtype)


def _lit(nl: np.ndarray, nh: np.ndarray, m: np.ndarray) -> np.ndarray:
    one = np.ones_like(nl)
    spec = np.where((nl < 0) | (nh < 0), 0, _pow(nh, m))
    return np.concatenate([one, np.maximum(nl, 0), spec, one], axis=1)


def _refract(i: np.ndarray, n: np.ndarray, eta: np.ndarray) -> np.ndarray:
    d = _sum(n * i)
    k = 1 - eta * eta * (1 - d * d)
    r = eta * i - (eta * d + np.sqrt(np.maximum(k, 0))) * n
    return np.where(k < 0, 0, r).astype(i.dtype)


def _mul(a: np.ndarray, b: np.ndarray, pa: Numeric, pb: Numeric) -> np.ndarray:
    if pa.is_scalar or pb.is_scalar:
        if pa.is_matrix or pb.is_matrix:
            s, m = (a, b) if pa.is_scalar else (b, a)
            return m * np.asarray(s).reshape(-1, 1, 1)
        return a * b
    if pa.is_vector and pb.is_vector:
        return _sum(a * b)
    if pa.is_vector and pb.is_matrix:      # row vector times matrix
        return np.einsum("ni,nic->nc", a, b)
    if pa.is_matrix and pb.is_vector:      # matrix times column vector
        return np.einsum("nri,ni->nr", a, b)
    return np.matmul(a, b)


def _bits(x: np.ndarray, src: str, dst: str) -> np.ndarray:
    """asfloat/asint/asuint: reinterpret the 32 bits (int results as int64 lanes)."""
    if src == dst:
        return x
    if src == "float":
        raw = x.astype(np.float32).view(np.int32 if dst == "int" else np.uint32)
        return raw.astype(np.int64)
    i = x.astype(np.int64).astype(np.uint32 if src == "uint" else np.int32)
    if dst == "float":
        return i.view(np.float32).astype(np.float64)
    return i.astype(np.uint32 if dst == "uint" else np.int32).astype(np.int64)


def _fract(x: np.ndarray) -> np.ndarray:
    return x - np.floor(x)


def _noise_hash(c: np.ndarray) -> np.ndarray:
    """``fxc_noise_hash``: uint32 arithmetic on the integer cell (wraps as GLSL's uint)."""
    u = c.astype(np.int64).astype(np.uint32)
    h = (u[:, 0] * np.uint32(1664525) + u[:, 1] * np.uint32(22695477)
         + u[:, 2] * np.uint32(1103515245))
    h ^= h >> np.uint32(16)
    h *= np.uint32(2246822519)
    h ^= h >> np.uint32(13)
    h *= np.uint32(3266489917)
    h ^= h >> np.uint32(16)
    return h


def _noise_grad(i: np.ndarray) -> np.ndarray:
    h = _noise_hash(i)
    m = np.uint32(1023)
    g = np.stack([h & m, (h >> np.uint32(10)) & m, (h >> np.uint32(20)) & m], axis=1)
    g = g.astype(i.dtype) / 511.5 - 1.0 + 1e-6
    return g / np.sqrt(_sum(g * g))


def _noise(x: np.ndarray) -> np.ndarray:
    """The GLSL helper ``_NOISE``, term for term: gradient noise on the integer lattice."""
    n = x.shape[1]
    p = np.concatenate([x[:, :3], np.zeros((x.shape[0], max(3 - n, 0)), x.dtype)], axis=1)
    i = np.floor(p)
    f = p - i
    u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0)

    def corner(c: tuple[int, int, int]) -> np.ndarray:
        o = np.array(c, x.dtype)
        return _sum(_noise_grad(i + o) * (f - o))[:, 0]

    def mix(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
        return a * (1 - t) + b * t
    ux, uy, uz = u[:, 0], u[:, 1], u[:, 2]
    r = mix(mix(mix(corner((0, 0, 0)), corner((1, 0, 0)), ux),
                mix(corner((0, 1, 0)), corner((1, 1, 0)), ux), uy),
            mix(mix(corner((0, 0, 1)), corner((1, 0, 1)), ux),
                mix(corner((0, 1, 1)), corner((1, 1, 1)), ux), uy), uz)
    return np.clip(r * 1.6, -1.0, 1.0)[:, None]


def _frexp(x: np.ndarray) -> tuple[np.ndarray, list[Any]]:
    m, e = np.frexp(x)
    return m, [None, e.astype(x.dtype)]


def _modf(x: np.ndarray) -> tuple[np.ndarray, list[Any]]:
    ip = np.trunc(x)
    return x - ip, [None, ip]


def _all_any(fn: str) -> Ref:
    def ref(a: list[Any], sig: Sig, profile: str) -> np.ndarray:
        v = np.asarray(a[0]).reshape(a[0].shape[0], -1) != 0
        return (v.all(axis=1) if fn == "all" else v.any(axis=1))[:, None]
    return ref


def _np(name: str) -> Callable[..., Any]:
    """numpy's function ``name``, looked up at the call: the table is built at import without
    importing numpy (fxc/lazy.py), which only folding and the interpreter need."""
    return lambda *a: getattr(np, name)(*a)


def r1(f: Callable[[np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0])


def r2(f: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0], a[1])


def r3(f: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]) -> Ref:
    return lambda a, sig, profile: f(a[0], a[1], a[2])


def _derivative(a: list[Any], sig: Sig, profile: str) -> np.ndarray:
    # Lanes are not 2x2 quads: the interpreter's derivatives are 0 (documented there).
    return np.zeros_like(a[0])


# --------------------------------------------------------------------------------------------
# The table: name, arity, signature, GLSL, reference (and whether it folds)

TABLE: dict[str, Intrinsic] = {}


def _add(name: str, arity: tuple[int, ...], resolve: Resolve, lower: Lower,
         ref: Ref | None = None, *, fold: bool = True, statement: bool = False) -> None:
    TABLE[name] = Intrinsic(name, arity, resolve, lower, statement, ref,
                            fold and ref is not None)


_UNARY_ROWS: list[tuple[str, str, Callable[[np.ndarray], np.ndarray]]] = [
        ("acos", "acos", _np("arccos")), ("asin", "asin", _np("arcsin")),
        ("atan", "atan", _np("arctan")), ("ceil", "ceil", _np("ceil")), ("cos", "cos", _np("cos")),
        ("cosh", "cosh", _np("cosh")), ("degrees", "degrees", _np("degrees")),
        ("exp", "exp", _np("exp")), ("exp2", "exp2", _np("exp2")), ("floor", "floor", _np("floor")),
        ("frac", "fract", _fract), ("log", "log", _np("log")), ("log2", "log2", _np("log2")),
        ("radians", "radians", _np("radians")),
        ("rsqrt", "inversesqrt", lambda x: 1 / np.sqrt(x)), ("sin", "sin", _np("sin")),
        ("sinh", "sinh", _np("sinh")), ("sqrt", "sqrt", _np("sqrt")), ("tan", "tan", _np("tan")),
        ("tanh", "tanh", _np("tanh")), ("trunc", "trunc", _np("trunc"))]
for _n, _g, _f in _UNARY_ROWS:
    _add(_n, (1,), cw(1), call(_g), r1(_f))
for _n, _g in [("ddx", "dFdx"), ("ddy", "dFdy"), ("ddx_coarse", "dFdx"), ("ddy_coarse", "dFdy"),
               ("ddx_fine", "dFdx"), ("ddy_fine", "dFdy"), ("fwidth", "fwidth")]:
    _add(_n, (1,), cw(1), call(_g), _derivative, fold=False)
_add("abs", (1,), cw(1, keep_int=True), call("abs"), r1(_np("abs")))
_add("sign", (1,), cw(1, keep_int=True), call("sign"), r1(_np("sign")))
# IEEE minNum/maxNum (D3D10): a NaN operand loses.
_add("min", (2,), cw(2, keep_int=True), call("min"), r2(_np("fmin")))
_add("max", (2,), cw(2, keep_int=True), call("max"), r2(_np("fmax")))
_add("clamp", (3,), cw(3, keep_int=True), call("clamp"),
     r3(lambda x, a, b: np.fmin(np.fmax(x, a), b)))
_add("atan2", (2,), cw(2), call("atan"), r2(_np("arctan2")))
_add("pow", (2,), cw(2), call("pow"), r2(_pow))
_add("step", (2,), cw(2), call("step"), r2(lambda a, x: (x >= a).astype(x.dtype)))
_add("lerp", (3,), cw(3), call("mix"), r3(lambda a, b, s: a + s * (b - a)))
_add("smoothstep", (3,), cw(3), call("smoothstep"), r3(
    lambda a, b, x: (lambda t: t * t * (3 - 2 * t))(_saturate((x - a) / (b - a)))))
_add("fmod", (2,), cw(2), helper_call(
    "fxc_fmod", "{T} fxc_fmod({T} x, {T} y) {{ return x - y * trunc(x / y); }}"),
    r2(lambda x, y: x - y * np.trunc(x / y)))
_add("log10", (1,), cw(1), helper_call(
    "fxc_log10", "{T} fxc_log10({T} x) {{ return log2(x) * 0.30102999566398120; }}"),
    r1(_np("log10")))
_add("rcp", (1,), cw(1), lambda ctx, a, sig, ts: f"(1.0 / {a[0]})", r1(lambda x: 1 / x))
_add("mad", (3,), cw(3, keep_int=True), lambda ctx, a, sig, ts: f"({a[0]} * {a[1]} + {a[2]})",
     r3(lambda a, b, c: a * b + c))
_add("ldexp", (2,), cw(2), lambda ctx, a, sig, ts: f"({a[0]} * exp2({a[1]}))",
     r2(lambda x, e: x * np.exp2(e)))
_add("round", (1,), cw(1), _lower_round, r1(_np("rint")))  # ties to even, as roundEven
_add("saturate", (1,), cw(1), _lower_saturate, r1(_saturate))
_add("isnan", (1,), _resolve_float_to_bool, call("isnan"), r1(_np("isnan")))
_add("isinf", (1,), _resolve_float_to_bool, call("isinf"), r1(_np("isinf")))
_add("isfinite", (1,), _resolve_float_to_bool, _lower_isfinite, r1(_np("isfinite")))
_add("all", (1,), _resolve_all_any, _lower_all_any("all"), _all_any("all"))
_add("any", (1,), _resolve_all_any, _lower_all_any("any"), _all_any("any"))
# clip discards the pixel: the interpreter applies it to its lane mask (no value, no fold).
_add("clip", (1,), _resolve_clip, _lower_clip, statement=True)
_add("sincos", (3,), _resolve_sincos, _lower_sincos,
     lambda a, sig, profile: (None, [None, np.sin(a[0]), np.cos(a[0])]), statement=True,
     fold=False)
_add("modf", (2,), _resolve_modf, _lower_modf, lambda a, sig, profile: _modf(a[0]), fold=False)
_add("frexp", (2,), lambda ts: (lambda r: r if isinstance(r, str) else
                                Sig((r.params[0], r.params[0]), r.result, outs=(1,)))(cw(1)(ts[:1]))
     if len(ts) == 2 else "expects 2 arguments (x, out exp)", _lower_frexp,
     lambda a, sig, profile: _frexp(a[0]), fold=False)


def _lower_lit(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    ctx.helper("fxc_lit", _LIT)
    return f"fxc_lit({', '.join(a)})"


def _faceforward(n: np.ndarray, i: np.ndarray, ng: np.ndarray) -> np.ndarray:
    # D3D (and GLSL): n when dot(i, ng) < 0, else -n; dot == 0 gives -n (the HLSL page's
    # "-n * sign(dot(i, ng))" would give 0 there, which no driver returns).
    return np.where(_sum(i * ng) < 0, n, -n)


_add("lit", (3,), _resolve_lit, _lower_lit, r3(_lit))
_add("dot", (2,), _resolve_dot, _lower_dot, r2(lambda a, b: _sum(a * b)))
_add("cross", (2,), _resolve_cross, call("cross"), r2(lambda a, b: np.cross(a, b, axis=1)))
_add("length", (1,), _resolve_length, call("length"), r1(lambda x: np.sqrt(_sum(x * x))))
_add("distance", (2,), _resolve_distance, call("distance"),
     r2(lambda a, b: np.sqrt(_sum((a - b) ** 2))))
_add("normalize", (1,), _resolve_normalize, call("normalize"),
     r1(lambda x: x / np.sqrt(_sum(x * x))))
_add("reflect", (2,), _resolve_reflect, call("reflect"), r2(lambda i, n: i - 2 * _sum(n * i) * n))
_add("refract", (3,), _resolve_refract, call("refract"), r3(_refract))
_add("faceforward", (3,), _resolve_faceforward, call("faceforward"), r3(_faceforward))
_add("transpose", (1,), _resolve_transpose, _lower_transpose, r1(lambda m: np.swapaxes(m, 1, 2)))
_add("determinant", (1,), _resolve_determinant, _lower_determinant, r1(
    lambda m: np.linalg.det(m.astype(np.float64)).reshape(-1, 1).astype(m.dtype)))
_add("mul", (2,), _resolve_mul, _lower_mul,
     lambda a, sig, profile: _mul(a[0], a[1], sig.params[0], sig.params[1]))  # type: ignore[arg-type]
# noise is defined for texture fills only: not folded (fxc.exe rejects it in shaders).
_add("noise", (1,), _resolve_noise, _lower_noise, r1(_noise), fold=False)
# dst(a, b) = (1, a.y * b.y, a.z, b.w): the distance vector of the SM1 'dst' instruction.
_add("dst", (2,), fixed((T.vec("float", 4), T.vec("float", 4)), T.vec("float", 4)),
     lambda ctx, a, sig, ts: f"vec4(1.0, ({a[0]}).y * ({a[1]}).y, ({a[0]}).z, ({a[1]}).w)",
     r2(lambda a, b: np.stack([np.ones_like(a[:, 0]), a[:, 1] * b[:, 1], a[:, 2], b[:, 3]],
                              axis=1)))
for _n, _dst in (("asfloat", "float"), ("asint", "int"), ("asuint", "uint")):
    _add(_n, (1,), _resolve_bits("float", _dst), _lower_bits(_dst),
         (lambda d: lambda a, sig, profile: _bits(np.asarray(a[0]), sig.params[0].base, d))(_dst))
_add("D3DCOLORtoUBYTE4", (1,), _resolve_d3dcolor,
     lambda ctx, a, sig, ts: f"ivec4(({a[0]}).zyxw * 255.001953)",
     r1(lambda x: np.trunc(x[:, [2, 1, 0, 3]] * 255.001953)))
# Sampling needs textures: the interpreter samples through its Sampler (no ref, no fold).
for _kind, _stem in [("1D", "tex1D"), ("2D", "tex2D"), ("3D", "tex3D"), ("CUBE", "texCUBE")]:
    for _form in ("", "lod", "bias", "proj", "grad"):
        _add(_stem + _form, (2, 4) if _form == "" else ((4,) if _form == "grad" else (2,)),
             _resolve_tex(_kind, _form), _lower_tex(_kind, _form))


def lookup(name: str) -> Intrinsic | None:
    return TABLE.get(name)
