"""fxc.effect.build: the Effect built from real effect text (parameters, textures, samplers,
techniques, states, scripts, used_by) and its E03xx/W03xx diagnostics."""
from pathlib import Path

import pytest

import fxc
from fxc.api import effect_diagnostics, front_end
from fxc.effect.build import build_effect

FX = Path(__file__).parents[1] / "fx" / "effect"


def build(text):
    """Front end without the checker, then the effect model: isolates this stage's messages."""
    comp = front_end(text, path="t.fx", check=False)
    return build_effect(comp.module, comp.diagnostics), comp.diagnostics


def codes(d):
    return [x.code for x in d.items]


def where(d, code):
    x = next(x for x in d.items if x.code == code)
    return x.origin.line, x.origin.col


QUAD = """
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return 1; }
"""


# --- the seed's Phong effect ---------------------------------------------------------------

@pytest.fixture(scope="module")
def phong():
    return fxc.load(str(FX / "phong.fx"))


def test_phong_parameters_semantics_and_initial_values(phong):
    assert [(p.name, p.type, p.semantic) for p in phong.parameters[:5]] == [
        ("matW", "float4x4", "World"), ("matV", "float4x4", "View"),
        ("matVI", "float4x4", "ViewInverse"), ("matWV", "float4x4", "WorldView"),
        ("matWVP", "float4x4", "WorldViewProjection")]
    assert [p.name for p in phong.by_semantic("worldviewprojection")] == ["matWVP"]
    assert phong.parameter("lightColor").initial == [1.0, 1.0, 1.0]
    assert phong.parameter("materialShininess").initial == 32.0     # a scalar is a number
    assert phong.parameter("ambientLightColor").initial is None
    kd = phong.parameter("materialKd")
    assert kd.annotation("uimin") == 0.0 and kd.annotation("UIMax") == 1.0
    assert phong.parameter("materialColor").annotation("UIName") == "Colour"
    assert phong.parameter("matW").location.line == 2


def test_phong_used_by_and_shaders(phong):
    assert phong.parameter("unusedThing").used_by == []
    for p in phong.parameters:
        if p.name != "unusedThing":
            assert p.used_by == ["Lighting/p0"], p.name
    p0 = phong.technique("Lighting").pass_("p0")
    vs, ps = p0.shaders["vertex"], p0.shaders["pixel"]
    assert (vs.profile, vs.entry, vs.args, ps.profile, ps.entry) == (
        "vs_2_0", "LightingVS", [], "ps_2_0", "LightingPS")
    assert p0.script is None and phong.technique("Lighting").script is None
    assert phong.standards_global is None


# --- the seed's post-process blur ---------------------------------------------------------

@pytest.fixture(scope="module")
def blur():
    return fxc.load(str(FX / "blur.fx"))


def test_blur_standards_global(blur):
    sg = blur.standards_global
    assert (sg.version, sg.script_class, sg.script_order, sg.script_output) == (
        0.8, "scene", "postprocess", "color")
    assert [(c.command, c.value) for c in sg.script] == [("Technique", "Main?Main10")]
    assert "Script" not in [p.name for p in blur.parameters]


def test_blur_technique_script_with_locations(blur):
    main = blur.technique("Main")
    assert [(c.command, c.value, c.index) for c in main.script] == [
        ("RenderColorTarget", "ScnMap", 0), ("RenderDepthStencilTarget", "DepthBuffer", 0),
        ("ClearSetColor", "ClearColor", 0), ("ClearSetDepth", "ClearDepth", 0),
        ("Clear", "Color", 0), ("Clear", "Depth", 0), ("ScriptExternal", "color", 0),
        ("Pass", "Blur_Horz", 0), ("Pass", "Blur_Vert", 0), ("Pass", "BlendPass", 0)]
    # Each command is located inside its piece of the concatenated literal.
    assert [(c.location.line, c.location.col) for c in main.script[:3]] == [
        (49, 6), (50, 6), (51, 6)]
    vert = main.pass_("Blur_Vert").script
    assert [(c.command, c.location.col) for c in vert] == [
        ("RenderColorTarget", 39), ("Draw", 66)]
    blend = main.pass_("BlendPass").script
    assert [(c.command, c.value) for c in blend] == [
        ("RenderColorTarget", ""), ("RenderDepthStencilTarget", ""), ("Draw", "Buffer")]
    assert [(c.location.line, c.location.col) for c in blend] == [(73, 27), (74, 14), (75, 14)]


