"""The D3D9 fixed-function configuration of one pass: ``Pass`` -> ``FixedFunction``.

Input:  a built ``effect.model.Pass`` (canonical states, ``State.parameter`` for values naming
        a parameter) and its shaders.
Output: ``FixedFunction``: which stages fxc generates (``vertex``, ``pixel``), the effective
        fixed-function states with D3D9's defaults filled in (d3d9types.h; "Texture Stage
        States", "Lights and Materials", "Fog" in the Direct3D 9 documentation), and
        ``issues``: (state or None, message) for what the generated pipeline does not do, which
        the effect builder reports as located W0301 warnings. fxc/ir/fixed_function.py turns the
        configuration into HLSL that the normal path lowers.

Invariants:
- The vertex stage is generated when the pass has no HLSL/asm vertex shader (``NULL`` or
  none) and sets a fixed-function vertex state (transforms, lighting, materials, fog, texture
  coordinate states); otherwise a pass without one keeps the pass-through vertex stage
  (positions as given, the vertex's colours and texture coordinates: what D3D9 does for
  pre-transformed vertices).
- The pixel stage is generated when the pass has no pixel shader and sets a texture stage
  state, a stage texture (``Texture[n]``/``Sampler[n]``), TextureFactor, fog or
  SpecularEnable, or when the vertex stage is generated.
- Stages run from 0 up to the first whose ColorOp is DISABLE (at most 8). D3D9 defaults:
  stage 0 MODULATE(TEXTURE, CURRENT) with alpha SELECTARG1(TEXTURE), later stages DISABLE;
  arguments 0 and the result CURRENT; TexCoordIndex[n] = n; TextureFactor opaque white;
  Lighting TRUE, Ambient 0, ColorVertex TRUE, material sources COLOR1/COLOR2/MATERIAL/MATERIAL,
  LocalViewer TRUE, SpecularEnable/NormalizeNormals/FogEnable FALSE, transforms identity,
  lights disabled until LightEnable[n] = TRUE.
- ``Value`` is what a state holds for the generator: numbers (constants) or a parameter name
  (read by the generated shader every draw).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from fxc.effect import states
from fxc.effect.model import Pass, State
from fxc.source import slot_setters


@dataclass(frozen=True, slots=True)
class Value:
    """A fixed-function state's value: numbers, or the effect parameter they are read from."""
    numbers: tuple[float, ...] = ()
    parameter: str | None = None

    def __init__(self, numbers: tuple[float, ...] = (), parameter: str | None = None) -> None:
        # written out (fxc/source.py's _FAST_INIT): a plan makes one per state
        _v_numbers(self, numbers)
        _v_parameter(self, parameter)


_v_numbers, _v_parameter = slot_setters(Value)


@dataclass(slots=True)
class Light:
    """One fixed-function light (D3DLIGHT9), with D3D's defaults."""
    index: int
    type: str = "DIRECTIONAL"     # d3d9types.h's D3DLIGHT9 defaults: a white directional light
    diffuse: Value = Value((1.0, 1.0, 1.0, 0.0))
    specular: Value = Value((0.0, 0.0, 0.0, 0.0))
    ambient: Value = Value((0.0, 0.0, 0.0, 0.0))
    position: Value = Value((0.0, 0.0, 0.0))
    direction: Value = Value((0.0, 0.0, 1.0))
    range: Value = Value((3.4e38,))
    falloff: Value = Value((0.0,))
    attenuation: tuple[Value, Value, Value] = (Value((1.0,)), Value((0.0,)), Value((0.0,)))
    theta: Value = Value((0.0,))
    phi: Value = Value((0.0,))


@dataclass(slots=True)
class Stage:
    """One texture stage of the fixed-function pipeline: its color and alpha operations, texture
    coordinates and sampler."""
    index: int
    color_op: str = "DISABLE"
    color_args: tuple[str, str, str] = ("CURRENT", "TEXTURE", "CURRENT")    # arg0, arg1, arg2
    alpha_op: str = "DISABLE"
    alpha_args: tuple[str, str, str] = ("CURRENT", "TEXTURE", "CURRENT")
    result: str = "CURRENT"
    texcoord: int = 0                  # the vertex's texture coordinate set
    texgen: str = "PASSTHRU"           # or CAMERASPACENORMAL / POSITION / REFLECTIONVECTOR
    transform_count: int = 0           # D3DTTFF_COUNTn (0: no texture transform)
    projected: bool = False
    transform: Value | None = None
    texture: str | None = None         # effect texture bound by Texture[n] (or the sampler's)
    sampler: str | None = None         # effect sampler bound by Sampler[n]
    sampler_states: dict[str, Any] = field(default_factory=dict)   # MinFilter[n] = ...
    constant: Value = Value((1.0, 1.0, 1.0, 1.0))

    def uses(self, arg: str) -> bool:
        ops = [(self.color_op, self.color_args), (self.alpha_op, self.alpha_args)]
        return any(arg in a.split("|")[0] for op, args in ops if op != "DISABLE"
                   for a in _args_of(op, args)) or self.result == arg


