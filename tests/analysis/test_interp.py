"""The float64 reference interpreter (fxc/analysis/interp.py): results equal independent numpy formulas
of HLSL's definitions; masks for control flow; NaN/Inf origins with their source location."""
from __future__ import annotations

import numpy as np
import pytest

from fxc import api
from fxc.analysis.interp import ImageSampler, Interpreter
from fxc.analysis.stages import entry_stage, input_name, pass_stages

RNG = np.random.default_rng(7)
N = 64


def run(src: str, inputs: dict[str, np.ndarray], entry: str = "PS", n: int = N, **kw):
    comp = api.front_end(src, path="t.fx")
    profile = kw.pop("profile", "ps_3_0")
    it = Interpreter(comp.checked, **kw)
    return it.run(entry_stage(comp, entry, profile), inputs, n)


def color(src: str, inputs: dict[str, np.ndarray], **kw) -> np.ndarray:
    return run(src, inputs, **kw).outputs["COLOR0"]


def u(*shape: int, lo: float = -1.0, hi: float = 1.0) -> np.ndarray:
    return RNG.uniform(lo, hi, shape)


def test_fmod_truncates_toward_zero():
    src = "float4 PS(float2 a : TEXCOORD0) : COLOR0 { return fmod(a.x, a.y); }"
    a = np.array([[-0.5, 6.5], [7.0, 3.0], [-7.0, 3.0], [7.0, -3.0]])
    out = color(src, {"TEXCOORD0": a}, n=4)
    assert out[0, 0] == -0.5                    # DESIGN.md: fmod(-0.5, 6.5) = -0.5
    np.testing.assert_array_equal(out[:, 0], [-0.5, 1.0, -1.0, 1.0])   # C fmod, not GLSL mod


def test_mul_row_vector_translation_in_row_3():
    src = """float4x4 M;
    float4 PS(float3 p : TEXCOORD0) : COLOR0 { return mul(float4(p, 1), M); }"""
    m = np.eye(4)
    m[3, :3] = [10.0, 20.0, 30.0]              # D3D translation lives in row 3
    p = u(N, 3)
    comp = api.front_end(src, path="t.fx")
    out = Interpreter(comp.checked, uniforms={"M": m.ravel().tolist()}).run(
        entry_stage(comp, "PS", "ps_3_0"), {"TEXCOORD0": p}, N).outputs["COLOR0"]
    np.testing.assert_allclose(out[:, :3], p + [10, 20, 30])
    np.testing.assert_allclose(out[:, 3], 1.0)


def test_mul_matrix_vector_and_matrix_matrix():
    src = """float3x3 A; float3x3 B;
    float4 PS(float3 v : TEXCOORD0) : COLOR0
    { return float4(mul(A, v), mul(mul(A, B), v).x); }"""
    a, b = u(3, 3), u(3, 3)
    v = u(N, 3)
    comp = api.front_end(src, path="t.fx")
    out = Interpreter(comp.checked, uniforms={"A": a.ravel(), "B": b.ravel()}).run(
        entry_stage(comp, "PS", "ps_3_0"), {"TEXCOORD0": v}, N).outputs["COLOR0"]
    np.testing.assert_allclose(out[:, :3], v @ a.T)          # column vector: A v
    np.testing.assert_allclose(out[:, 3], (v @ (a @ b).T)[:, 0])


