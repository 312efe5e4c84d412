"""Parser tests: every construct of the effect language checked on the AST it produces.

Inputs are small strings (identity source map) or the .fx files in tests/fx/; the seed's
listings go through the real preprocessor too (fxc.api.front_end).
"""
from __future__ import annotations

import dataclasses
import pathlib

import lark
import pytest

from fxc.front import ast as A
from fxc.diagnostics import Diagnostics
from fxc.front.parse import parse, prescan_type_names
from fxc.front.tokens import Token
from fxc.source import Preprocessed, SourceMap, Span

FX = pathlib.Path(__file__).parents[1] / "fx"


def parse_src(src: str, path: str = "x.fx") -> tuple[A.Module, Diagnostics]:
    diags = Diagnostics()
    module = parse(Preprocessed(src, SourceMap.identity(src, path)), diags)
    return module, diags


def ok(src: str) -> A.Module:
    module, diags = parse_src(src)
    assert not diags.items, diags.render()
    return module


def one(src: str):
    items = ok(src).items
    assert len(items) == 1, items
    return items[0]


def body(src: str) -> tuple:
    """Statements of a function wrapped around ``src``."""
    fn = one("void f() {\n" + src + "\n}")
    assert isinstance(fn, A.Function) and fn.body is not None
    return fn.body.stmts


def expr(src: str):
    (stmt,) = body(src + ";")
    assert isinstance(stmt, A.ExprStmt)
    return stmt.expr


def init(src: str):
    """The initialiser of ``float x = <src>;``."""
    v = one(f"float x = {src};")
    return v.init


def line_col(module: A.Module, offset: int) -> tuple[int, int]:
    o = module.source_map.origin(offset)
    return o.line, o.col


def strip(node):
    """``node`` with every span zeroed, for structural comparison."""
    if isinstance(node, tuple):
        return tuple(strip(x) for x in node)
    if isinstance(node, Span):
        return Span(0, 0)
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        return dataclasses.replace(node, **{f.name: strip(getattr(node, f.name))
                                            for f in dataclasses.fields(node) if f.init})
    return node


S0 = Span(0, 0)


def I(name: str) -> A.Ident:   # noqa: E743 - short helper for expected trees
    return A.Ident(S0, name)


def N(v: int) -> A.IntLit:
    return A.IntLit(S0, v)


def T(name: str, *args) -> A.TypeRef:
    return A.TypeRef(S0, name, tuple(args))


# ------------------------------------------------------------------------------ seed listings

def test_phong_effect_parses_to_expected_declarations():
    src = (FX / "phong.fx").read_text()
    m = ok(src)
    kinds = [(type(i).__name__, i.name) for i in m.items]
    assert kinds[:5] == [("Variable", "matW"), ("Variable", "matV"), ("Variable", "matVI"),
                         ("Variable", "matWV"), ("Variable", "matWVP")]
    assert kinds[-5:] == [("Struct", "a2v"), ("Struct", "v2f"), ("Function", "LightingVS"),
                          ("Function", "LightingPS"), ("Technique", "Lighting")]
    matw = m.items[0]
    assert matw.type.name == "float4x4" and matw.semantic == "World"
    v2f = m.items[-4]
    assert [(f.name, f.type.name, f.semantic) for f in v2f.fields] == [
        ("hposition", "float4", "POSITION"), ("normal", "float3", "TEXCOORD1"),
        ("lightVec", "float3", "TEXCOORD2"), ("eyeVec", "float3", "TEXCOORD4")]
    vs = m.items[-3]
    assert vs.return_type.name == "v2f" and [(p.name, p.type.name) for p in vs.params] == [
        ("IN", "a2v")]
    first = vs.body.stmts[1]            # OUT.hposition = mul(IN.position, matWVP);
    assert strip(first.expr) == A.Assign(S0, "=", A.Member(S0, I("OUT"), "hposition"),
                                         A.Call(S0, "mul", (A.Member(S0, I("IN"), "position"),
                                                            I("matWVP"))))
    ps = m.items[-2]
    assert ps.semantic == "COLOR0"
    tech = m.items[-1]
    assert tech.kind == "technique" and [p.name for p in tech.passes] == ["p0"]
    states = tech.passes[0].states
    assert [(s.name, s.value.profile, s.value.entry) for s in states] == [
        ("VertexShader", "vs_2_0", "LightingVS"), ("PixelShader", "ps_2_0", "LightingPS")]


def test_phong_through_the_preprocessor():
    from fxc.api import front_end
    path = FX / "phong.fx"
    comp = front_end(path.read_text(), path=str(path), check=False)
    m = comp.module
    assert [i.name for i in m.items][-3:] == ["LightingVS", "LightingPS", "Lighting"]
    # Spans still resolve to the user's file through the preprocessor's source map.
    tech = m.items[-1]
    o = m.source_map.origin(tech.span.start)
    assert (o.line, o.col) == (87, 1) and o.file.endswith("phong.fx")


SEED_TEXTURE = """
texture tex1 : DIFFUSE;
sampler2D tex1sampler = sampler_state {
    Texture = <tex1>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Wrap;
    AddressV = Wrap;
};
struct vertex2fragment { float2 UV : TEXCOORD0; };
float freq;
float4 std_PS(vertex2fragment IN) : COLOR {
    float result = IN.UV.x;
    result = result * freq;
    result = fmod( result, 1 );
    result = step( result, 0.5 );
    return float4(result.xxx, 1);
}
"""


def test_seed_texture_and_procedural_listings():
    m = ok(SEED_TEXTURE)
    tex, smp = m.items[0], m.items[1]
    assert tex.type.name == "texture" and tex.semantic == "DIFFUSE"
    assert isinstance(smp.init, A.StateBlock) and smp.init.keyword == "sampler_state"
    assert [(s.name, s.value.name, s.value.angle) for s in smp.init.states] == [
        ("Texture", "tex1", True), ("MinFilter", "Linear", False), ("MipFilter", "Linear", False),
        ("MagFilter", "Linear", False), ("AddressU", "Wrap", False), ("AddressV", "Wrap", False)]
    ret = m.items[-1].body.stmts[-1]
    assert strip(ret.value) == A.Constructor(S0, T("float4"), (
        A.Member(S0, I("result"), "xxx"), N(1)))


