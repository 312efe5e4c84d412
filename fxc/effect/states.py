"""The table of effect states: every name D3DX accepts in a pass, a ``sampler_state`` or a
D3D10/11 state object, with the kind of value it takes.

Input:  a state name as written (any case) and its value (already folded by ``consteval``:
        bool, int, float, str, ``Sym`` for a bare identifier, or a list for float4 values).
Output: ``StateDef`` (canonical name, value kind, enum) and the canonical value (module
        invariants of ``fxc.effect``: enum values are upper-case D3D names without prefix,
        booleans are ``bool``, numbers ``int``/``float``, masks ``int``).

Invariants:
- Names and enum values match case-insensitively, as D3DX does; enum values may carry their
  C prefix (``D3DCULL_NONE``, ``D3DBLEND_SRCALPHA``, ``D3D10_BLEND_SRC_ALPHA``) and, for the
  D3D10 enums, underscores may be left out (``SRCALPHA`` reads as ``SRC_ALPHA``).
- An integer written for an enum is read with the D3D numeric value (``CullMode = 1`` is NONE).
- D3D9 render states follow D3DRENDERSTATETYPE and sampler states D3DSAMPLERSTATETYPE
  (d3d9types.h; "Effect States (Direct3D 9)" in the D3DX docs lists the effect spellings);
  D3D10 state-object fields follow D3D10_BLEND_DESC, D3D10_DEPTH_STENCIL_DESC,
  D3D10_RASTERIZER_DESC and D3D10_SAMPLER_DESC ("Effect State Groups (Direct3D 10)").
- Shader assignments (``VertexShader``, ``SetPixelShader``, ...) and state-object setters
  (``SetBlendState``, ...) are not render states: see ``SHADER_STATES`` / ``OBJECT_SETTERS``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fxc.sema.consteval import Sym  # noqa: F401  (state values hold it; re-exported)


class StateValueError(ValueError):
    """The value does not fit the state; the message says what is allowed."""


@dataclass(frozen=True, slots=True)
class Enum:
    """A D3D enumeration a state takes (``D3DCULL``, ...): its names, their numeric values and
    the prefixes a value may be written with."""
    name: str                          # 'D3DCULL'
    values: dict[str, int]             # canonical upper-case name -> D3D numeric value
    prefixes: tuple[str, ...] = ()     # 'D3DCULL_' ...

    def lookup(self, text: str) -> str | None:
        key = text.strip().upper()
        for p in self.prefixes:
            if key.startswith(p):
                key = key[len(p):]
                break
        if key in self.values:
            return key
        squashed = key.replace("_", "")
        for v in self.values:
            if v.replace("_", "") == squashed:
                return v
        return None

    def by_number(self, n: int) -> str | None:
        for k, v in self.values.items():
            if v == n:
                return k
        return None

    def allowed(self) -> str:
        return ", ".join(self.values)


# Value kinds: 'bool', 'int', 'float', 'color' (D3DCOLOR int or float4), 'float4', 'enum',
# 'mask' (flags combined with |, stored as int), 'texture' (a texture name), 'sampler'
# (a sampler name), 'any' (fixed-function states the runtime ignores: kept as evaluated).
@dataclass(frozen=True, slots=True)
class StateDef:
    """One render or sampler state the effect syntax accepts: its value kind, enumeration and
    index range."""
    name: str
    kind: str
    enum: Enum | None = None
    max_index: int = 0                 # >0: the state takes [i] with 0 <= i < max_index
    fixed_function: bool = False       # a D3D9 fixed-function state: accepted, ignored at run time


def _enum(name: str, prefixes: tuple[str, ...], values: dict[str, int]) -> Enum:
    return Enum(name, values, prefixes)


# --- D3D9 enums (d3d9types.h) ----------------------------------------------------------------
D3DZBUFFERTYPE = _enum("D3DZBUFFERTYPE", ("D3DZB_",), {"FALSE": 0, "TRUE": 1, "USEW": 2})
D3DFILLMODE = _enum("D3DFILLMODE", ("D3DFILL_",), {"POINT": 1, "WIREFRAME": 2, "SOLID": 3})
D3DSHADEMODE = _enum("D3DSHADEMODE", ("D3DSHADE_",), {"FLAT": 1, "GOURAUD": 2, "PHONG": 3})
D3DBLEND = _enum("D3DBLEND", ("D3DBLEND_",), {
    "ZERO": 1, "ONE": 2, "SRCCOLOR": 3, "INVSRCCOLOR": 4, "SRCALPHA": 5, "INVSRCALPHA": 6,
    "DESTALPHA": 7, "INVDESTALPHA": 8, "DESTCOLOR": 9, "INVDESTCOLOR": 10, "SRCALPHASAT": 11,
    "BOTHSRCALPHA": 12, "BOTHINVSRCALPHA": 13, "BLENDFACTOR": 14, "INVBLENDFACTOR": 15,
    "SRCCOLOR2": 16, "INVSRCCOLOR2": 17})
D3DBLENDOP = _enum("D3DBLENDOP", ("D3DBLENDOP_",), {
    "ADD": 1, "SUBTRACT": 2, "REVSUBTRACT": 3, "MIN": 4, "MAX": 5})
D3DCULL = _enum("D3DCULL", ("D3DCULL_",), {"NONE": 1, "CW": 2, "CCW": 3})
D3DCMPFUNC = _enum("D3DCMPFUNC", ("D3DCMP_",), {
    "NEVER": 1, "LESS": 2, "EQUAL": 3, "LESSEQUAL": 4, "GREATER": 5, "NOTEQUAL": 6,
    "GREATEREQUAL": 7, "ALWAYS": 8})
D3DSTENCILOP = _enum("D3DSTENCILOP", ("D3DSTENCILOP_",), {
    "KEEP": 1, "ZERO": 2, "REPLACE": 3, "INCRSAT": 4, "DECRSAT": 5, "INVERT": 6, "INCR": 7,
    "DECR": 8})
D3DFOGMODE = _enum("D3DFOGMODE", ("D3DFOG_",), {"NONE": 0, "EXP": 1, "EXP2": 2, "LINEAR": 3})
D3DMATERIALCOLORSOURCE = _enum("D3DMATERIALCOLORSOURCE", ("D3DMCS_",), {
    "MATERIAL": 0, "COLOR1": 1, "COLOR2": 2})
D3DVERTEXBLENDFLAGS = _enum("D3DVERTEXBLENDFLAGS", ("D3DVBF_",), {
    "DISABLE": 0, "1WEIGHTS": 1, "2WEIGHTS": 2, "3WEIGHTS": 3, "TWEENING": 255, "0WEIGHTS": 256})
D3DPATCHEDGESTYLE = _enum("D3DPATCHEDGESTYLE", ("D3DPATCHEDGE_",), {
    "DISCRETE": 0, "CONTINUOUS": 1})
D3DDEBUGMONITORTOKENS = _enum("D3DDEBUGMONITORTOKENS", ("D3DDMT_",), {"ENABLE": 0, "DISABLE": 1})
D3DDEGREETYPE = _enum("D3DDEGREETYPE", ("D3DDEGREE_",), {
    "LINEAR": 1, "QUADRATIC": 2, "CUBIC": 3, "QUINTIC": 5})
D3DTEXTUREADDRESS = _enum("D3DTEXTUREADDRESS", ("D3DTADDRESS_",), {
    "WRAP": 1, "MIRROR": 2, "CLAMP": 3, "BORDER": 4, "MIRRORONCE": 5})
# Texture stage states (D3DTEXTUREOP, D3DTA_*, D3DTSS_TCI_*, D3DTEXTURETRANSFORMFLAGS) and
# lights (D3DLIGHTTYPE): the fixed-function pipeline fxc/ir/fixed_function.py generates.
D3DTEXTUREOP = _enum("D3DTEXTUREOP", ("D3DTOP_",), {
    "DISABLE": 1, "SELECTARG1": 2, "SELECTARG2": 3, "MODULATE": 4, "MODULATE2X": 5,
    "MODULATE4X": 6, "ADD": 7, "ADDSIGNED": 8, "ADDSIGNED2X": 9, "SUBTRACT": 10, "ADDSMOOTH": 11,
    "BLENDDIFFUSEALPHA": 12, "BLENDTEXTUREALPHA": 13, "BLENDFACTORALPHA": 14,
    "BLENDTEXTUREALPHAPM": 15, "BLENDCURRENTALPHA": 16, "PREMODULATE": 17,
    "MODULATEALPHA_ADDCOLOR": 18, "MODULATECOLOR_ADDALPHA": 19, "MODULATEINVALPHA_ADDCOLOR": 20,
    "MODULATEINVCOLOR_ADDALPHA": 21, "BUMPENVMAP": 22, "BUMPENVMAPLUMINANCE": 23,
    "DOTPRODUCT3": 24, "MULTIPLYADD": 25, "LERP": 26})
D3DLIGHTTYPE = _enum("D3DLIGHTTYPE", ("D3DLIGHT_",), {"POINT": 1, "SPOT": 2, "DIRECTIONAL": 3})
# D3DTA: one argument (low bits) and modifiers; the canonical value is "TEXTURE",
# "TEXTURE|COMPLEMENT", "DIFFUSE|ALPHAREPLICATE", ...
TEXARG_VALUES = {"DIFFUSE": 0, "CURRENT": 1, "TEXTURE": 2, "TFACTOR": 3, "SPECULAR": 4,
                 "TEMP": 5, "CONSTANT": 6}
TEXARG_MODIFIERS = {"COMPLEMENT": 0x10, "ALPHAREPLICATE": 0x20}
TEXCOORDINDEX_FLAGS = {"PASSTHRU": 0, "CAMERASPACENORMAL": 0x10000,
                       "CAMERASPACEPOSITION": 0x20000, "CAMERASPACEREFLECTIONVECTOR": 0x30000,
                       "SPHEREMAP": 0x40000}
TEXTURETRANSFORM_FLAGS = {"DISABLE": 0, "COUNT1": 1, "COUNT2": 2, "COUNT3": 3, "COUNT4": 4,
                          "PROJECTED": 256}
D3DTEXTUREFILTERTYPE = _enum("D3DTEXTUREFILTERTYPE", ("D3DTEXF_",), {
    "NONE": 0, "POINT": 1, "LINEAR": 2, "ANISOTROPIC": 3, "PYRAMIDALQUAD": 6,
    "GAUSSIANQUAD": 7, "CONVOLUTIONMONO": 8})

# Flag sets combined with '|' (stored as int).
COLORWRITE_FLAGS = {"RED": 1, "GREEN": 2, "BLUE": 4, "ALPHA": 8}      # D3DCOLORWRITEENABLE_*
WRAP_FLAGS = {"U": 1, "V": 2, "W": 4, "COORD0": 1, "COORD1": 2, "COORD2": 4, "COORD3": 8}
D3D10_COLORWRITE_FLAGS = {"RED": 1, "GREEN": 2, "BLUE": 4, "ALPHA": 8, "ALL": 15}
MASK_PREFIXES = ("D3DCOLORWRITEENABLE_", "D3D10_COLOR_WRITE_ENABLE_", "D3D11_COLOR_WRITE_ENABLE_",
                 "D3DWRAP_", "D3DWRAPCOORD_", "D3DTA_", "D3DTSS_TCI_", "D3DTTFF_")


def _s(name: str, kind: str, enum: Enum | None = None, max_index: int = 0,
       ff: bool = False) -> StateDef:
    return StateDef(name, kind, enum, max_index, ff)


# --- D3D9 render states (D3DRENDERSTATETYPE, effect spellings) --------------------------------
_RENDER: list[StateDef] = [
    _s("ZEnable", "enum", D3DZBUFFERTYPE),
    _s("FillMode", "enum", D3DFILLMODE),
    _s("ShadeMode", "enum", D3DSHADEMODE),
    _s("ZWriteEnable", "bool"),
    _s("AlphaTestEnable", "bool"),
    _s("LastPixel", "bool"),
    _s("SrcBlend", "enum", D3DBLEND),
    _s("DestBlend", "enum", D3DBLEND),
    _s("CullMode", "enum", D3DCULL),
    _s("ZFunc", "enum", D3DCMPFUNC),
    _s("AlphaRef", "int"),
    _s("AlphaFunc", "enum", D3DCMPFUNC),
    _s("DitherEnable", "bool"),
    _s("AlphaBlendEnable", "bool"),
    _s("FogEnable", "bool", ff=True),
    _s("SpecularEnable", "bool", ff=True),
    _s("FogColor", "color", ff=True),
    _s("FogTableMode", "enum", D3DFOGMODE, ff=True),
    _s("FogStart", "float", ff=True),
    _s("FogEnd", "float", ff=True),
    _s("FogDensity", "float", ff=True),
    _s("RangeFogEnable", "bool", ff=True),
    _s("StencilEnable", "bool"),
    _s("StencilFail", "enum", D3DSTENCILOP),
    _s("StencilZFail", "enum", D3DSTENCILOP),
    _s("StencilPass", "enum", D3DSTENCILOP),
    _s("StencilFunc", "enum", D3DCMPFUNC),
    _s("StencilRef", "int"),
    _s("StencilMask", "int"),
    _s("StencilWriteMask", "int"),
    _s("TextureFactor", "color", ff=True),
    *[_s(f"Wrap{i}", "mask", ff=True) for i in range(16)],
    _s("Clipping", "bool"),
    _s("Lighting", "bool", ff=True),
    _s("Ambient", "color", ff=True),
    _s("FogVertexMode", "enum", D3DFOGMODE, ff=True),
    _s("ColorVertex", "bool", ff=True),
    _s("LocalViewer", "bool", ff=True),
    _s("NormalizeNormals", "bool", ff=True),
    _s("DiffuseMaterialSource", "enum", D3DMATERIALCOLORSOURCE, ff=True),
    _s("SpecularMaterialSource", "enum", D3DMATERIALCOLORSOURCE, ff=True),
    _s("AmbientMaterialSource", "enum", D3DMATERIALCOLORSOURCE, ff=True),
    _s("EmissiveMaterialSource", "enum", D3DMATERIALCOLORSOURCE, ff=True),
    _s("VertexBlend", "enum", D3DVERTEXBLENDFLAGS, ff=True),
    _s("ClipPlaneEnable", "mask"),
    _s("PointSize", "float", ff=True),
    _s("PointSize_Min", "float", ff=True),
    _s("PointSpriteEnable", "bool", ff=True),
    _s("PointScaleEnable", "bool", ff=True),
    _s("PointScale_A", "float", ff=True),
    _s("PointScale_B", "float", ff=True),
    _s("PointScale_C", "float", ff=True),
    _s("MultiSampleAntialias", "bool"),
    _s("MultiSampleMask", "int"),
    _s("PatchEdgeStyle", "enum", D3DPATCHEDGESTYLE, ff=True),
    _s("DebugMonitorToken", "enum", D3DDEBUGMONITORTOKENS, ff=True),
    _s("PointSize_Max", "float", ff=True),
    _s("IndexedVertexBlendEnable", "bool", ff=True),
    _s("ColorWriteEnable", "mask"),
    _s("TweenFactor", "float", ff=True),
    _s("BlendOp", "enum", D3DBLENDOP),
    _s("PositionDegree", "enum", D3DDEGREETYPE, ff=True),
    _s("NormalDegree", "enum", D3DDEGREETYPE, ff=True),
    _s("ScissorTestEnable", "bool"),
    _s("SlopeScaleDepthBias", "float"),
    _s("AntialiasedLineEnable", "bool"),
    _s("MinTessellationLevel", "float", ff=True),
    _s("MaxTessellationLevel", "float", ff=True),
    _s("AdaptiveTess_X", "float", ff=True),
    _s("AdaptiveTess_Y", "float", ff=True),
    _s("AdaptiveTess_Z", "float", ff=True),
    _s("AdaptiveTess_W", "float", ff=True),
    _s("EnableAdaptiveTessellation", "bool", ff=True),
    _s("TwoSidedStencilMode", "bool"),
    _s("CCW_StencilFail", "enum", D3DSTENCILOP),
    _s("CCW_StencilZFail", "enum", D3DSTENCILOP),
    _s("CCW_StencilPass", "enum", D3DSTENCILOP),
    _s("CCW_StencilFunc", "enum", D3DCMPFUNC),
    _s("ColorWriteEnable1", "mask"),
    _s("ColorWriteEnable2", "mask"),
    _s("ColorWriteEnable3", "mask"),
    _s("BlendFactor", "color"),
    _s("SRGBWriteEnable", "bool"),
    _s("DepthBias", "float"),
    _s("SeparateAlphaBlendEnable", "bool"),
    _s("SrcBlendAlpha", "enum", D3DBLEND),
    _s("DestBlendAlpha", "enum", D3DBLEND),
    _s("BlendOpAlpha", "enum", D3DBLENDOP),
]

# Fixed-function states of a D3D9 effect pass that are not D3DRENDERSTATETYPE members (texture
# stage states, lights, materials, transforms, shader constants). Kinds: 'texop'/'texarg' the
# stage operations and arguments; 'vector' 1-4 numbers; 'matrix' 16 numbers; 'constant' the
# numbers of shader constant registers. A value naming a parameter (``<World>``, ``(gDir)``)
# keeps the parameter's name in ``State.parameter`` (fxc.effect.build): the generated
# fixed-function shader reads the parameter itself, as D3DX reads it at every BeginPass.
_FIXED_FUNCTION_INDEXED: list[tuple[str, str, Enum | None]] = [
    ("ColorOp", "enum", D3DTEXTUREOP), ("AlphaOp", "enum", D3DTEXTUREOP),
    *[(n, "texarg", None) for n in ("ColorArg0", "ColorArg1", "ColorArg2", "AlphaArg0",
                                     "AlphaArg1", "AlphaArg2", "ResultArg")],
    *[(n, "float", None) for n in ("BumpEnvMat00", "BumpEnvMat01", "BumpEnvMat10",
                                    "BumpEnvMat11", "BumpEnvLScale", "BumpEnvLOffset")],
    ("TexCoordIndex", "texcoordindex", None), ("TextureTransformFlags", "ttff", None),
    ("Constant", "color", None),
    ("LightType", "enum", D3DLIGHTTYPE), ("LightDiffuse", "color", None),
    ("LightSpecular", "color", None), ("LightAmbient", "color", None),
    ("LightPosition", "vector", None), ("LightDirection", "vector", None),
    *[(n, "float", None) for n in ("LightRange", "LightFalloff", "LightAttenuation0",
                                    "LightAttenuation1", "LightAttenuation2", "LightTheta",
                                    "LightPhi")],
    ("LightEnable", "bool", None), ("WorldTransform", "matrix", None),
    ("TextureTransform", "matrix", None), ("ClipPlane", "vector", None),
    *[(n, "constant", None) for n in (
        "VertexShaderConstant", "VertexShaderConstantF", "VertexShaderConstantB",
        "VertexShaderConstantI", "VertexShaderConstant1", "VertexShaderConstant2",
        "VertexShaderConstant3", "VertexShaderConstant4", "PixelShaderConstant",
        "PixelShaderConstantF", "PixelShaderConstantB", "PixelShaderConstantI",
        "PixelShaderConstant1", "PixelShaderConstant2", "PixelShaderConstant3",
        "PixelShaderConstant4")]]
_FIXED_FUNCTION: list[tuple[str, str]] = [
    ("MaterialDiffuse", "color"), ("MaterialAmbient", "color"), ("MaterialSpecular", "color"),
    ("MaterialEmissive", "color"), ("MaterialPower", "float"), ("ViewTransform", "matrix"),
    ("ProjectionTransform", "matrix"), ("FVF", "int")]
# Kinds whose value may name a parameter the generated shader reads.
PARAMETER_KINDS = ("color", "vector", "matrix", "constant", "float")

# --- D3D9 sampler states (D3DSAMPLERSTATETYPE) + the effect's Texture -------------------------
_SAMPLER: list[StateDef] = [
    _s("AddressU", "enum", D3DTEXTUREADDRESS),
    _s("AddressV", "enum", D3DTEXTUREADDRESS),
    _s("AddressW", "enum", D3DTEXTUREADDRESS),
    _s("BorderColor", "color"),
    _s("MagFilter", "enum", D3DTEXTUREFILTERTYPE),
    _s("MinFilter", "enum", D3DTEXTUREFILTERTYPE),
    _s("MipFilter", "enum", D3DTEXTUREFILTERTYPE),
    _s("MipMapLodBias", "float"),
    _s("MaxMipLevel", "int"),
    _s("MaxAnisotropy", "int"),
    _s("SRGBTexture", "bool"),
    _s("ElementIndex", "int"),
    _s("DMapOffset", "int"),
    _s("Texture", "texture"),
]

# --- D3D10/11 state objects ----------------------------------------------------------------
D3D10_BLEND = _enum("D3D10_BLEND", ("D3D10_BLEND_", "D3D11_BLEND_"), {
    "ZERO": 1, "ONE": 2, "SRC_COLOR": 3, "INV_SRC_COLOR": 4, "SRC_ALPHA": 5, "INV_SRC_ALPHA": 6,
    "DEST_ALPHA": 7, "INV_DEST_ALPHA": 8, "DEST_COLOR": 9, "INV_DEST_COLOR": 10,
    "SRC_ALPHA_SAT": 11, "BLEND_FACTOR": 14, "INV_BLEND_FACTOR": 15, "SRC1_COLOR": 16,
    "INV_SRC1_COLOR": 17, "SRC1_ALPHA": 18, "INV_SRC1_ALPHA": 19})
D3D10_BLEND_OP = _enum("D3D10_BLEND_OP", ("D3D10_BLEND_OP_", "D3D11_BLEND_OP_"), {
    "ADD": 1, "SUBTRACT": 2, "REV_SUBTRACT": 3, "MIN": 4, "MAX": 5})
D3D10_COMPARISON = _enum("D3D10_COMPARISON_FUNC", ("D3D10_COMPARISON_", "D3D11_COMPARISON_"), {
    "NEVER": 1, "LESS": 2, "EQUAL": 3, "LESS_EQUAL": 4, "GREATER": 5, "NOT_EQUAL": 6,
    "GREATER_EQUAL": 7, "ALWAYS": 8})
D3D10_STENCIL_OP = _enum("D3D10_STENCIL_OP", ("D3D10_STENCIL_OP_", "D3D11_STENCIL_OP_"), {
    "KEEP": 1, "ZERO": 2, "REPLACE": 3, "INCR_SAT": 4, "DECR_SAT": 5, "INVERT": 6, "INCR": 7,
    "DECR": 8})
D3D10_DEPTH_WRITE_MASK = _enum("D3D10_DEPTH_WRITE_MASK", (
    "D3D10_DEPTH_WRITE_MASK_", "D3D11_DEPTH_WRITE_MASK_"), {"ZERO": 0, "ALL": 1})
D3D10_FILL_MODE = _enum("D3D10_FILL_MODE", ("D3D10_FILL_", "D3D11_FILL_"), {
    "WIREFRAME": 2, "SOLID": 3})
D3D10_CULL_MODE = _enum("D3D10_CULL_MODE", ("D3D10_CULL_", "D3D11_CULL_"), {
    "NONE": 1, "FRONT": 2, "BACK": 3})
D3D10_TEXTURE_ADDRESS = _enum("D3D10_TEXTURE_ADDRESS_MODE", (
    "D3D10_TEXTURE_ADDRESS_", "D3D11_TEXTURE_ADDRESS_"), {
    "WRAP": 1, "MIRROR": 2, "CLAMP": 3, "BORDER": 4, "MIRROR_ONCE": 5})
D3D10_FILTER = _enum("D3D10_FILTER", ("D3D10_FILTER_", "D3D11_FILTER_"), {
    "MIN_MAG_MIP_POINT": 0x00, "MIN_MAG_POINT_MIP_LINEAR": 0x01,
    "MIN_POINT_MAG_LINEAR_MIP_POINT": 0x04, "MIN_POINT_MAG_MIP_LINEAR": 0x05,
    "MIN_LINEAR_MAG_MIP_POINT": 0x10, "MIN_LINEAR_MAG_POINT_MIP_LINEAR": 0x11,
    "MIN_MAG_LINEAR_MIP_POINT": 0x14, "MIN_MAG_MIP_LINEAR": 0x15, "ANISOTROPIC": 0x55,
    "COMPARISON_MIN_MAG_MIP_POINT": 0x80, "COMPARISON_MIN_MAG_POINT_MIP_LINEAR": 0x81,
    "COMPARISON_MIN_POINT_MAG_LINEAR_MIP_POINT": 0x84,
    "COMPARISON_MIN_POINT_MAG_MIP_LINEAR": 0x85, "COMPARISON_MIN_LINEAR_MAG_MIP_POINT": 0x90,
    "COMPARISON_MIN_LINEAR_MAG_POINT_MIP_LINEAR": 0x91,
    "COMPARISON_MIN_MAG_LINEAR_MIP_POINT": 0x94, "COMPARISON_MIN_MAG_MIP_LINEAR": 0x95,
    "COMPARISON_ANISOTROPIC": 0xD5})

_BLEND_STATE: list[StateDef] = [
    _s("AlphaToCoverageEnable", "bool"),
    _s("IndependentBlendEnable", "bool"),          # D3D11_BLEND_DESC
    _s("BlendEnable", "bool", max_index=8),
    # D3D10 has one SrcBlend..BlendOpAlpha for all targets; D3D11 one per target ([i]).
    _s("SrcBlend", "enum", D3D10_BLEND, max_index=8),
    _s("DestBlend", "enum", D3D10_BLEND, max_index=8),
    _s("BlendOp", "enum", D3D10_BLEND_OP, max_index=8),
    _s("SrcBlendAlpha", "enum", D3D10_BLEND, max_index=8),
    _s("DestBlendAlpha", "enum", D3D10_BLEND, max_index=8),
    _s("BlendOpAlpha", "enum", D3D10_BLEND_OP, max_index=8),
    _s("RenderTargetWriteMask", "mask", max_index=8),
]
_DEPTH_STENCIL_STATE: list[StateDef] = [
    _s("DepthEnable", "bool"),
    _s("DepthWriteMask", "enum", D3D10_DEPTH_WRITE_MASK),
    _s("DepthFunc", "enum", D3D10_COMPARISON),
    _s("StencilEnable", "bool"),
    _s("StencilReadMask", "int"),
    _s("StencilWriteMask", "int"),
    _s("FrontFaceStencilFail", "enum", D3D10_STENCIL_OP),
    _s("FrontFaceStencilDepthFail", "enum", D3D10_STENCIL_OP),
    _s("FrontFaceStencilPass", "enum", D3D10_STENCIL_OP),
    _s("FrontFaceStencilFunc", "enum", D3D10_COMPARISON),
    _s("BackFaceStencilFail", "enum", D3D10_STENCIL_OP),
    _s("BackFaceStencilDepthFail", "enum", D3D10_STENCIL_OP),
    _s("BackFaceStencilPass", "enum", D3D10_STENCIL_OP),
    _s("BackFaceStencilFunc", "enum", D3D10_COMPARISON),
]
_RASTERIZER_STATE: list[StateDef] = [
    _s("FillMode", "enum", D3D10_FILL_MODE),
    _s("CullMode", "enum", D3D10_CULL_MODE),
    _s("FrontCounterClockwise", "bool"),
    _s("DepthBias", "int"),
    _s("DepthBiasClamp", "float"),
    _s("SlopeScaledDepthBias", "float"),
    _s("DepthClipEnable", "bool"),
    _s("ScissorEnable", "bool"),
    _s("MultisampleEnable", "bool"),
    _s("AntialiasedLineEnable", "bool"),
]
_SAMPLER_STATE_10: list[StateDef] = [
    _s("Filter", "enum", D3D10_FILTER),
    _s("AddressU", "enum", D3D10_TEXTURE_ADDRESS),
    _s("AddressV", "enum", D3D10_TEXTURE_ADDRESS),
    _s("AddressW", "enum", D3D10_TEXTURE_ADDRESS),
    _s("MipLODBias", "float"),
    _s("MaxAnisotropy", "int"),
    _s("ComparisonFunc", "enum", D3D10_COMPARISON),
    _s("BorderColor", "float4"),
    _s("MinLOD", "float"),
    _s("MaxLOD", "float"),
    _s("Texture", "texture"),     # FX10 accepts a texture in a SamplerState for D3D9-style use
]


def _table(defs: list[StateDef]) -> dict[str, StateDef]:
    return {d.name.lower(): d for d in defs}


RENDER_STATES = _table(_RENDER)
SAMPLER_STATES = _table(_SAMPLER)
FIXED_FUNCTION_STATES = _table(
    # 8 texture stages and D3D9's light indices (lights: any DWORD; 32 kept, as before)
    [_s(n, k, e, max_index=32, ff=True) for n, k, e in _FIXED_FUNCTION_INDEXED]
    + [_s(n, k, ff=True) for n, k in _FIXED_FUNCTION]
    # A D3D9 pass may bind textures and samplers to stages: Texture[0] = <t>; Sampler[0] = (s);
    + [_s("Texture", "texture", max_index=16), _s("Sampler", "sampler", max_index=16)])
OBJECT_STATES: dict[str, dict[str, StateDef]] = {
    "blendstate": _table(_BLEND_STATE),
    "depthstencilstate": _table(_DEPTH_STENCIL_STATE),
    "rasterizerstate": _table(_RASTERIZER_STATE),
    "samplerstate": _table(_SAMPLER_STATE_10),
    "samplercomparisonstate": _table(_SAMPLER_STATE_10),
}

# Shader assignments: D3D9 form ``VertexShader = ...`` and D3D10/11 call form
# ``SetVertexShader(...)`` ("Effect Technique Syntax (Direct3D 10)").
SHADER_STATES: dict[str, str] = {
    "vertexshader": "vertex", "pixelshader": "pixel", "geometryshader": "geometry",
    "hullshader": "hull", "domainshader": "domain", "computeshader": "compute",
    "setvertexshader": "vertex", "setpixelshader": "pixel", "setgeometryshader": "geometry",
    "sethullshader": "hull", "setdomainshader": "domain", "setcomputeshader": "compute",
}
# State-object setters of a D3D10/11 pass -> the object type they take.
OBJECT_SETTERS: dict[str, str] = {
    "setblendstate": "blendstate",
    "setdepthstencilstate": "depthstencilstate",
    "setrasterizerstate": "rasterizerstate",
}
STAGE_PREFIX = {"vertex": "vs", "pixel": "ps", "geometry": "gs", "hull": "hs", "domain": "ds",
                "compute": "cs"}


def pass_state(name: str) -> StateDef | None:
    """A state of a D3D9 effect pass: a render state, a fixed-function state, or a sampler
    state written with its sampler index (``MinFilter[0] = Linear;``)."""
    key = name.lower()
    return RENDER_STATES.get(key) or FIXED_FUNCTION_STATES.get(key) or _indexed_sampler(key)


def _indexed_sampler(key: str) -> StateDef | None:
    d = SAMPLER_STATES.get(key)
    if d is None or d.kind == "texture":
        return None
    return StateDef(d.name, d.kind, d.enum, 16, False)


def sampler_state(name: str, object_type: str = "sampler") -> StateDef | None:
    """A state inside ``sampler_state { }`` (D3D9) or a ``SamplerState`` body (D3D10/11). The D3D9
    names are accepted in D3D10 objects too (both appear in real FX10 files)."""
    key = name.lower()
    if object_type.lower() in ("samplerstate", "samplercomparisonstate"):
        return OBJECT_STATES["samplerstate"].get(key) or SAMPLER_STATES.get(key)
    # FX Composer-era files write D3D10 fields in a D3D9 sampler_state (Filter = ...):
    # accepted, and ``d3d9_sampler_states`` turns them into the D3D9 states.
    return SAMPLER_STATES.get(key) or OBJECT_STATES["samplerstate"].get(key)


def d3d9_sampler_states(name: str, value: Any) -> dict[str, Any]:
    """A D3D10 SamplerState field written in a D3D9 sampler, as D3D9 sampler states:
    ``Filter`` splits into Min/Mag/MipFilter (D3D10_FILTER: bit 0x10 min, 0x04 mag, 0x01 mip
    linear; 0x40 anisotropic), ``MipLODBias`` is ``MipMapLodBias``; others stay as they are."""
    if name == "Filter" and isinstance(value, str):
        n = D3D10_FILTER.values[value]
        if n & 0x40:
            return {"MinFilter": "ANISOTROPIC", "MagFilter": "ANISOTROPIC", "MipFilter": "LINEAR"}
        pick = {True: "LINEAR", False: "POINT"}
        return {"MinFilter": pick[bool(n & 0x10)], "MagFilter": pick[bool(n & 0x04)],
                "MipFilter": pick[bool(n & 0x01)]}
    if name == "MipLODBias":
        return {"MipMapLodBias": value}
    if name in ("AddressU", "AddressV", "AddressW") and value == "MIRROR_ONCE":
        return {name: "MIRRORONCE"}
    return {name: value}


def object_state(object_type: str, name: str) -> StateDef | None:
    table = OBJECT_STATES.get(object_type.lower())
    return None if table is None else table.get(name.lower())


def known_names(table: dict[str, StateDef]) -> list[str]:
    return [d.name for d in table.values()]


# --- values ------------------------------------------------------------------------------------

_FLAG_KINDS: dict[str, dict[str, int]] = {
    "texarg": {**TEXARG_VALUES, **TEXARG_MODIFIERS}, "texcoordindex": TEXCOORDINDEX_FLAGS,
    "ttff": TEXTURETRANSFORM_FLAGS}


def symbol_value(sdef: StateDef, name: str) -> Any:
    """What a bare identifier means in this state's value (None: not a symbol of the state).
    Masks give their flag's number so ``RED | GREEN`` folds to 3."""
    up = name.upper()
    if up in ("TRUE", "FALSE"):
        return up == "TRUE"
    if sdef.kind in _FLAG_KINDS:
        key = up
        for p in MASK_PREFIXES:
            if key.startswith(p):
                key = key[len(p):]
                break
        return _FLAG_KINDS[sdef.kind].get(key)
    if sdef.kind == "mask":
        key = up
        for p in MASK_PREFIXES:
            if key.startswith(p):
                key = key[len(p):]
                break
        flags = D3D10_COLORWRITE_FLAGS if sdef.max_index else (
            WRAP_FLAGS if sdef.name.startswith("Wrap") else COLORWRITE_FLAGS)
        if key in flags:
            return flags[key]
        if key == "ALL" and flags is COLORWRITE_FLAGS:
            return 15
        return None
    if sdef.enum is not None:
        return sdef.enum.lookup(name)
    return None


