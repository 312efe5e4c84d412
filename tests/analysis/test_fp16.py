"""Real fp16 evaluation of the whole-technique reference (fxc/analysis/fp16.py) and the
reference-side error of ``fxc tradeoff --vary precision=float,half``: a planted effect whose
fp16 result is computed by hand in numpy float16."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

import fxc
from fxc.analysis import tradeoff as T
from fxc.analysis.reference import reference_technique

import needs

SIZE = 16

# u = (VPOS + 0.5) / 16 is k/32: exact in fp16 and float64 alike. (u + Big) - Big is u in
# float64, but fp16 spaces its values 0.5 apart near 1000, so there it rounds u to a multiple
# of 0.5; the blue channel's product of two k/32 is exact in fp16 (10 significant bits).
FX = """
float Script : STANDARDSGLOBAL <
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=T;";
> = 0.8;

float Big = 1000.0;

float4 VS(float4 Pos : POSITION) : POSITION { return Pos; }

float4 PS(float2 vpos : VPOS) : COLOR0 {
    float2 u = (vpos + 0.5) / 16.0;
    float r = (u.x + Big) - Big;
    float g = (u.y * 3.0 + Big) - Big;
    return float4(r, g, u.x * u.y, 1.0);
}

technique T < string Script = "RenderColorTarget0=; Pass=P;"; > {
    pass P < string Script = "Draw=Buffer;"; > {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 VS();
        PixelShader = compile ps_3_0 PS();
    }
}
"""


@pytest.fixture()
def planted(tmp_path: pathlib.Path) -> pathlib.Path:
    p = tmp_path / "fp16.fx"
    p.write_text(FX)
    return p


def _by_hand(dtype: type) -> np.ndarray:
    """The planted pixel shader over the SIZE x SIZE frame, every operation in ``dtype``."""
    f = dtype
    y, x = np.mgrid[0:SIZE, 0:SIZE]
    ux = (x.astype(f) + f(0.5)) / f(16.0)
    uy = (y.astype(f) + f(0.5)) / f(16.0)
    big = f(1000.0)
    r = (ux + big) - big
    g = (uy * f(3.0) + big) - big
    return np.stack([r, g, ux * uy, np.ones_like(r)], -1).astype(np.float64)


def test_float16_reference_rounds_every_operation_like_numpy_float16(planted):
    eff = fxc.load(str(planted))
    half = reference_technique(eff, "T", size=(SIZE, SIZE), precision="float16",
                               back_format="A32B32G32R32F")
    full = reference_technique(eff, "T", size=(SIZE, SIZE), back_format="A32B32G32R32F")
    # Tolerance 0: both sides are the same IEEE binary16 (resp. binary64) operations.
    np.testing.assert_array_equal(half.image, _by_hand(np.float16))
    np.testing.assert_array_equal(full.image, _by_hand(np.float64))
    assert np.abs(half.image - full.image).max() > 0.2      # fp16's rounding is visible


def test_a_half_float_policy_is_the_whole_shader():
    """float-typed values are fp16 too (the variant is mediump everywhere, /Gpp in D3D terms)
    while ints stay exact."""
    from fxc.analysis import fp16
    eff = fxc.load(str(pathlib.Path(__file__).parents[2] / "samples" / "blur.fx"))
    it = fp16.interpreter(eff)
    assert it.dtype("float") is np.float16 and it.dtype("half") is np.float16
    assert it.dtype("int") is np.int64


def test_tradeoff_half_variant_shows_the_fp16_error_and_float_shows_none(planted, capsys):
    needs.gl_context()
    rep = T.tradeoff(str(planted), ["precision=float,half"], technique="T", reps=1,
                     size=(SIZE, SIZE))
    assert rep.reference == "float64" and rep.best == "precision=float"
    by = {r.settings["precision"]: r for r in rep.rows}
    err = np.abs(_by_hand(np.float16) - _by_hand(np.float64))
    # The half row's reference-side error is the hand fp16 error (1e-12: the RMS's sum order).
    assert by["half"].ref_max_abs == pytest.approx(float(err.max()), abs=1e-12)
    assert by["half"].ref_rms == pytest.approx(float(np.sqrt(np.mean(err ** 2))), abs=1e-12)
    assert by["half"].ref_max_abs > 0.2
    # The float variant is the reference itself on the reference side (exactly 0), and its GPU
    # image is the float64 one up to float32 rounding (the values are k/32 and k/1024 + 1000:
    # float32 holds them exactly; 1e-6 leaves room for a device's fused multiply-add).
    assert by["float"].ref_max_abs == 0 and by["float"].ref_rms == 0
    assert by["float"].max_abs < 1e-6
    assert any(n.startswith("ref err:") for n in rep.notes)
    # the table shows the two columns, the half row with its fp16 error
    from fxc.cli.tradeoff import print_table
    print_table(rep)
    out = capsys.readouterr().out
    assert "ref max" in out and "ref RMS" in out
    half_line = next(line for line in out.splitlines() if "precision=half" in line)
    assert f"{by['half'].ref_max_abs:.3g}" in half_line
