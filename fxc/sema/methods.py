"""SM4 texture-object methods (``tex.Sample(s, uv)``, ``Load``, ``GetDimensions``...):
signatures typed by their object, and their GLSL.

Input:  the object's ``ObjectType``, the method name and the argument types (``resolve_method``),
        later the combined GLSL sampler and the converted arguments (``lower_method``).
Output: ``MethodSig`` / a GLSL expression or statements. The float64 interpreter evaluates the
        same methods in ``fxc.analysis.interp_intrinsics.method`` (sampling needs its images).
Invariants: a method's signature is resolved here once, from its object's type; the checker
        records that ``MethodSig`` and the GLSL writer and the interpreter both take it from the
        record.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

from fxc.sema import types as T
from fxc.sema.intrinsic_glsl import LowerCtx
from fxc.sema.types import FLOAT, INT, Numeric, ObjectType, Type



@dataclass(frozen=True, slots=True)
class MethodSig:
    """An object method resolved for its arguments (``Sample``, ``Load``, ...): parameter and
    result types, out arguments, sampler needs."""
    params: tuple[Type, ...]
    result: Type
    outs: tuple[int, ...] = ()
    needs_sampler: bool = True          # first argument is a SamplerState
    shadow: bool = False                # SampleCmp*: comparison sampler


def _elem(obj: ObjectType) -> Numeric:
    e = obj.elem
    return e if isinstance(e, Numeric) else T.vec("float", 4)


def _coord(kind: str | None) -> Numeric:
    n = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 3, "1DARRAY": 2, "2DARRAY": 3, "CUBEARRAY": 4,
         "2DMS": 2}.get(kind or "2D", 2)
    return T.vec("float", n) if n > 1 else FLOAT


def _icoord(kind: str | None) -> Numeric:
    n = {"1D": 1, "2D": 2, "3D": 3, "1DARRAY": 2, "2DARRAY": 3}.get(kind or "2D", 2)
    return T.vec("int", n) if n > 1 else INT


def resolve_method(obj: ObjectType, method: str, ts: Sequence[Type]) -> MethodSig | str:
    """The signature of ``obj.method(args)`` for SM4 texture objects."""
    if not obj.is_texture:
        return f"type '{obj}' has no methods"
    kind = obj.kind or "2D"
    c = _coord(kind)
    res = _elem(obj)
    ss = T.ObjectType("samplerstate")
    m = method
    if m == "Sample":
        if len(ts) not in (2, 3):
            return "Sample(sampler, location[, offset])"
        return MethodSig((ss, c) + ((_icoord(kind),) if len(ts) == 3 else ()), res)
    if m == "SampleLevel":
        if len(ts) not in (3, 4):
            return "SampleLevel(sampler, location, lod[, offset])"
        return MethodSig((ss, c, FLOAT) + ((_icoord(kind),) if len(ts) == 4 else ()), res)
    if m == "SampleBias":
        if len(ts) not in (3, 4):
            return "SampleBias(sampler, location, bias[, offset])"
        return MethodSig((ss, c, FLOAT) + ((_icoord(kind),) if len(ts) == 4 else ()), res)
    if m == "SampleGrad":
        if len(ts) not in (4, 5):
            return "SampleGrad(sampler, location, ddx, ddy[, offset])"
        return MethodSig((ss, c, c, c) + ((_icoord(kind),) if len(ts) == 5 else ()), res)
    if m in ("SampleCmp", "SampleCmpLevelZero"):
        if len(ts) not in (3, 4):
            return f"{m}(sampler, location, compare_value[, offset])"
        return MethodSig((T.ObjectType("samplercomparisonstate"), c, FLOAT)
                         + ((_icoord(kind),) if len(ts) == 4 else ()), FLOAT, shadow=True)
    if m == "Load":
        n = {"1D": 2, "2D": 3, "3D": 4, "2DARRAY": 4, "1DARRAY": 3, "2DMS": 2}.get(kind, 3)
        if len(ts) not in (1, 2):
            return "Load(location[, offset])"
        return MethodSig((T.vec("int", n),) + ((_icoord(kind),) if len(ts) == 2 else ()), res,
                         needs_sampler=False)
    if m == "GetDimensions":
        dims = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 2, "2DARRAY": 3, "1DARRAY": 2}.get(kind, 2)
        if len(ts) == dims:
            return MethodSig(tuple(ts), T.VOID, outs=tuple(range(dims)), needs_sampler=False)
        if len(ts) == dims + 2:
            return MethodSig((T.UINT,) + tuple(ts[1:]), T.VOID, outs=tuple(range(1, dims + 2)),
                             needs_sampler=False)
        return f"GetDimensions expects {dims} or {dims + 2} arguments"
    return f"unknown method '{method}' of '{obj}'"


def length_size(obj: ObjectType) -> int:
    """Components of the SM4 ``Length`` property of texture ``obj`` (its size in texels:
    width, height, depth or array layers, as uint), 0 where it has none (cube textures)."""
    if not obj.is_texture:
        return 0
    return {"1D": 1, "2D": 2, "2DMS": 2, "1DARRAY": 2, "2DARRAY": 3, "2DMSARRAY": 3,
            "3D": 3}.get(obj.kind or "", 0)


def lower_length(obj: ObjectType, sampler: str) -> str:
    """GLSL of ``obj.Length`` for the combined sampler ``sampler``."""
    n = length_size(obj)
    size = f"textureSize({sampler}, 0)"
    if obj.kind in ("2DARRAY", "2DMSARRAY"):
        # Array and multisampled textures are bound as plain 2D samplers (one layer, one
        # sample): the layer count is 1.
        return f"uvec3({size}, 1u)"
    return f"uint({size})" if n == 1 else f"uvec{n}({size})"


def lower_method(ctx: LowerCtx, obj: ObjectType, method: str, sampler: str, a: list[str],
                 sig: MethodSig, backs: Sequence[Any]) -> str:
    """GLSL for a texture method; ``sampler`` is the combined GLSL sampler expression and
    ``a`` the converted arguments after the SamplerState (if any); ``backs`` the checker's
    copy-back record (``symbols.Convert``) of each out argument, None for the others."""
    kind = obj.kind or "2D"
    res = sig.result
    conv = (lambda code: code) if not isinstance(res, Numeric) or res.size == 4 else (
        lambda code: f"{code}.{'xyz'[:res.size] if res.size > 1 else 'x'}")
    if method == "Sample":
        return conv(f"textureOffset({sampler}, {a[0]}, {a[1]})" if len(a) == 2
                    else f"texture({sampler}, {a[0]})")
    if method == "SampleLevel":
        return conv(f"textureLodOffset({sampler}, {a[0]}, {a[1]}, {a[2]})" if len(a) == 3
                    else f"textureLod({sampler}, {a[0]}, {a[1]})")
    if method == "SampleBias":
        return conv(f"textureOffset({sampler}, {a[0]}, {a[2]}, {a[1]})" if len(a) == 3
                    else f"texture({sampler}, {a[0]}, {a[1]})")
    if method == "SampleGrad":
        return conv(f"textureGradOffset({sampler}, {a[0]}, {a[1]}, {a[2]}, {a[3]})"
                    if len(a) == 4 else f"textureGrad({sampler}, {a[0]}, {a[1]}, {a[2]})")
    if method in ("SampleCmp", "SampleCmpLevelZero"):
        n = _coord(kind).size
        coord = f"vec{n + 1}({a[0]}, {a[1]})"
        if method == "SampleCmpLevelZero" and kind != "CUBE":
            return f"textureLod({sampler}, {coord}, 0.0)"
        return f"texture({sampler}, {coord})"
    if method == "Load":
        n = {"1D": 1, "2D": 2, "3D": 3, "2DARRAY": 3, "1DARRAY": 2}.get(kind, 2)
        sw = "xyzw"[:n]
        last = "xyzw"[n]
        if kind == "2DMS":
            return conv(f"texelFetch({sampler}, ({a[0]}).xy, 0)")
        if len(a) == 2:
            return conv(f"texelFetchOffset({sampler}, ({a[0]}).{sw}, ({a[0]}).{last}, {a[1]})")
        return conv(f"texelFetch({sampler}, ({a[0]}).{sw}, ({a[0]}).{last})")
    if method == "GetDimensions":
        dims = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 2, "2DARRAY": 3, "1DARRAY": 2}.get(kind, 2)
        size = f"textureSize({sampler}, {'int(' + a[0] + ')' if len(a) == dims + 2 else '0'})"
        outs = a[1:] if len(a) == dims + 2 else a
        outs_t = backs[1:] if len(a) == dims + 2 else backs

        def out(code: str, b: Any) -> str:
            # GLSL's int query result as the method's out value, then the checker's record
            return ctx.convert(ctx.convert(code, INT, b.src), b.src, b.dst)
        parts = []
        for i in range(dims):
            comp = f"{size}.{'xyz'[i]}" if dims > 1 else size
            parts.append(f"{outs[i]} = {out(comp, outs_t[i])};")
        if len(a) == dims + 2:
            # textureQueryLevels is core in GLSL 4.30; GLSL 330 uses ARB_texture_query_levels
            # where the driver has it (Mesa does) and reports 1 level elsewhere.
            st = {"1D": "sampler1D", "2D": "sampler2D", "3D": "sampler3D",
                  "CUBE": "samplerCube"}.get(kind, "sampler2D")
            if ctx.glsl_version >= 430:
                parts.append(f"{outs[-1]} = "
                             f"{out(f'textureQueryLevels({sampler})', outs_t[-1])};")
                return " ".join(parts)
            ctx.helper("#extension GL_ARB_texture_query_levels", "")
            ctx.helper(f"fxc_levels:{st}", f"int fxc_levels({st} s)\n{{\n#if defined(GL_ARB_texture_query_levels) || __VERSION__ >= 430\n"
                       "    return textureQueryLevels(s);\n#else\n    return 1;\n#endif\n}")
            parts.append(f"{outs[-1]} = {out(f'fxc_levels({sampler})', outs_t[-1])};")
        return " ".join(parts)
    raise ValueError(method)
