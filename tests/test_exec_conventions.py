"""D3D conventions executed on llvmpipe: matrices (mul order, constructors, rows, swizzles),
pixel positions (VPOS, SV_Position, half-pixel rasterisation), ddy sign under the y flip,
texture origin and tex2Dlod/bias/proj, VFACE winding, SM2/3 integer emulation and HLSL
operator semantics on vectors. Each expected value is computed independently (numpy or by
hand); exact equality unless a tolerance is given."""
from __future__ import annotations

import numpy as np
import pytest

from execgl import compile_entry, compile_pass, run

f32 = np.float32

T = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [10, 20, 30, 1]], f32)  # translation
R = np.arange(1, 17, dtype=f32).reshape(4, 4)


def px(src: str, size=(1, 1), profile="ps_3_0", **kw):
    return run(compile_entry(src, "main", profile), size=size, **kw)


def test_mul_row_vector_with_translation_in_row_3():
    src = """uniform float4x4 M; float4 main() : COLOR { return mul(float4(1, 2, 3, 1), M); }"""
    got = px(src, uniforms={"M": T})[0, 0]
    np.testing.assert_array_equal(got, [11, 22, 33, 1])
    np.testing.assert_array_equal(got, np.array([1, 2, 3, 1], f32) @ T)


def test_mul_matrix_column_vector():
    src = """uniform float4x4 M; float4 main() : COLOR { return mul(M, float4(1, -1, 2, 0.5)); }"""
    got = px(src, uniforms={"M": R})[0, 0]
    np.testing.assert_allclose(got, R @ np.array([1, -1, 2, 0.5], f32))


def test_mul_matrix_matrix_rows():
    src = """uniform float4x4 A; uniform float4x4 B;
    float4 main(float2 p : VPOS) : COLOR { return mul(A, B)[(int)p.x]; }"""
    got = px(src, size=(4, 1), uniforms={"A": R, "B": T + R.T})[0]
    np.testing.assert_allclose(got, R @ (T + R.T))


def test_mul_float3_by_float4x3_and_float3x3_truncation():
    src = """uniform float4x4 M;
    float4 main() : COLOR { float3 n = mul(float3(1, 2, 3), (float3x3)M); return float4(n, 0); }"""
    got = px(src, uniforms={"M": R})[0, 0]
    np.testing.assert_allclose(got[:3], np.array([1, 2, 3], f32) @ R[:3, :3])


def test_matrix_constructor_fills_rows():
    src = """float4 main() : COLOR { float2x2 m = float2x2(1, 2, 3, 4);
        float3x3 n = float3x3(float3(1, 2, 3), float3(4, 5, 6), float3(7, 8, 9));
        return float4(m[1], n[2].yz); }"""
    np.testing.assert_array_equal(px(src)[0, 0], [3, 4, 8, 9])


def test_uniform_matrix_row_index_and_swizzles():
    src = """uniform float4x4 M;
    float4 main() : COLOR { return float4(M[3].xy, M._m01, M._43); }"""
    got = px(src, uniforms={"M": R})[0, 0]
    np.testing.assert_array_equal(got, [R[3, 0], R[3, 1], R[0, 1], R[3, 2]])


def test_matrix_multi_swizzle_and_component_wise_product():
    src = """uniform float4x4 M;
    float4 main() : COLOR { float2x2 a = (float2x2)M; float2x2 p = a * a;
        return float4(M._m00_m11_m22_m33.xy, p[1]); }"""
    got = px(src, uniforms={"M": R})[0, 0]
    np.testing.assert_array_equal(got, [R[0, 0], R[1, 1], R[1, 0] ** 2, R[1, 1] ** 2])


def test_vpos_is_pixel_index_from_top_left():
    src = """float4 main(float2 p : VPOS) : COLOR { return float4(p, 0, 1); }"""
    out = px(src, size=(4, 3))
    ys, xs = np.mgrid[0:3, 0:4]
    np.testing.assert_array_equal(out[..., 0], xs)
    np.testing.assert_array_equal(out[..., 1], ys)