def test_lit_saturate_step_smoothstep_lerp():
    src = """float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        float4 l = lit(x.x, x.y, x.z * 10 + 10);
        return l + float4(saturate(x.w * 3), step(0.25, x.w), smoothstep(-0.5, 0.5, x.w),
                          lerp(x.x, x.y, x.w));
    }"""
    x = u(N, 4)
    x[0] = [0.3, 0.0, -1.0, 0.0]                  # pow(0, 0) in lit's specular
    out = color(src, {"TEXCOORD0": x})
    nl, nh, m = x[:, 0], x[:, 1], x[:, 2] * 10 + 10
    with np.errstate(all="ignore"):
        spec = np.where((nl < 0) | (nh < 0), 0.0, np.exp2(m * np.log2(nh)))
    t = np.clip((x[:, 3] + 0.5) / 1.0, 0, 1)
    want = np.stack([1 + np.clip(x[:, 3] * 3, 0, 1), np.maximum(nl, 0) + (x[:, 3] >= 0.25),
                     spec + t * t * (3 - 2 * t), 1 + x[:, 0] + x[:, 3] * (x[:, 1] - x[:, 0])], 1)
    np.testing.assert_allclose(out[1:], want[1:], rtol=1e-12)
    assert np.isnan(out[0, 2])                    # pow(0, 0) = exp2(0 * -inf) = NaN (D3D pow)


def test_vector_intrinsics_match_numpy():
    src = """float4 PS(float3 i : TEXCOORD0, float3 n : TEXCOORD1) : COLOR0 {
        float3 nn = normalize(n);
        float3 r = reflect(i, nn);
        float3 t = refract(normalize(i), nn, 0.7);
        return float4(r + t + cross(i, n), dot(i, n) + length(i) + distance(i, n));
    }"""
    i, n = u(N, 3), u(N, 3)
    out = color(src, {"TEXCOORD0": i, "TEXCOORD1": n})
    nn = n / np.linalg.norm(n, axis=1, keepdims=True)
    r = i - 2 * np.sum(nn * i, 1, keepdims=True) * nn
    ii = i / np.linalg.norm(i, axis=1, keepdims=True)
    d = np.sum(nn * ii, 1, keepdims=True)
    k = 1 - 0.49 * (1 - d * d)
    t = np.where(k < 0, 0, 0.7 * ii - (0.7 * d + np.sqrt(np.maximum(k, 0))) * nn)
    np.testing.assert_allclose(out[:, :3], r + t + np.cross(i, n), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out[:, 3], np.sum(i * n, 1) + np.linalg.norm(i, axis=1)
                               + np.linalg.norm(i - n, axis=1), rtol=1e-12)


def test_round_frac_and_profiles():
    src = "float4 PS(float4 x : TEXCOORD0) : COLOR0 { return float4(round(x.x), frac(x.y), " \
          "trunc(x.z), sign(x.w)); }"
    x = np.array([[2.5, -1.25, -1.7, -3.0], [-0.5, 2.75, 1.7, 0.0]])
    comp = api.front_end(src, path="t.fx")
    sm3 = Interpreter(comp.checked).run(entry_stage(comp, "PS", "ps_3_0"), {"TEXCOORD0": x}, 2)
    sm4 = Interpreter(comp.checked).run(entry_stage(comp, "PS", "ps_4_0"), {"TEXCOORD0": x}, 2)
    # round ties to even in every profile, as the emitted roundEven (it was floor(x + 0.5) at
    # SM2/3 here, so `fxc accuracy` counted the convention as error)
    np.testing.assert_array_equal(sm3.outputs["COLOR0"][:, 0], [2.0, -0.0])
    np.testing.assert_array_equal(sm4.outputs["COLOR0"][:, 0], [2.0, -0.0])
    np.testing.assert_array_equal(sm4.outputs["COLOR0"][:, 1:],
                                  [[0.75, -1.0, -1.0], [0.75, 1.0, 0.0]])


def test_swizzles_read_write_and_matrix_swizzles():
    src = """float3x3 M;
    float4 PS(float4 v : TEXCOORD0) : COLOR0 {
        float4 o = v.wzyx;
        o.xz = v.yy * 2;
        o.w += M._m01_m10.x + M._12 + M[2].y;
        return o;
    }"""
    v = u(N, 4)
    m = np.arange(9.0).reshape(3, 3)
    comp = api.front_end(src, path="t.fx")
    out = Interpreter(comp.checked, uniforms={"M": m.ravel()}).run(
        entry_stage(comp, "PS", "ps_3_0"), {"TEXCOORD0": v}, N).outputs["COLOR0"]
    want = v[:, [3, 2, 1, 0]].copy()
    want[:, 0] = want[:, 2] = v[:, 1] * 2
    want[:, 3] += m[0, 1] + m[0, 1] + m[2, 1]          # _12 is one-based: row 0, col 1
    np.testing.assert_allclose(out, want)


