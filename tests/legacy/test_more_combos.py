"""More legacy-style effects of our own (tests/fx/legacy/combos/), each combining issue 10's
classes as real libraries do: ``fxc check`` (exactly the expected warnings), ``fxc compile
--all`` to GLSL 330 and SPIR-V, ``fxc render`` (finite, not flat) and the pixels against numpy
computations of what the effect computes.

Tolerances: 1.5/255 for exact arithmetic through 8-bit targets and output (one step plus
rounding); 0.02 where a lit sphere's centre pixel is read (the interpolated normal there is
within a few thousandths of the exact one); 1e-6 for the float (EXR) feedback frames.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from test_items import CLEAR, SIZE, TOL, assert_sphere, fxc, through

from fxc.runtime.textures import read_image

COMBOS = Path(__file__).resolve().parents[2] / "tests" / "fx" / "legacy" / "combos"
LIT_TOL = 0.02


def pixel_grid(size: int = SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Column and row index of every pixel (top row first)."""
    j, i = np.mgrid[0:size, 0:size].astype(np.float64)
    return i, j


def gradient(tmp_path: Path, size: int = SIZE) -> tuple[np.ndarray, tuple[str, str]]:
    """An input image (red across, green down, blue their mean) written as a PNG, as 8-bit
    values, and the render flags that pass it."""
    i, j = pixel_grid(size)
    r, g = (i + 0.5) / size, (j + 0.5) / size
    img = np.round(np.stack([r, g, 0.5 * (r + g)], -1) * 255) / 255
    path = tmp_path / "input.png"
    out = oiio.ImageOutput.create(str(path))
    assert out is not None, oiio.geterror()
    out.open(str(path), oiio.ImageSpec(size, size, 3, oiio.UINT8))
    out.write_image(np.round(img * 255).astype(np.uint8))
    out.close()
    return img, ("--input", str(path))


def test_fixed_function_pass_beside_an_hlsl_pass(tmp_path: Path) -> None:
    img = through(tmp_path, COMBOS / "ff_beside_hlsl.fx")
    # HLSL base colour + (vertex colour * TFactor) added by the fixed-function pass
    want = np.array([0.2, 0.1, 0.05]) + np.array([0.5, 0.25, 1.0]) * (0x40 / 255)
    assert_sphere(img, want)
    sphere = np.abs(img[..., :3] - want).max(-1) <= TOL
    background = np.abs(img[..., :3] - CLEAR).max(-1) <= TOL
    assert (sphere | background).all()          # both passes cover exactly the sphere