def test_sv_position_in_sm4_is_pixel_centre():
    src = """float4 main(float4 p : SV_Position) : SV_Target { return p; }"""
    out = px(src, size=(2, 2), profile="ps_4_0")
    np.testing.assert_array_equal(out[..., 0], [[0.5, 1.5], [0.5, 1.5]])
    np.testing.assert_array_equal(out[..., 1], [[0.5, 0.5], [1.5, 1.5]])


def test_ddy_points_down_like_d3d():
    src = """float4 main(float2 p : VPOS) : COLOR { return float4(ddx(p.x), ddy(p.y), 0, 1); }"""
    out = px(src, size=(4, 4))
    np.testing.assert_array_equal(out[..., 0], 1)
    np.testing.assert_array_equal(out[..., 1], 1)       # +1 per row downwards, as in D3D


TEX = np.zeros((4, 4, 4), f32)
for _y in range(4):
    for _x in range(4):
        TEX[_y, _x] = (_x, _y, _x + 4 * _y, 1)


def test_tex2d_row_zero_is_top_of_image():
    src = """sampler2D s; float4 main(float2 p : VPOS) : COLOR { return tex2D(s, (p + 0.5) / 4); }"""
    out = px(src, size=(4, 4), textures={"s": TEX})
    np.testing.assert_array_equal(out, TEX)


def test_tex2dproj_divides_by_w():
    src = """sampler2D s;
    float4 main(float2 p : VPOS) : COLOR { float w = 2.5; return tex2Dproj(s, float4((p + 0.5) / 4 * w, 0, w)); }"""
    out = px(src, size=(4, 4), textures={"s": TEX})
    np.testing.assert_array_equal(out, TEX)


def _mip1(tex):
    return tex.reshape(2, 2, 2, 2, 4).mean(axis=(1, 3))


def test_tex2dlod_reads_the_given_level():
    src = """sampler2D s;
    float4 main(float2 p : VPOS) : COLOR { return tex2Dlod(s, float4((p + 0.5) / 2, 0, 1)); }"""
    out = px(src, size=(2, 2), textures={"s": TEX}, mipmaps=True)
    np.testing.assert_allclose(out, _mip1(TEX), rtol=1e-6)


def test_tex2dbias_adds_to_the_lod():
    # 4x4 texture drawn on 4x4 pixels: lod 0; bias 1 -> level 1.
    src = """sampler2D s;
    float4 main(float2 p : VPOS) : COLOR { return tex2Dbias(s, float4((p + 0.5) / 4, 0, 1)); }"""
    out = px(src, size=(4, 4), textures={"s": TEX}, mipmaps=True)
    want = np.repeat(np.repeat(_mip1(TEX), 2, axis=0), 2, axis=1)
    np.testing.assert_allclose(out, want, rtol=1e-6)


def test_sm4_texture_object_sample_and_load():
    src = """Texture2D t; SamplerState ss;
    float4 main(float4 p : SV_Position) : SV_Target {
        return t.Sample(ss, p.xy / 4) + t.Load(int3(p.xy, 0)) * 100; }"""
    prog = compile_entry(src, "main", "ps_4_0")
    names = sorted((s.name, s.sampler, s.texture) for s in prog.samplers)
    assert names == [("t", "", "t"), ("t_ss", "ss", "t")]
    out = run(prog, size=(4, 4), textures={"t": TEX})
    np.testing.assert_allclose(out, TEX * 101)


def test_vface_positive_for_d3d_clockwise_triangle():
    src = """float4 main(float face : VFACE) : COLOR { return float4(face, 0, 0, 1); }"""
    prog = compile_entry(src)
    cw = np.array([[-1, -1, 0.5, 1], [-1, 3, 0.5, 1], [3, -1, 0.5, 1]], f32)   # clockwise in D3D
    ccw = cw[[0, 2, 1]]
    assert run(prog, size=(2, 2), positions=cw)[0, 0, 0] == 1
    assert run(prog, size=(2, 2), positions=ccw)[0, 0, 0] == -1