SEED_POSTPROCESS = '''
float Script : STANDARDSGLOBAL <
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
> = 0.8;
technique Main < string Script =
    "RenderColorTarget0=ScnMap;"
    "RenderDepthStencilTarget=DepthBuffer;"
    "ClearColor=ClearColor;"
    "Pass=Blur_Horz;"> {
    pass Blur_Horz
        < string Script = "RenderColorTarget=texture1;"
            "Draw=Buffer;"> {
    }
    pass BlendPass
        < string Script= "RenderColorTarget0="
            "RenderDepthStencilTarget="
            "Draw=Buffer;"> {
    }
}
'''


def test_seed_postprocess_script_annotations_concatenate():
    m, diags = parse_src(SEED_POSTPROCESS)
    # The seed leaves out the ';' after the last annotation: accepted with a warning each.
    assert not diags.has_errors
    assert [(d.code, d.origin.line) for d in diags.items] == [("W0201", 10), ("W0201", 13),
                                                              ("W0201", 18)]
    script, tech = m.items
    assert script.semantic == "STANDARDSGLOBAL" and script.init.value == 0.8
    assert [(a.type.name, a.name, a.value.value) for a in script.annotations] == [
        ("string", "ScriptClass", "scene"), ("string", "ScriptOrder", "postprocess")]
    assert tech.annotations[0].value.value == (
        "RenderColorTarget0=ScnMap;RenderDepthStencilTarget=DepthBuffer;"
        "ClearColor=ClearColor;Pass=Blur_Horz;")
    assert [p.name for p in tech.passes] == ["Blur_Horz", "BlendPass"]
    assert tech.passes[1].annotations[0].value.value == (
        "RenderColorTarget0=RenderDepthStencilTarget=Draw=Buffer;")
    assert tech.passes[0].states == ()


def test_nvidia_shader_library_style_effect():
    m = ok((FX / "nvidia_style.fx").read_text())
    by = {i.name: i for i in m.items if not isinstance(i, A.Technique)}
    lamp = by["Lamp0Pos"]
    assert lamp.semantic == "Position"
    assert [(a.name, a.value.value) for a in lamp.annotations] == [
        ("Object", "PointLight0"), ("UIName", "Lamp 0 Position"), ("Space", "World")]
    neg, two, x = lamp.init.items
    assert strip(neg) == A.Unary(S0, "-", A.FloatLit(S0, 0.5, "0.5f", "f"))
    assert (two.value, two.suffix, x.text) == (2.0, "f", "1.25f")
    ks = by["Ks"]
    assert {a.name: a.value.value for a in ks.annotations}["UIMax"] == 1.0
    sampler = by["ColorSampler"]
    assert sampler.init.states[0].value == A.Ident(sampler.init.states[0].value.span,
                                                   "ColorTexture", angle=True)
    cb = by["PerFrame"]
    assert isinstance(cb, A.Buffer) and cb.kind == "cbuffer" and cb.register == "b0"
    assert [(v.name, v.packoffset) for v in cb.members] == [("ViewProj", None), ("Tint", "c4")]
    blend = by["DisableBlend"]
    assert blend.type.name == "BlendState" and blend.init.keyword == ""
    assert [(s.name, s.index, s.value.name) for s in blend.init.states] == [
        ("BlendEnable", 0, "FALSE")]
    t10, t9 = [i for i in m.items if isinstance(i, A.Technique)]
    assert (t10.kind, t10.name, t9.kind, t9.name) == ("technique10", "Main10", "technique", "Main")
    st = t10.passes[0].states
    assert all(s.call_form for s in st)
    assert st[0].name == "SetVertexShader" and isinstance(st[0].value, A.CompileExpr)
    assert (st[0].value.profile, st[0].value.entry) == ("vs_4_0", "std_VS")
    assert [a.name for a in st[0].value.args] == ["WorldITXf", "Lamp0Pos"]
    assert (st[1].name, st[1].value.name) == ("SetGeometryShader", "NULL")
    assert st[5].name == "SetBlendState" and st[5].value.name == "DisableBlend"
    assert isinstance(st[5].extra[0], A.Constructor) and st[5].extra[1].value == 0xFFFFFFFF
    assert st[4].extra[0].value == 0                       # SetDepthStencilState(DSS, 0)
    dx9 = {s.name: s.value for s in t9.passes[0].states}
    assert dx9["VertexShader"].profile == "vs_3_0" and dx9["ZEnable"] == A.BoolLit(
        dx9["ZEnable"].span, True)
    assert dx9["ZFunc"].name == "LessEqual" and dx9["CullMode"].name == "None"


# ---------------------------------------------------------------------------------- globals

def test_multiple_declarators_become_one_variable_each():
    m = ok("float a, b = 1, c[2];")
    assert [(v.name, v.init, v.array_dims) for v in strip(m.items)] == [
        ("a", None, ()), ("b", N(1), ()), ("c", None, (N(2),))]
    assert all(v.type.name == "float" for v in m.items)


def test_storage_classes_and_type_modifiers():
    m = ok("static const float PI = 3.14;\nuniform extern shared volatile float u;\n"
           "groupshared float g[64];\nrow_major float4x4 R;\ncolumn_major float3x3 C;\n"
           "unorm float un; snorm float sn;\nstatic row_major const float2x2 M2;")
    pi, u, g, r, c, un, sn, m2 = m.items
    assert pi.storage == ("static", "const") and pi.init.value == 3.14
    assert u.storage == ("uniform", "extern", "shared", "volatile")
    assert g.storage == ("groupshared",) and g.array_dims[0].value == 64
    assert r.type.modifiers == ("row_major",) and c.type.modifiers == ("column_major",)
    assert un.type.modifiers == ("unorm",) and sn.type.modifiers == ("snorm",)
    assert m2.storage == ("static", "const") and m2.type.modifiers == ("row_major",)


