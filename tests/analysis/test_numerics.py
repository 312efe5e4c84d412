"""Stability and accuracy analyses (fxc/analysis/numerics.py) and their commands (fxc/cli/numerics.py)."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from fxc import cli
from fxc.analysis import numerics

import needs

HERE = pathlib.Path(__file__).parents[1]
FX = HERE / "fx" / "numerics"
SAMPLES = HERE.parent / "samples"


def _where(rep: numerics.StabilityReport) -> dict[str, numerics.Issue]:
    return {f"{i.line}:{i.col}": i for i in rep.issues}


def _triggers(i: numerics.Issue) -> set[tuple[str, str]]:
    return {(t.input, t.value) for t in i.triggers}


def test_stability_finds_each_unsafe_line_and_its_trigger():
    rep = numerics.stability(FX / "unsafe.fx")
    got = _where(rep)
    # normalize(n) line 4 col 16; 1.0 / uv.x line 5 col 15; sqrt line 6; log line 7.
    assert set(got) == {"4:16", "5:15", "6:15", "7:15"}
    norm, div, sqrt, log = got["4:16"], got["5:15"], got["6:15"], got["7:15"]
    assert norm.expression == "normalize(n)" and norm.kind == "NaN"
    assert ("n", "0") in _triggers(norm) and not norm.ordinary     # the zero-length vector
    assert div.expression == "1.0 / uv.x" and div.kind == "Inf" and ("uv", "0") in _triggers(div)
    assert sqrt.kind == "NaN" and sqrt.ordinary           # uv.y - 2 < 0 for every ordinary input
    assert log.expression == "log(abs(uv.z))" and log.kind == "Inf"
    assert ("uv", "0") in _triggers(log) and not log.ordinary
    assert all(i.file.endswith("unsafe.fx") and i.stage == "pixel" for i in rep.issues)


def test_stability_reports_nothing_for_the_guarded_shader_in_float64():
    assert numerics.stability(FX / "safe.fx", precision="float64").issues == []


def test_stability_float32_finds_length_overflow_on_huge_vectors():
    # In float32, dot(v, v) overflows for |v| > 1.8e19: the guarded shader's length() is Inf.
    rep = numerics.stability(FX / "safe.fx")
    assert [(i.line, i.expression, i.kind) for i in rep.issues] == [(6, "length(v)", "Inf")]
    assert _triggers(rep.issues[0]) == {("n", "1e38"), ("n", "-1e38")}


def test_stability_on_phong_sample_points_at_normalize_of_the_normal():
    path = SAMPLES / "phong.fx"
    text = path.read_text().splitlines()
    line = next(i for i, t in enumerate(text, 1) if "normalize(IN.normal)" in t)
    col = text[line - 1].index("normalize(IN.normal)") + 1
    rep = numerics.stability(path)
    hit = [i for i in rep.issues if (i.line, i.col) == (line, col)]
    assert hit and hit[0].stage == "pixel" and hit[0].kind == "NaN"
    assert ("IN.normal", "0") in _triggers(hit[0])
    assert not any(i.ordinary for i in rep.issues)   # ordinary inputs are fine in phong


def test_stability_cli_exit_codes_and_json(capsys):
    assert cli.main(["stability", str(FX / "unsafe.fx")]) == 0
    out = capsys.readouterr().out
    assert "unsafe.fx:4:16" in out and "normalize(n)" in out
    assert cli.main(["stability", str(FX / "unsafe.fx"), "--strict"]) == 1
    capsys.readouterr()
    assert cli.main(["stability", str(FX / "safe.fx"), "--strict", "--precision",
                     "float64"]) == 0
    capsys.readouterr()
    assert cli.main(["stability", str(FX / "unsafe.fx"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {i["where"].split("unsafe.fx:")[1] for i in data["issues"]} == \
        {"4:16", "5:15", "6:15", "7:15"}


def test_probe_lowering_reads_varyings_from_texel_fetches():
    # The accuracy probe is an option of lowering: the writer declares the varyings as plain
    # variables set from their textures, StageSource.probes lists them by semantic, and the
    # vertex stage is one viewport-covering triangle without attributes.
    from fxc import api
    from fxc.diagnostics import Diagnostics
    from fxc.back.glsl.program import lower_pass
    from fxc.program import ProbeInfo
    src = ("float4 VS(float4 p : POSITION, out float4 t : TEXCOORD0, out int4 k : TEXCOORD1)"
           " : POSITION { t = p; k = int4(p); return p; }\n"
           "float4 PS(float4 t : TEXCOORD0, nointerpolation int4 k : TEXCOORD1) : COLOR0"
           " { return t + k; }\n"
           "technique T { pass P { VertexShader = compile vs_4_0 VS(); "
           "PixelShader = compile ps_4_0 PS(); } }\n")
    comp = api.front_end(src, path="t.fx")
    plain = lower_pass(comp, "T", "P", "glsl330", Diagnostics())
    prog = lower_pass(comp, "T", "P", "glsl330", Diagnostics(), probe=True)
    assert plain.fragment is not None and prog.fragment is not None
    assert plain.fragment.probes == []
    assert prog.fragment.probes == [ProbeInfo("TEXCOORD0", "fxc_probe_TEXCOORD0", False, "v_TEXCOORD0"),
                                    ProbeInfo("TEXCOORD1", "fxc_probe_TEXCOORD1", True, "v_TEXCOORD1")]
    out = prog.fragment.code
    assert "in vec4 v_TEXCOORD0;" in plain.fragment.code and " in vec4 v_TEXCOORD0" not in out
    assert "uniform isampler2D fxc_probe_TEXCOORD1;\nivec4 v_TEXCOORD1;" in out
    assert "void main()\n{\n    v_TEXCOORD0 = vec4(texelFetch(fxc_probe_TEXCOORD0, " \
        "ivec2(gl_FragCoord.xy), 0));" in out
    assert prog.vertex is not None and plain.vertex is not None and plain.attributes
    assert prog.attributes == [] and " in " not in prog.vertex.code
    assert "gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);" in prog.vertex.code


def test_ulp_distance_counts_float32_steps():
    one = np.float32(1.0)
    nxt = np.nextafter(one, np.float32(2))
    assert numerics.ulp_distance(np.array([one, nxt, -0.0]), np.array([one, one, 0.0])).tolist() \
        == [0, 1, 0]
    assert numerics.ulp_distance(np.array([np.float32(-1e-45)]), np.array([1e-45])).tolist() == [2]


@pytest.fixture(scope="module")
def gl_ok():
    needs.gl_context()


def test_accuracy_arithmetic_shader_within_4_ulp(gl_ok):
    rep = numerics.accuracy(FX / "arith.fx", "T", size=(32, 32), reps=5)
    assert rep.lanes == 32 * 32 and rep.nonfinite_mismatch == 0
    # Arithmetic only: each op is correctly rounded on llvmpipe (division may be a*rcp(b)).
    assert rep.max_ulp <= 4, rep.worst
    assert rep.max_abs < 1e-5
    assert rep.wall_time_ms > 0 and (rep.gpu_time_ms is None or rep.gpu_time_ms > 0)
    w = rep.worst
    assert set(w["inputs"]) == {"a", "b"} and len(w["inputs"]["a"]) == 4
    # The worst pixel's reference is the float64 formula on its own (float32) inputs.
    a, b = np.array(w["inputs"]["a"]), np.array(w["inputs"]["b"])
    ref = a * b * 0.5 + [2.0, 2.5, 3.0, 1.5] + a / (np.abs(b) + 1)
    assert w["reference"] == pytest.approx(ref["xyzw".index(w["component"])], rel=1e-15)


def test_accuracy_phong_sample_reports_error_and_time(gl_ok):
    path = SAMPLES / "phong.fx"
    rep = numerics.accuracy(path, "Lighting", size=(32, 32), reps=3)
    assert rep.entry == "LightingPS" and rep.lanes == 32 * 32
    # pow(x, 32) amplifies float32 rounding ~32x: errors are small in absolute terms, and the
    # float32 interpreter shows the same order (the error is rounding, not a wrong formula).
    assert rep.max_abs < 1e-4 and 0 < rep.max_ulp < 2000
    assert rep.f32_max_ulp > 0 and rep.max_ulp < 10 * max(rep.f32_max_ulp, 16)
    assert rep.wall_time_ms > 0


def test_accuracy_cli_table(gl_ok, capsys):
    assert cli.main(["accuracy", str(FX / "arith.fx"), "-t", "T", "--size", "16x16",
                     "--reps", "3"]) == 0
    out = capsys.readouterr().out
    assert "time (GPU/wall)" in out and "max ulp" in out and "worst input" in out
    assert cli.main(["accuracy", str(FX / "arith.fx"), "-t", "Nope"]) == 1


@pytest.mark.parametrize("technique", ["Intrinsics", "Vectors", "Matrices", "Control"])
def test_differential_gpu_agrees_with_float64_interpreter(gl_ok, technique):
    # The compiled GLSL (fxc/ir/lower.py + fxc/back/glsl/writer.py) and the interpreter implement HLSL
    # independently; on O(1) values they must agree to float32 rounding (abs error < 5e-6).
    rep = numerics.accuracy(FX / "differential.fx", technique, size=(32, 32), reps=2)
    assert rep.nonfinite_mismatch == 0
    assert rep.max_abs < 5e-6, rep.worst
    if technique == "Control":      # discard when a.x < -0.8: ~10% of uniform [-1, 1] inputs
        assert 0.05 < 1 - rep.lanes / (32 * 32) < 0.15
    else:
        assert rep.lanes == 32 * 32


def test_accuracy_unwritten_varying_reads_0001_on_both_sides(gl_ok):
    rep = numerics.accuracy(FX / "missing_varying.fx", "T", size=(16, 16), reps=2)
    assert rep.max_abs == 0.0 and rep.lanes == 256
    assert rep.worst["inputs"]["c"] == [0.0, 0.0, 0.0, 1.0]


def test_stability_both_precisions_separates_float32_overflow_from_formula_issues():
    safe = numerics.stability(FX / "safe.fx", precision="both")
    assert [(i.expression, i.precision) for i in safe.issues] == [("length(v)", "float32")]
    unsafe = numerics.stability(FX / "unsafe.fx", precision="both")
    assert {i.precision for i in unsafe.issues} == {"both"}     # wrong in any precision


def test_accuracy_cli_says_not_available_without_a_gl_context(monkeypatch, capsys):
    import fxc.runtime.context as rc

    def no_context(gpu=None, **kw):   # numerics calls shared_context(gpu, current=False)
        raise RuntimeError("cannot create a headless OpenGL 3.3 context")
    monkeypatch.setattr(rc, "shared_context", no_context)
    assert cli.main(["accuracy", str(FX / "arith.fx"), "-t", "T"]) == 1
    err = capsys.readouterr().err
    assert "not available" in err and "OpenGL" in err


def test_accuracy_reports_what_the_interpreter_cannot_evaluate(tmp_path, capsys, monkeypatch):
    # An intrinsic whose table row has no reference is compiled but not interpreted: a located
    # E0560 at the entry's name, exit 1. (Every row has one today, so one is taken away.)
    import dataclasses
    from fxc.sema import intrinsics as I
    monkeypatch.setitem(I.TABLE, "dst", dataclasses.replace(I.TABLE["dst"], ref=None, fold=False))
    fx = tmp_path / "dst.fx"
    fx.write_text("float4 PS(float4 a : TEXCOORD0) : COLOR { return dst(a, a); }\n"
                  "technique T { pass P { PixelShader = compile ps_3_0 PS(); } }\n")
    from fxc import cli
    assert cli.main(["accuracy", str(fx), "-t", "T", "--size", "4x4"]) == 1
    err = capsys.readouterr().err
    assert f"{fx}:1:8: error[E0560]" in err and "'dst' is not interpreted" in err


def test_accuracy_compares_derivatives_in_quads(gl_ok, tmp_path):
    # ddx/ddy/fwidth/ddx_fine (ps_5_0: the fine form needs SM5) of a product of random
    # per-pixel inputs: the reference runs the
    # probe's pixels as the GPU's 2x2 quads, so both take the same neighbours' differences
    # (coarse and fine differ by O(1) on such inputs, and a reference without quads has 0).
    # Tolerance: float32 rounding of differences of values in [-1, 1] plus the emitted coarse
    # form's correction term: 1e-6.
    fx = tmp_path / "ddx.fx"
    fx.write_text("float4 PD(float2 uv : TEXCOORD0) : COLOR { float p = uv.x * uv.y;\n"
                  "    return float4(ddx(p), ddy(p), fwidth(p), ddx_fine(p)); }\n"
                  "technique D { pass P { PixelShader = compile ps_5_0 PD(); } }\n")
    rep = numerics.accuracy(fx, "D", size=(16, 12), reps=1)
    assert rep.lanes == 16 * 12 and rep.nonfinite_mismatch == 0
    assert rep.max_abs < 1e-6, rep.worst
    assert not any("ddx" in n for n in rep.notes)
    # A frame of odd size has no whole quads: the reference takes derivatives as 0, and says so.
    odd = numerics.accuracy(fx, "D", size=(5, 3), reps=1)
    assert any("ddx" in n and "not comparable" in n for n in odd.notes)
    assert odd.max_abs > 0.01


@pytest.mark.parametrize("size", ["abc", "-5x10", "0x4", "99999x2"])
def test_accuracy_rejects_a_bad_size_like_render_does(size, capsys):
    assert cli.main(["accuracy", str(HERE.parent / "samples" / "phong.fx"), "-t", "Lighting",
                     "--size", size]) == 1
    err = capsys.readouterr().err
    assert "error[E0605]" in err and "expected WxH" in err and "not available" not in err


def test_precision_loss_reports_the_cancellation_not_its_stable_rewrite():
    # cancel.fx: line 6 `1 - cos(x)` (cancels for small x), line 7 `2 * sin(h) * sin(h)`, the
    # same value computed stably. Only line 6 may be reported, at the subtraction (cos(x) is
    # accurate), triggered by the small input, with the stable form suggested.
    rep = numerics.stability(FX / "cancel.fx", bits=12)
    assert rep.issues == []
    assert [(x.line, x.col, x.expression) for x in rep.losses] == [(6, 17, "1 - cos(x)")]
    loss = rep.losses[0]
    assert (loss.trigger.input, loss.trigger.value) == ("uv", "1e-3")
    # Independent numbers: float32 cos(1e-3) rounds to 1 - 2**-21 (ulp 2**-24 below 1), so
    # 1 - cos gives 2**-21 = 4.768e-7 against 5.0e-7: relative error 0.0463, 24 + log2 = 19.6.
    x = np.float32(1e-3)
    f32 = np.float32(1) - np.cos(x)
    f64 = 1 - np.cos(np.float64(x))
    expect = 24 + np.log2(abs(float(f32) - f64) / f64)
    assert loss.bits == pytest.approx(expect, abs=0.05) and loss.bits > 12
    assert loss.float32 == [pytest.approx(float(f32))] and loss.float64 == [pytest.approx(f64)]
    assert loss.inputs["uv"][0] == pytest.approx(1e-3)
    assert loss.suggestion == "2 * sin(x / 2) * sin(x / 2)"
    # A higher threshold than the loss reports nothing; bits=None does not run the check.
    assert numerics.stability(FX / "cancel.fx", bits=20).losses == []
    off = numerics.stability(FX / "cancel.fx", bits=None)
    assert off.losses == [] and off.bits is None


def test_precision_loss_cli_table_json_and_strict(capsys):
    assert cli.main(["stability", str(FX / "cancel.fx")]) == 0
    out = capsys.readouterr().out
    assert "cancel.fx:6:17" in out and "1 - cos(x)" in out and "19.6" in out
    assert "cancel.fx:7:" not in out
    assert cli.main(["stability", str(FX / "cancel.fx"), "--json", "--bits", "12"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["bits"] == 12 and data["issues"] == []
    [loss] = data["losses"]
    assert loss["where"].endswith("cancel.fx:6:17") and loss["expression"] == "1 - cos(x)"
    assert loss["bits"] == pytest.approx(19.6, abs=0.05)
    assert loss["trigger"]["value"] == "1e-3"
    assert loss["suggestion"] == "2 * sin(x / 2) * sin(x / 2)"
    assert cli.main(["stability", str(FX / "cancel.fx"), "--strict"]) == 1
    capsys.readouterr()
    assert cli.main(["stability", str(FX / "cancel.fx"), "--strict", "--bits", "0"]) == 0
    capsys.readouterr()
