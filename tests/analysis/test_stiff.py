"""Planted stiff and ill-conditioned expressions (issue 14 items 3 and 4): each file under
tests/fx/numerics/stiff/ holds a known-unstable expression and its known-stable rewrite; only
the first may be reported by ``fxc stability``, at its line:column, with the bits lost that an
independent numpy float32/float64 computation of the same formula gives on the reported input,
and the stable form from ``fxc.analysis.stable_forms``."""
from __future__ import annotations

import pathlib
from typing import Callable

import numpy as np
import pytest

from fxc.analysis import numerics, stable_forms

FX = pathlib.Path(__file__).parents[1] / "fx" / "numerics" / "stiff"
F32, F64 = np.float32, np.float64


def _bits(v32: np.ndarray, v64: np.ndarray) -> float:
    """Bits of float32's 24 lost: all where float32 is NaN/Inf and float64 is not."""
    v32, v64 = np.atleast_1d(v32).astype(F64), np.atleast_1d(v64).astype(F64)
    if not np.isfinite(v32).all():
        assert np.isfinite(v64).all()
        return 24.0
    scale = np.abs(v64).max() if np.abs(v64).max() > 0 else np.abs(v32).max()
    err = np.abs(v32 - v64).max()
    return float(np.clip(24 + np.log2(err / scale), 0, 24)) if err else 0.0


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.sqrt((v * v).sum())


def _diffsq(uv: np.ndarray, t: type) -> np.ndarray:
    a, b = uv[0].astype(t), uv[1].astype(t)
    return a * a - b * b


def _length(uv: np.ndarray, t: type) -> np.ndarray:
    p = uv[:3].astype(t)
    return np.sqrt((p * p).sum())


def _pow(uv: np.ndarray, t: type) -> np.ndarray:
    n = _normalize(uv[:3].astype(t))
    d = t(1) - (n * n).sum()
    return np.exp2(t(2.5) * np.log2(d))        # D3D's pow


def _acos_or_asin(fn: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray, type],
                                                                       np.ndarray]:
    def f(uv: np.ndarray, t: type) -> np.ndarray:
        v = uv[:3].astype(t)
        return fn((_normalize(v) * _normalize(v * t(2))).sum())
    return f


def _normalize_tiny(uv: np.ndarray, t: type) -> np.ndarray:
    return _normalize(uv[:3].astype(t) * t(1e-25))


def _exp(uv: np.ndarray, t: type) -> np.ndarray:
    return np.exp(uv[0].astype(t) * t(100))


def _exp2(uv: np.ndarray, t: type) -> np.ndarray:
    return np.exp2(uv[1].astype(t) * t(200))


# file, unstable expression, its numpy formula, the stable form suggested, the lines of the
# stable rewrites (nothing may be reported there), the kind of the worst lane
CASES = [
    ("diffsq.fx", "a * a - b * b", _diffsq, "(a - b) * (a + b)", [7], "rounding"),
    ("length.fx", "length(p)", _length,
     "m * length(v / m) with v = p, m = max(abs(v.x), max(abs(v.y), abs(v.z)))", [7, 8], "Inf"),
    ("pow.fx", "pow(d, 2.5)", _pow,
     "pow(max(d, 0), 2.5)  (or pow(abs(d), 2.5) for a signed base)", [8], "NaN"),
    ("acos.fx", "acos(c)", _acos_or_asin(np.arccos),
     "acos(clamp(c, -1, 1)); " + stable_forms.ANGLE, [11, 12, 13], "NaN"),
    ("acos.fx", "asin(c)", _acos_or_asin(np.arcsin),
     "asin(clamp(c, -1, 1)); 1.5707963 - (the acos form: " + stable_forms.ANGLE + ")",
     [11, 12, 13], "NaN"),
    ("normalize.fx", "normalize(v)", _normalize_tiny,
     "normalize(v / m) with v = v, m = max(abs(v.x), max(abs(v.y), abs(v.z))) (m > 0)", [7, 8],
     "NaN"),
    ("exp.fx", "exp(x)", _exp, "exp(min(x, 88))", [9, 10], "Inf"),
    ("exp.fx", "exp2(y)", _exp2, "exp2(min(y, 127))", [9, 10], "Inf"),
]


