"""GLSL lowering of the HLSL intrinsics (``fxc.sema.intrinsics``' GLSL column, ``G.``).

Input:  the GLSL code of the arguments, already converted to the row's ``Sig.params``, the
        ``Sig`` and the argument types, and a ``LowerCtx`` (the writer's profile, GLSL version,
        conversions and temporaries).
Output: a GLSL expression (a statement for ``statement`` rows: ``clip``, ``sincos``); a helper
        function a spelling needs is registered with ``ctx.helper`` ("define once, emit when
        used": a program's GLSL contains only the helpers its code calls).
Invariant: where a GLSL built-in does not compute what HLSL defines, the helper is written from
the row's reference formula (``fmod``, ``noise``, ``frexp``, ``lit``).
"""
from __future__ import annotations

from typing import Callable, Protocol, Sequence

from fxc.sema import intrinsic_sigs as S
from fxc.sema import types as T
from fxc.sema.intrinsic_sigs import Sig
from fxc.sema.types import FLOAT, Numeric, Type


class LowerCtx(Protocol):
    profile: str

    @property
    def glsl_version(self) -> int: ...  # 330, 450, 300 (ES)

    @property
    def es(self) -> bool: ...           # GLSL ES (300)

    def helper(self, key: str, code: str) -> None: ...
    def convert(self, code: str, src: Type, dst: Type) -> str: ...
    def tmp(self) -> str: ...


Lower = Callable[[LowerCtx, list[str], Sig, Sequence[Type]], str]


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


def all_any(fn: str) -> Lower:
    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        t = ts[0]
        if isinstance(t, Numeric) and t.size == 1:
            return _truth(a[0] if t.is_scalar else a[0], T.Numeric(t.base))
        if isinstance(t, Numeric) and T.glsl_is_mat(t):
            cols = [f"{fn}({_truth(f'{a[0]}[{i}]', T.vec(t.base, t.cols))})" for i in range(t.rows)]
            return "(" + (" && " if fn == "all" else " || ").join(cols) + ")"
        return f"{fn}({_truth(a[0], t)})"
    return lower


# D3D's ddx/ddy (and SM5's ddx_coarse/ddy_coarse) are coarse: one difference for the whole
# 2x2 quad (D3D11.3 functional spec, deriv_rtx_coarse; fxc.analysis.quad is the reference:
# the top row for x, the left column for y). No GLSL function promises that: the plain
# dFdx/dFdy leave coarse or fine to the implementation, and GLSL 4.50's dFdxCoarse only
# *allows* fewer differences (llvmpipe's, Mesa 22.3, is per row of the quad: a 4.50 shader's
# dFdxCoarse(u * v) differs between the quad's rows by 1/(W H)). So the coarse forms are
# computed (tests/analysis/test_derivatives.py runs them on llvmpipe): each of the
# functions gives both pixels of a quad row the same x difference (fine: the row's own,
# coarse: one for the quad), so a pixel of the quad's second row (odd gl_FragCoord.y; the
# first row is the image's top, as every target holds it) subtracts the y difference of the
# row differences, which leaves the first row's; where the function is coarse that term is
# 0. 4.50 spells them with dFdxCoarse (SPIR-V DPdxCoarse, capability DerivativeControl, which
# Vulkan 1.0 requires of every device), the cheapest form on GPUs whose coarse is coarse;
# 3.30 and ES 3.00 have no derivative control (GL_ARB_derivative_control needs GLSL 4.00, and
# glslang, which validates every output, has its functions from 4.00 only) and use
# dFdx/dFdy. The fine forms are dFdxFine/dFdyFine in 4.50, dFdx/dFdy elsewhere (fine on
# llvmpipe and desktop drivers; where a driver's dFdx is coarse, ddx_fine is coarse there).
#
# The row order of the target (fxc/program.py): where fxc_PixelAdjust.w is not 0 (a bottom-up
# target, GL row 0 = the image's bottom) GL's y runs up the image, so D3D's y difference is
# -dFdy ({S}) and the quad's first row is the one whose row counted from the image's top
# (D3D_FRAG_Y) is even. With w = 0 both are the plain forms.
_S = "(fxc_PixelAdjust.w != 0.0 ? -1.0 : 1.0)"
# D3D's window y of the fragment (rows from the image's top): gl_FragCoord.y on a top-down
# target (w = 0, the default), H - gl_FragCoord.y on a bottom-up one (w = H); exact in float.
# VPOS and SV_Position read the same (fxc/back/glsl/namer.py).
D3D_FRAG_Y = ("(fxc_PixelAdjust.w != 0.0 ? fxc_PixelAdjust.w - gl_FragCoord.y "
              ": gl_FragCoord.y)")
_COARSE = ("{T} fxc_ddx({T} v) {{ return {X}(v) - " + _S + " * {Y}({X}(v)) * mod(floor("
           + D3D_FRAG_Y + "), 2.0); }}",
           "{T} fxc_ddy({T} v) {{ return " + _S + " * ({Y}(v) - {X}({Y}(v)) * "
           "mod(floor(gl_FragCoord.x), 2.0)); }}")