def test_blur_warnings(blur):
    d = effect_diagnostics(blur)
    assert [(x.code, x.origin.line, x.origin.col) for x in d.items] == [
        ("W0640", 51, 6), ("W0641", 73, 27), ("W0641", 74, 14)]


def test_blur_render_targets(blur):
    scn = blur.texture("ScnMap")
    assert (scn.render_target, scn.depth_target, scn.viewport_ratio, scn.format,
            scn.mip_levels, scn.dimensions) == (True, False, (1.0, 1.0), "X8R8G8B8", 1, None)
    t1 = blur.texture("texture1")
    assert t1.render_target and t1.viewport_ratio == (0.5, 0.5)
    assert t1.format == "A16B16G16R16F"                         # D3DFMT_ stripped, upper-cased
    db = blur.texture("DepthBuffer")
    assert (db.depth_target, db.render_target, db.dimensions, db.format) == (
        True, False, (256, 128), "D24S8")


def test_blur_samplers_and_pass_states(blur):
    s = blur.sampler("ScnSamp")
    assert s.texture == "ScnMap"
    assert s.states == {"AddressU": "CLAMP", "AddressV": "CLAMP", "MinFilter": "LINEAR",
                        "MagFilter": "LINEAR", "MipFilter": "NONE"}
    assert blur.sampler("Tex1Samp").texture == "texture1"
    blend = blur.technique("Main").pass_("BlendPass")
    assert [(x.name, x.value) for x in blend.states] == [
        ("ZEnable", False), ("ZWriteEnable", False), ("AlphaBlendEnable", True),
        ("SrcBlend", "SRCALPHA"), ("DestBlend", "INVSRCALPHA"), ("ColorWriteEnable", 7)]
    assert blur.technique("Main").pass_("Blur_Vert").state("cullmode") == "NONE"


def test_blur_used_by_follows_samplers_to_textures(blur):
    assert blur.sampler("ScnSamp").used_by == ["Main/Blur_Horz", "Main/BlendPass"]
    assert blur.texture("texture1").used_by == ["Main/Blur_Vert", "Main/BlendPass"]
    assert blur.texture("DepthBuffer").used_by == []
    assert blur.parameter("ClearColor").used_by == []


# --- D3D10/11 -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def dx10():
    return fxc.load(str(FX / "dx10.fx"))


def test_dx10_parameters_storage_and_majority(dx10):
    names = [p.name for p in dx10.parameters]
    assert names == ["WorldViewProj", "World", "ViewExplicit", "Normals", "Tint", "Time",
                     "Offsets"]                      # static, const-with-init not parameters
    rm = {p.name: p.row_major for p in dx10.parameters}
    assert rm == {"WorldViewProj": True, "World": False, "ViewExplicit": False, "Normals": True,
                  "Tint": False, "Time": False, "Offsets": False}
    assert dx10.parameter("Tint").initial == [1.0, 0.5, 0.25, 1.0]
    off = dx10.parameter("Offsets")
    assert (off.array_size, off.initial) == (2, [0.0, 1.0, 2.0, 3.0])
    assert dx10.parameter("Time").semantic == "TIME"


@pytest.mark.parametrize("anns, file", [
    ('string ResourceName = "a.png"; string ResourceFile = "b.png";', "a.png"),
    ('string ResourceFile = "b.png"; string ResourceName = "a.png";', "a.png"),
    ('string ResourceName = "a.png"; string ResourceName = "c.png";', "a.png"),
    # a ResourceName that names no file gives way to ResourceFile: value and place both
    ('string ResourceName = ""; string ResourceFile = "b.png";', "b.png"),
    ('int ResourceName = 3; string ResourceFile = "b.png";', "b.png"),
    ('string ResourceName = "";', None),
])
def test_a_textures_file_and_where_it_is_written(anns, file):
    e, d = build(f"texture T < {anns} >;\n")
    tex = e.texture("T")
    assert tex.resource_name == file, codes(d)
    if file is None:
        assert tex.resource_location is None
    else:     # the column of the string literal that names the file (1-based)
        col = 1 + len("texture T < ") + anns.index(f'"{file}"')
        assert (tex.resource_location.line, tex.resource_location.col) == (1, col)