def test_out_and_inout_params_and_structs():
    src = """struct S { float a; float3 b; };
    void split(float4 x, out float s, inout float3 acc) { s = x.x + x.y; acc += x.yzw; }
    S make(float k) { S r; r.a = k; r.b = float3(k, 2 * k, 3 * k); return r; }
    float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        float s; float3 acc = 1;
        split(x, s, acc);
        S q = make(s);
        return float4(acc + q.b, q.a);
    }"""
    x = u(N, 4)
    out = color(src, {"TEXCOORD0": x})
    s = x[:, 0] + x[:, 1]
    np.testing.assert_allclose(out[:, :3], 1 + x[:, 1:] + s[:, None] * [1, 2, 3])
    np.testing.assert_allclose(out[:, 3], s)


def test_loops_with_per_lane_trip_counts_break_continue():
    src = """float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        int n = (int)x.x;
        float acc = 0;
        for (int i = 0; i < n; i++) {
            if (i == 2) continue;
            if (i >= 6) break;
            acc += i;
        }
        int k = 0;
        while (k < 3) { k++; }
        return float4(acc, k, 0, 0);
    }"""
    x = np.zeros((10, 4))
    x[:, 0] = np.arange(10)
    out = color(src, {"TEXCOORD0": x}, n=10)
    want = [sum(i for i in range(min(n, 6)) if i != 2) for n in range(10)]
    np.testing.assert_array_equal(out[:, 0], want)
    np.testing.assert_array_equal(out[:, 1], 3)


def test_discard_mask_and_early_return():
    src = """float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        if (x.x < 0) discard;
        clip(x.y);
        if (x.z > 0.5) return 1;
        return 0.25;
    }"""
    x = u(N, 4)
    res = run(src, {"TEXCOORD0": x})
    np.testing.assert_array_equal(res.discarded, (x[:, 0] < 0) | (x[:, 1] < 0))
    keep = ~res.discarded
    np.testing.assert_array_equal(res.outputs["COLOR0"][keep, 0],
                                  np.where(x[keep, 2] > 0.5, 1.0, 0.25))


def test_switch_and_conditional_operator():
    src = """float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        int c = (int)x.x;
        float r = 0;
        switch (c) { case 0: r = 10; break; case 1: r = 20; case 2: r += 1; break;
                     default: r = -1; }
        float3 v = x.yzw > 0 ? x.yzw : -x.yzw;
        return float4(r, v);
    }"""
    x = np.zeros((5, 4))
    x[:, 0] = [0, 1, 2, 3, 7]
    x[:, 1:] = u(5, 3)
    out = color(src, {"TEXCOORD0": x}, n=5)
    np.testing.assert_array_equal(out[:, 0], [10, 21, 1, -1, -1])
    np.testing.assert_allclose(out[:, 1:], np.abs(x[:, 1:]))   # per-component select


def test_float32_mode_rounds_like_the_gpu():
    src = "float4 PS(float4 x : TEXCOORD0) : COLOR0 { return x * 3.0 + 1.0 / 3.0; }"
    x = u(N, 4)
    f64 = color(src, {"TEXCOORD0": x})
    f32 = color(src, {"TEXCOORD0": x}, precision="float32")
    assert f32.dtype == np.float32 and f64.dtype == np.float64
    x32 = x.astype(np.float32)
    np.testing.assert_array_equal(f32, x32 * np.float32(3.0) + np.float32(1.0) / np.float32(3.0))
    np.testing.assert_allclose(f64, x * 3 + 1 / 3, rtol=1e-15)


