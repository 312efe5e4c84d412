"""Diagnostics about a stage's semantics: where they point (the semantic as written, not the
function) and W0508, a pixel input the pass's own vertex shader does not write."""
from __future__ import annotations

import pytest

from runcli import fxc


def check(tmp_path, src: str, *args: str) -> tuple[int, str]:
    f = tmp_path / "t.fx"
    f.write_text(src)
    rc, out, err = fxc("check", f, *args)
    return rc, (out + err).replace(str(tmp_path) + "/", "")


def one_function(tmp_path, src: str, profile: str) -> tuple[int, str]:
    f = tmp_path / "t.fx"
    f.write_text(src)
    rc, out, err = fxc("compile", f, "-E", "main", "-T", profile, "-o", tmp_path / "o.glsl")
    return rc, (out + err).replace(str(tmp_path) + "/", "")


# --- where a semantic error points ----------------------------------------------------------

@pytest.mark.parametrize("src,where,caret", [
    # a return semantic, a struct member's, an out parameter's
    ("float4 main(float4 c : COLOR0) : COLR0 { return c; }", "t.fx:1:34:", "^^^^^"),
    ("struct O { float4 c : COLOR0; float4 d : BLAH; };\n"
     "O main(float4 x : TEXCOORD0) { O o; o.c = x; o.d = x; return o; }", "t.fx:1:42:", "^^^^"),
    ("float4 main(float4 x : TEXCOORD0, out float4 d : FOO1) : COLOR { d = x; return x; }",
     "t.fx:1:50:", "^^^^"),
])
def test_a_bad_output_semantic_is_reported_at_the_semantic(tmp_path, src, where, caret):
    rc, text = one_function(tmp_path, src, "ps_3_0")
    assert rc != 0
    line = next(ln for ln in text.splitlines() if "error[E0504]" in ln)
    assert line.startswith(where), text
    assert caret in text and "^" * (len(caret) + 1) not in text


def test_a_profile_error_about_an_input_semantic_is_at_the_semantic(tmp_path):
    rc, text = one_function(tmp_path, "float4 main(float2 p : VPOS) : COLOR { return p.xyxy; }",
                            "ps_2_0")
    assert rc != 0
    assert "t.fx:1:24: error[E0506]: input semantic VPOS (needs ps_3_0)" in text, text


# --- what a profile has ---------------------------------------------------------------------

@pytest.mark.parametrize("profile", ["ps_2_0", "ps_3_0"])
def test_a_colour_output_past_oc3_is_refused_below_shader_model_4(tmp_path, profile):
    """D3D9 pixel shaders have four colour output registers, oC0-oC3."""
    rc, text = one_function(tmp_path, "float4 main(float4 c : COLOR0) : COLOR4 { return c; }",
                            profile)
    assert rc != 0
    assert f"t.fx:1:34: error[E0504]: invalid {profile} output semantic 'COLOR4': a shader " \
        "model 2 or 3 pixel shader has COLOR0-COLOR3 (oC0-oC3)" in text, text


@pytest.mark.parametrize("src,profile", [
    ("struct O { float4 a : COLOR0; float4 b : COLOR3; };\n"
     "O main(float4 c : COLOR0) { O o; o.a = c; o.b = c; return o; }", "ps_3_0"),
    ("float4 main(float4 c : COLOR0) : SV_Target4 { return c; }", "ps_4_0"),
])
def test_colour_outputs_the_profile_has_compile(tmp_path, src, profile):
    rc, text = one_function(tmp_path, src, profile)
    assert rc == 0, text


# --- W0508 ------------------------------------------------------------------------------------

EFFECT = """
struct VO { float4 pos : POSITION; float2 uv : %s; };
VO VS(float4 p : POSITION, float2 uv : TEXCOORD0) { VO o; o.pos = p; o.uv = uv; return o; }
float4 PS(float2 uv : %s) : COLOR0 { return uv.xyxy; }
technique T { pass P {
    %s
    PixelShader = compile ps_2_0 PS();
} }
"""
VS = "VertexShader = compile vs_2_0 VS();"


def test_a_pixel_input_no_vertex_output_writes_is_w0508_at_its_semantic(tmp_path):
    rc, text = check(tmp_path, EFFECT % ("TEXCORD0", "TEXCOORD0", VS))
    assert rc == 0, text
    assert ("t.fx:4:23: warning[W0508]: pass T/P: no vertex shader output of the pass writes "
            "TEXCOORD0, which pixel shader 'PS' declares: fxc feeds it (0, 0, 0, 1), as D3D9 "
            "does for a texture coordinate "
            "(vertex shader 'VS' writes POSITION0, TEXCORD0)") in text, text
    assert " 4 | float4 PS(float2 uv : TEXCOORD0)" in text
    rc, text = check(tmp_path, EFFECT % ("TEXCORD0", "TEXCOORD0", VS), "-W")
    assert rc != 0 and "W0508" in text


def test_a_pixel_input_at_an_index_nothing_writes_is_w0508(tmp_path):
    rc, text = check(tmp_path, EFFECT % ("TEXCOORD0", "TEXCOORD3", VS))
    assert "warning[W0508]: pass T/P: no vertex shader output of the pass writes TEXCOORD3" \
        in text, text


@pytest.mark.parametrize("vs", ["", "VertexShader = NULL;"])
def test_no_w0508_where_the_default_vertex_stage_feeds_the_pixel_shader(tmp_path, vs):
    """Without a vertex shader of the pass the generated one writes every TEXCOORDn read."""
    rc, text = check(tmp_path, EFFECT % ("TEXCORD0", "TEXCOORD3", vs))
    assert rc == 0 and "W0508" not in text, text


def test_no_w0508_where_the_semantics_match(tmp_path):
    rc, text = check(tmp_path, EFFECT % ("TEXCOORD0", "texcoord", VS), "-W")
    assert rc == 0 and "0 warnings" in text, text


def test_a_system_value_input_is_no_vertex_outputs_business(tmp_path):
    """SV_PrimitiveID, SV_Coverage (SM4+) come from the pipeline, not from a vertex shader
    output: W0508 named them ("no vertex shader output writes SV_PRIMITIVEID0 ... as in
    D3D9"). A COLOR input nothing writes is still W0508, without D3D9's texture-coordinate
    default (D3D9 leaves a colour undefined)."""
    src = """float4 VS(float4 p : POSITION) : SV_Position { return p; }
float4 PS(float4 p : SV_Position, uint id : SV_PrimitiveID, float4 c : COLOR1) : SV_Target
{ return c + id; }
technique10 T { pass P { SetVertexShader(CompileShader(vs_4_0, VS()));
                         SetPixelShader(CompileShader(ps_4_0, PS())); } }
"""
    rc, text = check(tmp_path, src)
    assert text.count("warning[W0508]") == 1 and "writes SV_PRIMITIVEID" not in text, text
    assert "writes COLOR1, which pixel shader 'PS' declares: fxc feeds it (0, 0, 0, 1) " \
        "(vertex shader 'VS'" in text, text
