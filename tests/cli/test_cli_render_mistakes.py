"""`fxc render` as a new user meets it: scene files with mistakes, paths as typed, --mesh.

Each test pins what trying the product found: a mistake in a scene is a located E0613 in the
TOML (never ignored, never at 1:1 when the place is known), diagnostics name files as typed
(as check and compile do), and an object effect can be drawn on the runtime's other meshes.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from runcli import fxc as run

ROOT = Path(__file__).resolve().parents[2]

# A constant colour on whatever mesh is drawn, with a warning (W0401) to see the path in.
FLAT_FX = """float4x4 WVP : WorldViewProjection;
float4 VS(float4 p : POSITION) : POSITION { return mul(p, WVP); }
float4 PS() : COLOR { float3 c = float4(0.25, 0.5, 0.75, 1); return float4(c, 1); }
technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""



@pytest.fixture
def proj(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "flat.fx").write_text(FLAT_FX)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def scene(proj: Path, text: str) -> Path:
    p = proj / "fx" / "s.toml"
    p.write_text(text)
    return p


OBJECT = '[[objects]]\nmesh = "sphere"\neffect = "flat.fx"\n'


# --- paths as typed ------------------------------------------------------------------------

def test_render_names_the_effect_as_typed(proj: Path) -> None:
    """`fxc render fx/flat.fx` printed '/abs/.../fx/flat.fx:3:...' for the effect's warnings
    (the default scene made the path absolute); check prints 'fx/flat.fx:3:...'."""
    rc, _, check_err = run("check", "fx/flat.fx")
    assert rc == 0 and "fx/flat.fx:3:" in check_err
    rc, _, err = run("render", "fx/flat.fx", "-o", "x.png", "--size", "8x8")
    assert rc == 0, err
    assert re.search(r"^fx/flat\.fx:3:\d+: warning\[W0401\]", err, re.M), err
    assert str(proj) not in err
    # and a scene's effects, from the scene's folder as typed
    scene(proj, OBJECT)
    rc, _, err = run("render", "fx/s.toml", "-o", "y.png", "--size", "8x8")
    assert rc == 0, err
    assert re.search(r"^fx/flat\.fx:3:\d+: warning\[W0401\]", err, re.M) and str(proj) not in err


# --- scene files ---------------------------------------------------------------------------

TEX_FX = """float4x4 WVP : WorldViewProjection;
texture tex1 < string ResourceName = "stripes.png"; >;
sampler2D s1 = sampler_state { Texture = <tex1>; };
float4 VS(float4 p : POSITION, inout float2 uv : TEXCOORD0) : POSITION { return mul(p, WVP); }
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(s1, uv); }
technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""


def test_a_missing_texture_the_scene_names_is_located_in_the_scene(proj: Path) -> None:
    """`[objects.textures] tex1 = "textures/nothere.png"` said "tex.fx:2:1: error[E0604]:
    texture 'tex1': image file 'fx/textures/nothere.png' not found (fxc render: --texture
    tex1=FILE ...)", pointing at the effect's texture declaration, where that path is not
    written: the error is the scene's line, as a missing effect's is."""
    (proj / "fx" / "tex.fx").write_text(TEX_FX)
    scene(proj, '[[objects]]\nmesh = "sphere"\neffect = "tex.fx"\n[objects.params]\n'
                'WVP = 1.0\n[objects.textures]\ntex1 = "textures/nothere.png"\n')
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png", "--size", "8x8")
    assert rc == 1 and "Traceback" not in err and not (proj / "x.png").exists()
    assert "fx/s.toml:7:1: error[E0604]: objects[0].textures.tex1: image file " \
           "'fx/textures/nothere.png' not found" in err, err
    assert "tex.fx:2" not in err
    # --missing-textures=checker still draws the checker in its place
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png", "--size", "8x8",
                     "--missing-textures=checker")
    assert rc == 0 and "W0601" in err and (proj / "x.png").exists(), err


def test_a_missing_effect_is_located_in_the_scene(proj: Path) -> None:
    """A scene naming an effect that is not there said "fxc: error[E0001]: cannot read
    '/abs/path/nothere.fx'", with no place in the TOML."""
    scene(proj, OBJECT + '\n[[objects]]\nmesh = "cube"\neffect = "nothere.fx"\n')
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png")
    assert rc == 1
    assert "fx/s.toml:7:1: error[E0613]: objects[1].effect: cannot read 'fx/nothere.fx'" in err
    assert "Traceback" not in err and not (proj / "x.png").exists()
    (proj / "fx" / "i.png").write_bytes((ROOT / "samples" / "textures" / "checker.png")
                                        .read_bytes())
    scene(proj, '[input]\nimage = "i.png"\n[[post]]\neffect = "gone.fx"\n')
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png")
    assert rc == 1 and "fx/s.toml:4:1: error[E0613]: post[0].effect: cannot read" in err, err
    (proj / "fx" / "i.png").unlink()
    (proj / "fx" / "pp.fx").write_text((ROOT / "samples" / "brightness_contrast.fx").read_text()
                                       .replace('#include "include/Quad.fxh"',
                                                f'#include "{ROOT}/samples/include/Quad.fxh"'))
    scene(proj, '[input]\nimage = "i.png"\n[[post]]\neffect = "pp.fx"\n')
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png", "--allow-any-path")
    assert rc == 1 and "fx/s.toml:2:1: error[E0604]: input image 'fx/i.png' not found" in err, err