def test_nan_origin_is_located_at_its_first_expression():
    src = ("float4 PS(float3 n : TEXCOORD0) : COLOR0\n"
           "{\n"
           "    float3 d = normalize(n);\n"
           "    return float4(d * 2.0, 1.0 / n.x);\n"
           "}\n")
    n = u(N, 3)
    n[3] = 0.0
    res = run(src, {"TEXCOORD0": n})
    by_text = {e.text: e for e in res.events}
    assert set(by_text) == {"normalize(n)", "1.0 / n.x"}    # d * 2.0 only propagates the NaN
    ev = by_text["normalize(n)"]
    assert (ev.file, ev.line, ev.col, ev.kind, ev.lanes) == ("t.fx", 3, 16, "NaN", 1)
    assert ev.mask[3] and ev.first[3]
    div = by_text["1.0 / n.x"]
    assert (div.line, div.col, div.kind) == (4, 28, "Inf")
    assert not div.first[3]                 # lane 3 was already NaN (normalize came first)


def test_guarded_branch_lanes_are_not_reported():
    src = """float4 PS(float3 n : TEXCOORD0) : COLOR0 {
        float l = length(n);
        float3 d = l > 0 ? n / l : float3(0, 0, 1);
        if (l > 0) d += normalize(n);
        return float4(d, 1);
    }"""
    n = u(N, 3)
    n[:8] = 0.0
    res = run(src, {"TEXCOORD0": n})
    assert res.events == []
    assert np.isfinite(res.outputs["COLOR0"]).all()


def test_texture_sampling_nearest_bilinear_wrap_clamp():
    src = """texture T; sampler2D S = sampler_state { Texture = <T>; MinFilter = LINEAR;
        MagFilter = LINEAR; AddressU = CLAMP; AddressV = WRAP; };
    sampler2D P = sampler_state { Texture = <T>; };
    float4 PS(float2 uv : TEXCOORD0) : COLOR0 { return tex2D(S, uv) * 10 + tex2D(P, uv); }"""
    img = RNG.uniform(0, 1, (4, 4, 4))
    uv = np.array([[0.125, 0.125], [0.25, 0.125], [1.5, 1.125], [-0.3, 0.6]])
    comp = api.front_end(src, path="t.fx")
    it = Interpreter(comp.checked)
    it.sampler.images["T"] = img
    out = it.run(entry_stage(comp, "PS", "ps_3_0"), {"TEXCOORD0": uv}, 4).outputs["COLOR0"]
    # texel centres: (0.125, 0.125) is texel (0, 0) exactly; u = 0.25 halfway to texel 1
    lin = np.stack([img[0, 0], (img[0, 0] + img[0, 1]) / 2, img[0, 3]], 0)
    near = np.stack([img[0, 0], img[0, 1], img[0, 2]], 0)   # wrap: 1.5 -> 0.5 -> texel 2
    np.testing.assert_allclose(out[:3], lin * 10 + near)
    # clamped u < 0 reads column 0; wrapped v = 0.6 -> row 2 (nearest), row 1.9 (linear)
    fy = 0.6 * 4 - 0.5
    want_lin = img[1, 0] * (1 - (fy - 1)) + img[2, 0] * (fy - 1)
    np.testing.assert_allclose(out[3], want_lin * 10 + img[2, (int(np.floor(-0.3 * 4)) % 4)])


def test_image_sampler_direct_nearest_wrap():
    img = np.arange(2 * 3 * 4, dtype=float).reshape(2, 3, 4)
    s = ImageSampler(images={"t": img})
    out = s("s", "t", "2D", np.array([[0.1, 0.1], [1.9, 0.9], [-0.1, 0.1]]), None)
    np.testing.assert_array_equal(out, [img[0, 0], img[1, 2], img[0, 2]])


