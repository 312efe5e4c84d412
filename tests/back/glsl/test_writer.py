"""The GLSL writer: explicit conversions, literals, names, helpers emitted once and only when
used, dialect options. Every shader here is validated with glslangValidator."""
from __future__ import annotations

import subprocess

import pytest

from fxc import api
from fxc.sema import types as T
from fxc.diagnostics import Diagnostics
from fxc.back.glsl.writer import ESSL300, GLSL330, GLSL450, float_lit, options_for, safe_name
from fxc.back.glsl.program import lower_entry


def frag(src: str, profile: str = "ps_3_0", target: str = "glsl330") -> str:
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", profile, target, Diagnostics())
    code = prog.fragment.code
    opts = ["-V", "-o", "/dev/null"] if target == "glsl450" else []
    r = subprocess.run(["glslangValidator", *opts, "--stdin", "-S", "frag"], input=code,
                       text=True, capture_output=True)
    assert r.returncode == 0, r.stdout + code
    return code


def body(code: str) -> str:
    """The user function's text (between 'main_fx(' and the wrapper main)."""
    start = code.index(" main_fx(")
    return code[start:code.index("void main()")]


@pytest.mark.parametrize("hlsl,glsl", [
    ("float3 x = 0;", "vec3 x = vec3(0.0, 0.0, 0.0);"),
    ("float3 x = u;", "vec3 x = u.xyz;"),
    ("int i = u.x;", "int i = int(u.x);"),
    ("float f = 2;", "float f = 2.0;"),
    ("float2x2 m = u;", "mat2 m = mat2(u);"),
    ("float3x3 n = M;", "mat3 n = mat3(M);"),
    ("float4 s = (float4)u.x;", "vec4 s = vec4(u.x);"),
    ("bool b = u.x;", "bool b = bool(u.x);"),
    ("float3 w = 1.0.xxx;", "vec3 w = vec3(1.0);"),
    ("float4 r = M[3];", "vec4 r = M[3];"),
    ("float e = M._m32;", "float e = M[3][2];"),
    ("float3 v = u.bgr;", "vec3 v = u.zyx;"),
])
def test_implicit_conversions_are_explicit(hlsl, glsl):
    src = f"float4 u; float4x4 M;\nfloat4 main() : COLOR {{ {hlsl} return 0; }}"
    assert glsl in body(frag(src))


@pytest.mark.parametrize("expr,glsl", [
    ("u < v", "lessThan(u, v)"),
    ("u == 1", "equal(u, vec4(1.0, 1.0, 1.0, 1.0))"),
    ("!u", "not(notEqual(u, vec4(0)))"),
    ("u.x < v.x", "(u.x < v.x)"),
    ("(u > 0) && (v > 0)", "fxc_and("),
])
def test_vector_comparisons_and_logic(expr, glsl):
    src = f"float4 u, v;\nfloat4 main() : COLOR {{ bool4 b = {expr}; return b; }}"
    assert glsl in body(frag(src))


def test_matrix_operations_follow_program_convention():
    src = """float4x4 M; float4x4 N; float4 u;
    float4 main() : COLOR { float4 a = mul(u, M); float4 b = mul(M, u); float4x4 c = mul(M, N);
        float4x4 d = M * N; float k = dot(u, u); return a + b + c[0] + d[0] + k; }"""
    b = body(frag(src))
    assert "vec4 a = (M * u);" in b and "vec4 b = (u * M);" in b
    assert "mat4 c = (N * M);" in b and "mat4 d = matrixCompMult(M, N);" in b


def test_helpers_are_emitted_once_and_only_when_used():
    src = """float4 u;
    float4 main() : COLOR { return fmod(u, 2) + fmod(u, 3) + fmod(u.x, 2); }"""
    code = frag(src)
    assert code.count("vec4 fxc_fmod(vec4 x, vec4 y)") == 1
    assert code.count("float fxc_fmod(float x, float y)") == 1
    plain = frag("float4 u; float4 main() : COLOR { return u; }")
    assert "fxc_" not in plain.replace("fxc_ret", "").replace("fxc: ", "").replace("fxc_p", "")


def test_float_and_int_literals():
    assert float_lit(0.1) == "0.1" and float_lit(3) == "3.0" and float_lit(1e-7) == "1.0e-07"
    assert float_lit(float("inf")) == "uintBitsToFloat(0x7F800000u)"
    code = frag("float4 main() : COLOR { int i = 3; uint j = 4u; return float4(i, j, 1e20, -0.5); }",
                profile="ps_4_0")
    assert "int i = 3;" in code and "uint j = 4u;" in code and "1.0e+20" in code