HALF_PIXEL_FX = """
struct V { float4 pos : POSITION; float2 uv : TEXCOORD0; };
V VS(float4 pos : POSITION) { V o; o.pos = pos; o.uv = float2(pos.x * 0.5 + 0.5, 0.5 - pos.y * 0.5); return o; }
float4 PS(float2 uv : TEXCOORD0) : COLOR { return float4(uv, 0, 1); }
technique T9 { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
technique T10 { pass P { SetVertexShader(CompileShader(vs_4_0, VS())); SetPixelShader(CompileShader(ps_4_0, PS())); } }
"""


def test_d3d9_half_pixel_rule_pixel_i_sees_uv_i_over_w():
    # D3D9: pixel centres are at integer screen coordinates, so a full-screen quad's uv at
    # pixel i is i/W (the reason post-process effects add half a texel).
    quad = np.array([[-1, 1, 0.5, 1], [1, 1, 0.5, 1], [-1, -1, 0.5, 1],
                     [1, 1, 0.5, 1], [1, -1, 0.5, 1], [-1, -1, 0.5, 1]], f32)
    out = run(compile_pass(HALF_PIXEL_FX, "T9", "P"), size=(4, 4), positions=quad)
    ys, xs = np.mgrid[0:4, 0:4]
    np.testing.assert_allclose(out[..., 0], xs / 4, atol=1e-6)
    np.testing.assert_allclose(out[..., 1], ys / 4, atol=1e-6)
    out10 = run(compile_pass(HALF_PIXEL_FX, "T10", "P"), size=(4, 4), positions=quad)
    np.testing.assert_allclose(out10[..., 0], (xs + 0.5) / 4, atol=1e-6)


@pytest.mark.parametrize("profile", ["ps_2_0", "ps_3_0", "ps_4_0"])
def test_integer_division_truncates_toward_zero(profile):
    src = """uniform float4 a;
    float4 main() : COLOR { int i = 7 / 2; int j = -7 / 2; int k = (int)a.x / 2; int m = (int)a.y % 2;
        return float4(i, j, k, m); }"""
    got = px(src, profile=profile, uniforms={"a": np.array([-7, -7, 0, 0], f32)})[0, 0]
    np.testing.assert_array_equal(got, [3, -3, -3, -1])


def test_float_to_int_conversion_truncates():
    src = """uniform float4 a; float4 main() : COLOR { int4 i = a; return i; }"""
    got = px(src, uniforms={"a": np.array([2.7, -2.7, 0.5, -0.5], f32)})[0, 0]
    np.testing.assert_array_equal(got, [2, -2, 0, 0])


def test_vector_comparison_select_and_logic_are_component_wise():
    src = """uniform float4 a; uniform float4 b;
    float4 main() : COLOR {
        bool4 lt = a < b;
        float4 sel = lt ? a : b;
        bool4 both = (a > 0) && (b > 0);
        return sel + (float4)both * 100 + (float4)(!lt) * 1000; }"""
    a = np.array([1, 5, -2, 3], f32)
    b = np.array([2, 4, -1, -3], f32)
    got = px(src, uniforms={"a": a, "b": b})[0, 0]
    want = np.where(a < b, a, b) + ((a > 0) & (b > 0)) * 100 + (~(a < b)) * 1000
    np.testing.assert_array_equal(got, want)


def test_float_modulo_operator_has_fmod_semantics():
    src = """uniform float4 a; float4 main() : COLOR { return a % 1.5; }"""
    a = np.array([-2.0, 2.0, -0.5, 4.0], f32)
    np.testing.assert_allclose(px(src, uniforms={"a": a})[0, 0], np.fmod(a, f32(1.5)))


def test_scalar_splat_truncation_and_scalar_swizzle():
    src = """uniform float4 a;
    float4 main() : COLOR { float3 x = 0; float2 t = a; x.xy = t; float y = 2; return float4(x.xy, y.xx); }"""
    got = px(src, uniforms={"a": np.array([5, 6, 7, 8], f32)})[0, 0]
    np.testing.assert_array_equal(got, [5, 6, 2, 2])


