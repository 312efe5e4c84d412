"""The whole-technique float64 reference (fxc/analysis/reference.py) against independent numpy
computations of the seed effects' formulas, and against the GPU path (llvmpipe here)."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

import fxc
from fxc.analysis.reference import compare, reference_technique

import needs

ROOT = pathlib.Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"
Y = np.array([0.299, 0.587, 0.114])


def _image(w: int, h: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = rng.random((h, w, 4))
    img[..., 3] = 1.0
    # The runtime uploads a host image as RGBA32F: float32 values are the input both sides see.
    return img.astype(np.float32).astype(np.float64)


@pytest.fixture(scope="module")
def gl_ok() -> None:
    needs.gl_context()


def test_greyscale_reference_is_the_yiq_luminance_of_the_input():
    # The YIQ technique with IQScale = 0 is Y = 0.299 r + 0.587 g + 0.114 b in every channel
    # (times TintColor = 1). The input is copied 1:1 into ScnMap (same size) and read at texel
    # centres, so in float64 the only error is rounding: tolerance 1e-12.
    img = _image(40, 24)
    ref = reference_technique(fxc.load(str(SAMPLES / "greyscale.fx")), "YIQ", size=(40, 24),
                              input=img)
    want = img[..., :3] @ Y
    assert ref.image.shape == (24, 40, 4)
    assert np.abs(ref.image[..., :3] - want[..., None]).max() < 1e-12
    assert np.abs(ref.image[..., 3] - 1.0).max() < 1e-12
    assert [name for name, _ in ref.passes] == ["PostPass"]


def test_greyscale_emulated_formats_quantise_each_8bit_target():
    # Emulated: ScnMap (A8R8G8B8) holds round(255 x)/255, the back buffer (A8R8G8B8) rounds Y
    # again; the result must be exactly that, and it differs from the ideal image by at most
    # half an 8-bit step plus the propagated step of the input (0.5/255 + 0.5/255).
    img = _image(40, 24, seed=2)
    eff = fxc.load(str(SAMPLES / "greyscale.fx"))
    emu = reference_technique(eff, "YIQ", size=(40, 24), input=img, emulate_formats=True)
    ideal = reference_technique(eff, "YIQ", size=(40, 24), input=img)
    q = np.rint(img * 255.0) / 255.0
    y255 = np.clip(q[..., :3] @ Y, 0, 1) * 255.0
    want = np.rint(y255) / 255.0
    # Where Y * 255 sits on a rounding tie (k + 0.5 up to float64 rounding), the order of the
    # sum decides the side: those pixels are left out (a handful of 960).
    clear = np.abs(y255 - np.floor(y255) - 0.5) > 1e-9
    assert clear.sum() > 900
    assert np.abs(emu.image[..., 0] - want)[clear].max() < 1e-9
    diff = np.abs(emu.image - ideal.image).max()
    assert 0 < diff <= 1.0 / 255.0 + 1e-12
    assert np.allclose(np.rint(emu.image * 255.0), emu.image * 255.0, atol=1e-9)
    assert np.allclose(ideal.image[..., 0], img[..., :3] @ Y, atol=1e-12)


@pytest.mark.parametrize("path,tech,params", [
    ("greyscale.fx", "YIQ", {}),
    ("bloom.fx", "Bloom", {}),
    ("blur.fx", "Main", {}),
])
def test_gpu_matches_the_emulated_reference_within_one_8bit_step(gl_ok, path, tech, params):
    # With the formats emulated, what is left is float32 arithmetic and llvmpipe's filtering
    # weights: a result on the other side of an 8-bit rounding boundary, at most 2 steps
    # (bloom blurs a 1/4-size 8-bit target through two passes). PSNR over 50 dB.
    from fxc.runtime import Runtime
    img = _image(64, 48, seed=3)
    rt = Runtime()
    fx = rt.load(str(SAMPLES / path))
    for k, v in params.items():
        fx.set(k, v)
    gpu = fx.technique(tech).render(size=(64, 48), input=img)
    ref = reference_technique(fx, tech, size=(64, 48), input=img, emulate_formats=True)
    c = compare(gpu, ref, threshold=2.5 / 255.0)
    assert c.max_abs <= 2.0 / 255.0 + 1e-6, c.worst
    assert c.psnr > 50.0
    assert c.pixels == 64 * 48
