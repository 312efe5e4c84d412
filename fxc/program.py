"""A compiled pass: the per-stage shader code plus the reflection the runtime binds by.

Input:  produced by lowering + a back end for one (technique, pass, target).
Output: plain data; ``fxc compile`` writes it as the JSON manifest beside the shader files.

Invariants: the conventions every back end and the runtime share (one place, here):
- Matrices: an HLSL ``floatRxC`` is a GLSL ``matRxC`` whose GLSL column i is HLSL row i. So
  ``M[i]`` means the same in both, ``mul(v, M)`` becomes ``M * v``, ``mul(M, v)`` becomes
  ``v * M``, and the runtime uploads a numpy matrix written in HLSL's row-vector convention
  (translation in row 3) as its C-order float32 bytes. ``row_major``/``column_major`` change
  only the D3D constant-register map (``UniformInfo.registers``), never the GLSL upload.
- Images: every texture and render target of the runtime is stored top row first (D3D
  order). The vertex stage ends with ``fxc_d3d_position()``: it adds the D3D9 half-pixel
  offset (``fxc_PixelAdjust.xy * w``; the runtime sets (1/W, -1/H) for SM2/SM3 passes and
  (0, 0) for SM4), flips y (so row 0 is the top) unless ``fxc_PixelAdjust.z`` is 1, and maps
  D3D depth [0, w] to GL's [-w, w]. With the y flip, a triangle that D3D sees as clockwise is
  counter-clockwise to GL (front face = GL_CCW).
- Bottom-up targets (a window: GL row 0 is the image's bottom; the runtime's
  ``render_to(origin="lower-left")``): ``fxc_PixelAdjust.w`` = the target's height, and either
  the y flip stays and the draw uses ``glClipControl(GL_UPPER_LEFT)`` (which undoes it and
  negates the facing, so GL_CCW stays the front face), or z = 1 (no flip, front face GL_CW).
  ``fxc_PixelAdjust.zw`` = (0, 0), the default of a host that never sets it, is the top-down
  order above.
- ``VPOS`` = (``gl_FragCoord.x``, D3D y) ``- 0.5`` (pixel index, from the top-left);
  ``SV_Position`` in a pixel shader = (``gl_FragCoord.x``, D3D y, ``gl_FragCoord.z``, clip w),
  centres at .5; D3D y = ``gl_FragCoord.y``, or w - ``gl_FragCoord.y`` where w is not 0.
  ``ddy`` = ``dFdy`` negated where w is not 0 (D3D's y runs down the image).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from fxc.plain import to_plain

PIXEL_ADJUST_UNIFORM = "fxc_PixelAdjust"


def separate_halves(sampler: str) -> tuple[str, str]:
    """The texture and sampler uniforms the GLSL writer splits sampler ``sampler``
    (``SamplerInfo.name``) into where samplers are separate (glsl450 and the targets made
    from it): what ``Program.resources`` lists them as."""
    return f"{sampler}_t", f"{sampler}_s"


@dataclass(slots=True)
class UniformInfo:
    """A uniform of the emitted code and the effect parameter it carries: type, D3D registers
    and, where the target has one, its block offset."""
    name: str                  # name in the emitted code
    parameter: str             # effect parameter it comes from ('Light.pos' for struct members)
    type: str                  # HLSL type: 'float', 'float4', 'float4x4', 'int2', 'bool', ...
    array_size: int = 0
    row_major: bool = False
    # D3D SM1-3 constant registers (first register, count) as d3dcompiler allocates them.
    registers: tuple[int, int] | None = None
    register_set: str = "c"    # 'c' float4, 'i' int4, 'b' bool
    # First 32-bit component in the flat constant file (register*4 in SM1-3; cbuffer packing
    # offset in SM4+), as shader_test ``uniform <offset>`` lines address it.
    offset: int | None = None
    # The stages that read it ('vertex', 'pixel'), and each one's (first register, count):
    # D3D9 vertex and pixel shaders have separate constant files, so one parameter can sit in
    # vs c4 and ps c0. ``registers`` is the first listed stage's (the vertex stage's when both).
    stages: list[str] = field(default_factory=list)
    stage_registers: dict[str, tuple[int, int]] = field(default_factory=dict)


@dataclass(slots=True)
class SamplerInfo:
    """A sampler of the emitted code: its effect sampler and texture, texture unit and the
    sampler states that apply."""
    name: str                  # sampler uniform name in the emitted code
    sampler: str               # effect sampler (its states apply)
    texture: str | None        # effect texture bound to it (None: set by the host)
    kind: str = "2D"           # '1D', '2D', '3D', 'CUBE'
    unit: int = 0
    shadow: bool = False
    pair: bool = False         # an SM4 texture object paired with a sampler state (t.Sample(s))
    # Sampler states that apply when ``sampler`` is no effect sampler: a fixed-function
    # stage's texture (``Texture[0] = <t>; MinFilter[0] = Linear;``), canonical D3D9 names.
    states: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class AttributeInfo:
    """A vertex input of the emitted code: its D3D semantic, HLSL type and attribute location."""
    name: str                  # vertex input name in the emitted code
    semantic: str              # 'POSITION0', 'NORMAL0', 'TEXCOORD0', 'TANGENT0', 'BINORMAL0', 'COLOR0'
    type: str                  # HLSL type, e.g. 'float4'
    location: int = 0


@dataclass(slots=True)
class OutputInfo:
    """A fragment output of the emitted code: its D3D semantic (COLORn, DEPTH0), type and
    location."""
    name: str
    semantic: str              # 'COLOR0'..'COLOR3' (SV_Target0..3), 'DEPTH0'
    type: str
    location: int = 0


@dataclass(slots=True)
class BlockMemberInfo:
    """A member of the emitted uniform block: its type, std140 byte offset and size."""
    name: str                  # member name in the block (the emitted uniform's name)
    type: str                  # the target's: GLSL's ('mat4', 'vec3', 'float[4]', 'struct
                               # Light') for glsl450 and spirv, the code's for wgsl
                               # ('mat4x4<f32>') and msl ('float4x4', 'packed_float3')
    offset: int                # std140 byte offset, as the compiled module decorates it
    size: int                  # bytes it occupies


@dataclass(slots=True)
class ResourceInfo:
    """One descriptor binding of the compiled program (targets built on Vulkan GLSL: glsl450,
    spirv, wgsl, msl), read back from the SPIR-V modules themselves, so it cannot disagree
    with them. ``kind``: 'uniform_block', 'texture', 'sampler' (separate, as Vulkan/WebGPU
    bind them) or 'combined'."""
    name: str                  # variable name in the module ('' for the anonymous block)
    kind: str
    set: int
    binding: int
    dim: str = ""              # textures: '1D', '2D', '3D', 'CUBE'
    block: str = ""            # uniform block type name ('fxc_Globals')
    size: int = 0              # uniform block size in bytes
    members: list[BlockMemberInfo] = field(default_factory=list)
    stages: list[str] = field(default_factory=list)     # 'vertex', 'fragment'


@dataclass(slots=True)
class ProbeInfo:
    """A varying the accuracy probe's fragment stage reads from a texture at its own pixel
    instead of interpolating it (``StageSource.probes``)."""
    semantic: str              # the varying's semantic ('TEXCOORD0'): what the probe's data is for
    texture: str               # the texture uniform in the emitted code it is fetched from
    integer: bool              # an integer varying: an RGBA32I texture (else RGBA32F)
    name: str                  # the varying in the emitted code


@dataclass(slots=True)
class StageSource:
    """One compiled stage of a pass: the emitted code (and binary, for SPIR-V), its entry and
    profile, and the line map back to the .fx."""
    stage: str                 # 'vertex' or 'fragment'
    code: str
    entry: str                 # HLSL entry function
    profile: str               # 'vs_2_0', 'ps_3_0', 'vs_4_0', ...
    # emitted line -> (file, line) of the .fx source, for mapping tool/driver errors back.
    line_map: dict[int, tuple[str, int]] = field(default_factory=dict)
    # Target 'spirv': the SPIR-V module (``code`` then holds its spirv-dis disassembly).
    binary: bytes | None = None
    # Lowered for the accuracy probe (fxc.analysis.accuracy): each varying the fragment code
    # reads from a texture instead.
    probes: list[ProbeInfo] = field(default_factory=list)
    # The function of ``code`` a pipeline names: msl's Metal function (spirv-cross renames
    # the SPIR-V's ``main``), spirv's and wgsl's entry point (Vulkan's pName, WebGPU's
    # entryPoint); "" for the GLSL targets, whose API takes the stage's code whole.
    function: str = ""


@dataclass(slots=True)
class Program:
    """One pass compiled for a target: both stages and the interface a host binds (uniforms,
    samplers, attributes, outputs, resources)."""
    technique: str
    pass_name: str
    target: str                                  # 'glsl330', 'glsl450', 'essl300', 'spirv', 'wgsl', 'msl'
    vertex: StageSource | None = None
    fragment: StageSource | None = None
    uniforms: list[UniformInfo] = field(default_factory=list)
    samplers: list[SamplerInfo] = field(default_factory=list)
    attributes: list[AttributeInfo] = field(default_factory=list)
    outputs: list[OutputInfo] = field(default_factory=list)
    half_pixel: bool = True                      # D3D9 rasterisation rules (SM2/SM3 profiles)
    functions: list[str] = field(default_factory=list)   # HLSL functions kept (dead code removed)
    # Descriptor bindings as compiled (empty for glsl330/essl300: loose uniforms, units set by
    # the host with glUniform1i).
    resources: list[ResourceInfo] = field(default_factory=list)

    def to_json(self) -> dict:
        return to_plain(self)
