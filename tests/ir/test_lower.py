"""Lowering: dead-code elimination, compile-argument binding, the stage interface (semantics,
varyings, built-ins), D3D constant registers, samplers/units, and ``lower_entry``. Every GLSL
program produced here is validated by glslangValidator."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.back.glsl.program import lower_entry, lower_pass
from fxc.ir.registers import allocate_registers
from fxc.sema.semantics import canonical_semantic

from execgl import context, glslang_ok


def compile_pass(src: str, tech: str, pass_name: str = "P", target: str = "glsl330"):
    comp = api.front_end(src, path="t.fx")
    return lower_pass(comp, tech, pass_name, target, Diagnostics(source_map=comp.diagnostics.source_map))


def assert_valid(prog) -> None:
    for st, stage in ((prog.vertex, "vert"), (prog.fragment, "frag")):
        if st is not None:
            ok, log = glslang_ok(st.code, stage)
            assert ok, log + st.code


def twenty_techniques() -> str:
    parts = ["float4x4 WVP;", "float unusedGlobal;", "float helperUnused(float x) { return x * unusedGlobal; }"]
    for i in range(20):
        parts.append(f"float4 Tint{i}; float Scale{i};")
        parts.append(f"float4 helper{i}(float4 c) {{ return c * Tint{i}; }}")
        parts.append(f"float4 deadHelper{i}(float4 c) {{ return c + Scale{i}; }}")
        parts.append(f"float4 VS{i}(float4 p : POSITION) : POSITION {{ return mul(p, WVP) * Scale{i}; }}")
        parts.append(f"float4 PS{i}() : COLOR {{ return helper{i}(float4(1, 1, 1, 1)); }}")
        parts.append(f"technique T{i} {{ pass P {{ VertexShader = compile vs_2_0 VS{i}(); "
                     f"PixelShader = compile ps_2_0 PS{i}(); }} }}")
    return "\n".join(parts)


def test_dead_code_elimination_over_twenty_techniques():
    src = twenty_techniques()
    prog = compile_pass(src, "T7")
    assert prog.functions == ["VS7", "helper7", "PS7"]
    assert sorted(u.parameter for u in prog.uniforms) == ["Scale7", "Tint7", "WVP"]
    code = prog.vertex.code + prog.fragment.code
    for i in range(20):
        assert f"deadHelper{i}" not in code
        if i != 7:
            assert f"Tint{i}" not in code and f"helper{i}(" not in code and f"VS{i}" not in code
    assert "unusedGlobal" not in code and "helperUnused" not in code
    assert "Tint7" not in prog.vertex.code and "WVP" not in prog.fragment.code
    assert_valid(prog)


def test_compile_arguments_become_constants_and_unbound_uniform_parameters_uniforms():
    src = """float4 VS(float4 p : POSITION, uniform float k) : POSITION { return p * k; }
    float4 PS(uniform float3 tint, uniform float gain) : COLOR { return float4(tint * gain, 1); }
    technique T { pass P { VertexShader = compile vs_2_0 VS(2.5); PixelShader = compile ps_2_0 PS(float3(1, 0.5, 0)); } }"""
    prog = compile_pass(src, "T")
    assert "VS(fxc_p0, 2.5)" in prog.vertex.code
    assert "PS(vec3(1.0, 0.5, 0.0), gain)" in prog.fragment.code
    assert [u.parameter for u in prog.uniforms] == ["gain"]
    assert_valid(prog)


def test_too_many_compile_arguments_is_an_error():
    src = """float4 VS(float4 p : POSITION) : POSITION { return p; }
    technique T { pass P { VertexShader = compile vs_2_0 VS(1); } }"""
    with pytest.raises(FxcError) as e:
        compile_pass(src, "T")
    assert [d.code for d in e.value.diagnostics.errors] == ["E0424"]     # found by the checker


INTERFACE_FX = """
struct VIn { float4 pos : POSITION; float3 n : NORMAL; float2 uv : TEXCOORD0; float4 col : COLOR0; };
struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; float3 n : TEXCOORD1; float4 col : COLOR0; };
VOut VS(VIn i) { VOut o; o.pos = i.pos; o.uv = i.uv; o.n = i.n; o.col = i.col; return o; }
struct POut { float4 c0 : COLOR0; float4 c1 : COLOR1; float d : DEPTH; };
POut PS(float2 n : TEXCOORD1, float4 col : COLOR0, float4 extra : TEXCOORD5, float face : VFACE, float2 vpos : VPOS) {
    POut o; o.c0 = float4(n, 0, 1) + col + extra; o.c1 = face; o.d = vpos.x; return o; }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""


