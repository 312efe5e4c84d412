"""Image loading/writing through OpenImageIO: texels, orientation (top row first), channel
expansion, sRGB decode, float formats, mip chains, missing files."""
from __future__ import annotations

import os

import numpy as np
import OpenImageIO as oiio
import pytest

from fxc.diagnostics import FxcError
from fxc.runtime import Runtime
from fxc.runtime import textures as TX
from fxc.limits import resolve_resource
from fxc.runtime.errors import Warnings


def _oiio_write(path: str, pixels: np.ndarray, fmt=oiio.UINT8) -> None:
    h, w, c = pixels.shape
    out = oiio.ImageOutput.create(path)
    spec = oiio.ImageSpec(w, h, c, fmt)
    spec.attribute("oiio:UnassociatedAlpha", 1)
    assert out.open(path, spec)
    assert out.write_image(pixels)
    out.close()


def test_png_round_trip_top_row_first(tmp_path):
    px = np.zeros((3, 2, 4), np.uint8)
    px[0, 0] = (255, 0, 0, 255)        # top-left red
    px[2, 1] = (0, 0, 255, 128)        # bottom-right blue, half alpha (not premultiplied)
    p = str(tmp_path / "a.png")
    _oiio_write(p, px)
    img = TX.read_image(p)
    a = img.faces[0][0]
    assert img.size == (2, 3) and img.kind == "2D" and img.source_dtype == "uint8"
    assert a[0, 0] == pytest.approx((1, 0, 0, 1))
    assert a[2, 1] == pytest.approx((0, 0, 1, 128 / 255))


def test_gray_and_rgb_expand_like_d3d9(tmp_path):
    p = str(tmp_path / "g.png")
    _oiio_write(p, np.full((1, 1, 1), 51, np.uint8))
    assert TX.read_image(p).faces[0][0][0, 0] == pytest.approx((0.2, 0.2, 0.2, 1.0))
    p3 = str(tmp_path / "c.tga")
    _oiio_write(p3, np.array([[[10, 20, 30]]], np.uint8))
    assert TX.read_image(p3).faces[0][0][0, 0] == pytest.approx((10 / 255, 20 / 255, 30 / 255, 1))


def test_srgb_decode(tmp_path):
    p = str(tmp_path / "s.png")
    _oiio_write(p, np.array([[[128, 0, 255, 128]]], np.uint8))
    a = TX.read_image(p, srgb=True).faces[0][0][0, 0]
    c = 128 / 255
    assert a[0] == pytest.approx(((c + 0.055) / 1.055) ** 2.4, abs=1e-6)
    assert a[2] == pytest.approx(1.0) and a[3] == pytest.approx(c)   # alpha stays linear


def test_exr_keeps_floats_and_writer_is_atomic(tmp_path):
    a = np.array([[[2.5, -1.0, 0.25, 1.0], [0, 0, 0, 0]]], np.float32)
    p = str(tmp_path / "f.exr")
    TX.write_image(p, a)
    img = TX.read_image(p)
    assert img.source_dtype in ("half", "float")
    assert img.faces[0][0] == pytest.approx(a)
    assert [f.name for f in tmp_path.iterdir()] == ["f.exr"]     # no temp file left behind
    p8 = str(tmp_path / "c.png")
    TX.write_image(p8, np.array([[[1.5, 0.5, -1, 1]]], np.float32))
    assert TX.read_image(p8).faces[0][0][0, 0] == pytest.approx((1, 128 / 255, 0, 1))


def test_mip_chain_from_file(tmp_path):
    # A mipmapped EXR made by OIIO's maketx (DDS mip chains load the same way: miplevels).
    p = str(tmp_path / "m.exr")
    a = np.zeros((4, 4, 4), np.float32)
    a[:, :2] = 1.0
    a[..., 3] = 1.0
    buf = oiio.ImageBuf(oiio.ImageSpec(4, 4, 4, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), a)
    assert oiio.ImageBufAlgo.make_texture(oiio.MakeTxTexture, buf, p, oiio.ImageSpec())
    img = TX.read_image(p)
    assert [lvl.shape[:2] for lvl in img.faces[0]] == [(4, 4), (2, 2), (1, 1)]
    assert img.faces[0][2][0, 0] == pytest.approx((0.5, 0.5, 0.5, 1.0))
    rt = Runtime()
    # rt.ctx is current only inside the runtime's entry points (another test's host context
    # may be the current one now), so raw calls on it go inside rt.active().
    with rt.active():
        gt = TX.upload(rt.ctx, "m", img)
        lvl2 = np.frombuffer(gt.tex.read(level=2), np.float32)
    assert gt.levels == 3
    assert list(lvl2) == [0.5, 0.5, 0.5, 1.0]