def test_compile_arguments_bind_uniform_parameters():
    fx = """
    float4 VS(float4 p : POSITION) : POSITION { return p; }
    float4 PS(uniform float k, uniform bool neg) : COLOR { return neg ? -k : k; }
    technique A { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(0.25, false); } }
    technique B { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(2, true); } }
    """
    assert run(compile_pass(fx, "A", "P"), size=(1, 1))[0, 0, 0] == 0.25
    assert run(compile_pass(fx, "B", "P"), size=(1, 1))[0, 0, 0] == -2


def test_static_globals_initialised_and_writable():
    src = """uniform float4 a; static float4 acc = a * 2; static const float K = 3.0 / 2;
    void add(float v) { acc.x += v; }
    float4 main() : COLOR { add(K); return acc; }"""
    got = px(src, uniforms={"a": np.array([1, 2, 3, 4], f32)})[0, 0]
    np.testing.assert_array_equal(got, [3.5, 4, 6, 8])


def test_tex2dgrad_picks_the_level_from_gradients():
    src = """sampler2D s;
    float4 main(float2 p : VPOS) : COLOR { float2 uv = (p + 0.5) / 2;
        return tex2Dgrad(s, uv, float2(0.5, 0), float2(0, 0.5)); }"""
    out = px(src, size=(2, 2), textures={"s": TEX}, mipmaps=True)
    np.testing.assert_allclose(out, _mip1(TEX), rtol=1e-6)     # 2 texels per pixel -> level 1


def test_vs2_colour_outputs_are_clamped_vs3_are_not():
    fx = """struct V { float4 p : POSITION; float4 c : COLOR0; };
    V VS(float4 p : POSITION) { V o; o.p = p; o.c = float4(2, -1, 0.5, 3); return o; }
    float4 PS(float4 c : COLOR0) : COLOR { return c; }
    technique T2 { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
    technique T3 { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }"""
    np.testing.assert_array_equal(run(compile_pass(fx, "T2", "P"), size=(1, 1))[0, 0], [1, 0, 0.5, 1])
    np.testing.assert_array_equal(run(compile_pass(fx, "T3", "P"), size=(1, 1))[0, 0], [2, -1, 0.5, 3])


def test_static_local_keeps_its_value_between_calls():
    src = """float counter() { static float n = 0; n += 1; return n; }
    float4 main() : COLOR { float a = counter(); float b = counter(); return float4(a, b, counter(), 0); }"""
    np.testing.assert_array_equal(px(src)[0, 0], [1, 2, 3, 0])


def test_logical_operators_and_conditional_evaluate_every_operand():
    # Before HLSL 2021, && || and ?: do not short-circuit.
    src = """uniform float4 x; static float calls = 0;
    bool side() { calls += 1; return true; }
    float4 main() : COLOR { bool a = (x.x > 0) && side(); bool b = (x.x < 0) || side();
        float c = (x.x > 0) ? (side() ? 10 : 0) : (side() ? 20 : 0); return float4(calls, a, b, c); }"""
    got = px(src, uniforms={"x": np.array([-1, 0, 0, 0], f32)})[0, 0]
    np.testing.assert_array_equal(got, [4, 0, 1, 20])


def test_dst_intrinsic():
    src = """uniform float4 a; uniform float4 b; float4 main() : COLOR { return dst(a, b); }"""
    got = px(src, uniforms={"a": np.array([9, 2, 3, 9], f32), "b": np.array([9, 5, 9, 7], f32)})
    np.testing.assert_array_equal(got[0, 0], [1, 10, 3, 7])


def test_scalar_matrix_arithmetic_and_intrinsics_are_per_element():
    src = """uniform float4 a;
    float4 main() : COLOR { float2x2 m = a.x; float2x2 n = float2x2(a.x, a.y, a.z, a.w);
        float2x2 r = (m + 1) * 2 - n / 2; float2x2 s = -abs(n); float2x2 f = floor(n / 3);
        return float4(r[0], s[1].x, f[1].y); }"""
    a = np.array([2, -4, 6, -8], f32)
    got = px(src, uniforms={"a": a})[0, 0]
    np.testing.assert_array_equal(got, [5, 8, -6, np.floor(-8 / 3)])