def test_interface_attributes_varyings_outputs_and_builtins():
    prog = compile_pass(INTERFACE_FX, "T")
    assert [(a.name, a.semantic, a.type, a.location) for a in prog.attributes] == [
        ("a_POSITION0", "POSITION0", "float4", 0), ("a_NORMAL0", "NORMAL0", "float3", 1),
        ("a_TEXCOORD0", "TEXCOORD0", "float2", 2), ("a_COLOR0", "COLOR0", "float4", 3)]
    assert [(o.name, o.semantic, o.location) for o in prog.outputs] == [
        ("o_COLOR0", "COLOR0", 0), ("o_COLOR1", "COLOR1", 1), ("gl_FragDepth", "DEPTH0", 0)]
    v, f = prog.vertex.code, prog.fragment.code
    assert "out vec4 v_TEXCOORD1;" in v and "in vec4 v_TEXCOORD1;" in f
    assert "v_TEXCOORD1 = vec4(fxc_ret.n, 1.0);" in v
    assert "fxc_p0 = v_TEXCOORD1.xy;" in f
    assert "gl_Position = fxc_d3d_position(fxc_ret.pos);" in v
    assert "v_TEXCOORD5" not in f and "vec4(0.0, 0.0, 0.0, 1.0)" in f     # not written by VS
    assert "(gl_FrontFacing ? 1.0 : -1.0)" in f
    # VPOS: rows from the image's top whatever the target's row order (fxc_PixelAdjust.w).
    assert "(vec2(gl_FragCoord.x, (fxc_PixelAdjust.w != 0.0 ? fxc_PixelAdjust.w - " \
        "gl_FragCoord.y : gl_FragCoord.y)) - 0.5)" in f
    assert "gl_FragDepth = fxc_ret.d;" in f
    assert_valid(prog)
    context().program(vertex_shader=v, fragment_shader=f).release()    # the stages link


def test_vertex_shader_without_position_is_an_error():
    src = """float4 VS(float4 p : POSITION) : TEXCOORD0 { return p; }
    technique T { pass P { VertexShader = compile vs_2_0 VS(); } }"""
    with pytest.raises(FxcError) as e:
        compile_pass(src, "T")
    assert e.value.diagnostics.errors[0].code == "E0504"


@pytest.mark.parametrize("sem,want", [("TEXCOORD", "TEXCOORD0"), ("texcoord3", "TEXCOORD3"),
                                      ("SV_Target1", "COLOR1"), ("SV_Position", "POSITION0"),
                                      ("Color", "COLOR0"), ("SV_Depth", "DEPTH0")])
def test_canonical_semantics(sem, want):
    assert canonical_semantic(sem) == want


REG_FX = """
float4 A; float4x4 Unused; float4x3 C; row_major float4x3 D; float E; float4 F[3]; bool Flag;
int N; float3x4 G;
float4 PS() : COLOR { float4 r = A + float4(mul(float4(1,1,1,1), C), 0) + float4(mul(float4(1,1,1,1), D), 0)
    + E + F[2] + N + float4(mul(float3(1,1,1), G)); if (Flag) r = 0; return r; }
"""


def test_sm3_constant_registers_by_size_then_declaration_order_and_majority():
    # d3dcompiler (SM1-3) places the uniforms taking more registers first, declaration order
    # among equals: D (row_major 4x3: 4 rows) and G (3x4: 4 columns), then C (4x3: 3 columns)
    # and F (F[2] read: 3 elements), then the one-register A, E, N. Flag steers a branch only:
    # a b# register.
    comp = api.front_end(REG_FX, path="t.fx")
    prog = lower_entry(comp, "PS", "ps_3_0", "glsl330", Diagnostics())
    regs = {u.parameter: (u.register_set, u.registers) for u in prog.uniforms}
    assert regs == {"D": ("c", (0, 4)), "G": ("c", (4, 4)), "C": ("c", (8, 3)),
                    "F": ("c", (11, 3)), "A": ("c", (14, 1)), "E": ("c", (15, 1)),
                    "N": ("c", (16, 1)), "Flag": ("b", (0, 1))}
    assert "Unused" not in regs
    assert {u.parameter: u.offset for u in prog.uniforms}["F"] == 44
    assert_valid(prog)