def test_missing_file_error_or_checker_fallback():
    rt = Runtime()
    with pytest.raises(FxcError) as e:
        TX.load_texture(rt.ctx, "tex1", None, wanted="nope.png")
    assert "E0604" in str(e.value) and "nope.png" in str(e.value)
    # the way out, for the command line and for a host, with the texture's own name (it
    # said "--texture NAME=FILE" to a Python host)
    assert ("(fxc render: --texture tex1=FILE or --missing-textures=checker; a host: "
            "fx.set_texture('tex1', ...) before rendering, or Runtime(texture_fallback=True))"
            in str(e.value))
    w = Warnings()
    with rt.active():           # raw calls on rt.ctx: see test_mip_chain_from_file
        t = TX.load_texture(rt.ctx, "tex1", None, fallback=True, warnings=w, wanted="nope.png")
        px = np.frombuffer(t.tex.read(), np.uint8).reshape(8, 8, 4)
    assert tuple(px[0, 0]) == (255, 0, 255, 255) and tuple(px[0, 1]) == (0, 0, 0, 255)
    assert w.diagnostics.items[0].code == "W0601"


def test_resolve_relative_then_search_paths(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "t.png").write_bytes(b"x")
    assert resolve_resource("t.png", str(tmp_path / "a"), [str(tmp_path / "b")]) == str(tmp_path / "b" / "t.png")
    assert resolve_resource("sub/t.png", str(tmp_path / "b")) is not None   # basename fallback
    assert resolve_resource("none.png", str(tmp_path / "a")) is None
    # Windows-authored effects: backslashes and letter case.
    assert resolve_resource("b\\T.PNG", str(tmp_path)) == str(tmp_path / "b" / "t.png")


def _write_dds_cube(path: str, faces: list[np.ndarray]) -> None:
    """An uncompressed A8R8G8B8 DDS cube map (faces +X, -X, +Y, -Y, +Z, -Z), by hand."""
    import struct
    h, w = faces[0].shape[:2]
    pf = struct.pack("<II4sIIIII", 32, 0x41, b"\0\0\0\0", 32, 0x00FF0000, 0x0000FF00, 0x000000FF,
                     0xFF000000)
    hdr = (struct.pack("<IIIIIII", 124, 0x100F, h, w, w * 4, 0, 1) + b"\0" * 44 + pf
           + struct.pack("<IIIII", 0x1008, 0xFE00, 0, 0, 0))
    with open(path, "wb") as f:
        f.write(b"DDS " + hdr + b"".join(x[..., [2, 1, 0, 3]].tobytes() for x in faces))


CUBE_COLOURS = [(255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), (255, 255, 0, 255),
                (0, 255, 255, 255), (255, 0, 255, 255)]


@pytest.fixture()
def cube_dds(tmp_path) -> str:
    faces = [np.tile(np.array(c, np.uint8), (2, 2, 1)) for c in CUBE_COLOURS]
    faces[0][0, 1] = (10, 20, 30, 255)      # +X face, top-right texel
    p = str(tmp_path / "cube.dds")
    _write_dds_cube(p, faces)
    return p


def test_dds_cube_map_faces(cube_dds):
    img = TX.read_image(cube_dds)
    assert img.kind == "CUBE" and len(img.faces) == 6
    for face, c in zip(img.faces, CUBE_COLOURS):
        assert face[0][1, 0] == pytest.approx(np.array(c) / 255)
    assert img.faces[0][0][0, 1] == pytest.approx(np.array((10, 20, 30, 255)) / 255)


@pytest.mark.parametrize("direction,colour", [
    ((1, 0, 0), CUBE_COLOURS[0]), ((-1, 0, 0), CUBE_COLOURS[1]), ((0, 1, 0), CUBE_COLOURS[2]),
    ((0, -1, 0), CUBE_COLOURS[3]), ((0, 0, 1), CUBE_COLOURS[4]), ((0, 0, -1), CUBE_COLOURS[5]),
    # D3D (and GL) +X face: u = -z, v = -y, so (1, 0.5, -0.5) is its top-right texel.
    ((1, 0.5, -0.5), (10, 20, 30, 255)),
])
def test_texcube_sampling_matches_d3d_face_layout(cube_dds, direction, colour):
    from fxc.effect.model import Parameter, Sampler, Texture
    from fxc.runtime import testing as T
    vs = ("#version 330 core\n" + T.D3D_POSITION + "in vec4 a_pos;\n"
          "void main() { gl_Position = fxc_d3d_position(a_pos); }\n")
    fs = ("#version 330 core\nuniform samplerCube s_cube;\nuniform vec3 Dir;\n"
          "layout(location = 0) out vec4 o_color;\n"
          "void main() { o_color = textureLod(s_cube, Dir, 0.0); }\n")
    prog = T.program("Main", "p", vs, fs, uniforms=[("Dir", "float3")],
                     samplers=[("s_cube", "Env", "EnvTex")],
                     attributes=[("a_pos", "POSITION0", "float4")], half_pixel=False)
    prog.samplers[0].kind = "CUBE"
    # The effect lives beside its texture: files outside its folder are refused (issue 11).
    eff = T.fake_effect(os.path.join(os.path.dirname(cube_dds), "test.fx"),
                        parameters=[Parameter("Dir", "float3", initial=list(direction))],
                        textures=[Texture("EnvTex", "textureCUBE", resource_name=cube_dds,
                                          resource_type="CUBE")],
                        samplers=[Sampler("Env", "samplerCUBE", texture="EnvTex")],
                        techniques=[T.technique("Main", [T.pass_("p", "Draw=Buffer;")])],
                        programs={("Main", "p"): prog})
    out = Runtime().load(eff).technique("Main").render(size=(2, 2))
    assert out[0, 0] == pytest.approx(np.array(colour) / 255, abs=0.006)


