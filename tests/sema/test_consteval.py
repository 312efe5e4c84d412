"""fxc.sema.consteval: folding initialisers the way HLSL does."""
import math

import numpy as np

import pytest

from fxc.sema import consteval
from fxc.api import front_end
from fxc.sema.consteval import NotConstant


def init_of(text, name):
    comp = front_end(text, path="t.fx", check=False)
    return next(v for v in comp.module.items if getattr(v, "name", None) == name).init


@pytest.mark.parametrize("expr, expected", [
    ("7 / 2", 3), ("-7 / 2", -3), ("-7 % 3", -1), ("7.0 / 2", 3.5), ("fmod(-0.5, 6.5)", -0.5),
    ("1 << 4 | 3", 19), ("true && !false", True), ("2 > 1 ? 10 : 20", 10),
    ("float3(1, 2, 3).zyx", [3.0, 2.0, 1.0]), ("float4(1, 2, 3, 4).a", 4.0),
    ("normalize(float3(3, 0, 4))", [0.6, 0.0, 0.8]), ("dot(float2(1, 2), float2(3, 4))", 11.0),
    ("lerp(0.0, 10.0, 0.25)", 2.5), ("saturate(float2(-1, 2))", [0.0, 1.0]),
    ("max(1, float2(0, 3))", [1.0, 3.0]), ("cross(float3(1,0,0), float3(0,1,0))", [0.0, 0.0, 1.0]),
    ("(int)3.9", 3), ("(float2)5", [5.0, 5.0]), ("float2(1, 2) * 2", [2.0, 4.0]),
])
def test_folds(expr, expected):
    got = consteval.evaluate(init_of(f"static const float x = {expr};", "x"))
    if isinstance(expected, list):
        assert got == pytest.approx(expected)
    else:
        assert got == pytest.approx(expected) and type(got) is type(expected)


def test_names_resolve_through_lookup():
    e = init_of("static const float x = k * 2 + radians(180);", "x")
    assert consteval.evaluate(e, {"k": 1.5}.get) == pytest.approx(3 + math.pi)


@pytest.mark.parametrize("expr", ["foo(1)", "1 / 0", "float3(1, 2)", "float2(1,2).xyz"])
def test_not_constant(expr):
    with pytest.raises(NotConstant):
        consteval.evaluate(init_of(f"static const float x = {expr};", "x"))


def test_shape_value():
    assert consteval.shape_value("float3", 1) == [1.0, 1.0, 1.0]
    assert consteval.shape_value("int", 2.7) == 2
    assert consteval.shape_value("bool2", [1, 0]) == [True, False]
    assert consteval.shape_value("float", 3, array_size=2) == [3.0, 3.0]
    assert consteval.type_shape("float3x4") == ("float", 3, 4)
    assert consteval.type_shape("MyStruct") is None


# --- one evaluator: the checker, the Effect, the GLSL and the interpreter agree -------------
# Each row: an int/float initialiser and HLSL's value (int32 wrap, shifts by the low 5 bits,
# truncating division, saturating float -> int, float32 arithmetic). Before one evaluator,
# `1 << 33` was 0 in the GLSL, 8589934592 in the Effect and 2 in the interpreter.
AGREE = [
    ("int", "1 << 33", 2),
    ("int", "1 << 32", 1),
    ("int", "-8 >> 33", -4),
    ("uint", "0xFFFFFFFFu >> 36", 0x0FFFFFFF),
    ("int", "2147483647 + 1", -2**31),
    # d3dcompiler folds signed + - * exactly and an out-of-range result is INT_MIN (x86's
    # conversion of a double that does not fit); uint arithmetic wraps
    ("int", "3000000000 + 3000000000", -2**31),
    ("int", "65536 * 65536", -2**31),
    ("int", "-2000000000 - 2000000000", -2**31),
    ("uint", "3000000000u + 3000000000u", 1705032704),
    ("uint", "3000000000 + 3000000000", 2**31),
    ("int", "-2147483648 / -1", -2**31),
    ("int", "-7 / 2", -3),
    ("int", "-7 % 2", -1),
    ("uint", "-1", 2**32 - 1),
    ("int", "3e9", 2**31 - 1),
    ("int", "-3e9", -2**31),
    ("int", "(int)-2.7", -2),
    ("float", "1.0 / 3", float(np.float32(1) / np.float32(3))),
    ("float", "0.1 + 0.2", float(np.float32(0.1) + np.float32(0.2))),
    ("float", "16777217", 16777216.0),
    ("float", "sqrt(2.0)", float(np.sqrt(np.float32(2)))),
]


@pytest.mark.parametrize("ty, expr, want", AGREE, ids=[a[1] for a in AGREE])
def test_checker_effect_and_interpreter_fold_alike(ty, expr, want):
    from fxc import api
    from fxc.analysis.interp import Interpreter
    from fxc.analysis.stages import entry_stage
    src = (f"{ty} P = {expr};\nstatic const {ty} S = {expr};\n"
           "float4 PS() : COLOR0 { return float4(P, S, 0, 1); }\n"
           "technique T { pass p { PixelShader = compile ps_4_0 PS(); } }\n")
    effect = api.load(src, path="t.fx")
    checked = effect._compilation.checked
    assert checked.globals["S"].value.values == (want,)          # the checker's fold
    assert checked.globals["P"].value.values == (want,)
    (param,) = effect.parameters                                   # the Effect's value
    assert type(param.initial) is type(want)
    if ty == "float":          # a float32 value, written as the shortest decimal reading back
        assert np.float32(param.initial) == np.float32(want)
    else:
        assert param.initial == want
    ps = entry_stage(effect._compilation, "PS", "ps_4_0")
    out = Interpreter(checked).run(ps, {}, 1).outputs["COLOR0"][0]
    # the interpreter evaluates the static's initialiser itself (float64 for floats)
    if ty == "float":
        assert out[1] == pytest.approx(want, rel=1e-6)
    else:
        assert out[1] == want


def test_glsl_writes_the_folded_int():
    from fxc import api
    effect = api.load("static const int S = 1 << 33;\nint K = -8 >> 33;\n"
                      "float4 PS() : COLOR0 { return float4(K, S, 0, 1); }\n"
                      "technique T { pass p { PixelShader = compile ps_4_0 PS(); } }\n",
                      path="t.fx")
    frag = effect.compile("T", "p").fragment.code
    assert "const int S = 2;" in frag and "uniform int K = -4;" in frag
