"""Issue 10's classes of legacy content, one minimal example each (tests/fx/legacy/items/).

Every example goes the whole way a user's file goes: ``fxc check`` (exit 0, the expected
warnings and no others), ``fxc compile --all`` to GLSL 330 and to SPIR-V, and ``fxc render``
to a 32x32 image that must be finite and, where the example computes something, equal to a
numpy computation of the HLSL (8-bit output: tolerance one step plus rounding, 1.5/255).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import OpenImageIO as oiio

from fxc.runtime.scene import Scene
from runcli import fxc

ROOT = Path(__file__).resolve().parents[2]
ITEMS = ROOT / "tests" / "fx" / "legacy" / "items"
TOLERANT = ROOT / "tests" / "fx" / "legacy" / "tolerant"
TOL = 1.5 / 255.0
SIZE = 32
CLEAR = np.array(Scene("x").clear[:3])        # the default scene's clear colour


def read(path: Path) -> np.ndarray:
    # straight (unassociated) alpha, as written: OIIO would premultiply a PNG's colours
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    buf = oiio.ImageBuf(str(path), 0, 0, config)
    px = buf.get_pixels(oiio.FLOAT)
    assert px is not None, oiio.geterror()
    return np.asarray(px)


def warnings_of(path: Path, *flags: str) -> list[str]:
    rc, out, err = fxc("check", str(path), "--diagnostics-format", "json", *flags)
    assert rc == 0, err
    return [d["code"] for d in json.loads(err)] if err.strip() else []


def through(tmp_path: Path, path: Path, *flags: str, warnings: list[str] | None = None,
            render_flags: tuple[str, ...] = ()) -> np.ndarray:
    """check (expected warnings), compile to glsl330 and spirv, render; the image (HxWx4)."""
    assert sorted(warnings_of(path, *flags)) == sorted(warnings or [])
    for target in ("glsl330", "spirv"):
        out = tmp_path / target
        rc, _, err = fxc("compile", str(path), "--all", "-T", target, "-o", str(out), *flags)
        assert rc == 0, err
        ext = ".spv" if target == "spirv" else ".glsl"
        assert any(p.name.endswith(ext) for p in out.iterdir())
    png = tmp_path / f"{path.stem}.png"
    rc, _, err = fxc("render", str(path), "-o", str(png), "--size", f"{SIZE}x{SIZE}", *flags,
                     *render_flags)
    assert rc == 0, err
    img = read(png)
    assert img.shape == (SIZE, SIZE, 4) and np.isfinite(img).all()
    return img


def assert_sphere(img: np.ndarray, colour: np.ndarray) -> None:
    """The default scene: a sphere in the middle, the clear colour in the corner."""
    assert np.abs(img[SIZE // 2, SIZE // 2, :3] - colour).max() <= TOL
    assert np.abs(img[0, 0, :3] - colour).max() > 0.05           # not flat


# ---- 1-4: the language as D3DX's compiler accepted it ----------------------------------------

@pytest.mark.parametrize("t,speed", [(0.7, 2.0), (0.3, 0.5), (1.9, 3.0)])
def test_item1_preshader_follows_the_current_parameters(tmp_path: Path, t: float,
                                                        speed: float) -> None:
    img = through(tmp_path, ITEMS / "item1_preshader.fx",
                  render_flags=("--set", f"gTime={t}", "--set", f"gSpeed={speed}"))
    phase = np.float32(t) * np.float32(speed)
    assert_sphere(img, np.full(3, phase - np.floor(phase)))
    assert abs(img[SIZE // 2, SIZE // 2, 3] - (phase - np.floor(phase))) <= TOL


def test_item1_info_shows_the_derived_value() -> None:
    rc, out, err = fxc("info", str(ITEMS / "item1_preshader.fx"), "--json")
    assert rc == 0, err
    ps = json.loads(out)["techniques"][0]["passes"][0]["shaders"]["pixel"]
    assert ps["args"] == ["scaled(gTime, gSpeed)"] and ps["derived"] == [0]
    rc, out, _ = fxc("info", str(ITEMS / "item1_preshader.fx"))
    assert "PS(derived: scaled(gTime, gSpeed))" in out


def test_item1_constant_and_parameter_arguments_are_not_derived() -> None:
    import fxc as api
    e = api.load("float k; const float c = 2; float4 PS(uniform float a, uniform float b,"
                 " uniform float d) : COLOR { return a + b + d; }\n"
                 "technique T { pass P { PixelShader = compile ps_2_0 PS(k, c * 2, k + 1); } }",
                 path="d.fx")
    assert e.techniques[0].passes[0].shaders["pixel"].derived == [2]
    code = e.compile("T", "P").fragment.code
    assert "PS(k, 4.0, (k + 1.0))" in code.replace("4.0f", "4.0")


def test_item2_const_array_compile_argument(tmp_path: Path) -> None:
    img = through(tmp_path, ITEMS / "item2_const_array_arg.fx")
    assert_sphere(img, np.array([0.25, 0.5, 0.5]))


def test_item3_shader_writes_to_globals_are_per_invocation(tmp_path: Path) -> None:
    path = ITEMS / "item3_global_write.fx"
    img = through(tmp_path, path, warnings=["W0407", "W0407"])
    # the pixel shader sees the parameter's own value (1.0, not the vertex shader's 1.5), and
    # doubles its own copy of waves[1].a
    assert_sphere(img, np.array([1.0 / 4, 0.25 * 2, 0.5]))
    rc, _, err = fxc("check", str(path))
    assert (f"{path}:7:45: warning[W0407]: assignment to parameter 'waves': writes a copy local "
            "to this shader invocation; the parameter keeps its value") in err


def test_item4_semantic_keywords_case_and_array_casts(tmp_path: Path) -> None:
    img = through(tmp_path, ITEMS / "item4_syntax.fx")
    assert_sphere(img, np.array([0.1, 0.2 + 0.4, 0.3]))
    rc, out, _ = fxc("info", str(ITEMS / "item4_syntax.fx"), "--json")
    d = json.loads(out)
    assert d["textures"][0]["name"] == "gSceneTex" and d["textures"][0]["semantic"] == "TEXTURE"
    assert [t["name"] for t in d["techniques"]] == ["T"]


def test_item4_constructor_as_lvalue_receives_the_derivative(tmp_path: Path) -> None:
    """``float4(d1, d2) = ddx(...)`` (the DirectX SDK's parallax occlusion sample): d1 gets
    components 0-1 of the derivative, d2 components 2-3."""
    img = through(tmp_path, ITEMS / "item4_ctor_lvalue.fx")
    # ddx on a 2x2 pixel quad: f(right column) - f(left column), the same for both pixels of a
    # pair; D3D9's VPOS is the integer pixel position (x, y), row 0 at the top.
    y, x = np.mgrid[0:SIZE, 0:SIZE].astype(np.float64)
    left, right = x - x % 2, x - x % 2 + 1
    f = np.stack([right ** 2 / 256 - left ** 2 / 256,                  # x * x / 256
                  0.5 * y - 0.5 * y,                                   # y * 0.5: no x change
                  right * 0.25 - left * 0.25,                          # x * 0.25
                  y - y], axis=-1)
    want = f + [0.0, 0.5, 0.0, 0.75]
    sphere = np.abs(img[..., 3] - 0.75) <= TOL           # the clear colour's alpha is 1
    assert sphere.sum() > SIZE * SIZE // 4 and want[..., 0].max() > 0.1   # a real range
    assert np.abs(img[sphere] - want[sphere]).max() <= TOL


# ---- 5: annotations with several declarators, procedural textures -----------------------------

def test_item5_annotations_with_several_declarators() -> None:
    rc, out, err = fxc("info", str(ITEMS / "item5_procedural.fx"), "--json")
    assert rc == 0, err
    tex = {t["name"]: t for t in json.loads(out)["textures"]}
    ann = {a["name"]: a["value"] for a in tex["NoiseVol"]["annotations"]}
    assert ann == {"function": "fill_noise", "target": "tx_1_0", "width": 16, "height": 16,
                   "depth": 8}
    assert tex["GradTex"]["dimensions"] == [8, 8]


def test_item5_procedural_2d_texture_pixels(tmp_path: Path) -> None:
    img = through(tmp_path, ITEMS / "item5_procedural.fx")
    # GradTex texel (i, j) holds ((i + .5) / 8, (j + .5) / 8, (1/8) * 4); the full-screen quad
    # samples it at u = x / 32 (D3D9 pixel centres), so pixel x reads texel x // 4. Pixels in
    # the middle of each 4-pixel run are compared (a run's edge is a texel edge).
    x = np.arange(2, SIZE, 4)
    want = np.zeros((len(x), len(x), 3))
    want[..., 0] = ((x // 4 + 0.5) / 8)[None, :]
    want[..., 1] = ((x // 4 + 0.5) / 8)[:, None]
    want[..., 2] = 0.5
    assert np.abs(img[np.ix_(x, x)][..., :3] - want).max() <= TOL


def test_item5_procedural_noise_volume(tmp_path: Path) -> None:
    import fxc.api as api
    effect = api.load(ITEMS / "item5_procedural.fx")
    kind, faces = api.procedural_texture(effect, "NoiseVol")
    (vol,) = faces
    assert kind == "3D" and vol.shape == (8, 16, 16, 4) and np.isfinite(vol).all()
    # the fill's own coordinates: G is the slice centre z, B the texel size 1/8
    z = (np.arange(8) + 0.5) / 8
    assert np.abs(vol[..., 1] - z[:, None, None]).max() <= 1e-6
    assert np.abs(vol[..., 2] - 1 / 8).max() <= 1e-6
    n = vol[..., 0]
    assert 0.0 <= n.min() and n.max() <= 1.0 and n.std() > 0.05     # noise, not a constant
    assert api.procedural_texture(effect, "NoiseVol")[1][0].tobytes() == vol.tobytes()
    img = through(tmp_path, ITEMS / "item5_procedural.fx",
                  render_flags=("--technique", "NoiseSphere"))
    sphere = img[10:22, 10:22, 0]
    assert sphere.std() > 0.02 and np.ptp(img[..., :3]) > 0.1


def test_item5_fill_function_that_cannot_run_is_located(tmp_path: Path) -> None:
    src = tmp_path / "bad_fill.fx"
    src.write_text('texture T < string function = "no_such_fn"; int width = 4, height = 4; >;\n'
                   "sampler2D S = sampler_state { Texture = <T>; };\n"
                   "float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }\n"
                   "technique X { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    rc, _, err = fxc("render", str(src), "-o", str(tmp_path / "x.png"), "--size", "8x8")
    assert rc == 1 and "Traceback" not in err
    assert f"{src}:1:1: error[E0618]: texture 'T': fill function 'no_such_fn' is not a " \
           "function of this effect" in err


# ---- 7: tolerant scripts ---------------------------------------------------------------------

def test_item7_script_naming_missing_things_warns_and_renders(tmp_path: Path) -> None:
    img = through(tmp_path, ITEMS / "item7_tolerant_script.fx",
                  warnings=["W0646", "W0647", "W0648"])
    # Draw=Buffer with the frame buffer still bound: every pixel is the pass's red
    assert np.abs(img[..., :3] - [1, 0, 0]).max() <= TOL


def test_item7_script_warnings_are_located_in_the_literal() -> None:
    rc, _, err = fxc("check", str(ITEMS / "item7_tolerant_script.fx"))
    assert rc == 0
    f = ITEMS / "item7_tolerant_script.fx"
    assert (f"{f}:3:75: warning[W0648]: 'Clear=Depth0': there is one depth buffer; read as "
            "'Clear=Depth'") in err
    assert f"{f}:3:35: warning[W0647]: 'ClearSetColor=NoSuchColor'" in err
    assert (f"{f}:4:29: warning[W0646]: 'RenderColorTarget=NoSuchTarget': no texture named "
            "'NoSuchTarget'; the frame buffer stays bound") in err


def test_item7_loops_over_bool_and_missing_counts(tmp_path: Path) -> None:
    img = through(tmp_path, ITEMS / "item7_loops.fx", warnings=["W0645", "W0647"])
    # bTwice (true) counts 1, NoSuchCount runs once, Pass=Missing is skipped: 2 additive draws
    # over the scene's clear colour (the script clears nothing)
    assert np.abs(img[..., :3] - (CLEAR + 2 * np.array([0.25, 0.125, 0]))).max() <= TOL
    img = through(tmp_path, ITEMS / "item7_loops.fx", warnings=["W0645", "W0647"],
                  render_flags=("--set", "bTwice=false"))
    assert np.abs(img[..., :3] - (CLEAR + [0.25, 0.125, 0])).max() <= TOL


@pytest.mark.parametrize("name,code,line,col,words", [
    ("script_missing_pass", "W0645", 4, 22, "no pass named 'Blur' in this technique; the "
                                            "command is skipped"),
    ("script_missing_texture", "W0646", 2, 32, "no texture named 'SceneMap'; the frame buffer"),
    ("script_missing_parameter", "W0647", 2, 32, "no parameter named 'ClearColour'; the "
                                                 "command is skipped"),
    ("script_in_macro", "W0645", 2, 17, "no pass named 'Nope'"),
])
def test_item7_former_script_errors_are_located_warnings(tmp_path: Path, name: str, code: str,
                                                         line: int, col: int,
                                                         words: str) -> None:
    path = TOLERANT / f"{name}.fx"
    rc, _, err = fxc("check", str(path))
    assert rc == 0, err
    assert f"{path}:{line}:{col}: warning[{code}]: " in err and words in err
    if name == "script_in_macro":
        assert "in expansion of macro 'SCRIPT'" in err
    img = through(tmp_path, path, warnings=[code])
    assert np.abs(img[SIZE // 2, SIZE // 2, :3] - 1.0).max() <= TOL     # PS returns 1


# ---- 9 and 10: includes from another machine, -I for render, missing textures ---------------

INC = ("-I", str(ITEMS / "shared"), "-I", str(ITEMS / "elsewhere"))


def test_item9_includes_found_by_base_name(tmp_path: Path) -> None:
    path = ITEMS / "item9_include_elsewhere.fx"
    img = through(tmp_path, path, *INC, warnings=["W0106", "W0106"])
    assert_sphere(img, np.array([0.25, 0.5, 0.75]) * 0.5 * 2)
    rc, _, err = fxc("check", str(path), *INC)
    assert (f"{path}:2:10: warning[W0106]: include file 'F:/SDK/MEDIA/HLSL/quadfx.fxh' does not "
            "exist as written; using") in err and "elsewhere/quadfx.fxh' found by its base name" in err


def test_item10_render_needs_the_same_include_dirs_as_check(tmp_path: Path) -> None:
    path = ITEMS / "item9_include_elsewhere.fx"
    for cmd in ("check", "render"):
        rc, _, err = fxc(cmd, str(path), "-o", str(tmp_path / "x.png"), "--size", "8x8") \
            if cmd == "render" else fxc(cmd, str(path))
        assert rc == 1 and "E0103" in err and "Traceback" not in err


def test_item10_missing_textures_error_or_checker(tmp_path: Path) -> None:
    path = ITEMS / "item10_missing_texture.fx"
    out = tmp_path / "t.png"
    rc, _, err = fxc("render", str(path), "-o", str(out), "--size", "32x32")
    assert rc == 1 and "E0604" in err and "--missing-textures=checker" in err
    rc, _, err = fxc("render", str(path), "-o", str(out), "--size", "32x32",
                     "--missing-textures=error")
    assert rc == 1 and "E0604" in err
    # check warns (W0314) where render would stop: the file is named, at the annotation
    img = through(tmp_path, path, warnings=["W0314"],
                  render_flags=("--missing-textures=checker",))
    rc, _, err = fxc("render", str(path), "-o", str(out), "--size", "32x32",
                     "--missing-textures=checker")
    assert rc == 0 and "W0601" in err and "no_such_file.dds" in err
    # the checker is magenta and black: the sphere shows both
    sphere = img[8:24, 8:24, :3].reshape(-1, 3)
    magenta = np.abs(sphere - [1, 0, 1]).max(axis=1) <= 0.1
    black = sphere.max(axis=1) <= 0.1
    assert magenta.any() and black.any() and (magenta | black).mean() > 0.5