@pytest.mark.parametrize("text, where", [
    ('[output]\nsize = [8, 8]\nclear = [1, 2,\n', "3:15"),     # unclosed: the end, not 1:1
    ('[output]\nsize = = 3\n', "2:8"),
])
def test_toml_syntax_errors_are_where_tomllib_stopped(proj: Path, text: str, where: str) -> None:
    scene(proj, text)
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png")
    assert rc == 1 and f"fx/s.toml:{where}: error[E0613]: bad TOML" in err, err


@pytest.mark.parametrize("text, where, words", [
    ("[scene]\nsize = [8, 8]\n" + OBJECT, "1:1", "'scene' is not a scene table"),
    ("[output]\nsize = [8, 8]\n" + OBJECT.replace("[[objects]]", "[[object]]"), "3:1",
     "'object' is not a scene table"),
    ("[output]\nsize = [8, 8]\n" + OBJECT + "tranlate = [0, 1, 0]\n", "6:1",
     "'tranlate' is not a key of [objects] (samples/SCENE.md; there are: defines, effect, "
     "mesh, params, rotate, scale, technique, textures, translate); did you mean 'translate'?"),
    ("[camera]\nfov = 60\n" + OBJECT, "2:1", "'fov' is not a key of [camera]"),
])
def test_unknown_tables_and_keys_are_errors(proj: Path, text: str, where: str,
                                            words: str) -> None:
    """`[[object]]` (for `[[objects]]`) or `tranlate = ...` were ignored without a word: the
    render succeeded with the object missing or unmoved."""
    scene(proj, text)
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png")
    assert rc == 1 and f"fx/s.toml:{where}: error[E0613]: {words}" in err, err


def test_every_scene_key_is_documented() -> None:
    """samples/SCENE.md (which samples/README.md and the scene module point to) names every
    table and key the loader takes, and the loader takes every key the samples use."""
    from fxc.runtime.scene import SCHEMA
    doc = (ROOT / "samples" / "SCENE.md").read_text()
    for table, keys in SCHEMA.items():
        assert re.search(rf"^#+ `\[+{table}\]+`", doc, re.M), table
        for k in keys:
            assert f"`{k}`" in doc, (table, k)
    import tomllib
    from fxc.runtime.scene import parse_scene
    for p in sorted((ROOT / "samples").glob("*.toml")):
        parse_scene(tomllib.loads(p.read_text()), str(p))


