"""Host values of arrays, structs and matrices (``LoadedEffect.set``, fxc/runtime/values.py):
checked as set against the parameter's HLSL type, and drawn as set.

A new-user trial: ``fx.set("lights", [{...}] * 3)`` was accepted and the next render raised a
bare TypeError; ``[1.0, 2.0]`` for a ``Light[3]``, ``[1, 2, 3]`` for a float4x4 and 2, 20 or
0.5 for a float[9] were accepted and drawn wrong without a word; ``lights[0].position`` (a
uniform name the manifest lists) was "no parameter". Pixels are compared with numpy's result of
the pixel shader's formula on a float target (values exactly representable in float32).
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from fxc.diagnostics import FxcError
from fxc.runtime import Runtime

FX = """
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
                                 string ScriptOutput = "color"; string Script = "Technique=L;"; > = 0.8;
struct Light { float3 position; float3 color; float range; };
Light lights[3];
float weights[4] = { 0, 0, 0, 0 };
float4x4 M;
float4 VS(float4 p : POSITION) : POSITION { return p; }
// Reads lights[2] only: where lights[2].color lies in the flat value must not depend on which
// members the program lists.
float4 PSL() : COLOR { return float4(lights[2].color * lights[2].range, weights[3]); }
float4 PSM() : COLOR { return mul(float4(1, 0.5, 0.25, 0.125), M); }
technique L { pass P < string Script = "Draw=Buffer;"; > { ZEnable = false; CullMode = None;
    VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PSL(); } }
technique T2 { pass P < string Script = "Draw=Buffer;"; > { ZEnable = false; CullMode = None;
    VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PSM(); } }