def test_sm3_bool_read_as_a_value_takes_a_float_register():
    src = """float2 v; bool Flag; bool Steer;
    float4 main() : COLOR { float4 r = float4(v, (float)Flag, 1); if (Steer) r = 0; return r; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    regs = {u.parameter: (u.register_set, u.registers) for u in prog.uniforms}
    assert regs == {"v": ("c", (0, 1)), "Flag": ("c", (1, 1)), "Steer": ("b", (0, 1))}


def test_sm4_named_cbuffer_keeps_unread_members():
    # a named cbuffer's layout is its declaration; only $Globals drops what no shader reads
    src = """cbuffer B { float2 skipped; float4 read; };
    float4 main() : SV_Target { return read; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", Diagnostics())
    assert {u.parameter: u.offset for u in prog.uniforms} == {"read": 4}


def test_sm4_cbuffer_packing_offsets():
    src = """float a; float3 b; float2 c; float4x4 m; float d[2];
    float4 main() : SV_Target { return a + float4(b, 1) + c.x + m[0] + d[1]; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", Diagnostics())
    assert {u.parameter: u.offset for u in prog.uniforms} == {"a": 0, "b": 1, "c": 4, "m": 8, "d": 24}


def test_samplers_units_texture_binding_and_kind_from_use():
    src = """texture T0; texture T1;
    sampler S0 = sampler_state { Texture = <T0>; };
    sampler S1 = sampler_state { Texture = (T1); };
    sampler SUnused = sampler_state { Texture = <T0>; };
    float4 PS(float3 d : TEXCOORD0) : COLOR { return texCUBE(S1, d) + tex2D(S0, d.xy); }
    float4 VS(float4 p : POSITION) : POSITION { return p; }
    technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }"""
    prog = compile_pass(src, "T")
    assert [(s.name, s.sampler, s.texture, s.kind, s.unit) for s in prog.samplers] == [
        ("S0", "S0", "T0", "2D", 0), ("S1", "S1", "T1", "CUBE", 1)]
    assert "uniform samplerCube S1;" in prog.fragment.code
    assert "SUnused" not in prog.fragment.code
    assert_valid(prog)


def test_lower_entry_adds_default_vertex_shader_with_texcoords():
    comp = api.front_end("float4 main(float2 uv : TEXCOORD0) : COLOR { return float4(uv, 0, 1); }",
                         path="t.fx")
    prog = lower_entry(comp, "main", "ps_2_0", "glsl330", Diagnostics())
    assert prog.half_pixel and prog.attributes[0].name == "a_POSITION0"
    assert "v_TEXCOORD0 = vec4((a_POSITION0.x + 1.0) * 0.5" in prog.vertex.code
    assert_valid(prog)


def test_reserved_glsl_names_are_renamed():
    src = """struct output { float4 input : COLOR0; };
    float4 mix(float4 sample) { return sample; }
    output main(float4 filter : TEXCOORD0) { float active = 1; float common = 2; float partition = 3;
        float smooth = 4; float gl_Thing = 5; float a__b = 6; output o; o.input = mix(filter) * active
        * common * partition * smooth * gl_Thing * a__b; return o; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    code = prog.fragment.code
    for name in ("input_fx", "output_fx", "mix_fx", "sample_fx", "filter_fx", "active_fx",
                 "common_fx", "partition_fx", "smooth_fx", "fxgl_Thing", "a_xb_fx"):
        assert name in code
    assert_valid(prog)


def test_line_map_points_back_to_fx_lines():
    src = "float4 k;\n\nfloat4 main() : COLOR\n{\n    return k * 2;\n}\n"
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    lines = prog.fragment.code.splitlines()
    (ret_line,) = [i + 1 for i, l in enumerate(lines) if "return (k * 2.0)" in l]
    assert prog.fragment.line_map[ret_line] == ("t.fx", 5)


def test_api_load_and_effect_compile():
    effect = api.load(twenty_techniques(), path="t.fx")
    prog = effect.compile("T3", "P")
    assert prog.functions == ["VS3", "helper3", "PS3"]
    assert effect.compile("T3", "P") is prog          # cached


@pytest.mark.parametrize("target,opts", [("glsl450", ["-V"]), ("essl300", [])])
def test_other_glsl_dialects_validate(target, opts):
    import subprocess
    for src_name in ("INTERFACE_FX",):
        prog = compile_pass(globals()[src_name], "T", target=target)
        for st, stage in ((prog.vertex, "vert"), (prog.fragment, "frag")):
            out = ["-o", "/dev/null"] if opts else []
            r = subprocess.run(["glslangValidator", *opts, "--stdin", "-S", stage, *out],
                               input=st.code, text=True, capture_output=True)
            assert r.returncode == 0, r.stdout + st.code


def test_register_allocation_unit():
    from fxc.sema.check import VarSym
    from fxc.sema import types as T
    syms = [VarSym("m", T.mat("float", 4, 4), "global"),
            VarSym("r", T.mat("float", 3, 4), "global", row_major=True),
            VarSym("s", T.StructType("S", (T.StructField("a", T.vec("float", 2)),
                                           T.StructField("b", T.mat("float", 2, 2)))), "global")]
    regs = allocate_registers(syms, "vs_3_0")
    assert [regs[id(s)][1:3] for s in syms] == [(0, 4), (4, 3), (7, 3)]


def test_explicit_register_is_honoured_and_others_fill_around_it():
    src = """float4 a; float4 b : register(c1); float4x4 m;
    float4 main() : COLOR { return a + b + m[0]; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    assert {u.parameter: u.registers for u in prog.uniforms} == {"a": (0, 1), "b": (1, 1), "m": (2, 4)}


def test_unnamed_technique_and_pass_names():
    src = """float4 VS(float4 p : POSITION) : POSITION { return p; }
    float4 PS() : COLOR { return 1; }
    technique { pass { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }"""
    prog = compile_pass(src, "technique0", "p0")
    assert prog.functions == ["VS", "PS"]


def test_pass_without_vertex_shader_gets_a_pass_through_one():
    src = """sampler2D s; float4 PS(float2 uv : TEXCOORD0, float4 c : COLOR0) : COLOR { return tex2D(s, uv) * c; }
    technique T { pass P { VertexShader = NULL; PixelShader = compile ps_2_0 PS(); } }"""
    prog = compile_pass(src, "T")
    assert [(a.name, a.location) for a in prog.attributes] == [
        ("a_POSITION0", 0), ("a_TEXCOORD0", 1), ("a_COLOR0", 2)]
    assert "v_TEXCOORD0 = a_TEXCOORD0;" in prog.vertex.code
    assert_valid(prog)
    context().program(vertex_shader=prog.vertex.code, fragment_shader=prog.fragment.code).release()


@pytest.mark.parametrize("entry_only", [False, True])
def test_glsl450_stages_share_one_uniform_block_and_link(entry_only):
    import subprocess, tempfile, os
    if entry_only:
        comp = api.front_end("float4 k; float4 main(float2 uv : TEXCOORD0) : COLOR { return k * uv.x; }",
                             path="t.fx")
        prog = lower_entry(comp, "main", "ps_3_0", "glsl450", Diagnostics())
    else:
        prog = compile_pass(INTERFACE_FX.replace("o.c0 = float4(n, 0, 1)", "o.c0 = K + float4(n, 0, 1)")
                            .replace("struct VIn", "float4 K; float4 J;\nstruct VIn")
                            .replace("o.pos = i.pos;", "o.pos = i.pos * J;"), "T", target="glsl450")
    with tempfile.TemporaryDirectory() as d:
        paths = []
        for st, ext in ((prog.vertex, "vert"), (prog.fragment, "frag")):
            p = os.path.join(d, f"s.{ext}")
            with open(p, "w") as f:
                f.write(st.code)
            paths.append(p)
        r = subprocess.run(["glslangValidator", "-V", "-l", *paths, "-o", os.path.join(d, "x.spv")],
                           capture_output=True, text=True)
    assert r.returncode == 0, r.stdout


def test_interpolation_modifiers_follow_the_pixel_shader():
    src = """struct V { float4 p : POSITION; float4 a : TEXCOORD0; float4 b : TEXCOORD1; };
    V VS(float4 p : POSITION) { V o; o.p = p; o.a = p; o.b = p; return o; }
    struct P { nointerpolation float4 a : TEXCOORD0; noperspective float4 b : TEXCOORD1; };
    float4 PS(P i) : COLOR { return i.a + i.b; }
    technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }"""
    prog = compile_pass(src, "T")
    for code, d in ((prog.vertex.code, "out"), (prog.fragment.code, "in")):
        assert f"flat {d} vec4 v_TEXCOORD0;" in code and f"noperspective {d} vec4 v_TEXCOORD1;" in code
    assert_valid(prog)
    context().program(vertex_shader=prog.vertex.code, fragment_shader=prog.fragment.code).release()


def test_geometry_shaders_are_reported_unsupported():
    src = """float4 VS(float4 p : POSITION) : SV_Position { return p; }
    float4 GS(float4 p : SV_Position) : SV_Position { return p; }
    technique10 T { pass P { SetVertexShader(CompileShader(vs_4_0, VS()));
        SetGeometryShader(CompileShader(gs_4_0, GS())); } }"""
    with pytest.raises(FxcError) as e:
        compile_pass(src, "T")
    assert [d.code for d in e.value.diagnostics.errors] == ["E0501"]


def test_overloads_reached_together_are_mangled():
    src = """float f(half x) { return x * 2; }
    float f(float x) { return x * 3; }
    float4 main(float2 uv : TEXCOORD0) : COLOR { half h = uv.x; return f(h) + f(uv.y); }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    assert "float f_o0(float x)" in prog.fragment.code and "float f_o1(float x)" in prog.fragment.code
    assert_valid(prog)


def test_unsupported_construct_is_a_located_lowering_error():
    src = "float4x4 A, B;\nfloat4 main() : COLOR {\n  bool4x4 c = A < B; return 0; }"
    comp = api.front_end(src, path="t.fx")
    with pytest.raises(FxcError) as e:
        lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics(source_map=comp.diagnostics.source_map))
    (d,) = e.value.diagnostics.errors
    assert (d.code, d.origin.line, d.origin.col) == ("E0501", 3, 15)
    assert "matrix comparisons" in d.message