# --- --mesh --------------------------------------------------------------------------------

def _coverage(path: Path) -> float:
    import OpenImageIO as oiio
    img = oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)
    # FLAT_FX's colour (8-bit: within 1/255) against the clear colour
    return float((np.abs(img[..., :3] - [0.25, 0.5, 0.75]).max(-1) <= 1.5 / 255).mean())


def test_mesh_option_draws_an_object_effect_on_another_mesh(proj: Path) -> None:
    """`fxc render x.fx` always drew a sphere and had no --mesh. The default camera (eye at
    z = -3, fov 45 degrees, square) sees the radius-1 sphere as a disc and the 2x2 plane as a
    square: areas in the ratio pi/4 (the perspective makes both a little larger alike)."""
    cover = {}
    for m in ("sphere", "plane", "teapot"):
        rc, _, err = run("render", "fx/flat.fx", "--mesh", m, "-o", f"{m}.png", "--size", "64x64")
        assert rc == 0, err
        cover[m] = _coverage(proj / f"{m}.png")
    t = np.tan(np.radians(45.0) / 2)             # the view's half-height at distance 1
    disc = np.pi * (np.tan(np.arcsin(1 / 3)) / t) ** 2 / 4     # the sphere's silhouette
    square = (2 / 3 / t) ** 2 / 4                               # the plane at distance 3
    # 64 pixels a side: an edge falls one pixel either way (1/32 of the width)
    assert abs(cover["sphere"] - disc) < 0.03 and abs(cover["plane"] - square) < 0.03, cover
    assert 0 < cover["teapot"] < cover["plane"] and cover["teapot"] != cover["sphere"]
    # an .obj from the current folder: one triangle facing the camera, half the plane's square
    (proj / "models").mkdir()
    (proj / "models" / "tri.obj").write_text("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nvn 0 0 1\n"
                                             "f 1//1 2//1 3//1\n")
    rc, _, err = run("render", "fx/flat.fx", "--mesh", "models/tri.obj", "-o", "tri.png",
                     "--size", "64x64")
    assert rc == 0, err
    assert abs(_coverage(proj / "tri.png") - cover["plane"] / 2) < 0.03


@pytest.mark.parametrize("argv, words", [
    (["fx/flat.fx", "--mesh", "donut"], "unknown mesh 'donut'"),
    (["fx/flat.fx", "--mesh", "gone.obj"], "--mesh: cannot read mesh 'gone.obj'"),
    (["fx/s.toml", "--mesh", "teapot"], "is a scene, which names each object's mesh"),
])
def test_mesh_option_mistakes(proj: Path, argv: list[str], words: str) -> None:
    scene(proj, OBJECT)
    rc, _, err = run("render", *argv, "-o", "x.png")
    assert rc == 1 and "error[E0615]" in err and words in err, err
    assert not (proj / "x.png").exists()


# --- parameter values of the wrong size ----------------------------------------------------

PHONG = ROOT / "samples" / "phong.fx"