def derivative(name: str) -> Lower:
    """``ddx``/``ddy``/``fwidth`` (= abs(ddx) + abs(ddy), coarse) and the SM5
    ``_coarse``/``_fine`` forms, as D3D means them (above): the coarse ones through the
    ``fxc_ddx``/``fxc_ddy``/``fxc_fwidth`` helpers, the fine ones as GLSL functions."""
    def lower(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
        control = ctx.glsl_version >= 450 and not ctx.es
        if name == "ddx_fine":
            return f"dFdx{'Fine' if control else ''}({a[0]})"
        ctx.helper("#fxc_PixelAdjust", "")     # the row order (above): the uniform is declared
        if name == "ddy_fine":
            return f"({_S} * dFdy{'Fine' if control else ''}({a[0]}))"
        tn = _tname(sig.params[0])
        x, y = ("dFdxCoarse", "dFdyCoarse") if control else ("dFdx", "dFdy")
        for axis, template in zip("xy", _COARSE):
            if name == "fwidth" or name[2] == axis:
                ctx.helper(f"fxc_dd{axis}:{tn}", template.format(T=tn, X=x, Y=y))
        if name == "fwidth":                  # a function: the argument is evaluated once
            ctx.helper(f"fxc_fwidth:{tn}", f"{tn} fxc_fwidth({tn} v) {{ return abs(fxc_ddx(v)) "
                       "+ abs(fxc_ddy(v)); }")
            return f"fxc_fwidth({a[0]})"
        return f"fxc_dd{name[2]}({a[0]})"
    return lower


def round_even(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    return f"roundEven({a[0]})"


def saturate(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    if isinstance(t, Numeric) and T.glsl_is_mat(t):
        tn = _tname(t)
        ctx.helper(f"fxc_saturate:{tn}", f"{tn} fxc_saturate({tn} m) {{ for (int i = 0; i < "
                   f"{t.rows}; ++i) m[i] = clamp(m[i], 0.0, 1.0); return m; }}")
        return f"fxc_saturate({a[0]})"
    return f"clamp({a[0]}, 0.0, 1.0)"


def clip(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    if isinstance(t, Numeric) and t.size > 1:
        return f"if (any(lessThan({a[0]}, {_zero(t)}))) discard;"
    return f"if ({a[0]} < 0.0) discard;"


def sincos(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    return (f"{a[1]} = {ctx.convert(f'sin({a[0]})', t, ts[1])}; "
            f"{a[2]} = {ctx.convert(f'cos({a[0]})', t, ts[2])};")


def modf(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    t = sig.params[0]
    tn = _tname(t)
    ctx.helper(f"fxc_modf:{tn}", f"{tn} fxc_modf({tn} x, out {tn} ip) {{ return modf(x, ip); }}")
    return f"fxc_modf({a[0]}, {a[1]})"


_FREXP1 = ("float fxc_frexp1(float x, out float e) { if (x == 0.0) { e = 0.0; return 0.0; } "
           "e = floor(log2(abs(x))) + 1.0; float m = x * exp2(-e); "
           "if (abs(m) >= 1.0) { m *= 0.5; e += 1.0; } if (abs(m) < 0.5) { m *= 2.0; e -= 1.0; } "
           "return m; }")


def frexp(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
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


_LIT = ("vec4 fxc_lit(float nl, float nh, float m) { return vec4(1.0, max(nl, 0.0), "
        "(nl < 0.0 || nh < 0.0) ? 0.0 : pow(nh, m), 1.0); }")


def lit(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    ctx.helper("fxc_lit", _LIT)
    return f"fxc_lit({', '.join(a)})"


def dot(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    if sig.params[0] == FLOAT:
        return f"({a[0]} * {a[1]})"
    return f"dot({a[0]}, {a[1]})"


def transpose(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    # A 1xN and its Nx1 transpose are the same GLSL vector (types.glsl_name).
    return f"transpose({a[0]})" if T.glsl_is_mat(sig.params[0]) else a[0]


def determinant(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    return f"determinant({a[0]})" if T.glsl_is_mat(sig.params[0]) else a[0]     # 1x1


def mul(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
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


def isfinite(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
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


def noise(ctx: LowerCtx, a: list[str], sig: Sig, ts: Sequence[Type]) -> str:
    ctx.helper("fxc_noise", _NOISE)
    t = sig.params[0]
    n = t.size if isinstance(t, Numeric) else 1
    arg = {1: f"vec3({a[0]}, 0.0, 0.0)", 2: f"vec3({a[0]}, 0.0)", 3: a[0], 4: f"{a[0]}.xyz"}[n]
    return f"fxc_noise({arg})"


def bits(dst_base: str) -> Lower:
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


def tex(kind: str, form: str) -> Lower:
    n = S.COORD[kind]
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