@pytest.mark.parametrize("src,name", [
    ("vector<float, 4> v;", "float4"), ("vector<int, 2> v;", "int2"), ("vector v;", "float4"),
    ("matrix<float, 4, 4> v;", "float4x4"), ("matrix<half, 3, 2> v;", "half3x2"),
    ("matrix v;", "float4x4"), ("float4 v;", "float4"), ("min16float3 v;", "min16float3"),
    ("dword v;", "dword"), ("double2x2 v;", "double2x2"), ("bool3 v;", "bool3"),
    ("uint v;", "uint"), ("half v;", "half"), ("string v;", "string"),
])
def test_vector_and_matrix_spellings_are_normalised(src, name):
    assert one(src).type.name == name and one(src).type.args == ()


def test_object_types_keep_template_arguments():
    m = ok("Texture2D<float4> t; Buffer<float4> b; Texture2DMS<float4, 4> ms; Texture2D plain;"
           "TextureCube c; Texture3D<uint> t3; Texture2DArray<float> ta; Texture1D<float2> t1;"
           "RWTexture2D<float4> rw; StructuredBuffer<float4> sb;")
    types = [strip(v.type) for v in m.items]
    assert types == [T("Texture2D", T("float4")), T("Buffer", T("float4")),
                     T("Texture2DMS", T("float4"), 4), T("Texture2D"), T("TextureCube"),
                     T("Texture3D", T("uint")), T("Texture2DArray", T("float")),
                     T("Texture1D", T("float2")), T("RWTexture2D", T("float4")),
                     T("StructuredBuffer", T("float4"))]


@pytest.mark.parametrize("name", [
    "texture", "Texture", "texture1D", "texture2D", "texture3D", "textureCUBE", "sampler",
    "sampler1D", "sampler2D", "sampler3D", "samplerCUBE", "SamplerState",
    "SamplerComparisonState", "VertexShader", "PixelShader", "vertexshader", "GeometryShader",
    "BlendState", "DepthStencilState", "RasterizerState"])
def test_effect_object_types(name):
    v = one(f"{name} obj;")
    assert v.type.name == name and v.name == "obj"


def test_arrays_multidimensional_and_unsized():
    a, b, c = ok("float2 a[4][2]; float b[]; float c[2 * 3];").items
    assert [d.value for d in a.array_dims] == [4, 2]
    assert b.array_dims == (None,)
    assert isinstance(c.array_dims[0], A.Binary)


def test_semantics_registers_and_packoffsets():
    a, b, c, d, e = ok("float4x4 a : WORLDVIEWPROJECTION : register(c0);\n"
                       "sampler s0_ : register(s1);\n"
                       "float4 c : packoffset(c1.y);\n"
                       "Texture2D d : register( t3 );\n"
                       "float4 e : register(ps_3_0, c4);").items
    assert (a.semantic, a.register) == ("WORLDVIEWPROJECTION", "c0")
    assert (b.semantic, b.register) == (None, "s1")
    assert c.packoffset == "c1.y"
    assert d.register == "t3"
    assert e.register == "ps_3_0,c4"


def test_annotations_of_every_kind():
    v = one('texture t < string ResourceName = "a.dds"; float2 Dimensions = {256, 128};\n'
            'int Mips = 1; bool Flag = true; string Both = "a" "b"; string W = slider;\n'
            'float UIMin = -1.5; float4 C = float4(1, 0, 0, 1); >;')
    ann = {a.name: a for a in v.annotations}
    assert ann["ResourceName"].type.name == "string" and ann["ResourceName"].value.value == "a.dds"
    assert ann["Dimensions"].type.name == "float2"
    assert [x.value for x in ann["Dimensions"].value.items] == [256, 128]
    assert ann["Mips"].value.value == 1 and ann["Flag"].value.value is True
    assert ann["Both"].value.value == "ab"
    assert strip(ann["W"].value) == I("slider")
    assert strip(ann["UIMin"].value) == A.Unary(S0, "-", A.FloatLit(S0, 1.5, "1.5"))
    assert isinstance(ann["C"].value, A.Constructor)


def test_annotation_on_variable_with_semantic_and_initialiser():
    v = one('float Ks : SPECULAR < string UIWidget = "slider"; float UIMax = 1.0; > = 0.4;')
    assert v.semantic == "SPECULAR" and v.init.value == 0.4 and len(v.annotations) == 2


def test_initialiser_lists_nested_and_trailing_comma():
    v = one("float3 n[2] = { {1, 2, 3}, {4, 5, 6}, };")
    assert strip(v.init) == A.InitList(S0, (A.InitList(S0, (N(1), N(2), N(3))),
                                            A.InitList(S0, (N(4), N(5), N(6)))))
    assert strip(one("float4 e = {};").init) == A.InitList(S0, ())


def test_string_literals_concatenate_and_unescape():
    v = one(r'string s = "a\"b" "\n" "c\\d";')
    assert v.init.value == 'a"b\nc\\d'


