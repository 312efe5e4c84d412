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


FXR = ROOT / "tests" / "fx" / "reference"


def _bilinear_clamped(img: np.ndarray, fx: np.ndarray, fy: np.ndarray) -> np.ndarray:
    """Bilinear read of img (h, w, c) at texel-space positions (already minus 0.5), clamped."""
    h, w = img.shape[:2]
    x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    ax, ay = (fx - x0)[None, :, None], (fy - y0)[:, None, None]
    xa, xb = np.clip(x0, 0, w - 1), np.clip(x0 + 1, 0, w - 1)
    ya, yb = np.clip(y0, 0, h - 1), np.clip(y0 + 1, 0, h - 1)
    top = img[ya][:, xa] * (1 - ax) + img[ya][:, xb] * ax
    bot = img[yb][:, xa] * (1 - ax) + img[yb][:, xb] * ax
    return top * (1 - ay) + bot * ay


def test_two_passes_through_a_quarter_target_match_numpy():
    # Down: one bilinear tap at each quarter texel's centre (4i + 1.5 in input texels) is the
    # mean of input texels 4i+1, 4i+2 (x and y); Up: bilinear of the quarter image at
    # (x + 0.5) / 4 - 0.5, clamped. Float32 targets: ideal and emulated agree to 1e-6; the ideal
    # reference equals numpy to 1e-12.
    w, h = 32, 24
    img = _image(w, h, seed=5)
    eff = fxc.load(str(FXR / "quarter.fx"))
    ref = reference_technique(eff, "Main", size=(w, h), input=img,
                              back_format="A32B32G32R32F")
    down = img.reshape(h // 4, 4, w // 4, 4, 4)[:, 1:3, :, 1:3, :].mean(axis=(1, 3))
    assert [(n, im.shape) for n, im in ref.passes] == [("Down", (h // 4, w // 4, 4)),
                                                        ("Up", (h, w, 4))]
    assert np.abs(ref.passes[0][1] - down).max() < 1e-12
    up = _bilinear_clamped(down, (np.arange(w) + 0.5) / 4 - 0.5, (np.arange(h) + 0.5) / 4 - 0.5)
    assert np.abs(ref.image - up).max() < 1e-12
    emu = reference_technique(eff, "Main", size=(w, h), input=img, emulate_formats=True,
                              back_format="A32B32G32R32F")
    assert 0 < np.abs(emu.image - ref.image).max() < 1e-6


def test_geometry_pass_phong_teapot_matches_the_gpu(gl_ok):
    # Draw=Geometry through the numpy rasteriser: the teapot under the default camera, depth
    # test on. With the 8-bit back buffer emulated, GPU and reference agree to one 8-bit step
    # on every pixel whose coverage is certain (PSNR > 50 dB), and the outline pixels left out
    # are few.
    from fxc.runtime import Runtime
    fx = Runtime().load(str(SAMPLES / "phong.fx"))
    gpu = fx.technique("Lighting").render(size=(64, 64), mesh="teapot", clear=(0.2, 0.2, 0.25, 1))
    ref = reference_technique(fx, "Lighting", size=(64, 64), mesh="teapot",
                              clear=(0.2, 0.2, 0.25, 1), emulate_formats=True)
    c = compare(gpu, ref, threshold=1.5 / 255.0)
    assert c.max_abs <= 1.0 / 255.0 + 1e-6, c.worst
    assert c.psnr > 50.0
    assert c.excluded < 20
    teapot = np.abs(ref.image - np.array([0.2, 0.2, 0.25, 1.0])).max(-1) > 1e-3
    assert 500 < teapot.sum() < 64 * 64 - 500          # the object covers part of the frame


def test_first_pass_over_the_threshold_is_the_lossy_one(gl_ok):
    # lossy.fx: Copy is exact, Lossy computes sqrt(x*x + 3000^2) - 3000 (float32 cancels it:
    # errors up to ~1e-4 against x*x/6000), Show copies. Float32 targets, so against the emulated reference only arithmetic is left:
    # pass 1 under 1e-6, pass 2 over 1e-5, and pass 2 is named first.
    from fxc.runtime import Runtime
    w, h = 16, 12
    img = _image(w, h, seed=7)
    fx = Runtime().load(str(FXR / "lossy.fx"))
    gpu_passes: list = []
    gpu = fx.technique("Main").render(size=(w, h), input=img, format="A32B32G32R32F",
                                      passes=gpu_passes)
    ref = reference_technique(fx, "Main", size=(w, h), input=img, emulate_formats=True,
                              back_format="A32B32G32R32F")
    c = compare(gpu, ref, threshold=1e-5, gpu_passes=gpu_passes)
    assert [p["pass"] for p in c.passes] == ["Copy", "Lossy", "Show"]
    assert c.passes[0]["max_abs"] < 1e-6
    assert c.passes[1]["max_abs"] > 1e-5
    assert c.first_pass_over == "Lossy (#2)"
    assert c.max_abs > 1e-5


def test_accuracy_whole_cli_json(gl_ok, capsys):
    import json
    from fxc import cli
    assert cli.main(["accuracy", str(SAMPLES / "greyscale.fx"), "-t", "YIQ", "--whole",
                     "--size", "32x24", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["technique"] == "YIQ" and out["size"] == [32, 24]
    assert [p["pass"] for p in out["passes"]] == ["PostPass"]
    # The 8-bit targets are most of the error: the GPU is within one step of the emulated one.
    assert out["arithmetic"]["max_abs"] <= 1.0 / 255.0 + 1e-6
    assert 0 < out["formats"]["max_abs"] <= 1.0 / 255.0
    assert out["total"]["pixels"] == 32 * 24


def test_accuracy_whole_cli_unknown_technique_is_a_located_error(gl_ok, capsys):
    from fxc import cli
    assert cli.main(["accuracy", str(SAMPLES / "greyscale.fx"), "-t", "Nope", "--whole"]) == 1
    err = capsys.readouterr().err
    assert "E0612" in err and "Traceback" not in err
