"""Built-in meshes and D3D winding: a sphere drawn with the default CullMode=CCW is visible,
shows its front hemisphere and covers the silhouette area computed analytically."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fxc.effect.model import Parameter
from fxc.runtime import Runtime
from fxc.runtime import geometry as G
from fxc.runtime import testing as T


@pytest.fixture(scope="module")
def rt() -> Runtime:
    return Runtime()


def _normals_fx(rt, **states):
    eff = T.fake_effect(
        parameters=[Parameter("WorldViewProjection", "float4x4", semantic="WorldViewProjection"),
                    Parameter("World", "float4x4", semantic="World")],
        techniques=[T.technique("Main", [T.pass_("p", None, **states)])],
        programs={("Main", "p"): T.normal_program("Main", "p")})
    return rt.load(eff)


def silhouette_pixels(size: int, radius: float = 1.0, dist: float = 3.0, fov_deg: float = 45.0) -> float:
    """Area (pixels) of a sphere's projected disc: angular radius asin(r/d)."""
    r_ndc = math.tan(math.asin(radius / dist)) / math.tan(math.radians(fov_deg) / 2)
    return math.pi * (r_ndc * size / 2) ** 2


def test_sphere_default_cull_shows_front_hemisphere(rt):
    img = _normals_fx(rt).technique().render(size=(64, 64))
    covered = img[..., 3] > 0.5
    # Tolerance 3%: the sphere is a 48x24 tessellation, slightly inside the true silhouette.
    assert covered.sum() == pytest.approx(silhouette_pixels(64), rel=0.03)
    n = img[32, 32, :3] * 2 - 1
    assert n[2] < -0.95                      # faces the camera (camera looks along +z)
    assert img[4:12, 32, 1].max() > 0.9      # top rows of the image see normals pointing up (+y)
    assert img[52:60, 32, 1].min() < 0.1


def test_cull_cw_shows_back_hemisphere_and_none_is_depth_sorted(rt):
    back = _normals_fx(rt, CullMode="CW").technique().render(size=(64, 64))
    assert (back[32, 32, :3] * 2 - 1)[2] > 0.95
    both = _normals_fx(rt, CullMode="NONE").technique().render(size=(64, 64))
    assert (both[32, 32, :3] * 2 - 1)[2] < -0.95


@pytest.mark.parametrize("name", ["sphere", "torus", "plane", "cube", "teapot", "quad"])
def test_builtin_meshes_have_d3d_attributes(name):
    m = G.get_mesh(name)
    for sem, k in (("POSITION0", 4), ("NORMAL0", 3), ("TANGENT0", 3), ("BINORMAL0", 3),
                   ("TEXCOORD0", 2), ("COLOR0", 4)):
        assert m.attributes[sem].shape == (m.vertex_count, k)
    assert np.all(m.attributes["POSITION0"][:, 3] == 1.0)
    assert m.indices.max() < m.vertex_count
    n = m.attributes["NORMAL0"]
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-4)
    if name != "quad":
        # Every triangle is clockwise seen from its normal's side (left-handed frame).
        p = m.attributes["POSITION0"][:, :3].astype(np.float64)
        i = m.indices.astype(np.int64)
        fn = np.cross(p[i[:, 1]] - p[i[:, 0]], p[i[:, 2]] - p[i[:, 0]])
        vn = n[i[:, 0]] + n[i[:, 1]] + n[i[:, 2]]
        assert np.all(np.einsum("ij,ij->i", fn, vn) > 0)


def test_closed_meshes_are_outward():
    for name in ("sphere", "torus", "cube"):
        m = G.get_mesh(name)
        p = m.attributes["POSITION0"][:, :3]
        n = m.attributes["NORMAL0"]
        radial = p - np.array([0, 0, 0]) if name != "torus" else p - 0.7 * G._unit(p * [1, 0, 1])
        assert np.mean(np.einsum("ij,ij->i", radial, n) > 0) > 0.99