def test_dx10_objects_and_shaders(dx10):
    assert [(t.name, t.type, t.resource_type) for t in dx10.textures] == [
        ("DiffuseTex", "Texture2D", "2D"), ("EnvTex", "TextureCube", "CUBE")]
    assert dx10.texture("DiffuseTex").resource_name == "diffuse.png"
    s = dx10.sampler("LinearSampler")
    assert s.states == {"Filter": "MIN_MAG_MIP_LINEAR", "AddressU": "WRAP", "AddressV": "CLAMP",
                        "BorderColor": [0.0, 0.0, 0.0, 1.0]}
    t = dx10.technique("Main10")
    assert t.kind == "technique10" and [p.name for p in t.passes] == ["p0"]
    p = t.passes[0]
    assert {k: (r.profile, r.entry) for k, r in p.shaders.items()} == {
        "vertex": ("vs_4_0", "VS"), "geometry": ("", None), "pixel": ("ps_4_0", "PS")}
    assert [(x.name, x.index, x.value) for x in p.states] == [
        ("AlphaToCoverageEnable", None, False), ("BlendEnable", 0, True),
        ("SrcBlend", None, "SRC_ALPHA"), ("DestBlend", None, "INV_SRC_ALPHA"),
        ("BlendOp", None, "ADD"), ("RenderTargetWriteMask", 0, 15),
        ("BlendFactor", None, [0.0, 0.0, 0.0, 0.0]), ("SampleMask", None, 0xFFFFFFFF),
        ("DepthEnable", None, False), ("DepthWriteMask", None, "ZERO"),
        ("DepthFunc", None, "LESS_EQUAL"), ("StencilRef", None, 0),
        ("CullMode", None, "NONE"), ("FillMode", None, "SOLID"),
        ("FrontCounterClockwise", None, True)]


def test_fxgroup_and_unnamed_names(dx10):
    assert [(t.name, t.kind, t.group) for t in dx10.techniques] == [
        ("Main10", "technique10", None), ("Plain", "technique11", "Extra"),
        ("technique2", "technique11", None)]
    assert dx10.techniques[2].passes[0].name == "p0"


def test_dx10_used_by_through_helpers_and_static_initialisers(dx10):
    # Main10's PS calls Shade (Tint, DiffuseTex, LinearSampler) and reads Time; PS2 reads the
    # static Derived, whose initialiser reads Tint.
    assert dx10.parameter("Tint").used_by == ["Main10/p0", "Plain/P0", "technique2/p0"]
    assert dx10.parameter("Time").used_by == ["Main10/p0"]
    assert dx10.parameter("World").used_by == []
    assert dx10.texture("DiffuseTex").used_by == ["Main10/p0"]
    assert dx10.sampler("LinearSampler").used_by == ["Main10/p0"]


def test_pack_matrix_recorded():
    e = fxc.load("#pragma pack_matrix(row_major)\nfloat4x4 M;\nfloat4 v;\n" + QUAD +
                 "technique T { pass { VertexShader = compile vs_2_0 VS(); } }", path="t.fx")
    assert e.pack_matrix == "row_major"
    assert e.parameter("M").row_major and not e.parameter("v").row_major


# --- values and shapes -------------------------------------------------------------------

def test_initial_values_shapes():
    e, d = build("""
typedef float3 colour;
float2x2 M = {1, 2, 3, 4};
float3x3 I = float3x3(1,0,0, 0,2,0, 0,0,3);
float4 splat = 1;
colour C = {0.5, 0.25, 0.125};
int N = 7 / 2;
bool B = true;
string Name = "hello";
float A[3] = {1, 2, 3};
float Neg = -2 * 1.5;
static const float K = 4;
float FromK = K * 2;
""")
    assert d.items == []
    v = {p.name: p.initial for p in e.parameters}
    assert v == {"M": [1.0, 2.0, 3.0, 4.0], "I": [1.0, 0, 0, 0, 2.0, 0, 0, 0, 3.0],
                 "splat": [1.0, 1.0, 1.0, 1.0], "C": [0.5, 0.25, 0.125], "N": 3, "B": True,
                 "Name": "hello", "A": [1.0, 2.0, 3.0], "Neg": -3.0, "FromK": 8.0}
    assert e.parameter("C").type == "float3"            # typedef resolved
    assert e.parameter("A").array_size == 3
    assert type(v["N"]) is int and type(v["B"]) is bool


