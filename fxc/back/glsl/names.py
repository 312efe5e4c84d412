"""Dialect options, GLSL reserved words and names, literals and code-shape helpers of the
GLSL writer (fxc/back/glsl/writer.py).

Input:  names chosen by the lowering, constant values (``Const``), GLSL code strings.
Output: GLSL spellings: safe identifiers, literals, constants, parenthesised operands.
Invariants: pure functions of their arguments (no writer state); a name that could clash with
GLSL (a reserved word or one of our own prefixes) is always renamed the same way.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from typing import Any

from fxc.codecache import regex
from fxc.sema import scalar as S
from fxc.sema import types as T
from fxc.sema.consteval import Const
from fxc.sema.types import ArrayType, Numeric, Type


@dataclass(frozen=True, slots=True)
class GlslOptions:
    """Which GLSL the writer emits: version, ES or desktop, separate samplers, probe inputs."""
    version: int = 330
    es: bool = False
    separate_samplers: bool = False
    # The accuracy probe (fxc.analysis.numerics): a fragment stage reads each varying from a
    # texture ``fxc_probe_<SEM>`` at its own pixel (texelFetch at gl_FragCoord) instead of
    # interpolating it, so the shader runs on exactly the inputs the reference is given.
    probe_inputs: bool = False
    # The wgsl target's GLSL 450: block members WGSL cannot declare as std140 lays them out
    # are declared padded, of the same bytes (fxc/back/glsl/padded.py).
    padded_block: bool = False

    @property
    def uniform_block(self) -> bool:
        return self.version >= 450

    @property
    def header(self) -> str:
        if self.es:
            return f"#version {self.version} es\nprecision highp float;\nprecision highp int;\n" \
                   "precision highp sampler2D;\nprecision highp samplerCube;\n" \
                   "precision highp sampler3D;"
        return f"#version {self.version} core" if self.version < 450 else f"#version {self.version}"


def with_default_float_precision(code: str, precision: str) -> str:
    """A GLSL ES stage of this writer with another default float precision ("mediump": the
    ``precision=half`` variants of ``fxc tradeoff``); desktop GLSL is returned unchanged. Both
    stages of a program must be given the same one (a uniform both declare must agree)."""
    if precision not in ("lowp", "mediump", "highp"):
        raise ValueError(f"not a GLSL precision: {precision!r}")
    return code.replace("\nprecision highp float;\n", f"\nprecision {precision} float;\n", 1)


GLSL330 = GlslOptions()
GLSL450 = GlslOptions(450, separate_samplers=True)
ESSL300 = GlslOptions(300, es=True)
GLSL450_WGSL = GlslOptions(450, separate_samplers=True, padded_block=True)


def options_for(target: str) -> GlslOptions:
    """The writer options a target needs (glsl330, glsl450 / spirv / msl, wgsl, essl300)."""
    if target == "glsl330":
        return GLSL330
    if target == "essl300":
        return ESSL300
    if target == "wgsl":
        return GLSL450_WGSL
    return GLSL450


class EmitError(Exception):
    def __init__(self, message: str, span: Any = None):
        super().__init__(message)
        self.span = span


# --------------------------------------------------------------------------------------------
# Names


GLSL_RESERVED = frozenset("""
attribute const uniform varying buffer shared coherent volatile restrict readonly writeonly
atomic_uint layout centroid flat smooth noperspective patch sample break continue do for while
switch case default if else subroutine in out inout float double int void bool true false
invariant precise discard return mat2 mat3 mat4 dmat2 dmat3 dmat4 mat2x2 mat2x3 mat2x4 mat3x2
mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 dmat2x2 dmat2x3 dmat2x4 dmat3x2 dmat3x3 dmat3x4 dmat4x2
dmat4x3 dmat4x4 vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3 bvec4 dvec2 dvec3 dvec4 uint uvec2
uvec3 uvec4 lowp mediump highp precision sampler1D sampler2D sampler3D samplerCube
sampler1DShadow sampler2DShadow samplerCubeShadow sampler1DArray sampler2DArray
sampler1DArrayShadow sampler2DArrayShadow isampler1D isampler2D isampler3D isamplerCube
isampler1DArray isampler2DArray usampler1D usampler2D usampler3D usamplerCube usampler1DArray
usampler2DArray sampler2DRect sampler2DRectShadow isampler2DRect usampler2DRect samplerBuffer
isamplerBuffer usamplerBuffer sampler2DMS isampler2DMS usampler2DMS sampler2DMSArray
isampler2DMSArray usampler2DMSArray samplerCubeArray samplerCubeArrayShadow isamplerCubeArray
usamplerCubeArray image1D iimage1D uimage1D image2D iimage2D uimage2D image3D iimage3D uimage3D
image2DRect iimage2DRect uimage2DRect imageCube iimageCube uimageCube imageBuffer iimageBuffer
uimageBuffer image1DArray iimage1DArray uimage1DArray image2DArray iimage2DArray uimage2DArray
imageCubeArray iimageCubeArray uimageCubeArray image2DMS iimage2DMS uimage2DMS image2DMSArray
iimage2DMSArray uimage2DMSArray struct common partition active asm class union enum typedef
template this resource goto inline noinline public static extern external interface long short
half fixed unsigned superp input output hvec2 hvec3 hvec4 fvec2 fvec3 fvec4 sampler3DRect
filter sizeof cast namespace using texture1D texture2D texture3D textureCube texture2DArray
sampler samplerShadow subpassInput main
radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2
log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp
mix step smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat uintBitsToFloat
fma frexp ldexp packUnorm2x16 packSnorm2x16 packUnorm4x8 packSnorm4x8 unpackUnorm2x16
unpackSnorm2x16 unpackUnorm4x8 unpackSnorm4x8 packHalf2x16 unpackHalf2x16 packDouble2x32
unpackDouble2x32 length distance dot cross normalize faceforward reflect refract
matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual greaterThan
greaterThanEqual equal notEqual any all not uaddCarry usubBorrow umulExtended imulExtended
bitfieldExtract bitfieldInsert bitfieldReverse bitCount findLSB findMSB textureSize
textureQueryLod textureQueryLevels textureSamples texture textureProj textureLod textureOffset
texelFetch texelFetchOffset textureProjOffset textureLodOffset textureProjLod
textureProjLodOffset textureGrad textureGradOffset textureProjGrad textureProjGradOffset
textureGather textureGatherOffset textureGatherOffsets dFdx dFdy dFdxFine dFdyFine dFdxCoarse
dFdyCoarse fwidth fwidthFine fwidthCoarse interpolateAtCentroid interpolateAtSample
interpolateAtOffset noise1 noise2 noise3 noise4 EmitVertex EndPrimitive barrier
memoryBarrier texture1D texture2D texture3D textureCube shadow1D shadow2D
""".split())

_OUR_PREFIXES = ("fxc_", "a_", "v_", "o_", "gl_")


# Pure functions of one string or number that the writer calls for every identifier and
# literal it writes (a batch of the samples: ~1,800 names, ~300 literals, mostly repeats):
# their answers, kept per process. Bounded (emptied when full) for a long-running one.
MEMO_MAX = 4096     # names and literals remembered (a writer asks for the same ones often)


@functools.lru_cache(maxsize=MEMO_MAX)
def safe_name(name: str) -> str:
    """A GLSL identifier for an HLSL one: reserved words, built-in function names, ``gl_``
    and our own prefixes get ``_fx`` appended; ``__`` (reserved in GLSL) is broken up."""
    out = name
    while "__" in out:
        out = out.replace("__", "_x")
    if out.startswith("gl_"):
        return "fx" + out
    if out in GLSL_RESERVED or out.startswith(_OUR_PREFIXES) or out != name:
        out = out + "_fx"
    return out


# --------------------------------------------------------------------------------------------
# Literals


def float_lit(v: float) -> str:
    """``v`` rounded to float32, as the shortest GLSL float literal that reads back as it."""
    if not v or v != v:
        return _float_lit(v)            # 0.0 == -0.0 and NaN != NaN: not dictionary keys
    return _float_lit_memo(v)


def _float_lit(v: float) -> str:
    f = S.f32(v)
    if f != f:
        return "uintBitsToFloat(0x7FC00000u)"
    if f in (float("inf"), float("-inf")):
        return "uintBitsToFloat(0x7F800000u)" if f > 0 else "uintBitsToFloat(0xFF800000u)"
    r = S.f32_str(f)                # shortest text that round-trips in float32 (numpy's)
    if "e" in r or "E" in r:
        mant, _, exp = r.partition("e")
        if "." not in mant:
            mant += ".0"
        return f"{mant}e{exp}"
    if "." not in r:
        r += ".0"
    return r


_float_lit_memo = functools.lru_cache(maxsize=MEMO_MAX)(_float_lit)


def scalar_lit(base: str, v: Any) -> str:
    if base == "bool":
        return "true" if v else "false"
    if base == "int":
        return str(int(v))
    if base == "uint":
        return f"{int(v) & 0xFFFFFFFF}u"
    return float_lit(float(v))


def const_code(c: Const, t: Type | None = None) -> str:
    t = t or c.type
    if isinstance(t, Numeric):
        base = "float" if t.base in ("half", "double") else t.base
        vals = [scalar_lit(base, v) for v in c.values]
        if t.size == 1:
            return vals[0]
        return f"{T.glsl_name(t)}({', '.join(vals)})"
    if isinstance(t, ArrayType) and isinstance(t.elem, Numeric):
        n = t.elem.size
        parts = [const_code(Const(t.elem, c.values[i * n:(i + 1) * n]))
                 for i in range(len(c.values) // n)]
        return f"{T.glsl_name(t.elem)}[{len(parts)}]({', '.join(parts)})"
    raise EmitError(f"cannot write a constant of type {t}")


def _flat_array(t: ArrayType) -> tuple[Type, int]:
    """The leaf element and total element count of a (possibly nested) array type."""
    n = 1
    cur: Type = t
    while isinstance(cur, ArrayType):
        n *= cur.size
        cur = cur.elem
    return cur, n


# A name, a number or a member access (``str.isalnum`` is what ``\w`` matches, with "_").
_PLAIN_CODE = regex(r"[\w.]*")


def _atomic(code: str) -> bool:
    """Whether ``code`` can take a postfix (.x, [i]) without parentheses."""
    if _PLAIN_CODE.fullmatch(code):
        return True
    depth = 0
    for i, ch in enumerate(code):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif depth == 0 and not (ch.isalnum() or ch in "_."):
            return False
    return True


def split_sampler(code: str) -> str:
    """``sampler2D(x_t, x_s)`` -> ``x_t, x_s`` (separate-sampler mode arguments)."""
    m = re.match(r"^\w+\((\w+), (\w+)\)$", code)
    return f"{m.group(1)}, {m.group(2)}" if m else code


def paren(code: str) -> str:
    return code if _atomic(code) else f"({code})"