def test_state_objects_and_sampler_states():
    m = ok("sampler2D s = sampler_state { Texture = <t>; texture = (t); MinFilter = LINEAR; };\n"
           "SamplerState ss { Filter = MIN_MAG_MIP_LINEAR; AddressU = Wrap; };\n"
           "BlendState b { BlendEnable[0] = TRUE; SrcBlend = SRC_ALPHA; "
           "RenderTargetWriteMask[1] = 0x0F; };\n"
           "DepthStencilState d { DepthEnable = FALSE; DepthFunc = LESS_EQUAL; };\n"
           "RasterizerState r { CullMode = None; FillMode = Solid; };")
    s, ss, b, d, r = m.items
    assert s.init.keyword == "sampler_state"
    assert [(x.name, x.value.angle) for x in s.init.states[:2]] == [("Texture", True),
                                                                      ("texture", False)]
    assert ss.init.keyword == "" and ss.init.states[0].value.name == "MIN_MAG_MIP_LINEAR"
    assert [(x.name, x.index) for x in b.init.states] == [
        ("BlendEnable", 0), ("SrcBlend", None), ("RenderTargetWriteMask", 1)]
    assert b.init.states[2].value.value == 15
    assert d.init.states[0].value.name == "FALSE" and r.init.states[1].value.name == "Solid"


def test_shader_variables_and_arrays_of_compiled_shaders():
    vs, ps, ps0 = ok("VertexShader vs = compile vs_2_0 VS(1, true);\n"
                     "PixelShader ps[2] = { compile ps_2_0 A(), compile ps_2_0 B(0.5) };\n"
                     "PixelShader p0 = asm { ps_1_1 mov r0, v0 };").items
    assert strip(vs.init) == A.CompileExpr(S0, "vs_2_0", "VS", (N(1), A.BoolLit(S0, True)))
    assert [(c.profile, c.entry, len(c.args)) for c in ps.init.items] == [
        ("ps_2_0", "A", 0), ("ps_2_0", "B", 1)]
    assert isinstance(ps0.init, A.AsmBlock) and "mov r0, v0" in ps0.init.text


# ---------------------------------------------------------------------------------- structs

def test_struct_fields_interpolation_and_multiple_declarators():
    st = one("struct V { float4 p : POSITION; nointerpolation float4 c : COLOR0;\n"
             "linear centroid float2 uv : TEXCOORD0; float m[2], n; row_major float4x4 M; };")
    assert [(f.name, f.type.name, f.semantic, f.interpolation) for f in st.fields] == [
        ("p", "float4", "POSITION", ()), ("c", "float4", "COLOR0", ("nointerpolation",)),
        ("uv", "float2", "TEXCOORD0", ("linear", "centroid")), ("m", "float", None, ()),
        ("n", "float", None, ()), ("M", "float4x4", None, ())]
    assert st.fields[3].array_dims[0].value == 2
    assert st.fields[5].type.modifiers == ("row_major",)


def test_struct_with_variables_and_inline_anonymous_struct():
    st, a, b, anon, x = ok("struct P { float x; } a, b;\nstruct { float y; } x;").items
    assert isinstance(st, A.Struct) and (a.type.name, b.type.name) == ("P", "P")
    assert isinstance(anon, A.Struct) and x.type.name == anon.name and anon.fields[0].name == "y"


def test_typedefs():
    t1, t2, st, t3 = ok("typedef float4 color;\ntypedef row_major float3x3 R3[2];\n"
                        "typedef struct { float q; } TS;\ntypedef TS TS2;").items
    assert (t1.name, t1.type.name) == ("color", "float4")
    assert t2.type.modifiers == ("row_major",) and t2.array_dims[0].value == 2
    assert isinstance(st, A.Struct) and st.name == "TS"
    assert (t3.name, t3.type.name) == ("TS2", "TS")


def test_cbuffer_and_tbuffer():
    cb, tb = ok("cbuffer PerFrame : register(b1) { float4x4 View; float4 Tint : packoffset(c4); "
                "float a, b; };\ntbuffer TB { float4 data[4]; }").items
    assert (cb.kind, cb.name, cb.register) == ("cbuffer", "PerFrame", "b1")
    assert [m.name for m in cb.members] == ["View", "Tint", "a", "b"]
    assert cb.members[1].packoffset == "c4"
    assert (tb.kind, tb.name, tb.register) == ("tbuffer", "TB", None)


# -------------------------------------------------------------------------------- functions

def test_function_parameters_qualifiers_semantics_defaults():
    f = one("float4 f(in float a, out float b, inout float c, uniform float d = 1.0,\n"
            "const float e : TEXCOORD0, float2 g[2], row_major float4x4 m) : COLOR { return a; }")
    assert [(p.name, p.qualifiers) for p in f.params] == [
        ("a", ("in",)), ("b", ("out",)), ("c", ("inout",)), ("d", ("uniform",)),
        ("e", ("const",)), ("g", ()), ("m", ())]
    assert f.params[3].default.value == 1.0 and f.params[4].semantic == "TEXCOORD0"
    assert f.params[5].array_dims[0].value == 2
    assert f.params[6].type.modifiers == ("row_major",)
    assert f.semantic == "COLOR" and f.return_type.name == "float4"


def test_prototypes_void_and_storage():
    proto, none, inl = ok("float g(float, float);\nfloat h(void);\n"
                          "inline static float k(float x) { return x; }").items
    assert proto.body is None and [p.type.name for p in proto.params] == ["float", "float"]
    assert none.params == () and none.body is None
    assert inl.storage == ("inline", "static") and isinstance(inl.body, A.Block)


def test_function_attributes():
    cs, gs = ok("[numthreads(8, 8, 1)]\nvoid CS(uint3 id : SV_DispatchThreadID) {}\n"
                "[maxvertexcount(3)]\nvoid GS(triangle float4 p[3] : SV_Position,\n"
                "        inout TriangleStream<float4> stream) { stream.Append(p[0]); }").items
    assert [(a.name, [x.value for x in a.args]) for a in cs.attributes] == [
        ("numthreads", [8, 8, 1])]
    assert cs.return_type.name == "void" and cs.params[0].semantic == "SV_DispatchThreadID"
    assert gs.attributes[0].name == "maxvertexcount"
    assert gs.params[0].qualifiers == ("triangle",)
    assert strip(gs.params[1].type) == T("TriangleStream", T("float4"))


# ------------------------------------------------------------------------------- statements