def test_asm_technique_falls_back_to_fixed_function(tmp_path: Path) -> None:
    img = through(tmp_path, COMBOS / "asm_fallback_ff.fx",
                  warnings=["W0580", "W0580", "W0301"])
    # directional light along the view: N.L = 1 at the centre; Cd * Ld + Ca * ambient
    want = np.clip(np.array([0.6, 0.4, 0.2]) + 1.0 * 0x33 / 255, 0, 1)
    c = img[SIZE // 2, SIZE // 2, :3]
    assert np.abs(c - want).max() <= LIT_TOL
    # towards the rim N.L falls: darker, never below the ambient term
    rim = img[SIZE // 2, SIZE // 2 + SIZE // 4, :3]
    assert (rim < c - 0.01).all() and (rim >= 0x33 / 255 - TOL).all()


def test_fixed_function_feedback_trail_over_three_frames(tmp_path: Path) -> None:
    path = COMBOS / "trail_ff.fx"
    through(tmp_path, path)                      # check, both targets, one render
    out = tmp_path / "trail.exr"
    rc, _, err = fxc("render", str(path), "-o", str(out), "--frames", "3", "--size", "8x8")
    assert rc == 0, err
    tf, c = np.float32(0x80 / 255), np.float32(0x40 / 255)
    x = np.float32(0.0)
    for n in range(3):
        x = np.clip(x * tf + c, 0, 1)            # Modulate(Prev, TFactor), Add(Current, Constant)
        img = np.asarray(read_image(str(tmp_path / f"trail_{n:04d}.exr")).faces[0][0])
        assert img.shape == (8, 8, 4)
        assert np.abs(img[..., :3] - x).max() <= 1e-6, (n, img[0, 0], x)
        assert np.abs(img[..., 3] - tf).max() <= 1e-6


def test_mme_controller_effect(tmp_path: Path) -> None:
    img = through(tmp_path, COMBOS / "mme_controller.fx", "-I", str(COMBOS / "mmd"),
                  warnings=["W0106"])
    # "Geometry" material: ambient + diffuse * N.L (1 at the centre), toon keeps it, Si = 10
    # scales by 1, Tr = 0.5 halves the material alpha
    want = np.array([0.1, 0.1, 0.1]) + np.array([0.6, 0.3, 0.9])
    c = img[SIZE // 2, SIZE // 2]
    assert np.abs(c[:3] - want).max() <= LIT_TOL and abs(c[3] - 0.5) <= TOL
    assert np.abs(img[0, 0, :3] - c[:3]).max() > 0.1


def test_blur_with_const_array_weights_and_a_preshader_spacing(tmp_path: Path) -> None:
    src, flags = gradient(tmp_path)
    img = through(tmp_path, COMBOS / "blur_weights.fx", warnings=["W0407", "W0407", "W0648"],
                  render_flags=flags)
    w = [0.0625, 0.25, 0.375, 0.25, 0.0625]
    cols = np.arange(SIZE)
    want = sum(wk * src[:, np.clip(cols + k - 2, 0, SIZE - 1)] for k, wk in enumerate(w))
    assert np.abs(img[..., :3] - want).max() <= TOL
    # a linear ramp blurred by a symmetric kernel is the ramp, away from the clamped edges
    assert np.abs(img[:, 2:-2, :3] - src[:, 2:-2]).max() <= TOL
    assert np.ptp(img[..., 0]) > 0.5


def test_procedural_volume_slice_chain(tmp_path: Path) -> None:
    src, flags = gradient(tmp_path)
    img = through(tmp_path, COMBOS / "noise_slices.fx", render_flags=flags)
    i, j = pixel_grid()
    # the volume holds its texel centres; point sampling at pixel centres (i + 0.5) / SIZE;
    # the slice is the preshader Slice * 2 = 0.625: texel 2 of 4, centre 0.625
    vol = np.stack([(np.floor((i + 0.5) / SIZE * 8) + 0.5) / 8,
                    (np.floor((j + 0.5) / SIZE * 8) + 0.5) / 8, np.full_like(i, 0.625)], -1)
    want = src * 0.5 + vol * 0.5
    assert np.abs(img[..., :3] - want).max() <= TOL
    assert np.ptp(img[..., 1]) > 0.3


def test_tolerant_scene_script(tmp_path: Path) -> None:
    img = through(tmp_path, COMBOS / "tolerant_scene.fx",
                  warnings=["W0648", "W0647", "W0647", "W0645", "W0646"])
    i, _ = pixel_grid()
    # Draw=Buffer: the quad's u at D3D9 pixel centre i is i / SIZE; exposure = 0.5 * 2
    want = np.array([0.9, 0.6, 0.3]) * 1.0 * (i / SIZE)[..., None]
    assert np.abs(img[..., :3] - want).max() <= TOL


def test_fixed_function_multitexturing_of_procedural_textures(tmp_path: Path) -> None:
    img = through(tmp_path, COMBOS / "ff_procedural_multitex.fx")
    i, j = pixel_grid()
    # D3D9 pixel centre (i, j) reads uv = (i, j) / SIZE; bilinear filtering of a ramp that
    # holds its texel centres reproduces uv, clamped to the outer texel centres
    u = np.clip(i / SIZE, 0.5 / 16, 1 - 0.5 / 16)
    v = np.clip(j / SIZE, 0.5 / 16, 1 - 0.5 / 16)
    ramp = np.stack([u, v, 1 - u], -1)
    want = np.clip(2 * ramp * np.array([0.5, 0.25, 0.375]), 0, 1)      # Modulate2x
    assert np.abs(img[..., :3] - want).max() <= TOL
    assert np.abs(img[..., 3] - 0xC0 / 255).max() <= TOL               # alpha: TFactor's
