"""The float64 interpreter runs the stage IR the GLSL writer writes (issue 8): one lowering
decides what a stage means, and both readers follow it.

"Follow" is shown by planting an IR record that differs from what lowering decided (a pixel
input made ``missing``, an output register made integer, a compile argument's folded value
changed) and checking that the GLSL written from that IR, drawn on llvmpipe, and the
interpreter run on that IR both give the planted meaning, computed here with numpy. The
planting wraps ``fxc.ir.lower``'s entry points, which both the writer (fxc/back/glsl/program.py)
and the analyses (fxc/analysis/stages.py) call: they read the very same StageIR object.
Tolerance: exact (the values are small dyadic numbers, exact in float32).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
import pytest

from execgl import run
from fxc import api
from fxc.analysis.interp import Interpreter
from fxc.analysis.stages import entry_stage, pass_stages
from fxc.back.glsl.program import lower_entry, lower_pass
from fxc.diagnostics import Diagnostics
from fxc.ir import lower as L
from fxc.ir.stage import StageIR
from fxc.sema import types as T
from fxc.sema.consteval import Const
from fxc.sema.symbols import Convert

def _planted(monkeypatch: pytest.MonkeyPatch, plant: Callable[[StageIR], None]) -> list[StageIR]:
    """Make ``fxc.ir.lower`` hand out stages changed by ``plant``; returns those it gave."""
    given: list[StageIR] = []
    entry, pass_ = L.lower_entry_stage, L.lower_pass_stages

    def lower_entry_stage(*a: Any, **kw: Any) -> StageIR:
        ir = entry(*a, **kw)
        plant(ir)
        given.append(ir)
        return ir

    def lower_pass_stages(*a: Any, **kw: Any) -> L.LoweredPass:
        lp = pass_(*a, **kw)
        for ir in lp.stages:
            plant(ir)
            given.append(ir)
        return lp
    monkeypatch.setattr(L, "lower_entry_stage", lower_entry_stage)
    monkeypatch.setattr(L, "lower_pass_stages", lower_pass_stages)
    return given


def _entry_both(src: str, inputs: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, str]:
    """(GPU pixel, interpreter pixel, fragment GLSL) of ``main`` at ps_3_0."""
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330",
                       Diagnostics(source_map=comp.diagnostics.source_map))
    gpu = run(prog, size=(1, 1))[0, 0]
    res = Interpreter(comp.checked, track=False).run(entry_stage(comp, "main", "ps_3_0"),
                                                     inputs, 1)
    assert prog.fragment is not None
    return gpu, res.outputs["COLOR0"][0], prog.fragment.code


def test_an_output_conversion_is_applied_as_the_ir_says_by_both(monkeypatch):
    src = "float4 main() : COLOR0 { return float4(1.75, -1.5, 0.25, 2.5); }\n"

    def plant(ir: StageIR) -> None:
        for v in ir.outputs:       # the entry's float4 written into an int4 register
            assert v.conv is not None
            v.conv = Convert(v.conv.src, T.vec("int", 4), "output")
    _planted(monkeypatch, plant)
    gpu, ref, code = _entry_both(src, {})
    assert "out ivec4 o_COLOR0" in code and "ivec4(" in code
    want = np.trunc([1.75, -1.5, 0.25, 2.5])                     # float -> int truncates
    # the writer declares the register ivec4: the float target holds its integers' bits
    np.testing.assert_array_equal(gpu.view(np.int32), want)
    np.testing.assert_array_equal(ref, want)


def test_an_input_conversion_is_applied_as_the_ir_says_by_both(monkeypatch):
    src = "float4 main(float4 uv : TEXCOORD0) : COLOR0 { return uv; }\n"

    def plant(ir: StageIR) -> None:
        for v in ir.inputs:        # the register read as one scalar
            assert v.conv is not None
            v.conv = Convert(T.FLOAT, v.conv.dst, "input")
    _planted(monkeypatch, plant)
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    # The writer declares the register a float and pads it into the float4 view with
    # (0, 0, 0, 1), as D3D reads a narrower register; the interpreter does the same.
    assert prog.fragment is not None
    assert "in float v_TEXCOORD0;" in prog.fragment.code
    assert "fxc_p0 = vec4(v_TEXCOORD0, 0.0, 0.0, 1.0);" in prog.fragment.code
    ir = entry_stage(comp, "main", "ps_3_0")
    res = Interpreter(comp.checked, track=False).run(ir, {"TEXCOORD0": [[0.75, 2, 3, 4]]}, 1)
    np.testing.assert_array_equal(res.outputs["COLOR0"][0], [0.75, 0, 0, 1])


PASS = """
float4 VS(float4 p : POSITION, out float4 c : TEXCOORD0) : POSITION
{ c = float4(0.5, 0.25, 0.125, 1); return p; }
float4 PS(float4 c : TEXCOORD0, uniform float k) : COLOR0 { return c * k; }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(2.0); } }
"""


def _pass_both(plant: Callable[[StageIR], None] | None, monkeypatch, source: str = PASS,
               varying: str = "TEXCOORD0") -> tuple[np.ndarray, np.ndarray]:
    """Pass T/P of ``source`` drawn by llvmpipe and run by the interpreter (vertex stage,
    then the pixel stage on its ``varying``): the pixel's COLOR0 from each."""
    if plant is not None:
        _planted(monkeypatch, plant)
    comp = api.front_end(source, path="t.fx")
    prog = lower_pass(comp, "T", "P", "glsl330", Diagnostics(source_map=comp.diagnostics.source_map))
    gpu = run(prog, size=(1, 1))[0, 0]
    stages = dict(pass_stages(comp, "T", "P"))
    it = Interpreter(comp.checked, track=False)
    vs = it.run(stages["vertex"], {"POSITION0": [[0.0, 0.0, 0.5, 1.0]]}, 1)
    ps = it.run(stages["pixel"], {varying: vs.outputs[varying]}, 1)
    return gpu, ps.outputs["COLOR0"][0]