def test_remembered_literals_and_names_are_the_ones_computed():
    # float_lit and safe_name remember their answers (fxc.back.glsl.names, bounded): the
    # signed zeros (equal as keys) and NaN (never equal) are not remembered
    from fxc.back.glsl import names
    for v in (0.0, -0.0, 0.0, float("nan"), -0.0):
        assert float_lit(v) == names._float_lit(v)
    assert float_lit(-0.0) == "-0.0" and float_lit(0.0) == "0.0"
    values = [0.1, 2.5, 1e-7, 3.0, -4.25, 0.1, 1e30, 2.5]
    assert [float_lit(v) for v in values] == [names._float_lit(v) for v in values]
    words = ["input", "a__b", "x", "gl_y", "input", "z", "a__b"]
    assert [safe_name(w) for w in words] == [safe_name.__wrapped__(w) for w in words]
    for memo in (names._float_lit_memo, safe_name):
        assert memo.cache_info().maxsize == names.MEMO_MAX


@pytest.mark.parametrize("name,want", [("input", "input_fx"), ("color", "color"),
                                       ("gl_Pos", "fxgl_Pos"), ("a__b", "a_xb_fx"),
                                       ("v_TEXCOORD0", "v_TEXCOORD0_fx"), ("sample", "sample_fx"),
                                       ("fxc_x", "fxc_x_fx")])
def test_safe_name(name, want):
    assert safe_name(name) == want


def test_glsl_names_of_types():
    assert T.glsl_name(T.mat("float", 4, 3)) == "mat4x3"
    assert T.glsl_name(T.mat("float", 3, 3)) == "mat3"
    assert T.glsl_name(T.vec("int", 2)) == "ivec2"
    assert T.glsl_name(T.vec("half", 4)) == "vec4"
    assert T.glsl_name(T.vec("bool", 3)) == "bvec3"
    assert T.glsl_name(T.vec("float", 1)) == "float"


def test_options_per_target():
    assert options_for("glsl330") is GLSL330 and options_for("essl300") is ESSL300
    assert options_for("spirv") == GLSL450 and GLSL450.separate_samplers
    assert ESSL300.header.startswith("#version 300 es\nprecision highp float;")


def test_glsl450_uses_uniform_block_and_separate_samplers():
    src = """float4 k; sampler2D s;
    float4 blur(sampler2D t, float2 uv) { return tex2D(t, uv); }
    float4 main(float2 uv : TEXCOORD0) : COLOR { return blur(s, uv) * k; }"""
    code = frag(src, target="glsl450")
    assert "layout(std140, binding = 0) uniform fxc_Globals" in code
    assert "uniform texture2D s_t;" in code and "uniform sampler s_s;" in code
    assert "blur(s_t, s_s, " in code and "texture(sampler2D(t_t, t_s), uv)" in code
    assert "layout(location = 0) in vec4 v_TEXCOORD0;" in code