def convert(sdef: StateDef, value: Any) -> Any:
    """The canonical value of ``value`` for ``sdef``; raises ``StateValueError``."""
    k = sdef.kind
    if isinstance(value, Sym):
        sym = symbol_value(sdef, value.name)
        if sym is None:
            raise StateValueError(_bad(sdef, value.name))
        value = sym
    if k == "any":
        return value
    if k == "enum":
        return _convert_enum(sdef, value)
    if k == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, (int, float)):
            return value != 0
        raise StateValueError(f"'{sdef.name}' takes TRUE or FALSE, not {_show(value)}")
    if k == "texarg":
        return _convert_texarg(sdef, value)
    if k in ("vector", "matrix", "constant"):
        return _convert_numbers(sdef, value)
    if k in ("int", "mask", "texcoordindex", "ttff"):
        # D3D9 render/sampler states and D3D10 masks are DWORDs: an HLSL int expression gives
        # its 32 bits (0xFFFFFFFF folds to the int -1, which is the DWORD 4294967295).
        if isinstance(value, bool):
            return int(value)
        if isinstance(value, int):
            return value & 0xFFFFFFFF
        if isinstance(value, float) and value.is_integer():
            return int(value) & 0xFFFFFFFF
        raise StateValueError(f"'{sdef.name}' takes an integer, not {_show(value)}")
    if k == "float":
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise StateValueError(f"'{sdef.name}' takes a number, not {_show(value)}")
    if k in ("color", "float4"):
        return _convert_color(sdef, value)
    if k in ("texture", "sampler"):
        if isinstance(value, str):
            return value
        raise StateValueError(f"'{sdef.name}' takes a {k} name, not {_show(value)}")
    raise AssertionError(k)