def test_local_declarations_and_expression_statements():
    d, d2, e, empty = body("float4 a = 0, b; static const float k[2] = {1, 2}; a = b; ;")
    assert isinstance(d, A.DeclStmt) and [v.name for v in d.vars] == ["a", "b"]
    assert d2.vars[0].storage == ("static", "const") and isinstance(d2.vars[0].init, A.InitList)
    assert isinstance(e, A.ExprStmt) and isinstance(e.expr, A.Assign)
    assert isinstance(empty, A.Empty)


def test_if_else_chains_and_attributes():
    (s,) = body("[branch] if (a) x = 1; else if (b) x = 2; else { x = 3; }")
    assert isinstance(s, A.If) and s.attributes[0].name == "branch"
    assert isinstance(s.else_, A.If) and isinstance(s.else_.else_, A.Block)
    (s2,) = body("if (a) if (b) x = 1; else x = 2;")   # dangling else binds to the inner if
    assert s2.else_ is None and s2.then.else_ is not None


def test_loops():
    f, w, dw, inf = body("[unroll(4)] for (int i = 0, j = 1; i < 4; i++, j++) { continue; }\n"
                         "[loop] while (x > 0) x--;\n"
                         "do { x *= 2; } while (x < 10);\n"
                         "[fastopt] for (;;) break;")
    assert f.attributes[0].name == "unroll" and f.attributes[0].args[0].value == 4
    assert isinstance(f.init, A.DeclStmt) and [v.name for v in f.init.vars] == ["i", "j"]
    assert isinstance(f.cond, A.Binary) and isinstance(f.step, A.Comma)
    assert isinstance(w, A.While) and w.attributes[0].name == "loop"
    assert isinstance(dw, A.DoWhile) and isinstance(dw.body, A.Block)
    assert (inf.init, inf.cond, inf.step) == (None, None, None) and isinstance(inf.body, A.Break)
    (g,) = body("for (i = 0, j = 0; i < 2; ++i) ;")
    assert isinstance(g.init, A.ExprStmt) and isinstance(g.init.expr, A.Comma)


def test_switch_cases_and_jumps():
    (s, r, r2, d) = body("switch (i) { case 0: case 1: x = 1; break; case 2: { } default: "
                         "x = 0; }\nreturn;\nreturn x + 1;\ndiscard;")
    assert [strip(c.values) for c in s.cases] == [(N(0), N(1)), (N(2),), (None,)]
    assert isinstance(s.cases[0].body[1], A.Break)
    assert r.value is None and isinstance(r2.value, A.Binary) and isinstance(d, A.Discard)


def test_statement_attributes_stack():
    (f,) = body("[allow_uav_condition] [unroll] for (int k = 0; k < 2; ++k) ;")
    assert [a.name for a in f.attributes] == ["allow_uav_condition", "unroll"]
    (i,) = body("[flatten] if (true) {}")
    assert i.attributes[0].name == "flatten"


# ------------------------------------------------------------------------------ expressions

@pytest.mark.parametrize("src,tree", [
    ("a + b * c", A.Binary(S0, "+", I("a"), A.Binary(S0, "*", I("b"), I("c")))),
    ("a - b - c", A.Binary(S0, "-", A.Binary(S0, "-", I("a"), I("b")), I("c"))),
    ("a || b && c", A.Binary(S0, "||", I("a"), A.Binary(S0, "&&", I("b"), I("c")))),
    ("a | b ^ c & d", A.Binary(S0, "|", I("a"), A.Binary(S0, "^", I("b"),
                                                          A.Binary(S0, "&", I("c"), I("d"))))),
    ("a == b < c", A.Binary(S0, "==", I("a"), A.Binary(S0, "<", I("b"), I("c")))),
    ("a << b + c", A.Binary(S0, "<<", I("a"), A.Binary(S0, "+", I("b"), I("c")))),
    ("a < b >= c", A.Binary(S0, ">=", A.Binary(S0, "<", I("a"), I("b")), I("c"))),
    ("a != b % c", A.Binary(S0, "!=", I("a"), A.Binary(S0, "%", I("b"), I("c")))),
    ("a = b = c", A.Assign(S0, "=", I("a"), A.Assign(S0, "=", I("b"), I("c")))),
    ("a += b ? c : d", A.Assign(S0, "+=", I("a"), A.Conditional(S0, I("b"), I("c"), I("d")))),
    ("a ? b : c ? d : e", A.Conditional(S0, I("a"), I("b"), A.Conditional(S0, I("c"), I("d"),
                                                                          I("e")))),
    ("-a * b", A.Binary(S0, "*", A.Unary(S0, "-", I("a")), I("b"))),
    ("!a && ~b", A.Binary(S0, "&&", A.Unary(S0, "!", I("a")), A.Unary(S0, "~", I("b")))),
    ("++a + b--", A.Binary(S0, "+", A.Unary(S0, "++", I("a")), A.Postfix(S0, "--", I("b")))),
    ("--a - +b++", A.Binary(S0, "-", A.Unary(S0, "--", I("a")),
                            A.Unary(S0, "+", A.Postfix(S0, "++", I("b"))))),
    ("(float)a * b", A.Binary(S0, "*", A.Cast(S0, T("float"), (), I("a")), I("b"))),
    ("(a) * b", A.Binary(S0, "*", I("a"), I("b"))),
    ("(a + b) * c", A.Binary(S0, "*", A.Binary(S0, "+", I("a"), I("b")), I("c"))),
    ("a, b", A.Comma(S0, (I("a"), I("b")))),
    ("-(float3)x.y", A.Unary(S0, "-", A.Cast(S0, T("float3"), (), A.Member(S0, I("x"), "y")))),
])
def test_operator_precedence_and_associativity(src, tree):
    assert strip(expr(src)) == tree


@pytest.mark.parametrize("op", ["=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "|=",
                                "^="])
