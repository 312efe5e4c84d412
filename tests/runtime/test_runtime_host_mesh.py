"""A host's own ``Mesh``: the arrays a host program builds with numpy's defaults draw as given.

Found by the session-8 new-user walk: ``Mesh(name, {"POSITION0": np.array(...)},
np.array([[0, 1, 2]]))`` holds float64 positions and int64 indices (numpy's defaults), whose
bytes were uploaded as float32 and uint32: the triangles came out as garbage without a
word. ``{"POSITION": ...}`` (D3D's POSITION is POSITION0) was a bare KeyError, an index past
the last vertex read outside the buffer, and ``mesh=[...]`` an AttributeError. Now the
arrays are converted at upload and the rest is a located E0615. And geometry that tests
depth drawn into a host framebuffer without a depth buffer (a torus came out in stripes) now
says so (W0606), where D3D had the device's depth buffer.

The image is checked against D3D9's rasterisation rule computed here: with the half-pixel
convention pixel column i is covered by a rectangle whose right edge lies at screen x = X
exactly when i < X (pixel centres at integers); the edge is put between centres so the
answer does not depend on tie rules. Tolerance 0: the colour is a constant.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fxc.diagnostics import FxcError
from fxc.runtime import Runtime
from fxc.runtime.geometry import Mesh
from hostgl import read

FLAT = """float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return float4(0.25, 0.5, 0.75, 1); }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""
W, H = 8, 4
RIGHT = 0.1          # the rectangle's right edge in clip space: screen x = (0.1 + 1) / 2 * 8 = 4.4


def _expected() -> np.ndarray:
    want = np.zeros((H, W, 4), np.float32)
    cols = np.arange(W) < (RIGHT + 1) / 2 * W          # D3D9: pixel i samples at x = i
    want[:, cols] = (0.25, 0.5, 0.75, 1)
    return want


def _rect(float_dtype: type, index_dtype: type, key: str = "POSITION0") -> Mesh:
    """The rectangle x in [-1, RIGHT], y in [-1, 1], as two triangles (front faces clockwise)."""
    pos = np.array([[-1, -1, 0.5, 1], [-1, 1, 0.5, 1], [RIGHT, 1, 0.5, 1], [RIGHT, -1, 0.5, 1]],
                   dtype=float_dtype)
    return Mesh("rect", {key: pos}, np.array([[0, 1, 2], [0, 2, 3]], dtype=index_dtype))


@pytest.fixture
def draw(host, tmp_path: Path):
    (tmp_path / "flat.fx").write_text(FLAT)
    rt = Runtime(ctx=host)
    tech = rt.load(tmp_path / "flat.fx").technique("T")
    tex = host.texture((W, H), 4, dtype="f4")
    fbo = host.framebuffer([tex])

    def run(mesh: object) -> np.ndarray:
        tech.render_to(fbo, mesh=mesh, clear=(0, 0, 0, 0), origin="upper-left")
        return read(tex)
    return run


@pytest.mark.parametrize("float_dtype, index_dtype", [
    (np.float32, np.uint32),          # what the built-in meshes hold
    (np.float64, np.int64),           # numpy's defaults: garbage triangles before
    (np.float16, np.int32),
])
def test_a_host_mesh_draws_whatever_numeric_dtypes_it_holds(draw, float_dtype, index_dtype):
    assert np.array_equal(draw(_rect(float_dtype, index_dtype)), _expected())


def test_an_attribute_named_without_its_index_is_index_0(draw):
    # D3D's POSITION is POSITION0, and semantics ignore case: this was KeyError 'POSITION0'
    assert np.array_equal(draw(_rect(np.float32, np.uint32, key="position")), _expected())
    # flat indices (3*M long) are triangles too
    m = _rect(np.float32, np.uint32)
    m.indices = m.indices.reshape(-1)
    assert np.array_equal(draw(m), _expected())


@pytest.mark.parametrize("mesh, words", [
    (Mesh("r", {"POSITION0": np.zeros((4, 4), np.float32)}, np.array([[0, 1, 4]])),
     "index 4 is outside its 4 vertices"),
    (Mesh("r", {"POSITION0": np.zeros((4, 4), np.float32)}, np.array([[0, -1, 2]])),
     "index -1 is outside its 4 vertices"),
    (Mesh("r", {"NORMAL0": np.zeros((4, 3), np.float32)}, np.array([[0, 1, 2]])),
     "has no POSITION0 attribute (attributes: NORMAL0)"),
    (Mesh("r", {"POSITION0": np.zeros((4, 5), np.float32)}, np.array([[0, 1, 2]])),
     "POSITION0 must be an (N, 1..4) array of numbers, got shape (4, 5)"),
    (Mesh("r", {"POSITION0": np.zeros((4, 4)), "NORMAL0": np.zeros((3, 3))},
          np.array([[0, 1, 2]])), "NORMAL0 has 3 vertices where POSITION0 has 4"),
    (Mesh("r", {"POSITION0": np.zeros((4, 4))}, np.array([0.0, 1.0, 2.0])),
     "indices must be integer triangles"),
    ([1, 2, 3], "expected a built-in mesh's name, an .obj path or a fxc.runtime.geometry.Mesh, "
                "got list"),
])
def test_a_mesh_the_draw_cannot_use_is_e0615(draw, mesh, words):
    with pytest.raises(FxcError) as e:
        draw(mesh)
    text = str(e.value)
    assert "E0615" in text and words in text