def _convert_texarg(sdef: StateDef, value: Any) -> str:
    """A D3DTA value (``Texture``, ``Diffuse | Complement``, 2) as its canonical name."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise StateValueError(f"'{shown(value)}' is not a valid value for '{sdef.name}'; expected "
                              f"one of {', '.join(TEXARG_VALUES)} (with | COMPLEMENT or "
                              "| ALPHAREPLICATE)")
    arg = value & 0xF
    names = [n for n, v in TEXARG_VALUES.items() if v == arg]
    if not names or value & ~0x3F:
        raise StateValueError(f"{value:#x} is not a D3DTA value for '{sdef.name}'")
    return "|".join(names + [n for n, v in TEXARG_MODIFIERS.items() if value & v])


def _convert_numbers(sdef: StateDef, value: Any) -> list[float]:
    """Vectors (1-4 numbers), matrices (16, row by row) and shader constants (any count)."""
    flat = value if isinstance(value, list) else [value]
    if not flat or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           for v in flat):
        raise StateValueError(f"'{sdef.name}' takes numbers or a parameter, not {shown(value)}")
    want = {"vector": (1, 4), "matrix": (16, 16)}.get(sdef.kind)
    if want and not want[0] <= len(flat) <= want[1]:
        raise StateValueError(f"'{sdef.name}' takes {want[0]}"
                              f"{'' if want[0] == want[1] else f'-{want[1]}'} numbers, "
                              f"not {len(flat)}")
    return [float(v) for v in flat]


def shown(value: Any) -> str:
    return _show(value)


def _convert_enum(sdef: StateDef, value: Any) -> Any:
    assert sdef.enum is not None
    if sdef.enum is D3DZBUFFERTYPE:    # ZEnable: TRUE/FALSE are booleans, USEW stays a name
        if isinstance(value, bool):
            return value
        if isinstance(value, int):
            if value in (0, 1):
                return bool(value)
            if value == 2:
                return "USEW"
    if isinstance(value, str):
        name = sdef.enum.lookup(value)
        if name is None:
            raise StateValueError(_bad(sdef, value))
        if sdef.enum is D3DZBUFFERTYPE and name in ("TRUE", "FALSE"):
            return name == "TRUE"
        return name
    if isinstance(value, int) and not isinstance(value, bool):
        name = sdef.enum.by_number(value)
        if name is not None:
            return name
    raise StateValueError(_bad(sdef, _show(value)))


def _convert_color(sdef: StateDef, value: Any) -> Any:
    if sdef.kind == "color" and isinstance(value, int) and not isinstance(value, bool):
        return value & 0xFFFFFFFF          # a D3DCOLOR (0xAARRGGBB): the int's 32 bits
    if isinstance(value, list) and len(value) == 4 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return [float(v) for v in value]
    raise StateValueError(f"'{sdef.name}' takes a float4"
                          + (" or a D3DCOLOR integer" if sdef.kind == "color" else "")
                          + f", not {_show(value)}")


def _bad(sdef: StateDef, shown: str) -> str:
    if sdef.kind == "mask":
        return (f"'{shown}' is not a valid value for '{sdef.name}'; use an integer or flags "
                "joined with '|' (RED, GREEN, BLUE, ALPHA)")
    if sdef.enum is None:
        return f"'{shown}' is not a valid value for '{sdef.name}'"
    return (f"'{shown}' is not a valid value for '{sdef.name}'; expected one of "
            f"{sdef.enum.allowed()}")


def _show(value: Any) -> str:
    if isinstance(value, Sym):
        return value.name
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)