def test_set_and_set_texture_share_one_contract():
    """fx.set returned True, fx.set_texture None: both now return True when the effect took
    the value; a name it lacks is an error (E0614 / E0604), or False with strict=False, and
    nothing is bound then. A value a texture cannot take stays an error with strict=False."""
    here = os.path.dirname(__file__)
    rt = Runtime()
    fx = rt.load(os.path.join(here, "..", "fx", "host", "tint.fx"))
    img = np.full((2, 2, 4), 0.25, np.float32)
    assert fx.set("Gain", [1.0, 1.0, 1.0, 1.0]) is True
    assert fx.set_texture("Overlay", img) is True
    assert fx.host_texture("Overlay") is not None
    assert fx.set("NoSuchParam", 1.0, strict=False) is False
    assert fx.set_texture("NoSuchTexture", img, strict=False) is False
    assert fx.host_texture("NoSuchTexture") is None
    with pytest.raises(FxcError) as e:
        fx.set_texture("NoSuchTexture", img)
    assert "E0604" in str(e.value) and "Overlay" in str(e.value)      # names the textures
    with pytest.raises(FxcError) as e:
        fx.set_texture("Overlay", 3.0, strict=False)
    assert "E0604" in str(e.value)


def test_a_host_that_changes_its_folder_after_loading_still_finds_the_textures(
        tmp_path, monkeypatch):
    """An effect loaded by a relative path reads its ResourceName textures at the first
    render; a host that changed its current folder in between still gets them (the effect's
    folder is kept absolute: fxc render's depfile spells paths relative on its own)."""
    (tmp_path / "fx").mkdir()
    (tmp_path / "elsewhere").mkdir()
    _oiio_write(str(tmp_path / "fx" / "red.png"), np.full((2, 2, 4), (255, 0, 0, 255), np.uint8))
    (tmp_path / "fx" / "e.fx").write_text("""
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string Script = "Technique=Main;"; > = 0.8;
texture Tex < string ResourceName = "red.png"; >;
sampler2D S = sampler_state { Texture = <Tex>; };
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }
technique Main { pass P { PixelShader = compile ps_2_0 PS(); } }
""")
    monkeypatch.chdir(tmp_path)
    fx = Runtime().load(os.path.join("fx", "e.fx"))
    monkeypatch.chdir(tmp_path / "elsewhere")
    out = fx.technique("Main").render(size=(2, 2))
    assert out[0, 0] == pytest.approx((1, 0, 0, 1), abs=1 / 255)


def test_a_host_that_changes_its_folder_after_loading_a_scene_still_finds_its_files(
        tmp_path, monkeypatch):
    """A scene loaded by a relative path finds its mesh and its textures at the first render,
    after the host changed its current folder (fxc/runtime/folders.py)."""
    (tmp_path / "s").mkdir()
    (tmp_path / "elsewhere").mkdir()
    _oiio_write(str(tmp_path / "s" / "red.png"), np.full((2, 2, 4), (255, 0, 0, 255), np.uint8))
    (tmp_path / "s" / "tri.obj").write_text(
        "v -1 -1 0.5\nv 3 -1 0.5\nv -1 3 0.5\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    (tmp_path / "s" / "e.fx").write_text("""
texture Tex;
sampler2D S = sampler_state { Texture = <Tex>; };
float4 VS(float4 p : POSITION, inout float2 uv : TEXCOORD0) : POSITION
{ return float4(p.xy, 0.5, 1); }
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }
technique T { pass P { CullMode = None; VertexShader = compile vs_2_0 VS();
                       PixelShader = compile ps_2_0 PS(); } }
""")
    (tmp_path / "s" / "a.toml").write_text('[output]\nsize = [4, 4]\n[[objects]]\nmesh = "tri.obj"\n'
                                           'effect = "e.fx"\n[objects.textures]\nTex = "red.png"\n')
    from fxc.runtime.scene import load_scene
    monkeypatch.chdir(tmp_path)
    scene = load_scene(os.path.join("s", "a.toml"))
    monkeypatch.chdir(tmp_path / "elsewhere")
    out = Runtime().render_scene(scene, size=(4, 4))
    assert out[0, 0] == pytest.approx((1, 0, 0, 1), abs=1 / 255)