def _args_of(op: str, args: tuple[str, str, str]) -> tuple[str, ...]:
    if op in ("SELECTARG1",):
        return (args[1],)
    if op in ("SELECTARG2",):
        return (args[2],)
    if op in ("MULTIPLYADD", "LERP"):
        return args
    return (args[1], args[2])


@dataclass(slots=True)
class FixedFunction:
    """The fixed-function states of a pass: transforms, lighting, fog and texture stages, and
    what is not supported."""
    vertex: bool = False
    pixel: bool = False
    world: Value | None = None
    view: Value | None = None
    projection: Value | None = None
    lighting: bool = True
    lights: list[Light] = field(default_factory=list)        # the enabled ones
    ambient: Value = Value((0.0, 0.0, 0.0, 0.0))
    material: dict[str, Value] = field(default_factory=lambda: {
        "Diffuse": Value((1.0, 1.0, 1.0, 1.0)), "Ambient": Value((0.0, 0.0, 0.0, 0.0)),
        "Specular": Value((0.0, 0.0, 0.0, 0.0)), "Emissive": Value((0.0, 0.0, 0.0, 0.0))})
    power: Value = Value((0.0,))
    color_vertex: bool = True
    sources: dict[str, str] = field(default_factory=lambda: {
        "Diffuse": "MATERIAL", "Specular": "MATERIAL", "Ambient": "MATERIAL",
        "Emissive": "MATERIAL"})
    normalize_normals: bool = False
    local_viewer: bool = True
    specular: bool = False
    fog: bool = False
    fog_table: str = "NONE"
    fog_vertex: str = "NONE"
    fog_range: bool = False
    fog_color: Value = Value((0.0, 0.0, 0.0, 0.0))
    fog_start: Value = Value((0.0,))
    fog_end: Value = Value((1.0,))
    fog_density: Value = Value((1.0,))
    texture_factor: Value = Value((1.0, 1.0, 1.0, 1.0))
    stages: list[Stage] = field(default_factory=list)        # up to the first disabled one
    issues: list[tuple[State | None, str]] = field(default_factory=list)

    @property
    def fog_mode(self) -> tuple[str, str]:
        """('table' | 'vertex', mode) or ('', 'NONE'): table fog takes precedence."""
        if not self.fog:
            return ("", "NONE")
        if self.fog_table != "NONE":
            return ("table", self.fog_table)
        if self.fog_vertex != "NONE":
            return ("vertex", self.fog_vertex)
        return ("", "NONE")


# States the generated pipeline implements, by the stage they belong to (lower-case names).
VERTEX_STATES = {
    "worldtransform", "viewtransform", "projectiontransform", "lighting", "lighttype",
    "lightdiffuse", "lightspecular", "lightambient", "lightposition", "lightdirection",
    "lightrange", "lightfalloff", "lightattenuation0", "lightattenuation1", "lightattenuation2",
    "lighttheta", "lightphi", "lightenable", "materialdiffuse", "materialambient",
    "materialspecular", "materialemissive", "materialpower", "ambient", "colorvertex",
    "diffusematerialsource", "specularmaterialsource", "ambientmaterialsource",
    "emissivematerialsource", "normalizenormals", "localviewer", "fogvertexmode",
    "rangefogenable", "texcoordindex", "texturetransform", "texturetransformflags",
    "fogenable", "fogtablemode", "fogstart", "fogend", "fogdensity", "fogcolor",
    "specularenable"}
PIXEL_STATES = {
    "colorop", "colorarg0", "colorarg1", "colorarg2", "alphaop", "alphaarg0", "alphaarg1",
    "alphaarg2", "resultarg", "constant", "texturefactor", "fogenable", "fogtablemode",
    "fogstart", "fogend", "fogdensity", "fogcolor", "specularenable"}