def test_shader_variables_args_and_asm():
    e, d = build("""
float4 VS(float4 p : POSITION, uniform float k) : POSITION { return p * k; }
float4 PS(uniform bool red) : COLOR { return red ? float4(1,0,0,1) : 1; }
VertexShader vsVar = compile vs_3_0 VS(2.0);
PixelShader psArr[2] = { compile ps_3_0 PS(false), compile ps_3_0 PS(true) };
technique T {
    pass a { VertexShader = (vsVar); PixelShader = (psArr[1]); }
    pass b { VertexShader = asm { vs_1_1 mov oPos, v0 }; PixelShader = NULL; }
}
""")
    a, b = e.technique("T").passes
    assert (a.shaders["vertex"].entry, a.shaders["vertex"].profile, a.shaders["vertex"].args) == (
        "VS", "vs_3_0", ["2.0"])
    assert (a.shaders["pixel"].entry, a.shaders["pixel"].args) == ("PS", ["true"])
    assert b.shaders["vertex"].asm and b.shaders["vertex"].entry is None
    assert b.shaders["pixel"].entry is None and not b.shaders["pixel"].asm
    assert codes(d) == ["W0580"]
    assert [p.name for p in e.parameters] == []         # shader variables are not parameters


# --- errors --------------------------------------------------------------------------------

def test_unknown_state_is_located_at_its_name():
    _, d = build(QUAD + """technique T { pass P {
    ZEnabled = true;
    VertexShader = compile vs_2_0 VS();
} }""")
    assert codes(d) == ["E0301"]
    assert where(d, "E0301") == (5, 5)
    assert "did you mean 'ZEnable'" in d.items[0].message


def test_bad_enum_value_lists_the_allowed_values():
    _, d = build(QUAD + "technique T { pass P { CullMode = Back; } }")
    assert codes(d) == ["E0302"]
    assert d.items[0].message.endswith("expected one of NONE, CW, CCW")


def test_bad_sampler_states():
    _, d = build("texture t; float notTex;\n"
                 "sampler s = sampler_state { Texture = <notTex>; MinFilter = Bilinear; Foo = 1; };")
    assert codes(d) == ["E0307", "E0302", "E0301"]
    assert "NONE, POINT, LINEAR, ANISOTROPIC, PYRAMIDALQUAD, GAUSSIANQUAD" in d.items[1].message


def test_missing_entry_point_and_profile_mismatch():
    _, d = build(QUAD + "technique T { pass P { VertexShader = compile vs_2_0 VSS(); "
                 "PixelShader = compile vs_2_0 PS(); } }")
    assert codes(d) == ["E0305", "E0312"]
    assert "did you mean 'VS'" in d.items[0].message
    assert where(d, "E0305") == (4, 39)


def test_duplicate_technique_and_pass_names():
    _, d = build(QUAD + "technique T { pass P { } pass P { } }\ntechnique T { }")
    assert codes(d) == ["E0303", "E0304"] or codes(d) == ["E0304", "E0303"]


def test_script_errors_located_in_the_literal():
    _, d = build(QUAD + 'technique T < string Script = "Pass=P; Pass=Q;"; > { pass P { } }')
    assert codes(d) == ["W0645"]
    assert where(d, "W0645") == (4, 40)


def test_state_using_a_parameter_warns_and_takes_its_initial_value():
    e, d = build("bool blend = true;\n" + QUAD + "technique T { pass P { AlphaBlendEnable = blend; } }")
    assert codes(d) == ["W0302"]
    assert e.technique("T").passes[0].state("AlphaBlendEnable") is True


def test_set_blend_state_needs_a_blend_state():
    _, d = build("RasterizerState r { CullMode = Back; };\n" + QUAD +
                 "technique10 T { pass P { SetBlendState(r, float4(0,0,0,0), 0xFFFFFFFF); } }")
    assert codes(d) == ["E0310"]


def test_load_raises_with_every_error():
    with pytest.raises(fxc.FxcError) as ei:
        fxc.load(QUAD + "technique T { pass P { ZFunc = Sometimes; SrcBlend = Nope; } }",
                 path="t.fx")
    assert codes(ei.value.diagnostics) == ["E0302", "E0302"]


def test_used_by_two_techniques_sharing_a_helper():
    e, d = build("""
float4 shared_colour; float4 only_a; float4 only_b; float4 shadowed;
texture T; sampler S = sampler_state { Texture = <T>; };
float4 helper(float4 x) { float4 shadowed = x; return shadowed * shared_colour; }
float4 deeper() { return helper(tex2D(S, float2(0, 0))); }
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PSA() : COLOR { return helper(only_a); }
float4 PSB() : COLOR { return deeper() + only_b; }
technique A { pass a0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PSA(); } }
technique B { pass b0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PSB(); } }
""")
    assert d.items == []
    u = {p.name: p.used_by for p in e.parameters}
    assert u == {"shared_colour": ["A/a0", "B/b0"], "only_a": ["A/a0"], "only_b": ["B/b0"],
                 "shadowed": []}
    assert e.sampler("S").used_by == ["B/b0"] and e.texture("T").used_by == ["B/b0"]