def test_two_keys_for_one_semantic_are_refused():
    with pytest.raises(FxcError, match=r"E0615.*'POSITION' and another both name POSITION0"):
        Mesh("r", {"POSITION0": np.zeros((3, 4)), "POSITION": np.zeros((3, 4))},
             np.array([[0, 1, 2]]))


SHADED = """float4 VS(float4 p : POSITION, float4 c : COLOR0, out float4 oc : COLOR0) : POSITION
{ oc = c; return p; }
float4 PS(float4 c : COLOR0) : COLOR { return c; }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS();
                       ZEnable = true; ZFunc = LessEqual; CullMode = None; } }
"""


def _near_then_far() -> Mesh:
    """Two full-target rectangles, the near red one (z 0.2) drawn before the far blue one
    (z 0.8): with D3D's depth test the red one is the image."""
    quad = np.array([[-1, -1], [-1, 1], [1, 1], [1, -1]], np.float32)
    pos = np.concatenate([np.c_[quad, np.full(4, z), np.ones(4)] for z in (0.2, 0.8)])
    col = np.repeat(np.array([[1, 0, 0, 1], [0, 0, 1, 1]], np.float32), 4, axis=0)
    return Mesh("two", {"POSITION0": pos, "COLOR0": col},
                np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]]))


def test_geometry_into_a_host_framebuffer_without_depth_warns_w0606(host, tmp_path: Path):
    (tmp_path / "shaded.fx").write_text(SHADED)
    red = np.broadcast_to(np.array([1, 0, 0, 1], np.float32), (H, W, 4))
    blue = np.broadcast_to(np.array([0, 0, 1, 1], np.float32), (H, W, 4))
    mesh = _near_then_far()

    def draw(make_dest):
        rt = Runtime(ctx=host)
        tech = rt.load(tmp_path / "shaded.fx").technique("T")
        tex = host.texture((W, H), 4, dtype="f4")
        tech.render_to(make_dest(tex), mesh=mesh, clear=(0, 0, 0, 0), origin="upper-left")
        draw.text = rt.warnings.diagnostics.render("caret")    # as the README tells hosts
        return read(tex), [d.code for d in rt.warnings.diagnostics.items]

    # a depth buffer of the host's, or the runtime's (render_to a texture): D3D's image
    img, codes = draw(lambda t: host.framebuffer([t], host.depth_renderbuffer((W, H))))
    assert np.array_equal(img, red) and "W0606" not in codes
    img, codes = draw(lambda t: t)
    assert np.array_equal(img, red) and "W0606" not in codes
    # none: GL passes every fragment, the far quad drawn last covers the near one; it used to
    # be drawn so without a word (a torus came out in stripes of its back faces)
    img, codes = draw(lambda t: host.framebuffer([t]))
    assert np.array_equal(img, blue) and codes.count("W0606") == 1
    assert "shaded.fx:4:15: warning[W0606]: pass 'T/P' tests depth" in draw.text


CUBE_FX = """texture Env < string ResourceType = "CUBE"; >;
samplerCUBE EnvS = sampler_state { Texture = <Env>; };
texture Flat;
sampler2D FlatS = sampler_state { Texture = <Flat>; };
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return texCUBE(EnvS, float3(1, 0, 0)) + tex2D(FlatS, float2(0.5, 0.5)); }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""


def test_set_texture_of_the_wrong_dimension_is_e0604(host, tmp_path: Path):
    # a 2D texture or array on the cube sampler's unit sampled as incomplete (black) without a
    # word; a (6, H, W, 4) array reached moderngl as "data size mismatch 1536 != 384"
    (tmp_path / "cube.fx").write_text(CUBE_FX)
    rt = Runtime(ctx=host)
    fx = rt.load(tmp_path / "cube.fx")
    cases = [
        ("Env", np.ones((4, 4, 4), np.float32), "the effect samples it as a CUBE texture, but "
         "an array (one 2D image) was given; give a moderngl.TextureCube or a cube image path"),
        ("Env", host.texture((4, 4), 4), "but a moderngl.Texture (2D) was given"),
        ("Flat", host.texture_cube((4, 4), 4), "the effect samples it as a 2D texture, but a "
         "moderngl.TextureCube (CUBE) was given"),
        ("Flat", np.ones((6, 4, 4, 4), np.float32),
         "an image array is (H, W) or (H, W, 1..4), top row first; got shape (6, 4, 4, 4)"),
    ]
    for name, value, words in cases:
        with pytest.raises(FxcError) as e:
            fx.set_texture(name, value)
        assert "E0604" in str(e.value) and words in str(e.value), str(e.value)
    # the right kinds are taken, and the draw samples them: the +X face's 64/255 plus the 2D
    # texel 0.25, through the 8-bit frame buffer render() reads (127.75 -> 128)
    face = np.full((4, 4, 4), 64, np.uint8).tobytes()
    fx.set_texture("Env", host.texture_cube((4, 4), 4, face * 6))
    assert "Env" not in fx.bottom_up_textures             # a cube map is used as it lies
    fx.set_texture("Flat", np.full((2, 2, 4), 0.25, np.float32))
    img = fx.technique("T").render(size=(2, 2), mesh="quad")
    assert np.allclose(img, np.round((64 / 255 + 0.25) * 255) / 255, atol=1e-6)
    with pytest.raises(FxcError, match=r"E0604.*got shape \(2, 2, 7\)"):
        fx.technique("T").render(size=(2, 2), input=np.zeros((2, 2, 7)))