STAGE_BINDINGS = {"texture", "sampler"}
SHADER_CONSTANTS = ("vertexshaderconstant", "pixelshaderconstant")
_SAMPLER_STATE_NAMES = {"addressu", "addressv", "addressw", "bordercolor", "magfilter",
                        "minfilter", "mipfilter", "mipmaplodbias", "maxmiplevel",
                        "maxanisotropy", "srgbtexture"}
# D3DTOP values the generator implements (the others pass the current colour on).
OPS = {"DISABLE", "SELECTARG1", "SELECTARG2", "MODULATE", "MODULATE2X", "MODULATE4X", "ADD",
       "ADDSIGNED", "ADDSIGNED2X", "SUBTRACT", "ADDSMOOTH", "BLENDDIFFUSEALPHA",
       "BLENDTEXTUREALPHA", "BLENDFACTORALPHA", "BLENDTEXTUREALPHAPM", "BLENDCURRENTALPHA",
       "MODULATEALPHA_ADDCOLOR", "MODULATECOLOR_ADDALPHA", "MODULATEINVALPHA_ADDCOLOR",
       "MODULATEINVCOLOR_ADDALPHA", "DOTPRODUCT3", "MULTIPLYADD", "LERP"}
MAX_STAGES = 8


def _value(st: State) -> Value:
    if st.parameter is not None:
        return Value((), st.parameter)
    v = st.value
    sdef = states.pass_state(st.name)
    if isinstance(v, bool):
        return Value((float(v),))
    if isinstance(v, int) and sdef is not None and sdef.kind == "color":
        return Value(color_of(v))
    if isinstance(v, (int, float)):
        return Value((float(v),))
    if isinstance(v, list):
        return Value(tuple(float(x) for x in v))
    return Value()


def _switches_off(st: State) -> bool:
    """Whether ``st`` turns a fixed-function feature off (``Lighting = false``,
    ``ColorOp[0] = Disable``). Legacy effects write these beside their shaders so the pass
    does not depend on state an earlier pass left; next to a shader they change nothing and
    could not have, so they get no W0301 (``Lighting = true`` there is a real mistake)."""
    if st.parameter is not None:
        return False
    v = st.value
    if isinstance(v, bool):
        return not v
    sdef = states.pass_state(st.name)
    if isinstance(v, int) and sdef is not None and sdef.kind == "bool":
        return v == 0
    return isinstance(v, str) and v.upper() in ("FALSE", "DISABLE")


def color_of(d3dcolor: int) -> tuple[float, float, float, float]:
    """A D3DCOLOR (0xAARRGGBB) as float RGBA."""
    c = d3dcolor & 0xFFFFFFFF
    return ((c >> 16 & 0xFF) / 255.0, (c >> 8 & 0xFF) / 255.0, (c & 0xFF) / 255.0,
            (c >> 24 & 0xFF) / 255.0)


def _shader(p: Pass, stage: str) -> str:
    """'hlsl', 'asm' or 'none' (NULL or not set)."""
    ref = p.shaders.get(stage)
    if ref is None or (ref.entry is None and not ref.asm):
        return "none"
    return "asm" if ref.asm else "hlsl"