def test_compile_arguments_may_name_global_parameters():
    src = """float4x4 WvpXf : WorldViewProjection; float4x4 WorldXf : World; float3 LampColor = {1, 0.5, 0};
    float4 std_VS(float4 p : POSITION, uniform float4x4 wvp, uniform float4x4 w) : POSITION { return mul(mul(p, w), wvp); }
    float4 PS(uniform float3 c, uniform float k) : COLOR { return float4(c * k, 1); }
    technique Main { pass p0 { VertexShader = compile vs_3_0 std_VS(WvpXf, WorldXf);
                               PixelShader = compile ps_3_0 PS(LampColor, 2); } }"""
    prog = compile_pass(src, "Main", "p0")
    assert "std_VS(fxc_p0, WvpXf, WorldXf)" in prog.vertex.code
    assert "PS(LampColor, 2.0)" in prog.fragment.code
    assert [u.parameter for u in prog.uniforms] == ["WvpXf", "WorldXf", "LampColor"]
    assert_valid(prog)


def test_struct_uniforms_are_reflected_member_by_member():
    src = """struct Light { float3 dir; float4 color; }; Light L; Light lights[2];
    float4 main() : COLOR { return float4(L.dir, 1) + L.color + lights[1].color; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    assert [(u.name, u.parameter, u.type, u.registers) for u in prog.uniforms] == [
        # lights (4 registers) before L (2): SM1-3 places the larger uniform first
        ("L.dir", "L.dir", "float3", (4, 1)), ("L.color", "L.color", "float4", (5, 1)),
        ("lights[0].dir", "lights[0].dir", "float3", (0, 1)),
        ("lights[0].color", "lights[0].color", "float4", (1, 1)),
        ("lights[1].dir", "lights[1].dir", "float3", (2, 1)),
        ("lights[1].color", "lights[1].color", "float4", (3, 1))]
    g = context().program(vertex_shader=prog.vertex.code, fragment_shader=prog.fragment.code)
    assert "L.color" in g and "lights[1].color" in g
    g.release()


@pytest.mark.parametrize("profile,body,what", [
    ("ps_2_0", "return tex2Dlod(s, float4(0.5, 0.5, 0, 0));", "tex2Dlod"),
    ("ps_2_0", "return ddx(uv.x);", "ddx"),
    ("ps_3_0", "int a = (int)uv.x; return a & 1;", "bitwise operator '&'"),
])
def test_profile_limits_are_errors(profile, body, what):
    src = f"sampler s;\nfloat4 main(float2 uv : TEXCOORD0) : COLOR {{ {body} }}"
    comp = api.front_end(src, path="t.fx")
    with pytest.raises(FxcError) as e:
        lower_entry(comp, "main", profile, "glsl330", Diagnostics(source_map=comp.diagnostics.source_map))
    (d,) = e.value.diagnostics.errors
    assert d.code == "E0506" and what in d.message and d.origin.line == 2


def test_profile_limits_allow_the_same_code_in_higher_profiles():
    src = "sampler s;\nfloat4 main(float2 uv : TEXCOORD0) : COLOR { int a = (int)uv.x; return tex2Dlod(s, float4(uv, 0, 0)) + ddx(uv.x) + (a & 1); }"
    comp = api.front_end(src, path="t.fx")
    lower_entry(comp, "main", "ps_4_0", "glsl330", Diagnostics())


def test_struct_member_majority_and_sm4_explicit_register():
    src = """struct S { row_major float2x2 r; float2x2 c; }; S s; float4 a; float4 b : register(c0);
    float4 main() : SV_Target { return float4(s.r[0], s.c[0]) + a + b; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", Diagnostics())
    info = {u.parameter: (u.row_major, u.offset) for u in prog.uniforms}
    assert info == {"b": (False, 0), "s.r": (True, 4), "s.c": (False, 12), "a": (False, 20)}
    prog3 = lower_entry(api.front_end(src.replace(" : register(c0)", ""), path="t.fx"), "main",
                        "ps_3_0", "glsl330", Diagnostics())
    assert {u.parameter: u.registers for u in prog3.uniforms} == {
        "s.r": (0, 2), "s.c": (2, 2), "a": (4, 1), "b": (5, 1)}


def test_unbound_uniform_parameter_does_not_clash_with_a_global():
    src = """float k = 2; float4 main(uniform float k2, uniform float4 k3) : COLOR { return k; }
    float4 other(uniform float k) : COLOR { return k; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "other", "ps_3_0", "glsl330", Diagnostics())
    assert [u.name for u in prog.uniforms] == ["k"]
    src2 = "float k;\nfloat4 f() { return k; }\nfloat4 main(uniform float k) : COLOR { return f() + k; }"
    prog2 = lower_entry(api.front_end(src2, path="t.fx"), "main", "ps_3_0", "glsl330", Diagnostics())
    assert sorted(u.name for u in prog2.uniforms) == ["k", "k_p"]
    assert_valid(prog2)


def test_packoffset_places_cbuffer_members():
    src = """cbuffer constants { float x : packoffset(c1.y); float2 y : packoffset(c0.z); float z; };
    float4 main() : SV_Target { return float4(x, y, z); }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", Diagnostics())
    assert {u.parameter: u.offset for u in prog.uniforms} == {"x": 5, "y": 2, "z": 0}


def test_unknown_pass_entry_and_non_constant_argument_errors():
    src = """float4 VS(float4 p : POSITION) : POSITION { return p; }
    float4 PS(uniform float k) : COLOR { return k; }
    float g;
    technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(g++); } }"""
    comp = api.front_end(src, path="t.fx")
    for tech, pname, code in (("T", "Nope", "E0502"), ("Nope", "P", "E0502"), ("T", "P", "E0505")):
        with pytest.raises(FxcError) as e:
            lower_pass(comp, tech, pname, "glsl330", Diagnostics(source_map=comp.diagnostics.source_map))
        assert e.value.diagnostics.errors[0].code == code
    with pytest.raises(FxcError) as e:
        lower_entry(comp, "Missing", "ps_3_0", "glsl330", Diagnostics())
    assert e.value.diagnostics.errors[0].code == "E0503"


def test_sm3_arrays_read_at_constant_indices_take_registers_up_to_the_last_read():
    src = """float4 arr[8]; float4 dyn[4]; float4 b; int i;
    float4 main() : COLOR { return arr[0] + arr[2] + dyn[i] + b; }"""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    assert {u.parameter: u.registers for u in prog.uniforms} == {
        "dyn": (0, 4), "arr": (4, 3), "b": (7, 1), "i": (8, 1)}     # larger first
    assert "uniform vec4 arr[8];" in prog.fragment.code


# --- per-stage registers (D3D9 vertex and pixel constant files are separate) ---------------

STAGES_FX = """struct L { float3 dir; float4 col; };
float4x4 WVP; float4 Tint; float Gain; L light;
float4 VS(float4 p : POSITION) : POSITION { return mul(p, WVP) * Gain * light.col; }
float4 PS() : COLOR { return Tint * Gain + light.col; }
technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""


def test_each_stage_reports_its_own_registers():
    """vs: WVP c0..c3, light.dir c4, light.col c5, Gain c6; ps: light.dir c0, light.col c1,
    Tint c2, Gain c3 (larger uniforms first, then declaration order; each stage allocating
    only what it reads)."""
    prog = compile_pass(STAGES_FX, "T")
    by = {u.name: u for u in prog.uniforms}
    assert [u.name for u in prog.uniforms].count("Gain") == 1          # one entry per uniform
    assert (by["WVP"].stages, by["WVP"].stage_registers) == (["vertex"], {"vertex": (0, 4)})
    assert (by["Tint"].stages, by["Tint"].stage_registers) == (["pixel"], {"pixel": (2, 1)})
    g = by["Gain"]
    assert g.stages == ["vertex", "pixel"]
    assert g.stage_registers == {"vertex": (6, 1), "pixel": (3, 1)}
    assert g.registers == (6, 1)                      # unchanged: the vertex stage's
    col = by["light.col"]
    assert col.stage_registers == {"vertex": (5, 1), "pixel": (1, 1)}
    assert col.registers == (5, 1)
    j = {u["name"]: u for u in prog.to_json()["uniforms"]}
    assert j["Gain"]["stage_registers"] == {"vertex": [6, 1], "pixel": [3, 1]}


def test_info_registers_shows_every_stage(capsys):
    from pathlib import Path
    import tempfile
    from fxc.cli import main
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "s.fx"
        path.write_text(STAGES_FX)
        assert main(["info", str(path), "--registers"]) == 0
    out = capsys.readouterr().out
    rows = {tuple(c.strip() for c in line.split("│")[1:-1]) for line in out.splitlines()
            if line.startswith("│") and "T/P" in line}
    assert ("T/P", "vs", "Gain", "float", "c6") in rows
    assert ("T/P", "ps", "Gain", "float", "c3") in rows
    assert ("T/P", "vs", "WVP", "float4x4", "c0..c3") in rows
    assert not any(r[1] == "vs" and r[2] == "Tint" for r in rows)


@pytest.mark.parametrize("name", ["ddx_fine", "ddy_fine", "ddx_coarse", "ddy_coarse"])
def test_fine_and_coarse_derivatives_need_shader_model_5(name):
    """D3D has ddx_fine/ddy_fine/ddx_coarse/ddy_coarse from SM5 only; they were accepted at
    ps_3_0 and ps_4_0. The error is at the call, and names the form that exists there."""
    src = f"float4 main(float2 uv : TEXCOORD0) : COLOR {{\n    return {name}(uv.x * uv.y); }}"
    comp = api.front_end(src, path="t.fx")
    for profile in ("ps_3_0", "ps_4_0", "ps_4_1", "ps_4_0_level_9_3"):
        with pytest.raises(FxcError) as e:
            lower_entry(comp, "main", profile, "glsl330",
                        Diagnostics(source_map=comp.diagnostics.source_map))
        (d,) = e.value.diagnostics.errors
        assert d.code == "E0506" and (d.origin.line, d.origin.col) == (2, 12)
        assert f"'{name}' (needs shader model 5" in d.message and f"write '{name[:3]}'" in d.message
    for profile in ("ps_5_0",):
        ir = lower_entry(comp, "main", profile, "glsl330",
                         Diagnostics(source_map=comp.diagnostics.source_map))
        assert ir is not None


def test_discard_and_clip_in_a_vertex_shader_are_errors():
    from fxc import FxcError, load
    for body in ("discard; return p;", "clip(p.x); return p;"):
        fx = load("float4 VS(float4 p : POSITION) : POSITION { " + body + " }\n"
                  "technique T { pass P { VertexShader = compile vs_3_0 VS(); } }\n", path="vs.fx")
        with pytest.raises(FxcError) as e:
            fx.compile("T", "P")
        d = e.value.diagnostics.errors[0]
        assert d.code == "E0506" and "vertex shader" in d.message
        assert (d.origin.line, d.origin.col) == (1, 45)


def test_a_stage_build_reads_each_kind_of_node_it_needs_in_walk_order():
    # The builder's steps read subsets of the reached functions' nodes (fxc.ir.profile
    # ``_nodes_of``): each is what a filtered walk gives, in the same order (the order decides
    # which error is reported first, and the order of the written uniforms and samplers)
    from fxc.front import ast
    from fxc.ir.builder import _StageBuilder
    comp = api.front_end(SUBSET_SRC, path="t.fx")
    cm = comp.checked
    b = _StageBuilder(cm, cm.entry("main"), "ps_3_0", Diagnostics(), [], None, {})
    b.build()
    walk = [n for f in b.ir.functions for n in ast.walk(f.decl)]
    assert len(b.ir.functions) == 2
    for classes in ((ast.Call,), (ast.Assign, ast.Unary, ast.Postfix, ast.Call), (ast.Index,)):
        got = b._nodes_of(classes)
        assert got == [n for n in walk if isinstance(n, classes)] and got
        assert b._nodes_of(classes) is got             # one filtering per build


SUBSET_SRC = """float4 C[4]; sampler2D S; static float G;
float f(float x) { G += x; return x * 2; }
float4 main(float2 uv : TEXCOORD0) : COLOR {
    float a = f(uv.x); a++; a = -a;
    return tex2D(S, uv) * C[1] + a + G;
}
"""


@pytest.mark.parametrize("profile, n, limit, what", [
    ("ps_2_0", 17, 16, "samplers"), ("ps_3_0", 17, 16, "samplers"), ("vs_3_0", 5, 4, "samplers"),
    ("ps_4_0", 17, 16, "sampler states")])
def test_more_samplers_than_the_profile_has_registers_are_a_warning(profile, n, limit, what):
    """d3dcompiler's X4509 (maximum sampler register index exceeded): 16 sampler registers a
    pixel shader, 4 a vs_3_0, 16 sampler states at SM4. It refuses only samplers its
    optimisation keeps (an uber-shader's extra sampler in a branch a compile argument turns
    off compiles), and fxc counts every branch's: W0507 at the first sampler past the limit,
    the stage still compiled; none at the limit."""
    vs = profile.startswith("vs")
    fetch = "tex2Dlod(S{u}, float4(uv, 0, 0))" if vs else "tex2D(S{u}, uv)"
    if profile == "ps_4_0":
        decl = "Texture2D T{u}; SamplerState S{u};\n"
        fetch = "T{u}.Sample(S{u}, uv)"
    else:
        decl = "sampler2D S{u};\n"

    def src(k):
        return ("".join(decl.format(u=u) for u in range(k))
                + f"float4 main(float2 uv : TEXCOORD0) : {'POSITION' if vs else 'COLOR'} "
                "{ return " + " + ".join(fetch.format(u=u) for u in range(k)) + "; }\n")
    for k, warned in ((n, True), (limit, False)):
        comp = api.front_end(src(k), path="t.fx")
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        assert lower_entry(comp, "main", profile, "glsl330", d) is not None
        said = [x for x in d.items if x.code == "W0507"]
        assert bool(said) == warned and not d.errors
        if warned:
            assert f"{n} {what} sampled" in said[0].message and f"has {limit}" in said[0].message
            assert said[0].origin.line == limit + 1     # the declaration of the first past it


def test_texture_objects_take_a_sampler_a_texture_and_state_pair_at_sm3():
    """D3D9 binds a texture object sampled with a SamplerState as one combined sampler per
    (texture, state) pair: 17 textures through one state are 17 samplers at ps_3_0."""
    src = ("SamplerState S;\n" + "".join(f"Texture2D T{u};\n" for u in range(17))
           + "float4 main(float2 uv : TEXCOORD0) : COLOR { return "
           + " + ".join(f"T{u}.Sample(S, uv)" for u in range(17)) + "; }\n")
    comp = api.front_end(src, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    assert lower_entry(comp, "main", "ps_3_0", "glsl330", d) is not None
    [w] = [x for x in d.items if x.code == "W0507"]
    assert "17 samplers sampled" in w.message and "'T16, S'" in w.message