def test_d3d9_pass_binds_stage_textures_and_indexed_sampler_states():
    e, d = build("texture t; sampler s;\n" + QUAD + """technique T { pass P {
    Texture[0] = <t>; Sampler[1] = (s); MinFilter[0] = Point; Lighting = true;
    VertexShader = compile vs_2_0 VS();
} }""")
    assert codes(d) == ["W0301"]                    # fixed-function Lighting is ignored
    st = [(x.name, x.index, x.value) for x in e.technique("T").passes[0].states]
    assert st == [("Texture", 0, "t"), ("Sampler", 1, "s"), ("MinFilter", 0, "POINT"),
                  ("Lighting", None, True)]


def test_state_index_errors():
    _, d = build(QUAD + "technique T { pass P { ZEnable[1] = true; MinFilter[16] = Point; } }")
    assert codes(d) == ["E0309", "E0309"]


def test_d3d10_filter_in_a_d3d9_sampler_becomes_d3d9_states():
    e, d = build("texture t;\n"
                 "sampler2D a = sampler_state { Texture = <t>; FILTER = MIN_MAG_MIP_LINEAR; };\n"
                 "sampler2D b = sampler_state { Filter = MIN_POINT_MAG_LINEAR_MIP_POINT; "
                 "AddressU = MIRROR_ONCE; MipLODBias = -1; };\n"
                 "sampler2D c = sampler_state { Filter = ANISOTROPIC; MaxAnisotropy = 8; };\n"
                 "SamplerState s10 { Filter = MIN_MAG_MIP_POINT; };")
    assert d.items == []
    assert e.sampler("a").states == {"MinFilter": "LINEAR", "MagFilter": "LINEAR",
                                     "MipFilter": "LINEAR"}
    assert e.sampler("b").states == {"MinFilter": "POINT", "MagFilter": "LINEAR",
                                     "MipFilter": "POINT", "AddressU": "MIRRORONCE",
                                     "MipMapLodBias": -1.0}
    assert e.sampler("c").states == {"MinFilter": "ANISOTROPIC", "MagFilter": "ANISOTROPIC",
                                     "MipFilter": "LINEAR", "MaxAnisotropy": 8}
    assert e.sampler("s10").states == {"Filter": "MIN_MAG_MIP_POINT"}


@pytest.mark.parametrize("text, code", [
    ("float4 VS() : POSITION { return 0; }\ntechnique T { pass P { VertexShader = 42; } }", "E0306"),
    ("int n = 2; float f = 1; float a[f * 0.5 + n * 0.0 + g];", "E0313"),
    ("sampler s = 3;", "E0314"),
    ('float Script : STANDARDSGLOBAL < string ScriptClass = "everything"; > = 0.8;', "W0303"),
    ("float4 VS() : POSITION { return 0; }\ntechnique T { pass P { "
     "VertexShader = compile vs_2_0 VS(); VertexShader = compile vs_2_0 VS(); } }", "W0304"),
    ("float x < float UIMin = undefined_thing + 1; >;", "W0308"),
    ("float y = undefined_thing * 2;", "W0311"),
    ('texture t < int Dimensions = 4; >;', "W0312"),
    ("technique T < float Script = 1; > { }", "E0651"),
])
def test_each_effect_code(text, code):
    _, d = build(text)
    assert code in codes(d), d.render()


def test_plain_texture_takes_its_kind_from_its_sampler():
    e, d = build("texture env; texture vol; texture flat;\n"
                 "texture tagged < string ResourceType = \"2D\"; >;\n"
                 "samplerCUBE a = sampler_state { Texture = <env>; };\n"
                 "sampler3D b = sampler_state { Texture = <vol>; };\n"
                 "sampler2D c = sampler_state { Texture = <flat>; };\n"
                 "samplerCUBE x = sampler_state { Texture = <tagged>; };")
    assert d.items == []
    assert [(t.name, t.resource_type) for t in e.textures] == [
        ("env", "CUBE"), ("vol", "3D"), ("flat", "2D"), ("tagged", "2D")]


# --- round 2: profiles, malformed texture annotations, macro notes ------------------------