def test_entry_inputs_and_struct_outputs():
    src = """struct VSIn { float4 p : POSITION; float3 n : NORMAL; };
    struct VSOut { float4 p : POSITION; float3 n : TEXCOORD1; };
    float4x4 W;
    VSOut VS(VSIn IN) { VSOut o; o.p = mul(IN.p, W); o.n = IN.n * 2; return o; }"""
    comp = api.front_end(src, path="t.fx")
    it = Interpreter(comp.checked)
    ir = entry_stage(comp, "VS", "vs_3_0")
    assert [(v.semantic, input_name(ir, v)) for v in ir.inputs] == [("POSITION0", "IN.p"),
                                                                    ("NORMAL0", "IN.n")]
    p, n = u(N, 4), u(N, 3)
    res = it.run(ir, {"POSITION0": p, "NORMAL0": n}, N)
    np.testing.assert_allclose(res.outputs["POSITION0"], p)     # W without a value: identity
    # the float3 view written into its float4 register (IOVar.conv): w reads 1, as D3D's
    np.testing.assert_allclose(res.outputs["TEXCOORD1"], np.c_[n * 2, np.ones(N)])
    np.testing.assert_allclose(res.views["TEXCOORD1"], n * 2)


def test_static_globals_and_uniform_defaults():
    src = """static const float3 K[2] = { {1, 2, 3}, {4, 5, 6} };
    float Gain = 0.5;
    float4 PS(float4 x : TEXCOORD0) : COLOR0 { return float4(K[(int)x.x] * Gain, Gain); }"""
    x = np.zeros((2, 4))
    x[1, 0] = 1
    out = color(src, {"TEXCOORD0": x}, n=2)
    np.testing.assert_allclose(out, [[0.5, 1, 1.5, 0.5], [2, 2.5, 3, 0.5]])


@pytest.mark.parametrize("name,fn", [("exp2", np.exp2), ("log2", np.log2), ("sqrt", np.sqrt),
                                     ("rsqrt", lambda x: 1 / np.sqrt(x)),
                                     ("frac", lambda x: x - np.floor(x)), ("sin", np.sin),
                                     ("atan", np.arctan), ("degrees", np.degrees)])
def test_componentwise_intrinsics(name, fn):
    src = f"float4 PS(float4 x : TEXCOORD0) : COLOR0 {{ return {name}(x); }}"
    x = u(N, 4, lo=0.01, hi=4.0)
    np.testing.assert_allclose(color(src, {"TEXCOORD0": x}), fn(x), rtol=1e-14)