"""

LIGHTS = [{"position": (0, 0, -1), "color": (1, 1, 1), "range": 0.5},
          {"position": (1, 2, 3), "color": (0.5, 0.5, 0.5), "range": 2},
          {"position": (4, 5, 6), "color": (0.25, 0.5, 1), "range": 0.5}]


@pytest.fixture()
def fx(tmp_path):
    path = tmp_path / "values.fx"
    path.write_text(FX)
    return Runtime().load(path)


def pixel(fx, technique: str) -> np.ndarray:
    out = fx.technique(technique).render(size=(4, 4), format="A32B32G32R32F")
    assert np.all(out == out[0, 0])
    return out[0, 0]


def test_an_array_of_structs_takes_dicts_or_its_flat_numbers_and_one_member_by_its_name(fx):
    fx.set("lights", LIGHTS)
    fx.set("weights", [0, 0, 0, 0.75])
    assert np.array_equal(pixel(fx, "L"), [0.125, 0.25, 0.5, 0.75])
    flat = [x for light in LIGHTS for k in ("position", "color", "range")
            for x in np.atleast_1d(light[k])]
    assert len(flat) == 21
    fx.set("lights", [0.0] * 21)
    assert np.array_equal(pixel(fx, "L"), [0, 0, 0, 0.75])
    fx.set("lights", flat)                  # the initialiser's form: numbers in member order
    assert np.array_equal(pixel(fx, "L"), [0.125, 0.25, 0.5, 0.75])
    fx.set("lights[2].color", (1, 0.5, 0.25))   # the manifest's uniform names
    fx.set("lights[2].range", 2)
    fx.set("weights[3]", 0.25)
    assert np.array_equal(pixel(fx, "L"), [2, 1, 0.5, 0.25])
    fx.set("lights[2]", LIGHTS[2])          # one element, as its struct takes it
    assert np.array_equal(pixel(fx, "L"), [0.125, 0.25, 0.5, 0.25])
    assert fx.get("lights")[7:14] == [1, 2, 3, 0.5, 0.5, 0.5, 2]     # lights[1], untouched
    fx.set("lights", [LIGHTS[1]])           # the first element only: lights[1], [2] kept
    assert np.array_equal(pixel(fx, "L"), [0.125, 0.25, 0.5, 0.25])
    assert fx.get("lights")[:14] == [1, 2, 3, 0.5, 0.5, 0.5, 2] * 2


def test_a_matrix_takes_16_numbers_4_rows_of_4_or_an_array_row_by_row(fx):
    m = np.arange(16, dtype=np.float64).reshape(4, 4) / 64
    want = np.array([1, 0.5, 0.25, 0.125]) @ m         # mul(v, M), M as written row by row
    for value in (m.reshape(-1).tolist(), m.tolist(), m):
        fx.set("M", value)
        assert np.array_equal(pixel(fx, "T2"), want.astype(np.float32))
    fx.set("M", 0.5)                        # one for all, as HLSL promotes a scalar
    assert np.array_equal(pixel(fx, "T2"), [0.9375] * 4)


@pytest.mark.parametrize("name, value, message", [
    ("lights", [1.0, 2.0], re.escape("'lights' (Light[3]): expected 21 numbers or 3 values of "
                                     "Light (or the first K: K*7 numbers or K values), got 2 "
                                     "numbers ([1.0, 2.0])")),
    ("lights", [0.0] * 8, r"'lights' \(Light\[3\]\): expected 21 numbers .*got 8 numbers"),
    ("lights", [0.0] * 28, r"'lights' \(Light\[3\]\): expected 21 numbers .*got 28 numbers"),
    ("lights", LIGHTS * 2, re.escape("'lights' (Light[3]): expected 21 numbers or 3 values of "
                                     "Light")),
    ("lights", [{"position": 0, "color": 1}] * 3,
     re.escape("'lights[0]' (Light): expected a dict of position (float3), color (float3), range "
               "(float), or 7 numbers in member order; no value for 'range' (set one member as "
               "'lights[0].range')")),
    ("lights", [dict(LIGHTS[0], radius=1)] * 3, r"'lights\[0\]' \(Light\): .*no member 'radius'"),
    ("lights", [dict(LIGHTS[0], color=(1, 1))] * 3,
     r"'lights\[0\].color' \(float3\): expected 3 numbers \(or 1 for all\), got 2 numbers"),
    ("lights[0].position", (1, 2), r"'lights\[0\].position' \(float3\): expected 3 numbers"),
    ("M", [1, 2, 3], re.escape("'M' (float4x4): expected 16 numbers or 4 rows of 4 (or 1 for "
                               "all), got 3 numbers")),
    ("M", np.zeros((2, 8)), r"'M' \(float4x4\): expected 16 numbers or 4 rows of 4"),
    ("weights", [1.0] * 20, re.escape("'weights' (float[4]): expected 4 numbers (or the first K, "
                                      "in a list), got 20 numbers")),
    ("weights", [1.0] * 5, r"'weights' \(float\[4\]\): expected 4 numbers .*got 5 numbers"),
    ("weights", 0.5, r"'weights' \(float\[4\]\): expected 4 numbers .*got 0.5"),
    ("weights", [], r"'weights' \(float\[4\]\): expected 4 numbers .*got 0 numbers"),
    ("weights", "1 2 3 4 5", r"'weights' \(float\[4\]\): expected 4 numbers"),
    ("weights[1]", [1, 2], r"'weights\[1\]' \(float\): expected 1 number"),
])
def test_a_value_that_does_not_fit_its_type_is_refused_as_set(fx, name, value, message):
    with pytest.raises(FxcError, match="E0614") as e:
        fx.set(name, value)
    assert re.search(message, str(e.value)), str(e.value)
    assert "lights" not in fx.values and "weights" not in fx.values and "M" not in fx.values


def test_a_part_the_parameter_does_not_have_is_no_parameter(fx):
    for name in ("lights[3].color", "lights[0].colour", "weights[4]", "weights.x", "M[0]"):
        with pytest.raises(FxcError, match=re.escape(f"no parameter or semantic '{name}'")):
            fx.set(name, 1)
        assert fx.set(name, 1, strict=False) is False


def test_what_worked_before_still_does(fx):
    fx.set("weights", "0 0 0 0.5")
    fx.set("weights", np.array([0, 0, 0, 0.5]))
    fx.set("lights", np.zeros((3, 7)))
    assert np.array_equal(pixel(fx, "L"), [0, 0, 0, 0.5])


# D3DX hosts: Set*Array with a Count below the array's length (skinning uploads the bones in
# use), SetMatrix's 16 floats for a smaller matrix. Both were E0614 after fx.set began checking.
SKIN = """
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
                                 string ScriptOutput = "color"; string Script = "Technique=B;"; > = 0.8;
float4x4 bones[4];
float4x3 bones3[4];
float w[4] = { 0.5, 0.25, 0.125, 1 };
float3x3 R;
float4x3 Q;
static const float4 V = float4(1, 0.5, 0.25, 0.125);
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PSB() : COLOR { return mul(V, bones[0]) + 2 * mul(V, bones[1]) + 4 * mul(V, bones[2])
                              + 8 * mul(V, bones[3]); }
float4 PSC() : COLOR { return float4(mul(V, bones3[0]) + 2 * mul(V, bones3[1])
                                     + 4 * mul(V, bones3[2]) + 8 * mul(V, bones3[3]),
                                     dot(float4(w[0], w[1], w[2], w[3]), float4(1, 2, 4, 8))); }