def _locate(path: pathlib.Path, expr: str) -> tuple[int, int]:
    for i, line in enumerate(path.read_text().splitlines(), 1):
        if f"= {expr};" in line:
            return i, line.index(expr) + 1
    raise AssertionError(expr)


@pytest.fixture(scope="module")
def reports() -> dict[str, numerics.StabilityReport]:
    return {f: numerics.stability(FX / f, bits=12) for f in {c[0] for c in CASES}}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}:{c[1]}" for c in CASES])
def test_only_the_unstable_form_is_reported(case, reports):
    fname, expr, formula, stable, stable_lines, kind = case
    rep = reports[fname]
    line, col = _locate(FX / fname, expr)
    hit = [x for x in rep.losses if (x.line, x.col) == (line, col)]
    assert len(hit) == 1, [(x.where, x.expression) for x in rep.losses]
    loss = hit[0]
    assert loss.expression == expr and loss.file.endswith(fname) and loss.kind == kind
    assert loss.suggestion == stable
    # the bits lost, recomputed with numpy on the reported (float32-exact) input
    uv = np.asarray(loss.inputs["uv"], F64)
    assert (uv.astype(F32).astype(F64) == uv).all()
    v32, v64 = formula(uv.astype(F32), F32), formula(uv, F64)
    assert loss.bits == pytest.approx(_bits(v32, v64), abs=0.05) and loss.bits > 12
    assert np.allclose(np.atleast_1d(v64), loss.float64, rtol=1e-12, atol=0)
    with np.errstate(all="ignore"):
        assert np.array_equal(np.atleast_1d(v32).astype(F64), loss.float32, equal_nan=True)
    # the stable rewrite is never reported (no loss on its lines)
    assert not [x.where for x in rep.losses if x.line in stable_lines]


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_acos_asin_of_a_clamped_argument_are_not_reported():
    """acos/asin with the argument clamped into [-1, 1] (clamp with int or float bounds,
    saturate, nested min/max with constants) are the table's stable form: of the eight calls of
    acos_clamp.fx, on the same NaN-producing dot of unit vectors, only the two unclamped ones
    are reported."""
    path = FX / "acos_clamp.fx"
    rep = numerics.stability(path, bits=12)
    lines = path.read_text().splitlines()
    calls = {i for i, t in enumerate(lines, 1) if "acos(" in t or "asin(" in t}
    assert len(calls) == 8
    reported = {x.line: x for x in rep.losses if x.line in calls}
    assert set(reported) == {9, 10}, [(x.where, x.expression) for x in rep.losses]
    assert reported[9].expression == "acos(c)" and "NaN" in reported[9].kinds
    assert reported[10].expression == "asin(c)" and "NaN" in reported[10].kinds
    # the dot itself did round past 1 on the reported lane: float32's c is > 1, float64's is not
    uv = np.asarray(reported[9].inputs["uv"], F64)
    c32 = _acos_or_asin(lambda c: c)(uv.astype(F32), F32)
    c64 = _acos_or_asin(lambda c: c)(uv, F64)
    assert c32 > 1 >= c64


def test_clamped_to_domain_reads_the_bounds():
    from fxc.front import ast
    from fxc.source import Span
    sp = Span(0, 0)

    def call(name: str, *args: ast.Expr) -> ast.Call:
        return ast.Call(sp, name, tuple(args))

    def num(v: float) -> ast.FloatLit:
        return ast.FloatLit(sp, v, str(v))
    x = ast.Ident(sp, "x")

    def const(e: object) -> float | None:
        return e.value if isinstance(e, ast.FloatLit) else None
    ok = stable_forms.clamped_to_domain
    assert ok(call("acos", call("clamp", x, num(-1), num(1))), const)
    assert ok(call("asin", call("clamp", x, num(0), num(0.5))), const)
    assert ok(call("acos", call("saturate", x)), const)
    assert ok(call("acos", call("max", num(-1), call("min", x, num(1)))), const)
    assert not ok(call("acos", x), const)
    assert not ok(call("acos", call("clamp", x, num(-2), num(1))), const)
    assert not ok(call("acos", call("min", x, num(1))), const)        # no lower bound
    assert not ok(call("acos", call("clamp", x, x, num(1))), const)   # a bound not constant
    assert not ok(call("cos", call("saturate", x)), const)