def test_assignment_operators(op):
    assert strip(expr(f"a {op} 1")) == A.Assign(S0, op, I("a"), N(1))


def test_casts_to_builtin_and_struct_types():
    assert strip(expr("(float3)x")) == A.Cast(S0, T("float3"), (), I("x"))
    # The struct is declared after its use: the pre-scan knows the name anyway.
    m = ok("void f() { x = (MyStruct)0; }\nstruct MyStruct { float a; };")
    assert strip(m.items[0].body.stmts[0].expr.value) == A.Cast(S0, T("MyStruct"), (), N(0))
    assert strip(expr("(float4x4)(m)")) == A.Cast(S0, T("float4x4"), (), I("m"))
    assert strip(expr("(vector<float, 2>)x")) == A.Cast(S0, T("float2"), (), I("x"))


def test_constructors_calls_and_methods():
    assert strip(expr("float4(v, 1)")) == A.Constructor(S0, T("float4"), (I("v"), N(1)))
    assert strip(expr("float3x3(a, b, c)")).type.name == "float3x3"
    assert strip(expr("matrix<float, 2, 2>(1, 0, 0, 1)")).type.name == "float2x2"
    assert strip(expr("mul(a, b)")) == A.Call(S0, "mul", (I("a"), I("b")))
    assert strip(expr("f()")) == A.Call(S0, "f", ())
    assert strip(expr("tex.Sample(s, uv)")) == A.MethodCall(S0, I("tex"), "Sample",
                                                            (I("s"), I("uv")))
    assert strip(expr("t.GetDimensions(w, h)")).method == "GetDimensions"
    assert strip(expr("a[i].b.Load(0)")) == A.MethodCall(
        S0, A.Member(S0, A.Index(S0, I("a"), I("i")), "b"), "Load", (N(0),))


def test_member_swizzle_and_index():
    assert strip(expr("v.xyz")) == A.Member(S0, I("v"), "xyz")
    assert strip(expr("m._m00_m11")) == A.Member(S0, I("m"), "_m00_m11")
    assert strip(expr("m._11")) == A.Member(S0, I("m"), "_11")
    assert strip(expr("m[3].xyz")) == A.Member(S0, A.Index(S0, I("m"), N(3)), "xyz")
    assert strip(expr("a[1][2]")) == A.Index(S0, A.Index(S0, I("a"), N(1)), N(2))


@pytest.mark.parametrize("src,value,text,suffix", [
    ("1.0", 1.0, "1.0", ""), ("1.0f", 1.0, "1.0f", "f"), ("1.h", 1.0, "1.h", "h"),
    (".5", 0.5, ".5", ""), ("1e-3", 0.001, "1e-3", ""), ("1.5e+2f", 150.0, "1.5e+2f", "f"),
    ("2.", 2.0, "2.", ""), ("3.25L", 3.25, "3.25L", "l"), ("2.f", 2.0, "2.f", "f"),
])
def test_float_literals(src, value, text, suffix):
    assert strip(expr(src)) == A.FloatLit(S0, value, text, suffix)


@pytest.mark.parametrize("src,value,suffix", [
    ("0", 0, ""), ("42", 42, ""), ("0xFF", 255, ""), ("0x1fu", 31, "u"), ("017", 15, ""),
    ("10u", 10, "u"), ("3L", 3, "l"), ("0xFFFFFFFF", 0xFFFFFFFF, ""),
])
def test_int_literals(src, value, suffix):
    assert strip(expr(src)) == A.IntLit(S0, value, suffix)


def test_bool_literals():
    assert strip(expr("true")) == A.BoolLit(S0, True)
    assert strip(expr("false")) == A.BoolLit(S0, False)


def test_scalar_swizzles_lex_correctly():
    assert strip(expr("1.0.xxx")) == A.Member(S0, A.FloatLit(S0, 1.0, "1.0"), "xxx")
    assert strip(expr("1.xx")) == A.Member(S0, N(1), "xx")
    assert strip(expr("1.0f.x")) == A.Member(S0, A.FloatLit(S0, 1.0, "1.0f", "f"), "x")
    assert strip(expr("1.xx.xxy")) == A.Member(S0, A.Member(S0, N(1), "xx"), "xxy")
    assert strip(expr("(0.5).rgb")) == A.Member(S0, A.FloatLit(S0, 0.5, "0.5"), "rgb")


def test_contextual_keywords_stay_usable_as_names():
    stmts = body("float3 point = 0; float sample = 1; float line = point.x + sample;")
    assert [s.vars[0].name for s in stmts] == ["point", "sample", "line"]


# ------------------------------------------------------------------- techniques and passes

def test_technique_pass_states_of_every_form():
    t = one("technique T1 < string Script = \"Pass=P0;\"; > {\n"
            " pass P0 < string Script = \"Draw=Geometry;\"; > {\n"
            "  VertexShader = compile vs_2_0 VS(1, true);\n"
            "  PixelShader = asm { ps_1_1 tex t0 mov r0, t0 };\n"
            "  Sampler[0] = (s1);\n"
            "  Texture[0] = <tex1>;\n"
            "  BlendEnable[0] = TRUE;\n"
            "  CullMode = None; ZEnable = true; ZFunc = LessEqual;\n"
            "  ColorWriteEnable = RED | GREEN; AlphaRef = 0x80; PointSize = 1.5;\n"
            "  FogColor = {1, 0, 0, 1};\n"
            " }\n"
            " pass { VertexShader = NULL; PixelShader = (psArray[0]); }\n"
            "}")
    assert (t.name, t.kind, t.annotations[0].value.value) == ("T1", "technique", "Pass=P0;")
    p0, p1 = t.passes
    assert p0.annotations[0].name == "Script" and p1.name is None
    s = p0.states
    assert strip(s[0].value) == A.CompileExpr(S0, "vs_2_0", "VS", (N(1), A.BoolLit(S0, True)))
    assert isinstance(s[1].value, A.AsmBlock) and s[1].value.text.strip().startswith("ps_1_1")
    assert (s[2].name, s[2].index, strip(s[2].value)) == ("Sampler", 0, I("s1"))
    assert (s[3].name, s[3].index, s[3].value.angle) == ("Texture", 0, True)
    assert (s[4].name, s[4].index, s[4].value.name) == ("BlendEnable", 0, "TRUE")
    assert [x.value.name for x in s[5:8:2]] == ["None", "LessEqual"]
    assert s[6].value.value is True
    assert strip(s[8].value) == A.Binary(S0, "|", I("RED"), I("GREEN"))
    assert s[9].value.value == 0x80 and s[10].value.value == 1.5
    assert isinstance(s[11].value, A.InitList)
    assert not any(x.call_form for x in s)
    assert strip(p1.states[0].value) == I("NULL")
    assert strip(p1.states[1].value) == A.Index(S0, I("psArray"), N(0))