def test_a_lone_pixel_shaders_struct_uniform_is_declared_in_the_default_vertex_shader():
    """GLSL 450 puts a program's uniforms in one block both stages declare alike, so the
    default vertex shader of a lone pixel shader declares a struct uniform's member too: it
    named struct L without defining it, and glslang refused the pass for glsl450 and spirv
    (E0703), so for wgsl and msl as well. The pair, each stage validated by glslangValidator,
    declares the same struct and the same block."""
    src = """struct Inner { float2 a; }; struct L { float3 p; float r; Inner i[2]; };
    L light; float4 k;
    float4 main() : COLOR { return float4(light.p + light.i[1].a.x, light.r) * k; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl450", Diagnostics())
    heads = []
    for stage, code in (("vert", prog.vertex.code), ("frag", prog.fragment.code)):
        r = subprocess.run(["glslangValidator", "-V", "-o", "/dev/null", "--stdin", "-S", stage],
                           input=code, text=True, capture_output=True)
        assert r.returncode == 0, r.stdout + code
        start = code.index("struct Inner")
        end = code.index("};", code.index("uniform fxc_Globals")) + 2
        heads.append(" ".join(code[start:end].split()))
    assert heads[0] == heads[1]
    assert heads[0].startswith("struct Inner { vec2 a; }; struct L { vec3 p; float r; "
                               "Inner i[2]; };")
    assert heads[0].endswith("{ L light; vec4 k; vec4 fxc_PixelAdjust; };")
    assert "// fxc: default vertex shader" in prog.vertex.code


def test_essl300_has_no_uniform_initialisers():
    code = frag("float4 k = {1, 2, 3, 4}; float4 main() : COLOR { return k; }", target="essl300")
    assert "uniform vec4 k;" in code


def test_integer_remainder_and_division():
    code = frag("int4 a; float4 main() : COLOR { return a % 3 + a / 2; }", profile="ps_4_0")
    b = body(code)
    assert "fxc_imod(a, ivec4(3, 3, 3, 3))" in b and "fxc_idiv(a, ivec4(2, 2, 2, 2))" in b


def test_switch_for_and_statements_validate():
    src = """int n;
    float4 main() : COLOR { float4 c = 0;
      for (int i = 0, j = 1; i < 4; ++i, j += 2) { if (i == n) continue; c.x += j; }
      switch (n) { case 0: c.y = 1; break; default: c.z = 2; }
      [loop] while (c.x < 10) c.x += 1;
      return c; }"""
    b = body(frag(src))
    assert "int i = 0;" in b and "int j = 1;" in b and "switch (n)" in b


def test_texture_forms_validate():
    src = """sampler1D s1; sampler3D s3; samplerCUBE sc; sampler2D s2;
    float4 main(float4 t : TEXCOORD0) : COLOR {
        return tex1D(s1, t.x) + tex3D(s3, t.xyz) + texCUBE(sc, t.xyz) + texCUBElod(sc, t)
             + tex2Dlod(s2, t) + tex2Dbias(s2, t) + tex2Dproj(s2, t) + tex2Dgrad(s2, t.xy, t.zw, t.wz)
             + tex3Dlod(s3, t) + tex1Dproj(s1, t) + tex2D(s2, t.xy, t.zw, t.wz); }"""
    code = frag(src)
    for want in ("uniform sampler1D s1;", "uniform sampler3D s3;", "uniform samplerCube sc;",
                 "textureLod(s2, (t).xy, (t).w)", "texture(s2, (t).xy, (t).w)",
                 "textureProj(s2, t)", "textureGrad(s2, t.xy, t.zw, t.wz)"):
        assert want in code


def test_sm4_texture_methods_validate():
    src = """Texture2D<float4> t; Texture2D<float> d; TextureCube c; Texture3D v;
    SamplerState ss; SamplerComparisonState cmp;
    float4 main(float4 p : SV_Position, float2 uv : TEXCOORD0) : SV_Target {
        float w, h, levels; t.GetDimensions(0, w, h, levels);
        return t.Sample(ss, uv) + t.SampleLevel(ss, uv, 1) + t.SampleBias(ss, uv, 0.5)
             + t.SampleGrad(ss, uv, ddx(uv), ddy(uv)) + t.Sample(ss, uv, int2(1, 0))
             + d.SampleCmp(cmp, uv, 0.5) + d.SampleCmpLevelZero(cmp, uv, 0.5)
             + c.Sample(ss, p.xyz) + v.SampleLevel(ss, p.xyz, 0) + t.Load(int3(p.xy, 0)) + d.Load(int3(0, 0, 0)) + w; }"""
    code = frag(src, profile="ps_4_0")
    for want in ("uniform sampler2D t_ss;", "uniform sampler2DShadow d_cmp;", "uniform samplerCube c_ss;",
                 "uniform sampler3D v_ss_fx;", "textureOffset(t_ss, uv, ivec2(1, 0))",
                 "texture(d_cmp, vec3(uv, 0.5))", "textureLod(d_cmp, vec3(uv, 0.5), 0.0)",
                 "texelFetch(t, (ivec3(p.xy, 0)).xy, (ivec3(p.xy, 0)).z)"):
        assert want in code, want


def test_get_dimensions_levels_uses_texture_query_levels():
    src = """Texture2D t; float4 main() : SV_Target { uint w, h, n; t.GetDimensions(0, w, h, n); return float4(w, h, n, 0); }"""
    code = frag(src, profile="ps_4_0")
    assert code.splitlines()[1] == "#extension GL_ARB_texture_query_levels : enable"
    assert "n = uint(fxc_levels(t));" in code and "return textureQueryLevels(s);" in code


@pytest.mark.parametrize("profile,glsl", [
    # SM 2/3 folds integers as floats (StageIR.folded); a value the ordinary fold agrees with
    # keeps the ordinary text (the int literal a float constructor converts) ...
    ("ps_3_0", "vec4(u.xyz, 1)"),
    ("ps_4_0", "vec4(u.xyz, 1)"),
])
def test_a_folded_integer_the_checker_agrees_with_is_written_as_before(profile, glsl):
    src = "float4 u;\nfloat4 main() : COLOR { float4 r = float4(u.xyz, 1); return r; }"
    assert glsl in body(frag(src, profile))


@pytest.mark.parametrize("profile,value", [
    # ... and a value only the SM 2/3 rule gives is written as a float literal where a float
    # uses it: 3000000000u kept as 3e9 (no int register to wrap into), -INT_MIN as +2^31;
    # SM 4 keeps the 32-bit integer (int(3000000000u) = -1294967296, -INT_MIN = INT_MIN).
    ("ps_3_0", ("vec4(u.xy, 3.0e+09, 2.1474836e+09)",)),
    ("ps_4_0", ("int x = -1294967296;", "vec4(u.xy, x, -m)")),
])
def test_a_folded_integer_beyond_int_is_a_float_literal_at_sm3(profile, value):
    src = ("float4 u;\nfloat4 main() : COLOR { int x = 3000000000u; int m = -2147483648;\n"
           "  float4 r = float4(u.xy, x, -m); return r; }")
    code = body(frag(src, profile))
    assert all(v in code for v in value), code