def test_for_effect_uses_parameter_initial_values_and_overrides(tmp_path):
    from fxc import load
    fx = tmp_path / "e.fx"
    fx.write_text("float3 Tint = {0.5, 0.25, 2.0}; float Gain = 3;\n"
                  "float4 PS(float4 c : COLOR0) : COLOR0 { return float4(c.rgb * Tint, Gain); }\n"
                  "technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    eff = load(fx)
    c = u(N, 4, lo=0, hi=1)
    ps = dict(pass_stages(eff._compilation, "T", "P"))["pixel"]
    out = Interpreter.for_effect(eff, uniforms={"Gain": 7.0}).run(ps, {"COLOR0": c}, N)
    np.testing.assert_allclose(out.outputs["COLOR0"][:, :3], c[:, :3] * [0.5, 0.25, 2.0])
    np.testing.assert_array_equal(out.outputs["COLOR0"][:, 3], 7.0)
    per_lane = np.arange(N, dtype=float)[:, None]          # (N, 1): one Gain per lane
    out = Interpreter.for_effect(eff, uniforms={"Gain": per_lane}).run(ps, {"COLOR0": c}, N)
    np.testing.assert_array_equal(out.outputs["COLOR0"][:, 3], np.arange(N))


def test_lvalues_arrays_of_structs_matrix_rows_and_integer_ops():
    src = """struct L { float3 c; float k; };
    float4 PS(float4 x : TEXCOORD0) : COLOR0 {
        L ls[3];
        int j = (int)x.w;                    // 0, 1 or 2: a per-lane index
        for (int i = 0; i < 3; i++) { ls[i].c = i; ls[i].k = 0; }
        ls[j].c.y = 10;
        ls[j].k += x.x;
        float2x2 m = float2x2(1, 2, 3, 4);
        m[1] = x.yz;
        int a = 7, b = -2;
        int q = a / b, r = a % b;           // truncate toward zero: -3, 1
        int bits = (a << 2) | (a & 3) ^ 1;
        float s, c;
        sincos(x.x, s, c);
        return float4(ls[j].c.y + ls[j].k + ls[(j + 1) % 3].c.y, m[1].x + m._11 + m._m10,
                      q * 100 + r + bits * 1000, s * s + c * c);
    }"""
    x = np.zeros((6, 4))
    x[:, 0] = u(6)
    x[:, 1:3] = u(6, 2)
    x[:, 3] = [0, 1, 2, 0, 1, 2]
    out = color(src, {"TEXCOORD0": x}, n=6, profile="ps_4_0")   # bitwise ops: SM4
    j = x[:, 3].astype(int)
    np.testing.assert_allclose(out[:, 0], 10 + x[:, 0] + (j + 1) % 3)   # other slots keep c = i
    np.testing.assert_allclose(out[:, 1], x[:, 1] + 1 + x[:, 1])         # m[1] = x.yz; _11 = 1
    bits = (7 << 2) | ((7 & 3) ^ 1)
    np.testing.assert_array_equal(out[:, 2], -3 * 100 + 1 + bits * 1000)
    np.testing.assert_allclose(out[:, 3], 1.0)


def test_index_is_evaluated_before_the_object():
    """D3D (SM2-SM4) evaluates ``a[i]``'s index before its object: in ``next()[next().x]``
    the index's call comes first, so it reads the counter's first value (index 1) and the
    object the second: (2.1, 2.2, 2.3, 2.4)[1]. The assignment in an index happens before
    the array is read (``x[x[1] = 0] -> x[0]``)."""
    src = """static float n = 0;
    float4 next() { n += 1; return float4(0.1, 0.2, 0.3, 0.4) + n; }
    float4 PS(float2 a : TEXCOORD0) : COLOR0
    {
        float x[2] = { a.x, a.y };
        float r = next()[next().x];
        return float4(r, x[x[1] = 0], n, 0);
    }"""
    a = u(N, 2)
    out = color(src, {"TEXCOORD0": a})
    np.testing.assert_allclose(out[:, 0], 2.2)
    np.testing.assert_allclose(out[:, 1], a[:, 0])
    np.testing.assert_allclose(out[:, 2], 2.0)


def test_assignments_to_casts_and_constructors():
    """A cast or constructor target writes the value's components, in order, into the
    components it designates (HLSL: the first components of the operand; a matrix view keeps
    the upper-left block; a scalar viewed as N components takes each in turn, so the last
    stays; a constructor's arguments one after another; a swizzle picks components)."""
    src = """float4 PS(float4 v : TEXCOORD0, float4 w : TEXCOORD1) : COLOR0
    {
        float4 p = {-1, -2, -3, -4};
        (float2)p = v.zw;
        (float)p.w = v.x;
        float3x3 m = 0;
        (float2x2)m = float2x2(v);
        ((float3x2)m)._m21_m20 = w.zw;
        float a = 0, b = 0, s = 0;
        float2(a, b) = w.yx;
        (float3)s = v.yxz;
        return p + float4(m[0][1] + m._m21 * 10, m[1][0] + m._m20 * 10, a - b * 100, s * 1000);
    }"""
    v, w = u(N, 4), u(N, 4)
    out = color(src, {"TEXCOORD0": v, "TEXCOORD1": w})
    p = np.stack([v[:, 2], v[:, 3], np.full(N, -3.0), v[:, 0]], axis=1)
    want = p + np.stack([v[:, 1] + w[:, 2] * 10, v[:, 2] + w[:, 3] * 10,
                         w[:, 1] - w[:, 0] * 100, v[:, 2] * 1000], axis=1)
    np.testing.assert_allclose(out, want, rtol=1e-12)