def test_stable_forms_table_is_the_one_source():
    # every intrinsic row is a real intrinsic of the one intrinsic table, and every domain row
    # fixes a NaN
    from fxc.sema import intrinsics
    for name, row in stable_forms.TABLE.items():
        assert name in intrinsics.TABLE and row.name == name
        if row.domain is not None:
            assert "NaN" in row.kinds
    assert stable_forms.overflow_guard("exp") and not stable_forms.overflow_guard("length")


def test_a_saturate_that_went_the_other_way_taints_what_uses_it():
    # samples/pom.fx:175 was reported (24 bits at `ambientLightColor + diffuseInt * ...`) on
    # IN.eyeVec = 1e-38: float32 normalize(IN.eyeVec) is NaN there, the parallax ray samples
    # other texels, and saturate(dot(n, l)) is 0.78 in float32 but 0 in float64. A float64 value
    # of 0 gave "0 bits lost" (no scale), so diffuseInt looked accurate and the sum became the
    # origin. Our attribution bug, not a float32 loss nor a convention difference: a float64 0
    # against a float32 0.78 loses every bit.
    from fxc.analysis import precision
    assert precision.bits_lost(np.array([[0.78]]), np.array([[0.0]]), 0.0)[0] == 24.0
    assert precision.bits_lost(np.array([[1e-35]]), np.array([[0.0]]))[0] == 0.0   # underflow
    rep = numerics.stability(FX.parents[2].parent / "samples" / "pom.fx", bits=12)
    text = (FX.parents[2].parent / "samples" / "pom.fx").read_text().splitlines()
    line = next(i for i, t in enumerate(text, 1) if "ambientLightColor + diffuseInt" in t)
    assert not [x.where for x in rep.losses if x.line == line]
    # what remains are real float32 losses: normalize of 1e-38 vectors (dot underflows), and
    # the ray-march's `rayDepth - surface`, a cancellation of the accumulated rayDepth
    assert {x.expression for x in rep.losses if x.stage == "pixel"} == \
        {"normalize(IN.eyeVec)", "normalize(IN.lightVec)", "rayDepth - surface"}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_extremes_and_stable_forms_name_only_components_a_vector_has(tmp_path):
    """A float2 input's 'unit -z' extreme sets its y to -1: it is shown as 'unit -y' (it was
    'unit -z', which a float2 does not have); the scaled normalize/length form spells m with
    the components of the argument (a float2's m used abs(v.z), which does not compile)."""
    fx = tmp_path / "n2.fx"
    fx.write_text("float4 PS(float2 uv : TEXCOORD0, float4 c : COLOR0) : COLOR {\n"
                  "    float2 d = normalize(uv + float2(0, 1));\n"
                  "    return float4(d, length(c), 1);\n"
                  "}\n"
                  "technique Main { pass P0 { PixelShader = compile ps_3_0 PS(); } }\n")
    rep = numerics.stability(fx)
    nan = [i for i in rep.issues if i.line == 2]
    assert nan and {t.value for t in nan[0].triggers} == {"unit -y"}
    values = {t.value for i in rep.issues for t in i.triggers}
    assert "unit -z" not in values
    forms = {x.line: x.suggestion for x in rep.losses}
    assert "m = max(abs(v.x), abs(v.y)) (m > 0)" in forms[2]
    assert "m = max(abs(v.x), max(abs(v.y), max(abs(v.z), abs(v.w))))" in forms[3]
    assert stable_forms.max_abs(1) == "m = abs(v)"