def test_a_value_of_the_wrong_size_is_refused(proj: Path) -> None:
    """`--set materialColor=1,0` (a float3), `materialColor = [1, 0]` in a scene and
    `fx.set("materialColor", [1, 2])` were padded with 0 and drawn without a word; a dict
    was a TypeError (an "internal error"), None drew NaN (black)."""
    rc, _, err = run("render", PHONG, "--set", "materialColor=1,0", "-o", "x.png")
    assert rc == 1 and "error[E0614]: parameter 'materialColor' (float3): expected 3 " \
        "numbers (or 1 for all), got '1,0'" in err, err
    scene(proj, f'[[objects]]\nmesh = "sphere"\neffect = "{PHONG}"\n[objects.params]\n'
                'materialKd = 0.5\nmaterialColor = [1, 0]\n')
    rc, _, err = run("render", "fx/s.toml", "-o", "x.png")
    assert rc == 1 and "fx/s.toml:6:1: error[E0614]: objects[0].params.materialColor: " \
        "parameter 'materialColor' (float3): expected 3 numbers" in err, err
    assert not (proj / "x.png").exists()
    from fxc.diagnostics import FxcError
    from fxc.runtime import Runtime
    fx = Runtime().load(PHONG)
    for bad in ([1, 2], [1, 2, 3, 4, 5], np.zeros(7), None, {"a": 1}, "1 2"):
        with pytest.raises(FxcError, match="E0614"):
            fx.set("materialColor", bad)
    with pytest.raises(FxcError, match=r"'materialShininess' \(float\): expected 1 number"):
        fx.set("materialShininess", [1, 2])
    # what stays accepted: the count, one for all, a colour with alpha (D3DX's SetVector)
    for good in ([1, 0, 0], 0.5, [1, 0, 0, 1], np.ones(3), "1 0 0"):
        fx.set("materialColor", good)
    fx.set("matW", np.identity(4))          # matrices are not checked



def test_render_finds_a_resource_name_in_an_include_folder(tmp_path: Path) -> None:
    """README ("Untrusted effects"): textures are read from the effect's folder and the -I
    folders. `fxc render -I lib` ignored lib for ResourceName (E0604) while `fxc check -I lib`
    and #include found files there. The texture's one texel must reach the image."""
    import OpenImageIO as oiio
    fx = tmp_path / "fx" / "tex.fx"
    fx.parent.mkdir()
    fx.write_text('float Script : STANDARDSGLOBAL < string ScriptOrder = "postprocess"; > = 0.8;\n'
                  'texture T < string ResourceName = "one.png"; >;\n'
                  'sampler2D S = sampler_state { Texture = <T>; };\n'
                  'float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }\n'
                  'technique Main { pass P0 { PixelShader = compile ps_3_0 PS(); } }\n')
    lib = tmp_path / "lib"
    lib.mkdir()
    texel = np.array([[[51, 102, 204, 255]]], dtype=np.uint8)   # 0.2, 0.4, 0.8, 1.0
    out = oiio.ImageOutput.create(str(lib / "one.png"))
    out.open(str(lib / "one.png"), oiio.ImageSpec(1, 1, 4, "uint8"))
    out.write_image(texel)
    out.close()
    rc, _, err = run("render", fx, "-o", tmp_path / "no.png")
    assert rc == 1 and "E0604" in err and "tex.fx:2:35:" in err   # at the annotation
    rc, _, err = run("render", fx, "-I", lib, "-o", tmp_path / "x.exr", "--size", "4x4")
    assert rc == 0, err
    img = oiio.ImageBuf(str(tmp_path / "x.exr")).get_pixels(oiio.FLOAT)
    # a full-screen quad: every pixel samples the one texel; 8-bit -> float
    assert np.allclose(img, texel[0, 0] / 255.0, atol=1e-6)


def test_a_missing_texture_file_given_with_texture_is_named_as_typed(tmp_path: Path) -> None:
    """`--texture T=nothere.png` was reported at the effect's ResourceName annotation with the
    hint "pass --texture NAME=FILE", which the user had done: the file is theirs."""
    fx = tmp_path / "tex.fx"
    fx.write_text('float Script : STANDARDSGLOBAL < string ScriptOrder = "postprocess"; > = 0.8;\n'
                  'texture T < string ResourceName = "one.png"; >;\n'
                  'sampler2D S = sampler_state { Texture = <T>; };\n'
                  'float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }\n'
                  'technique Main { pass P0 { PixelShader = compile ps_3_0 PS(); } }\n')
    rc, out, err = run("render", fx, "--texture", "T=nothere.png", "-o", tmp_path / "x.png")
    assert rc == 1 and out == ""
    assert err.strip() == "fxc: error[E0604]: --texture T=nothere.png: no such file"
    assert not (tmp_path / "x.png").exists()