def test_sphere_texcoords_d3d_v_down_and_tangents():
    m = G.sphere()
    p, uv = m.attributes["POSITION0"], m.attributes["TEXCOORD0"]
    top = p[:, 1] > 0.99
    assert np.all(uv[top, 1] < 0.05)                      # v = 0 at the top
    t, b, n = m.attributes["TANGENT0"], m.attributes["BINORMAL0"], m.attributes["NORMAL0"]
    mid = np.abs(p[:, 1]) < 0.5
    assert np.all(np.abs(np.einsum("ij,ij->i", t[mid], n[mid])) < 1e-3)
    assert np.all(b[mid][:, 1] < -0.5)                    # dP/dv points down (v grows downwards)


def test_quad_covers_target_with_top_left_uv(rt, tmp_path):
    from fxc.effect.model import Sampler, Texture
    from fxc.runtime.textures import write_image
    img = np.zeros((4, 4, 4), np.float32)
    img[..., 0] = np.arange(4)[None, :] / 3.0      # red grows to the right
    img[..., 1] = np.arange(4)[:, None] / 3.0      # green grows downwards
    img[..., 3] = 1
    path = tmp_path / "g.png"
    write_image(str(path), img)
    eff = T.fake_effect(textures=[Texture("Tex", "texture")],
                        samplers=[Sampler("Samp", "sampler2D", texture="Tex")],
                        techniques=[T.technique("Main", [T.pass_("p", "Draw=Buffer;")])],
                        programs={("Main", "p"): T.quad_program("Main", "p", "Samp", "Tex")})
    out = rt.load(eff, textures={"Tex": str(path)}).technique().render(size=(4, 4))
    assert out == pytest.approx(img, abs=0.006)


def test_obj_loader_mirrors_into_d3d_frame(tmp_path):
    obj = tmp_path / "tri.obj"
    # A right-handed CCW triangle facing +z (towards an OpenGL viewer at +z).
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    m = G.load_obj(str(obj))
    assert np.allclose(m.attributes["NORMAL0"], [0, 0, -1])          # mirrored: faces -z
    assert np.allclose(sorted(m.attributes["TEXCOORD0"][:, 1]), [0, 1, 1])  # v flipped
    with pytest.raises(Exception) as e:
        G.get_mesh("nonesuch")
    assert "E0615" in str(e.value)


def test_missing_mesh_attribute_binds_zeros_with_a_warning(rt):
    # The program asks for TEXCOORD5 (no built-in mesh has it): zeros + W0602, not a crash.
    vs = ("#version 330 core\n" + T.D3D_POSITION +
          "uniform mat4 WorldViewProjection;\nin vec4 a_pos;\nin vec4 a_t5;\nout vec4 v;\n"
          "void main() { v = a_t5; gl_Position = fxc_d3d_position(WorldViewProjection * a_pos); }\n")
    fs = ("#version 330 core\nin vec4 v;\nlayout(location = 0) out vec4 o_color;\n"
          "void main() { o_color = v + vec4(0.0, 0.0, 0.0, 1.0); }\n")
    prog = T.program("Main", "p", vs, fs, uniforms=[("WorldViewProjection", "float4x4")],
                     attributes=[("a_pos", "POSITION0", "float4"), ("a_t5", "TEXCOORD5", "float4")])
    eff = T.fake_effect(parameters=[Parameter("WorldViewProjection", "float4x4", semantic="WorldViewProjection")],
                        techniques=[T.technique("Main", [T.pass_("p")])], programs={("Main", "p"): prog})
    img = rt.load(eff).technique().render(size=(16, 16))
    assert img[8, 8] == pytest.approx((0, 0, 0, 1))
    assert any(d.code == "W0602" and "TEXCOORD5" in d.message for d in rt.warnings.diagnostics.items)