def test_a_pass_runs_as_lowered_by_both(monkeypatch):
    gpu, ref = _pass_both(None, monkeypatch)
    want = np.array([0.5, 0.25, 0.125, 1]) * 2.0
    np.testing.assert_array_equal(gpu, want)
    np.testing.assert_array_equal(ref, want)


def test_a_pass_follows_planted_compile_arguments_and_interface(monkeypatch):
    def plant(ir: StageIR) -> None:
        if ir.stage != "fragment":
            return
        for a in ir.args:          # compile ps_3_0 PS(2.0) read as PS(3.0)
            if a.kind == "const":
                a.value = Const(T.FLOAT, (3.0,))
        for v in ir.inputs:        # and its TEXCOORD0 as if the vertex stage wrote none
            v.missing = True
    gpu, ref = _pass_both(plant, monkeypatch)
    want = np.array([0.0, 0.0, 0.0, 1.0]) * 3.0
    np.testing.assert_array_equal(gpu, want)
    np.testing.assert_array_equal(ref, want)


COLOR_PASS = """
float4 VS(float4 p : POSITION, out float4 c : COLOR0) : POSITION
{ c = float4(2.5, -0.5, 0.25, 1.5); return p; }
float4 PS(float4 c : COLOR0) : COLOR0 { return c; }
technique T { pass P { VertexShader = compile {VS} VS(); PixelShader = compile ps_2_0 PS(); } }
"""


@pytest.mark.parametrize("profile,planted,clamped", [
    ("vs_2_0", None, True), ("vs_3_0", None, False),     # D3D9 oD0 saturates, vs_3_0's o# not
    ("vs_2_0", False, False), ("vs_3_0", True, True)])   # and both readers follow the record
def test_colour_output_saturation_is_the_irs_record(profile, planted, clamped, monkeypatch):
    def plant(ir: StageIR) -> None:
        for v in ir.outputs:
            if v.semantic == "COLOR0" and ir.stage == "vertex":
                v.saturate = planted
    gpu, ref = _pass_both(None if planted is None else plant, monkeypatch,
                          COLOR_PASS.replace("{VS}", profile), "COLOR0")
    c = np.array([2.5, -0.5, 0.25, 1.5])
    want = np.clip(c, 0, 1) if clamped else c
    np.testing.assert_array_equal(gpu, want)
    np.testing.assert_array_equal(ref, want)


