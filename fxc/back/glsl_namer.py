"""The GLSL namer: the spelling in GLSL of the stage IR's interface records (fxc/ir/stage.py).

Input:  the IR's semantic records, read by attribute (``fxc.back`` does not import ``fxc.ir``):
        an interface variable (``semantic``, ``kind``, ``builtin``, ``type``, ``flat``), a
        sampler binding (``sampler``, ``texture``, ``pair``, ``kind``, ``shadow``), and the
        GLSL version.
Output: ``io_name`` (the variable's GLSL l/rvalue), ``io_decl_type`` (the GLSL type to
        declare, None for built-ins), ``builtin_type`` (the HLSL type a built-in reads as),
        ``sampler_name`` (the sampler uniform; an element ``s[i]`` of a sampler array is
        ``s_i``), ``sampler_use`` (the expression that samples
        it: the uniform, or Vulkan GLSL's ``sampler2D(t, s)`` built at the point of use),
        ``sampler_type``, ``probe_texture`` (the accuracy probe's texture of a varying).
Invariants: the naming conventions of fxc/program.py, which the runtime and the reflection
        (``Program.attributes``/``outputs``/``samplers``) rely on: attributes ``a_<SEM>``,
        varyings ``v_<SEM>`` (always ``vec4``, ``ivec4`` flat for ints), colour outputs
        ``o_<SEM>`` (``vec4``), sampler uniforms named after the effect sampler, an SM4
        (texture, sampler state) pair ``<texture>_<sampler>``; every name is ``safe_name``'d.
"""
from __future__ import annotations

from typing import Any

from fxc.back.glsl_names import safe_name
from fxc.sema import types as T
from fxc.sema.types import Numeric

# Built-in interface values: IR name -> GLSL (D3D's SV_Position.w is the clip w, GL's
# gl_FragCoord.w is 1/w; VPOS is the pixel's corner, gl_FragCoord its centre).
_BUILTINS = {"vertex_id": "gl_VertexID", "instance_id": "gl_InstanceID",
             "position": "gl_Position", "point_size": "gl_PointSize", "depth": "gl_FragDepth",
             "frag_position": "vec4(gl_FragCoord.xyz, 1.0 / gl_FragCoord.w)",
             "vpos": "(gl_FragCoord.xy - 0.5)", "vface": "(gl_FrontFacing ? 1.0 : -1.0)",
             "front_facing": "gl_FrontFacing", "sample_index": "0"}
_VULKAN = {"vertex_id": "gl_VertexIndex", "instance_id": "gl_InstanceIndex"}
_BUILTIN_TYPES: dict[str, Numeric] = {
    "vertex_id": T.INT, "instance_id": T.INT, "frag_position": T.vec("float", 4),
    "vpos": T.vec("float", 2), "vface": T.FLOAT, "front_facing": T.BOOL, "sample_index": T.INT}
_PREFIX = {"attribute": "a_", "varying": "v_", "target": "o_"}
_SAMPLER = {"1D": "sampler1D", "2D": "sampler2D", "3D": "sampler3D", "CUBE": "samplerCube"}


def io_name(v: Any, version: int) -> str:
    """The GLSL name (or expression, for read-only built-ins) of an interface variable."""
    if v.kind == "builtin":
        if version >= 450 and v.builtin in _VULKAN:    # Vulkan GLSL spells them *Index
            return _VULKAN[v.builtin]
        return _BUILTINS[v.builtin]
    return _PREFIX[v.kind] + v.semantic


def io_decl_type(v: Any) -> str | None:
    """The GLSL type an interface variable is declared with; None for built-ins."""
    if v.kind == "builtin":
        return None
    if v.kind == "attribute":
        n = v.type.size if isinstance(v.type, Numeric) else 4
        return "float" if n == 1 else f"vec{n}"
    if v.kind == "varying":
        return "ivec4" if v.flat else "vec4"
    return "vec4"


def builtin_type(v: Any) -> Numeric:
    """The HLSL type a built-in input reads as in GLSL (before conversion to the entry's)."""
    return _BUILTIN_TYPES[v.builtin]


def sampler_name(b: Any) -> str:
    """The sampler uniform of a binding: the effect sampler's name, or ``texture_sampler``
    for an SM4 (texture, sampler state) pair."""
    # An element of a sampler or texture array, ``s[1]``, is one of its own: ``s_1``.
    smp = _flat(b.sampler)
    if b.pair:
        return safe_name(f"{_flat(b.texture)}_{smp}" if smp else _flat(b.texture))
    return safe_name(smp)


def _flat(name: str) -> str:
    return name.replace("][", "_").replace("[", "_").replace("]", "")


def probe_texture(v: Any) -> str:
    """The texture the accuracy probe feeds a varying from (``GlslOptions.probe_inputs``)."""
    return "fxc_probe_" + v.semantic


def probe_inputs(inputs: Any) -> list[tuple[str, str, bool]]:
    """(varying, probe texture, integer) of each varying a probed fragment stage declares,
    in declaration order (``StageSource.probes``)."""
    return [(io_name(v, 330), probe_texture(v), v.flat) for v in inputs
            if v.kind == "varying" and not v.missing]


def sampler_type(kind: str, shadow: bool = False) -> str:
    return _SAMPLER[kind] + ("Shadow" if shadow else "")


def sampler_use(b: Any, separate: bool) -> str:
    """What the code samples through: the uniform, or (separate samplers) the combined
    sampler built from its texture and sampler halves at the point of use."""
    name = sampler_name(b)
    if not separate:
        return name
    return f"{sampler_type(b.kind, b.shadow)}({name}_t, {name}_s)"