def test_draw_scene_draws_every_object_with_its_world(rt):
    from fxc.runtime.execution import DrawItem, Execution, RenderStats
    from fxc.runtime.frame_ops import clear_all
    from fxc.runtime.semantics import world_matrix
    from fxc.runtime.targets import Targets, make_color
    from fxc.runtime.formats import lookup
    from fxc.runtime.technique_run import default_frame
    from fxc.runtime import gl

    eff = T.fake_effect(
        parameters=[Parameter("C0", "float4", initial=[1, 1, 1, 1]),
                    Parameter("WorldViewProjection", "float4x4", semantic="WorldViewProjection")],
        techniques=[T.technique("Main", [T.pass_("p", "Draw=Scene;")])],
        programs={("Main", "p"): T.solid_program("Main", "p", "C0")})
    fx = rt.load(eff)
    size = (32, 16)
    sphere = rt.mesh("sphere")
    items = [DrawItem(sphere, world_matrix((-1.5, 0, 0), (0, 0, 0), (0.4, 0.4, 0.4))),
             DrawItem(sphere, world_matrix((1.5, 0, 0), (0, 0, 0), (0.4, 0.4, 0.4)))]
    with rt.active():       # a GL state session: Execution binds through rt.state
        targets = Targets(rt.ctx, size, rt.warnings, state=rt.state)
        back = make_color(rt.ctx, "fb", size, lookup("A8R8G8B8"), state=rt.state)
        try:
            stats = RenderStats()
            depth = targets.default_depth(size)
            rt.state.bind_framebuffer(targets.framebuffer((back,), depth))
            clear_all((0, 0, 0, 0), 1.0, 0, 1, rt.state)
            Execution(fx, eff.techniques[0], targets, back, depth, default_frame(size),
                      items[:1], None, None, stats, items).run()
            rt.state.bind_framebuffer(targets.framebuffer((back,), None))
            img = gl.read_rgba_f32(0, *size)
        finally:
            targets.release()
            back.release()
    assert stats.draws == 2
    assert img[8, 6, 0] > 0.5 and img[8, 25, 0] > 0.5 and img[8, 16, 0] < 0.5


def test_teapot_is_newells_patches_with_outward_normals():
    """The Utah teapot from Newell's 32 Bezier patches: the tessellation passes through the
    patch corners (control points), the body's normals point away from the axis and the
    lid's / bottom's up / down, the spout points to +x and the height is the data's 3.15."""
    from fxc.runtime import teapot as TP
    cp = TP.control_points()
    assert cp.shape == (32, 4, 4, 3)
    m = G.get_mesh("teapot")
    p = m.attributes["POSITION0"][:, :3].astype(np.float64)
    n = m.attributes["NORMAL0"].astype(np.float64)
    ext = p.max(0) - p.min(0)
    assert ext[1] == pytest.approx(3.15 * TP.SCALE, rel=1e-6)  # bottom centre to knob top
    per = (12 + 1) ** 2                                   # vertices per patch
    assert int(np.argmax(p[:, 0])) // per in (16, 17, 18, 19)   # the spout reaches +x
    assert int(np.argmin(p[:, 0])) // per in (12, 13, 14, 15)   # the handle -x
    # Every patch corner is a vertex (mapped: centre, scale, x z y).
    corners = (cp[:, [0, 0, 3, 3], [0, 3, 0, 3]].reshape(-1, 3) - TP.centre()) * TP.SCALE
    corners = corners[:, [0, 2, 1]]
    d = np.min(np.linalg.norm(p[None, :, :] - corners[:, None, :], axis=2), axis=1)
    assert d.max() < 1e-5
    body = slice(4 * per, 12 * per)
    radial = p[body] * [1, 0, 1]
    assert np.mean(np.einsum("ij,ij->i", radial, n[body]) > 0) > 0.99
    assert np.all(n[24 * per:28 * per, 1] > -1e-6)       # lid: up
    assert np.mean(n[28 * per:32 * per, 1] < 0) > 0.9    # bottom: down (its centre is flat)