def test_d3d10_call_form_states():
    t = one("technique11 T { pass P {\n"
            " SetVertexShader(CompileShader(vs_5_0, VS(1)));\n"
            " SetGeometryShader(NULL);\n"
            " SetPixelShader(CompileShader(ps_4_0, PS()));\n"
            " SetBlendState(AdditiveBlend, float4(0, 0, 0, 0), 0xFFFFFFFF);\n"
            " SetRasterizerState(rs);\n"
            "} }")
    assert t.kind == "technique11"
    vs, gs, ps, blend, rs = t.passes[0].states
    assert all(s.call_form for s in (vs, gs, ps, blend, rs))
    assert strip(vs.value) == A.CompileExpr(S0, "vs_5_0", "VS", (N(1),)) and vs.extra == ()
    assert strip(gs.value) == I("NULL")
    assert (ps.value.profile, ps.value.entry, ps.value.args) == ("ps_4_0", "PS", ())
    assert strip(blend.value) == I("AdditiveBlend")
    assert strip(blend.extra) == (A.Constructor(S0, T("float4"), (N(0),) * 4),
                                  A.IntLit(S0, 0xFFFFFFFF))
    assert rs.name == "SetRasterizerState"


def test_state_names_may_be_type_words_and_keywords_of_other_contexts():
    v = one("sampler s = sampler_state { texture = <t>; Texture = <t>; sampler = s2; "
            "MaxAnisotropy = 4; };")
    assert [x.name for x in v.init.states] == ["texture", "Texture", "sampler", "MaxAnisotropy"]
    t = one("technique T { pass P { PixelShader = compile ps_2_0 PS(); Texture[1] = <t>; "
            "VertexShader = vs; } }")
    assert [x.name for x in t.passes[0].states] == ["PixelShader", "Texture", "VertexShader"]


def test_unnamed_techniques_passes_and_fxgroups():
    t, g = ok("technique { pass {} }\n"
              "fxgroup G < string x = \"y\"; > { technique11 A { pass P {} } technique11 B {} }"
              ).items
    assert t.name is None and t.passes[0].name is None and t.passes[0].states == ()
    assert isinstance(g, A.FxGroup) and g.name == "G" and g.annotations[0].value.value == "y"
    assert [(x.name, x.kind, len(x.passes)) for x in g.techniques] == [
        ("A", "technique11", 1), ("B", "technique11", 0)]


def test_technique_followed_by_semicolon_and_technique10():
    a, b = ok("technique10 A { pass P { SetPixelShader(NULL); } };\ntechnique B {}").items
    assert (a.kind, b.kind) == ("technique10", "technique")


# ------------------------------------------------------------------ spans, pragmas, module

def test_spans_map_to_lines_and_columns():
    src = ("float a;\n"
           "  float4 PS(float2 uv : TEXCOORD0) : COLOR\n"
           "{\n"
           "    return tex2D(s, uv) * 2;\n"
           "}\n"
           "technique T {\n"
           "  pass P { ZEnable = true; }\n"
           "}\n")
    m = ok(src)
    a, ps, t = m.items
    assert line_col(m, a.span.start) == (1, 1) and src[a.name_span.start:a.name_span.end] == "a"
    assert line_col(m, ps.span.start) == (2, 3) and line_col(m, ps.name_span.start) == (2, 10)
    assert src[ps.name_span.start:ps.name_span.end] == "PS"
    uv = ps.params[0]
    assert line_col(m, uv.name_span.start) == (2, 20)
    ret = ps.body.stmts[0]
    assert line_col(m, ret.span.start) == (4, 5)
    mul = ret.value
    assert src[mul.span.start:mul.span.end] == "tex2D(s, uv) * 2"
    assert src[mul.left.span.start:mul.left.span.end] == "tex2D(s, uv)"
    state = t.passes[0].states[0]
    assert line_col(m, state.span.start) == (7, 12)
    assert src[state.span.start:state.span.end] == "ZEnable = true;"
    assert src[t.span.start:t.span.end].startswith("technique T {") and t.span.end == len(src) - 1


def test_binary_spans_include_parenthesised_operands():
    (stmt,) = body("x = (a + b) * (c);")
    src = "void f() {\nx = (a + b) * (c);\n}"
    mul = stmt.expr.value
    assert src[mul.span.start:mul.span.end] == "(a + b) * (c)"
    assert src[mul.left.span.start:mul.left.span.end] == "a + b"


def test_spans_of_every_node_lie_inside_their_parent():
    m = ok((FX / "constructs.fx").read_text())

    def check(node, outer):
        for child in A.children(node):
            sp = child.span
            assert outer.start <= sp.start <= sp.end <= outer.end, (child, outer)
            check(child, sp)

    for item in m.items:
        check(item, item.span)


