"""The HLSL intrinsic functions: one row per intrinsic with its signature, its GLSL lowering,
its numpy reference and whether it folds, side by side (ReShade's intrinsics table).
The rows are here (``TABLE``); what a row names lives in one module a column:
``fxc.sema.intrinsic_sigs`` (``S.``: signatures), ``fxc.sema.intrinsic_glsl`` (``G.``: GLSL
lowering and its helper functions), ``fxc.sema.intrinsic_refs`` (``N.``: numpy references).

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

Where HLSL and GLSL disagree (each has an execution test in tests/sema/test_exec_intrinsics.py):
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
  still compile; values do not match D3DX's table. The GLSL helper and ``N.noise`` are the same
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
from typing import TYPE_CHECKING, Callable

from fxc.lazy import lazy
from fxc.sema import intrinsic_glsl as G
from fxc.sema import intrinsic_refs as N
from fxc.sema import intrinsic_sigs as S
from fxc.sema import types as T
from fxc.sema.intrinsic_glsl import Lower, LowerCtx
from fxc.sema.intrinsic_refs import Ref
from fxc.sema.intrinsic_sigs import Resolve, Sig

if TYPE_CHECKING:
    import numpy as np
else:
    np = lazy("numpy")  # imported on first use (fxc/lazy.py)

# The table's API, wherever each piece is defined.
__all__ = ["Intrinsic", "Lower", "LowerCtx", "Ref", "Resolve", "Sig", "TABLE", "lookup"]


@dataclass(frozen=True, slots=True)
class Intrinsic:
    """One row of the intrinsic table: name, arities, how a call resolves, lowers and folds, and
    its reference implementation."""
    name: str
    arity: tuple[int, ...]
    resolve: Resolve
    lower: Lower
    statement: bool = False             # void: lowered as a statement (clip, sincos, ...)
    ref: Ref | None = None              # the numpy definition (None: needs the pipeline)
    fold: bool = False                  # constant arguments fold through ``ref``


# --------------------------------------------------------------------------------------------
# The table: name, arity, signature, GLSL, reference (and whether it folds)

TABLE: dict[str, Intrinsic] = {}


def _add(name: str, arity: tuple[int, ...], resolve: Resolve, lower: Lower,
         ref: Ref | None = None, *, fold: bool = True, statement: bool = False) -> None:
    TABLE[name] = Intrinsic(name, arity, resolve, lower, statement, ref,
                            fold and ref is not None)


_UNARY_ROWS: list[tuple[str, str, Callable[[np.ndarray], np.ndarray]]] = [
        ("acos", "acos", N.numpy_fn("arccos")), ("asin", "asin", N.numpy_fn("arcsin")),
        ("atan", "atan", N.numpy_fn("arctan")), ("ceil", "ceil", N.numpy_fn("ceil")),
        ("cos", "cos", N.numpy_fn("cos")), ("cosh", "cosh", N.numpy_fn("cosh")),
        ("degrees", "degrees", N.numpy_fn("degrees")), ("exp", "exp", N.numpy_fn("exp")),
        ("exp2", "exp2", N.numpy_fn("exp2")), ("floor", "floor", N.numpy_fn("floor")),
        ("frac", "fract", N.fract), ("log", "log", N.numpy_fn("log")),
        ("log2", "log2", N.numpy_fn("log2")), ("radians", "radians", N.numpy_fn("radians")),
        ("rsqrt", "inversesqrt", lambda x: 1 / np.sqrt(x)), ("sin", "sin", N.numpy_fn("sin")),
        ("sinh", "sinh", N.numpy_fn("sinh")), ("sqrt", "sqrt", N.numpy_fn("sqrt")),
        ("tan", "tan", N.numpy_fn("tan")), ("tanh", "tanh", N.numpy_fn("tanh")),
        ("trunc", "trunc", N.numpy_fn("trunc"))]
for _n, _g, _f in _UNARY_ROWS:
    _add(_n, (1,), S.cw(1), G.call(_g), N.r1(_f))
for _n in ("ddx", "ddy", "ddx_coarse", "ddy_coarse", "ddx_fine", "ddy_fine", "fwidth"):
    _add(_n, (1,), S.cw(1), G.derivative(_n), N.derivative, fold=False)
_add("abs", (1,), S.cw(1, keep_int=True), G.call("abs"), N.r1(N.numpy_fn("abs")))
_add("sign", (1,), S.cw(1, keep_int=True), G.call("sign"), N.r1(N.numpy_fn("sign")))
# IEEE minNum/maxNum (D3D10): a NaN operand loses.
_add("min", (2,), S.cw(2, keep_int=True), G.call("min"), N.r2(N.numpy_fn("fmin")))
_add("max", (2,), S.cw(2, keep_int=True), G.call("max"), N.r2(N.numpy_fn("fmax")))
_add("clamp", (3,), S.cw(3, keep_int=True), G.call("clamp"),
     N.r3(lambda x, a, b: np.fmin(np.fmax(x, a), b)))
_add("atan2", (2,), S.cw(2), G.call("atan"), N.r2(N.numpy_fn("arctan2")))
_add("pow", (2,), S.cw(2), G.call("pow"), N.r2(N.d3d_pow))
_add("step", (2,), S.cw(2), G.call("step"), N.r2(lambda a, x: (x >= a).astype(x.dtype)))
_add("lerp", (3,), S.cw(3), G.call("mix"), N.r3(lambda a, b, s: a + s * (b - a)))
_add("smoothstep", (3,), S.cw(3), G.call("smoothstep"), N.r3(
    lambda a, b, x: (lambda t: t * t * (3 - 2 * t))(N.saturate((x - a) / (b - a)))))
_add("fmod", (2,), S.cw(2), G.helper_call(
    "fxc_fmod", "{T} fxc_fmod({T} x, {T} y) {{ return x - y * trunc(x / y); }}"),
    N.r2(lambda x, y: x - y * np.trunc(x / y)))
_add("log10", (1,), S.cw(1), G.helper_call(
    "fxc_log10", "{T} fxc_log10({T} x) {{ return log2(x) * 0.30102999566398120; }}"),
    N.r1(N.numpy_fn("log10")))
_add("rcp", (1,), S.cw(1), lambda ctx, a, sig, ts: f"(1.0 / {a[0]})", N.r1(lambda x: 1 / x))
_add("mad", (3,), S.cw(3, keep_int=True), lambda ctx, a, sig, ts: f"({a[0]} * {a[1]} + {a[2]})",
     N.r3(lambda a, b, c: a * b + c))
_add("ldexp", (2,), S.cw(2), lambda ctx, a, sig, ts: f"({a[0]} * exp2({a[1]}))",
     N.r2(lambda x, e: x * np.exp2(e)))
_add("round", (1,), S.cw(1), G.round_even, N.r1(N.numpy_fn("rint")))  # ties to even, as roundEven
_add("saturate", (1,), S.cw(1), G.saturate, N.r1(N.saturate))
_add("isnan", (1,), S.float_to_bool, G.call("isnan"), N.r1(N.numpy_fn("isnan")))
_add("isinf", (1,), S.float_to_bool, G.call("isinf"), N.r1(N.numpy_fn("isinf")))
_add("isfinite", (1,), S.float_to_bool, G.isfinite, N.r1(N.numpy_fn("isfinite")))
_add("all", (1,), S.all_any, G.all_any("all"), N.all_any("all"))
_add("any", (1,), S.all_any, G.all_any("any"), N.all_any("any"))
# clip discards the pixel: the interpreter applies it to its lane mask (no value, no fold).
_add("clip", (1,), S.clip, G.clip, statement=True)
_add("sincos", (3,), S.sincos, G.sincos,
     lambda a, sig, profile: (None, [None, np.sin(a[0]), np.cos(a[0])]), statement=True,
     fold=False)
_add("modf", (2,), S.modf, G.modf, lambda a, sig, profile: N.modf(a[0]), fold=False)
_add("frexp", (2,), S.frexp, G.frexp, lambda a, sig, profile: N.frexp(a[0]), fold=False)
_add("lit", (3,), S.lit, G.lit, N.r3(N.lit))
_add("dot", (2,), S.dot, G.dot, N.r2(lambda a, b: N.lane_sum(a * b)))
_add("cross", (2,), S.cross, G.call("cross"), N.r2(lambda a, b: np.cross(a, b, axis=1)))
_add("length", (1,), S.length, G.call("length"), N.r1(lambda x: np.sqrt(N.lane_sum(x * x))))
_add("distance", (2,), S.distance, G.call("distance"),
     N.r2(lambda a, b: np.sqrt(N.lane_sum((a - b) ** 2))))
_add("normalize", (1,), S.normalize, G.call("normalize"),
     N.r1(lambda x: x / np.sqrt(N.lane_sum(x * x))))
_add("reflect", (2,), S.reflect, G.call("reflect"),
     N.r2(lambda i, n: i - 2 * N.lane_sum(n * i) * n))
_add("refract", (3,), S.refract, G.call("refract"), N.r3(N.refract))
_add("faceforward", (3,), S.faceforward, G.call("faceforward"), N.r3(N.faceforward))
_add("transpose", (1,), S.transpose, G.transpose, N.r1(lambda m: np.swapaxes(m, 1, 2)))
_add("determinant", (1,), S.determinant, G.determinant, N.r1(
    lambda m: np.linalg.det(m.astype(np.float64)).reshape(-1, 1).astype(m.dtype)))
_add("mul", (2,), S.mul, G.mul,
     lambda a, sig, profile: N.mul(a[0], a[1], sig.params[0], sig.params[1]))  # type: ignore[arg-type]
# noise is defined for texture fills only: not folded (fxc.exe rejects it in shaders).
_add("noise", (1,), S.noise, G.noise, N.r1(N.noise), fold=False)
# dst(a, b) = (1, a.y * b.y, a.z, b.w): the distance vector of the SM1 'dst' instruction.
_add("dst", (2,), S.fixed((T.vec("float", 4), T.vec("float", 4)), T.vec("float", 4)),
     lambda ctx, a, sig, ts: f"vec4(1.0, ({a[0]}).y * ({a[1]}).y, ({a[0]}).z, ({a[1]}).w)",
     N.r2(lambda a, b: np.stack([np.ones_like(a[:, 0]), a[:, 1] * b[:, 1], a[:, 2], b[:, 3]],
                                axis=1)))
for _n, _dst in (("asfloat", "float"), ("asint", "int"), ("asuint", "uint")):
    _add(_n, (1,), S.bits("float", _dst), G.bits(_dst),
         (lambda d: lambda a, sig, profile: N.bits(np.asarray(a[0]), sig.params[0].base, d))(_dst))
_add("D3DCOLORtoUBYTE4", (1,), S.d3dcolor,
     lambda ctx, a, sig, ts: f"ivec4(({a[0]}).zyxw * 255.001953)",
     N.r1(lambda x: np.trunc(x[:, [2, 1, 0, 3]] * 255.001953)))
# Sampling needs textures: the interpreter samples through its Sampler (no ref, no fold).
for _kind, _stem in [("1D", "tex1D"), ("2D", "tex2D"), ("3D", "tex3D"), ("CUBE", "texCUBE")]:
    for _form in ("", "lod", "bias", "proj", "grad"):
        _add(_stem + _form, (2, 4) if _form == "" else ((4,) if _form == "grad" else (2,)),
             S.tex(_kind, _form), G.tex(_kind, _form))


def lookup(name: str) -> Intrinsic | None:
    return TABLE.get(name)