def test_two_dimensional_arrays_and_matrix_write_masks():
    src = """uniform float4 x;
    float4 main() : COLOR { float m[2][3] = {1, 2, 3, 4, 5, 6}; float2x2 w = 0; w._m00_m11 = x.xy;
        int i = (int)x.z; m[i][2] = 10; return float4(m[1][0], m[i][2], w._m11, w._m01 + m[0][1]); }"""
    got = px(src, uniforms={"x": np.array([7, 8, 1, 0], f32)})[0, 0]
    np.testing.assert_array_equal(got, [4, 10, 8, 2])


def test_sv_position_w_is_the_clip_w_and_z_the_depth():
    fx = """struct V { float4 p : SV_Position; };
    V VS(float4 p : POSITION) { V o; o.p = p * 2; return o; }
    float4 PS(float4 p : SV_Position) : SV_Target { return float4(p.zw, 0, 1); }
    technique10 T { pass P { SetVertexShader(CompileShader(vs_4_0, VS())); SetPixelShader(CompileShader(ps_4_0, PS())); } }"""
    # positions have z = 0.5, w = 1; doubled: clip (x, y, 1, 2) -> depth z/w = 0.5, w = 2.
    got = run(compile_pass(fx, "T", "P"), size=(1, 1))[0, 0]
    np.testing.assert_allclose(got[:2], [0.5, 2.0], rtol=1e-6)


def test_sm4_texture_and_sampler_parameters_are_bound_per_call():
    src = """Texture2D a; Texture2D b; SamplerState ss;
    float4 fetch(Texture2D t, SamplerState s, float2 uv) { return t.Sample(s, uv); }
    float4 twice(Texture2D t, float2 uv) { return fetch(t, ss, uv) * 2; }
    float4 main(float4 p : SV_Position) : SV_Target { float2 uv = p.xy / 4;
        return fetch(a, ss, uv) + twice(b, uv) * 10; }"""
    prog = compile_entry(src, "main", "ps_4_0")
    assert sorted(s.name for s in prog.samplers) == ["a_ss_fx", "b_ss"]     # a_ is our prefix
    code = prog.fragment.code
    assert "vec4 fetch(vec2 uv)" in code and "vec4 fetch_s1(vec2 uv)" in code
    out = run(prog, size=(4, 4), textures={"a": TEX, "b": TEX * 2})
    np.testing.assert_allclose(out, TEX + TEX * 2 * 2 * 10)


def test_out_arguments_convert_on_copy_out():
    src = """uniform float4 a;
    void split(float4 v, out float4 rgba, inout float alpha, out float n) { rgba = v; alpha += v.a; n = 2.7; }
    float4 main() : COLOR { float3 c = 0; half al = 1; int n; split(a, c, al, n); return float4(c.xy, al, n); }"""
    got = px(src, uniforms={"a": np.array([1, 2, 3, 4], f32)})[0, 0]
    np.testing.assert_array_equal(got, [1, 2, 5, 2])


def test_pass_without_pixel_shader_outputs_the_diffuse_colour():
    fx = """struct V { float4 p : POSITION; float4 c : COLOR0; };
    V VS(float4 p : POSITION) { V o; o.p = p; o.c = float4(0.25, 0.5, 0.75, 1); return o; }
    float4 VS2(float4 p : POSITION) : POSITION { return p; }
    technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = NULL; } }
    technique U { pass P { VertexShader = compile vs_3_0 VS2(); } }"""
    np.testing.assert_array_equal(run(compile_pass(fx, "T", "P"), size=(1, 1))[0, 0], [0.25, 0.5, 0.75, 1])
    np.testing.assert_array_equal(run(compile_pass(fx, "U", "P"), size=(1, 1))[0, 0], [1, 1, 1, 1])