def plan(p: Pass) -> FixedFunction:
    """The fixed-function configuration of ``p`` (see the module docstring)."""
    ff = FixedFunction()
    vs, ps = _shader(p, "vertex"), _shader(p, "pixel")
    names = {s.name.lower() for s in p.states}
    vertex_set = bool(names & VERTEX_STATES)
    pixel_set = bool(names & PIXEL_STATES) or (
        ps == "none" and bool(names & STAGE_BINDINGS))
    ff.vertex = vs == "none" and vertex_set
    ff.pixel = ps == "none" and (pixel_set or ff.vertex)
    lights: dict[int, Light] = {}
    enabled: set[int] = set()
    stages = [Stage(i, texcoord=i) for i in range(MAX_STAGES)]
    stages[0].color_op, stages[0].alpha_op = "MODULATE", "SELECTARG1"
    for st in p.states:
        low = st.name.lower()
        i = st.index or 0
        v = _value(st)
        if low.startswith(SHADER_CONSTANTS):
            ff.issues.append((st, f"'{st.name}' sets shader constant registers (for asm "
                                  "shaders, which fxc does not run); HLSL shaders read their "
                                  "parameters: ignored"))
            continue
        # A state of a stage a shader replaces does nothing; 'Lighting = false' there is
        # what the shader gets anyway, so only the other values are reported.
        if low in VERTEX_STATES and vs != "none" and low not in PIXEL_STATES:
            if not _switches_off(st):
                ff.issues.append((st, f"'{st.name}' has no effect: the pass's vertex shader "
                                      "replaces the fixed-function vertex stage"))
            continue
        if low in PIXEL_STATES and ps != "none" and low not in VERTEX_STATES:
            if not _switches_off(st):
                ff.issues.append((st, f"'{st.name}' has no effect: the pass's pixel shader "
                                      "replaces the texture stages"))
            continue
        if low == "fogenable" and ps != "none" and st.value:
            ff.issues.append((st, "fog after an HLSL pixel shader (D3D9 applies it after "
                                  "ps_2_x shaders) is not applied"))
        if low in ("worldtransform",):
            if i != 0:
                ff.issues.append((st, f"WorldTransform[{i}] is for vertex blending, which is "
                                      "not supported: ignored"))
            else:
                ff.world = v
        elif low == "viewtransform":
            ff.view = v
        elif low == "projectiontransform":
            ff.projection = v
        elif low == "lighting":
            ff.lighting = bool(st.value)
        elif low.startswith("light"):
            light = lights.setdefault(i, Light(i))
            field_ = low[len("light"):]
            if field_ == "enable":
                (enabled.add if st.value else enabled.discard)(i)
            elif field_ == "type":
                light.type = str(st.value)
            elif field_.startswith("attenuation"):
                k = int(field_[-1])
                att = list(light.attenuation)
                att[k] = v
                light.attenuation = (att[0], att[1], att[2])
            else:
                setattr(light, field_, v)
        elif low.startswith("material"):
            key = st.name[len("Material"):]
            if key == "Power":
                ff.power = v
            else:
                ff.material[key] = v
        elif low == "ambient":
            ff.ambient = v
        elif low == "colorvertex":
            ff.color_vertex = bool(st.value)
        elif low.endswith("materialsource"):
            ff.sources[st.name[: -len("MaterialSource")]] = str(st.value)
        elif low == "normalizenormals":
            ff.normalize_normals = bool(st.value)
        elif low == "localviewer":
            ff.local_viewer = bool(st.value)
        elif low == "specularenable":
            ff.specular = bool(st.value)
        elif low == "fogenable":
            ff.fog = bool(st.value)
        elif low == "fogtablemode":
            ff.fog_table = str(st.value)
        elif low == "fogvertexmode":
            ff.fog_vertex = str(st.value)
        elif low == "rangefogenable":
            ff.fog_range = bool(st.value)
        elif low in ("fogcolor", "fogstart", "fogend", "fogdensity"):
            setattr(ff, "fog_" + low[3:], v)
        elif low == "texturefactor":
            ff.texture_factor = v
        elif i >= MAX_STAGES and (low in PIXEL_STATES or low in (
                "texcoordindex", "texturetransformflags", "texturetransform")):
            ff.issues.append((st, f"texture stage {i}: D3D9 has {MAX_STAGES} stages: ignored"))
        elif low in ("colorop", "alphaop"):
            stg = stages[i]
            op = str(st.value)
            if op not in OPS:
                ff.issues.append((st, f"texture stage {i}: {st.name} {op} is not supported: "
                                      "the stage passes the current value on"))
                op = "SELECTARG1"
                if low == "colorop":
                    stg.color_args = (stg.color_args[0], "CURRENT", stg.color_args[2])
                else:
                    stg.alpha_args = (stg.alpha_args[0], "CURRENT", stg.alpha_args[2])
            if low == "colorop":
                stg.color_op = op
            else:
                stg.alpha_op = op
        elif low in ("colorarg0", "colorarg1", "colorarg2", "alphaarg0", "alphaarg1",
                     "alphaarg2"):
            stg = stages[i]
            k = int(low[-1])
            if low.startswith("color"):
                a = list(stg.color_args)
                a[k] = str(st.value)
                stg.color_args = (a[0], a[1], a[2])
            else:
                a = list(stg.alpha_args)
                a[k] = str(st.value)
                stg.alpha_args = (a[0], a[1], a[2])
        elif low == "resultarg":
            r = str(st.value).split("|")[0]
            if r not in ("CURRENT", "TEMP"):
                ff.issues.append((st, f"texture stage {i}: ResultArg {r} is not CURRENT or "
                                      "TEMP: CURRENT used"))
                r = "CURRENT"
            stages[i].result = r
        elif low == "constant":
            stages[i].constant = v
        elif low == "texcoordindex":
            n = int(st.value) if isinstance(st.value, (int, float)) else 0
            gen = {0: "PASSTHRU", 0x10000: "CAMERASPACENORMAL", 0x20000: "CAMERASPACEPOSITION",
                   0x30000: "CAMERASPACEREFLECTIONVECTOR", 0x40000: "SPHEREMAP"}.get(
                       n & 0xFFFF0000, "?")
            if gen in ("SPHEREMAP", "?"):
                ff.issues.append((st, f"texture stage {i}: TexCoordIndex {gen} texture "
                                      "coordinate generation is not supported: PASSTHRU used"))
                gen = "PASSTHRU"
            stages[i].texcoord, stages[i].texgen = n & 0xFFFF, gen
        elif low == "texturetransformflags":
            n = int(st.value) if isinstance(st.value, (int, float)) else 0
            stages[i].transform_count = n & 0xFF
            stages[i].projected = bool(n & 256)
        elif low == "texturetransform":
            stages[i].transform = v
        elif low == "texture" and i < MAX_STAGES:
            stages[i].texture = str(st.value)
        elif low == "sampler" and i < MAX_STAGES:
            stages[i].sampler = str(st.value)
        elif low in _SAMPLER_STATE_NAMES and st.index is not None and i < MAX_STAGES:
            stages[i].sampler_states[st.name] = st.value
        elif low == "shademode":
            if st.value != "GOURAUD":
                ff.issues.append((st, f"ShadeMode {st.value} is not supported: Gouraud "
                                      "shading is used"))
        elif st.name in _UNSUPPORTED_NOTE:
            ff.issues.append((st, f"fixed-function state '{st.name}' is not supported: "
                                  f"ignored ({_UNSUPPORTED_NOTE[st.name]})"))
    for i in sorted(enabled):
        ff.lights.append(lights.get(i, Light(i)))
    for light in lights.values():
        if light.index not in enabled and (ff.vertex and ff.lighting):
            ff.issues.append((None, f"light {light.index} is described but LightEnable"
                                    f"[{light.index}] is not TRUE: it is off, as in D3D9"))
    if ff.fog and ff.pixel and not ff.vertex:
        ff.issues.append((None, "fog with an HLSL vertex shader is not applied (the "
                                "fixed-function pixel stage gets no fog depth from it)"))
        ff.fog = False
    for stg in stages:
        if stg.color_op == "DISABLE":
            break
        ff.stages.append(stg)
    return ff