def test_a_static_local_keeps_its_value_between_calls_in_both():
    # The IR holds static locals as statics (initialised once, as main() does): the second
    # call sees the first call's increment, on the GPU and in the interpreter (which used to
    # initialise the local again at every call).
    src = ("float4 u;\nfloat count() { static float n = 0; n += u.x; return n; }\n"
           "float4 main() : COLOR0 { count(); return float4(count(), u.x, 0, 1); }\n")
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    gpu = run(prog, size=(1, 1), uniforms={"u": np.array([1.5, 0, 0, 0], np.float32)})[0, 0]
    it = Interpreter(comp.checked, uniforms={"u": np.array([1.5, 0, 0, 0])}, track=False)
    ref = it.run(entry_stage(comp, "main", "ps_3_0"), {}, 1).outputs["COLOR0"][0]
    np.testing.assert_array_equal(gpu, [3.0, 1.5, 0, 1])
    np.testing.assert_array_equal(ref, [3.0, 1.5, 0, 1])


def test_a_preshader_compile_argument_is_computed_from_the_uniforms_by_both():
    # compile ps_2_0 PS(Gain * 2): the IR's 'derived' EntryArg (D3DX's preshader), which
    # main() computes and the interpreter evaluates (it could not before: 'DERIVED' value)
    src = ("float Gain = 0.75;\nfloat4 VS(float4 p : POSITION) : POSITION { return p; }\n"
           "float4 PS(uniform float k) : COLOR0 { return float4(k, k * k, 0, 1); }\n"
           "technique T { pass P { VertexShader = compile vs_2_0 VS();"
           " PixelShader = compile ps_2_0 PS(Gain * 2); } }\n")
    comp = api.front_end(src, path="t.fx")
    prog = lower_pass(comp, "T", "P", "glsl330", Diagnostics())
    gpu = run(prog, size=(1, 1), uniforms={"Gain": np.float32(0.75)})[0, 0]
    ps = dict(pass_stages(comp, "T", "P"))["pixel"]
    assert [a.kind for a in ps.args] == ["derived"]
    ref = Interpreter(comp.checked, uniforms={"Gain": 0.75}, track=False).run(ps, {}, 1)
    np.testing.assert_array_equal(gpu, [1.5, 2.25, 0, 1])
    np.testing.assert_array_equal(ref.outputs["COLOR0"][0], [1.5, 2.25, 0, 1])


def test_the_interpreter_samples_with_the_irs_sampler_states():
    # SamplerBinding.states: the sampler state a stage samples with is lowering's record (the
    # Effect's resolution, copied into the IR), for an effect sampler and for an SM4
    # (texture, SamplerState) pair; the interpreter reads it there, so a changed record
    # changes what it samples (the Effect it was built from is not asked).
    src = """texture T; sampler2D S = sampler_state { Texture = <T>; AddressU = CLAMP; };
    Texture2D tex; SamplerState smp { AddressU = CLAMP; };
    float4 PS3(float2 uv : TEXCOORD0) : COLOR0 { return tex2D(S, uv); }
    float4 PS4(float2 uv : TEXCOORD0) : SV_Target { return tex.Sample(smp, uv); }"""
    img = np.arange(4 * 4 * 4, dtype=float).reshape(4, 4, 4)
    uv = np.array([[-0.3, 0.1], [0.6, 0.1]])
    comp = api.front_end(src, path="t.fx")
    effect = api.build(comp)
    for entry, profile, sampler, texture in (("PS3", "ps_3_0", "S", "T"),
                                              ("PS4", "ps_4_0", "smp", "tex")):
        ir = entry_stage(comp, entry, profile)
        [b] = ir.samplers
        assert (b.sampler, b.texture) == (sampler, texture)
        assert b.states == effect.sampler(sampler).states and b.states["AddressU"] == "CLAMP"
        it = Interpreter(comp.checked)
        it.sampler.images[texture] = img
        out = it.run(ir, {"TEXCOORD0": uv}, 2).outputs["COLOR0"]
        # point sampling, row 0; u = -0.3 -> texel -1.2: clamped to column 0, wrapped to 2
        np.testing.assert_array_equal(out, [img[0, 0], img[0, 2]])
        b.states["AddressU"] = "WRAP"
        out = it.run(ir, {"TEXCOORD0": uv}, 2).outputs["COLOR0"]
        np.testing.assert_array_equal(out, [img[0, 2], img[0, 2]])