def test_pragmas_are_carried_with_spans():
    text = "float a;\n"
    pp = Preprocessed(text, SourceMap.identity(text, "p.fx"),
                      pragmas=[("pack_matrix", "row_major", 0)], includes=["p.fx"])
    m = parse(pp, Diagnostics())
    assert m.pragmas == (("pack_matrix", "row_major", Span(0, 0)),)
    assert m.path == "p.fx"


def test_ast_holds_no_lark_objects_and_only_tuples():
    m = ok((FX / "constructs.fx").read_text() + (FX / "nvidia_style.fx").read_text())
    count = 0
    for node in A.walk(m):
        count += 1
        for f in dataclasses.fields(node):
            v = getattr(node, f.name)
            assert not isinstance(v, (lark.Tree, lark.Token, Token, list)), (node, f.name)
            if isinstance(v, tuple):
                assert not any(isinstance(x, (lark.Tree, lark.Token, Token, list)) for x in v)
            if isinstance(v, str):
                assert type(v) is str
    assert count > 500


def test_constructs_fixture_parses_cleanly():
    m = ok((FX / "constructs.fx").read_text())
    names = [getattr(i, "name", None) for i in m.items]
    for expected in ("a", "b", "PI", "RM", "tex", "arr", "color", "Pt", "pt1", "s1",
                     "AdditiveBlend", "f", "proto", "vs", "ps", "CS", "GS", "PS", "T1", "T11", "G"):
        assert expected in names


def test_prescan_finds_struct_and_typedef_names():
    names = prescan_type_names("struct A { float x; };\ntypedef float4 B;\n"
                               "typedef struct { float y; } C;\ntypedef float D[2];")
    assert {"A", "B", "C", "D"} <= names


def test_parser_is_reused_between_calls():
    from fxc.front.parse import get_parser
    assert get_parser() is get_parser()


def test_prescan_ignores_comments_and_strings():
    assert prescan_type_names('// struct foo\n/* typedef float bar; */\n'
                              'string s = "struct baz"; struct Real { float a; };') == {"Real"}
    # A variable named like a word in a comment still parses as a name.
    v = ok("// struct foo is not a type\nfloat foo = (foo) * 2;").items[0]
    assert strip(v.init) == A.Binary(S0, "*", I("foo"), N(2))


def test_greater_equal_and_shift_split_where_only_a_closing_angle_fits():
    v = one('float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; >= 0.8;')
    assert v.init.value == 0.8 and v.annotations[0].value.value == "scene"
    b = one("Buffer<vector<float, 4>> buf;")
    assert strip(b.type) == T("Buffer", T("float4"))
    assert strip(expr("a >> b >= c")) == A.Binary(S0, ">=", A.Binary(S0, ">>", I("a"), I("b")),
                                                  I("c"))


def test_lexer_agrees_with_the_grammar_terminals():
    """fxc.front.parse's lexer implements the grammar's FLOAT/INT/STRING/IDENT: same matches."""
    import re as _re

    from fxc.front.parse import _MASTER, get_parser
    parser = get_parser()
    samples = ["1.0.xxx", "1.xx", "1.h", ".5", "0x1Fu", "1e-3f", "2.", "017", "10u", "3.25L",
               '"a\\"b" x', "_m00_m11", "float4x4", "1.f", "1.5e+2f"]
    for text in samples:
        ours = _MASTER.match(text)
        theirs = None
        for name in ("FLOAT", "INT", "STRING", "IDENT"):   # the grammar's priority order
            m = _re.compile(parser.get_terminal(name).pattern.to_regexp()).match(text)
            if m:
                theirs = (name, m.group())
                break
        assert (ours.lastgroup, ours.group()) == theirs, text


def test_empty_and_comment_only_input():
    assert ok("").items == ()
    assert ok("// nothing\n/* here */\n").items == ()


def test_parse_is_thread_safe():
    from concurrent.futures import ThreadPoolExecutor
    srcs = [f"struct S{i} {{ float a; }};\nfloat4 f{i}() {{ return (S{i})0; }}" for i in range(8)]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(parse_src, srcs))
    for i, (m, d) in enumerate(results):
        assert not d.items and m.items[1].body.stmts[0].value.type.name == f"S{i}"


def test_stateblock_state_and_typedef_const():
    sb, td = ok("stateblock sb = stateblock_state { ZEnable = false; CullMode = CW; };\n"
                "typedef const float cf;").items
    assert sb.type.name == "stateblock" and sb.init.keyword == "stateblock_state"
    assert [(s.name, strip(s.value)) for s in sb.init.states] == [
        ("ZEnable", A.BoolLit(S0, False)), ("CullMode", I("CW"))]
    assert td.type.modifiers == ("const",)


def test_left_over_directives_are_skipped_in_unpreprocessed_text():
    m = ok('#include "x.fxh"\n  #pragma pack_matrix(row_major)\nfloat a;\n')
    assert [i.name for i in m.items] == ["a"]
    assert line_col(m, m.items[0].span.start) == (3, 1)


def test_asm_is_a_block_only_where_a_shader_value_can_start():
    t = one("technique T { pass P { PixelShader = asm { ps_2_0\n mov oC0, c0 }; } }")
    asm = t.passes[0].states[0].value
    assert isinstance(asm, A.AsmBlock) and asm.text.split() == ["ps_2_0", "mov", "oC0,", "c0"]
    assert [v.name for v in ok("float asm_x, xasm;").items] == ["asm_x", "xasm"]


def test_name_spans_of_variables_and_parameters():
    src = "float  alpha : A, beta = 2;\nvoid f(in float gamma) {}"
    a, b, f = ok(src).items
    assert [src[v.name_span.start:v.name_span.end] for v in (a, b)] == ["alpha", "beta"]
    assert src[a.span.start:a.span.end] == "float  alpha : A"
    assert src[b.span.start:b.span.end] == "float  alpha : A, beta = 2"
    g = f.params[0]
    assert src[g.name_span.start:g.name_span.end] == "gamma"
    assert src[g.span.start:g.span.end] == "in float gamma"