float4 PSR() : COLOR { return float4(mul(V.xyz, R), 0); }
float4 PSQ() : COLOR { return float4(mul(V, Q), 0); }
#define T(n, ps) technique n { pass P < string Script = "Draw=Buffer;"; > { ZEnable = false; \\
    CullMode = None; VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 ps(); } }
T(B, PSB)
T(C, PSC)
T(TR, PSR)
T(TQ, PSQ)
"""

V = np.array([1, 0.5, 0.25, 0.125])
SCALE = np.array([1, 2, 4, 8])


@pytest.fixture()
def skin(tmp_path):
    path = tmp_path / "skin.fx"
    path.write_text(SKIN)
    return Runtime().load(path)


def bone(i: int) -> np.ndarray:
    """A 4x4 whose numbers (k/64) are exact in float32, different for each bone."""
    return (np.arange(16, dtype=np.float64).reshape(4, 4) + 16 * i) / 64


def test_an_array_takes_its_first_elements_and_keeps_the_rest_as_set_float_array_does(skin):
    ident, moved = np.eye(4), bone(1)
    skin.set("bones", np.stack([bone(i) for i in range(4)]))
    skin.set("bones", np.stack([ident, moved]))             # the 2 bones in use
    want = sum(s * (V @ m) for s, m in zip(SCALE, [ident, moved, bone(2), bone(3)]))
    assert np.array_equal(pixel(skin, "B"), want.astype(np.float32))
    skin.set("bones", np.stack([bone(3)]).reshape(-1).tolist())   # 16 numbers flat: bones[0]
    want = sum(s * (V @ m) for s, m in zip(SCALE, [bone(3), moved, bone(2), bone(3)]))
    assert np.array_equal(pixel(skin, "B"), want.astype(np.float32))

    # float4x3: the 4x4s' top-left 4x3 blocks (three 4x4s are 3 bones, not 48 numbers), or 12
    # numbers a bone flat; w keeps its initial w[2], w[3].
    skin.set("bones3", np.stack([bone(i) for i in range(4)]))
    skin.set("bones3", np.stack([ident, moved, ident]))
    skin.set("w", [2, 4])
    rgb = sum(s * (V @ m[:, :3]) for s, m in zip(SCALE, [ident, moved, ident, bone(3)]))
    a = np.dot([2, 4, 0.125, 1], SCALE)
    assert np.array_equal(pixel(skin, "C"), np.append(rgb, a).astype(np.float32))
    skin.set("bones3", moved[:, :3].reshape(-1))
    skin.set("w", "8, 4")
    rgb = sum(s * (V @ m[:, :3]) for s, m in zip(SCALE, [moved, moved, ident, bone(3)]))
    a = np.dot([8, 4, 0.125, 1], SCALE)
    assert np.array_equal(pixel(skin, "C"), np.append(rgb, a).astype(np.float32))


@pytest.mark.parametrize("name, value, message", [
    ("bones", np.zeros((5, 4, 4)), re.escape("'bones' (float4x4[4]): expected 64 numbers or 4 "
                                             "values of float4x4 (or the first K: K*16 numbers "
                                             "or K values), got 80 numbers")),
    ("bones", [0.0] * 20, r"'bones' \(float4x4\[4\]\): expected 64 numbers .*got 20 numbers"),
    ("bones3", [0.0] * 16, r"'bones3' \(float4x3\[4\]\): expected 48 numbers .*got 16 numbers"),
    ("bones3", np.zeros((2, 3, 3)), r"'bones3\[0\]' \(float4x3\): expected 12 numbers"),
    ("R", [0.0] * 15, r"'R' \(float3x3\): expected 9 numbers or 3 rows of 3 \(or a 4x4\)"),
])
def test_more_elements_or_part_of_one_is_still_refused(skin, name, value, message):
    with pytest.raises(FxcError, match="E0614") as e:
        skin.set(name, value)
    assert re.search(message, str(e.value)), str(e.value)
    assert name not in skin.values


def test_16_numbers_flat_are_a_4x4_whose_top_left_block_a_smaller_matrix_takes(skin):
    m = bone(0)
    for value in (m.reshape(-1).tolist(), m.reshape(-1), " ".join(map(str, m.reshape(-1)))):
        skin.set("R", value)
        assert np.array_equal(pixel(skin, "TR"), np.append(V[:3] @ m[:3, :3], 0).astype(np.float32))
        skin.set("Q", value)
        assert np.array_equal(pixel(skin, "TQ"), np.append(V @ m[:, :3], 0).astype(np.float32))
    skin.set("R", m[:3, :3].reshape(-1))                     # its own 9 stay row by row
    assert np.array_equal(pixel(skin, "TR"), np.append(V[:3] @ m[:3, :3], 0).astype(np.float32))