@pytest.mark.parametrize("profile,code,words", [
    ("ps_9_9", "E0315", ("'ps_9_9' is not a shader profile", "ps_2_0", "ps_3_0", "ps_4_0")),
    ("ps_3", "E0315", ("'ps_3'",)),
    ("fx_2_0", "E0315", ("effect profile",)),
    ("vs_2_0", "E0312", ("cannot compile a pixel shader",)),
])
def test_unknown_or_wrong_shader_profile_is_an_error(profile, code, words):
    _, d = build(QUAD + f"technique T {{ pass P {{ PixelShader = compile {profile} PS(); }} }}")
    assert codes(d) == [code]
    for w in words:
        assert w in d.items[0].message, d.items[0].message
    assert where(d, code) == (4, 38)


@pytest.mark.parametrize("profile", ["vs_1_1", "vs_2_a", "vs_3_0", "vs_4_0_level_9_1",
                                     "vs_4_1", "vs_5_0", "VS_2_0"])
def test_every_real_vertex_profile_is_accepted(profile):
    _, d = build(QUAD + f"technique T {{ pass P {{ VertexShader = compile {profile} VS(); }} }}")
    assert codes(d) == []


@pytest.mark.parametrize("ann,code,name", [
    ('int2 Dimensions = {256, "wide"};', "W0312", "Dimensions"),
    ("int2 Dimensions = {1e999, 4};", "W0308", "Dimensions"),   # int(inf): does not fit
    ('int Width = 12; string Height = "x";', "W0312", "Width"),
    ('float2 ViewportRatio = {"half", 1};', "W0313", "ViewportRatio"),
    ("float ViewportRatio = 1e999;", "W0313", "ViewportRatio"),
    ('string MipLevels = "many";', "W0313", "MipLevels"),
    ("float MipLevels = 1e999;", "W0313", "MipLevels"),
])
def test_malformed_texture_annotations_warn_and_are_ignored(ann, code, name):
    text = f"texture Target : RENDERCOLORTARGET < {ann} >;\n"
    e, d = build(text)
    assert codes(d) == [code]
    assert where(d, code) == (1, text.index(ann) + ann.index("=") + 3)   # at the value
    tex = e.textures[0]
    assert tex.dimensions is None and tex.viewport_ratio is None and tex.mip_levels in (None, 0)
    assert name in d.items[0].message


def test_well_formed_texture_annotations_still_read():
    e, d = build("texture A < int2 Dimensions = {64, 32}; float MipLevels = 3; >;\n"
                 "texture B < float2 ViewportRatio = {0.5, 0.25}; >;\n"
                 "texture C < float ViewportRatio = 0.5; int Width = 8; int Height = 4; >;\n")
    assert codes(d) == []
    a, b, c = e.textures
    assert (a.dimensions, a.mip_levels) == ((64, 32), 3)
    assert b.viewport_ratio == (0.5, 0.25) and b.dimensions is None
    assert c.viewport_ratio == (0.5, 0.5) and c.dimensions == (8, 4)


def test_initial_values_that_do_not_fit_warn_not_crash():
    e, d = build("int X = 1e999; int Y = -1e999; float Big < int2 Size = {1e999, 1}; > = 1;\n")
    assert codes(d) == ["W0311", "W0311", "W0308"]
    assert e.parameter("X").initial is None and e.parameter("Big").initial == 1.0


def test_script_reference_error_inside_a_macro_notes_the_expansion():
    e, d = build(QUAD + '#define SCRIPT "Pass=P;" \\\n    "Pass=Nope;"\n'
                 "technique T < string Script = SCRIPT; > { pass P { } }\n")
    (x,) = d.items
    assert x.code == "W0645" and (x.origin.line, x.origin.col) == (5, 6)
    assert x.origin.expanded_from is not None
    assert (x.origin.expanded_from.line, x.origin.expanded_from.col) == (6, 31)
    assert "in expansion of macro 'SCRIPT'" in d.render("caret")


@pytest.mark.parametrize("ann,size", [("float2 Dimensions = {-5, 0};", "-5x0"),
                                      ("int Width = 0; int Height = 64;", "0x64")])
def test_non_positive_render_target_size_is_an_error(ann, size):
    # Issue 11: {-5, 0} was accepted (the output size used instead, in silence or with W0312).
    text = f"texture t : RenderColorTarget < {ann} >;\n"
    with pytest.raises(fxc.FxcError) as e:
        fxc.load(text, path="rt.fx")
    (d,) = e.value.diagnostics.errors
    assert d.code == "E0316" and f"size {size} is not positive" in d.message
    assert (d.origin.line, d.origin.col) == (1, text.index(ann) + ann.index("=") + 3)