_UNSUPPORTED_NOTE = {
    "VertexBlend": "vertex blending", "IndexedVertexBlendEnable": "vertex blending",
    "TweenFactor": "tweening", "PointSize": "point sprites", "PointSize_Min": "point sprites",
    "PointSize_Max": "point sprites", "PointSpriteEnable": "point sprites",
    "PointScaleEnable": "point sprites", "PointScale_A": "point sprites",
    "PointScale_B": "point sprites", "PointScale_C": "point sprites",
    "ClipPlane": "user clip planes",
    "BumpEnvMat00": "bump mapping", "BumpEnvMat01": "bump mapping",
    "BumpEnvMat10": "bump mapping", "BumpEnvMat11": "bump mapping",
    "BumpEnvLScale": "bump mapping", "BumpEnvLOffset": "bump mapping",
    "PatchEdgeStyle": "N-patches", "PositionDegree": "N-patches", "NormalDegree": "N-patches",
    "MinTessellationLevel": "adaptive tessellation", "MaxTessellationLevel":
    "adaptive tessellation", "EnableAdaptiveTessellation": "adaptive tessellation",
    "AdaptiveTess_X": "adaptive tessellation", "AdaptiveTess_Y": "adaptive tessellation",
    "AdaptiveTess_Z": "adaptive tessellation", "AdaptiveTess_W": "adaptive tessellation",
    "DebugMonitorToken": "debug monitors", "FVF": "the mesh's own vertex attributes are used",
    **{f"Wrap{i}": "cylindrical texture wrapping" for i in range(16)},
}
