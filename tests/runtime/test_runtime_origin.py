"""The row order of a host's destination: ``render_to(..., origin=...)`` (issue 13).

A window shows GL row 0 at the bottom; the runtime's own targets hold D3D's top row at GL row
0. tests/fx/host/orient.fx draws an asymmetric pair of triangles from clip coordinates whose
pixels record VPOS, ddy of the image's v (times the height) and VFACE, so one readback tells
orientation, culling, the pixel positions the shader saw and the derivative's sign. The
expected images are computed here with numpy from the triangles (D3D9's rules: pixel centres
at integer coordinates under the half-pixel offset, top-left fill rule); values are exact
except the derivative (1e-4: one float rounding of v per pixel, times the height).
"""
from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest

from fxc.runtime import Runtime, gl
from fxc.runtime.geometry import Mesh
from hostgl import read

FX = Path(__file__).parents[1] / "fx" / "host"
W, H = 16, 12
# A: clockwise on D3D's screen (y down): front, kept by CullMode=CCW; its top and left edges
# run through pixel centres (row 0, column 0), which D3D's top-left rule covers.
# B: counter-clockwise: culled by CCW, drawn with VFACE = -1 without culling.
A = [(-1.0, 1.0), (0.35, 1.0), (-1.0, -0.4)]
B = [(1.0, -1.0), (1.0, 0.2), (-0.3, -1.0)]
Z = 0.5
DDY_TOL = 1e-4


def mesh() -> Mesh:
    pos = np.array([(x, y, Z) for x, y in A + B], np.float32)
    return Mesh("orient", {"POSITION0": pos}, np.array([[0, 1, 2], [3, 4, 5]], np.uint32))


def _screen(tri):
    """Clip (x, y) -> D3D9 screen coordinates (pixel centres at integers)."""
    return [((x + 1) * 0.5 * W, (1 - y) * 0.5 * H) for x, y in tri]


def _inside(tri) -> np.ndarray:
    """D3D9 coverage of a triangle at the integer pixel centres (rows from the top): strictly
    inside, or on a top or left edge (the top-left rule)."""
    r, c = np.mgrid[0:H, 0:W].astype(np.float64)
    pts = _screen(tri)
    area = (pts[1][0] - pts[0][0]) * (pts[2][1] - pts[0][1]) - \
        (pts[1][1] - pts[0][1]) * (pts[2][0] - pts[0][0])
    sign = 1.0 if area > 0 else -1.0           # clockwise on screen: positive in y-down
    ok = np.ones((H, W), bool)
    for i in range(3):
        (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % 3]
        e = sign * ((x1 - x0) * (r - y0) - (y1 - y0) * (c - x0))
        # Edges that pass through centres are only A's top (y = 0) and left (x = 0) ones.
        on = np.abs(e) < 1e-9
        assert not on.any() or (y0 == y1 == 0) or (x0 == x1 == 0), "a centre on a slanted edge"
        ok &= (e > 0) | on
    return ok


def expected(cull: str) -> np.ndarray:
    """orient.fx's image, top row first: (VPOS.x, VPOS.y, ddy(v) * H, VFACE), zeros elsewhere."""
    r, c = np.mgrid[0:H, 0:W].astype(np.float32)
    img = np.zeros((H, W, 4), np.float32)
    for tri, face in ((A, 1.0), (B, -1.0)):
        if (cull == "CCW" and face < 0) or (cull == "CW" and face > 0):
            continue
        m = _inside(tri)
        img[m] = np.stack([c, r, np.ones_like(c), np.full_like(c, face)], -1)[m]
    return img


def close(got: np.ndarray, want: np.ndarray, mask: np.ndarray | None = None) -> bool:
    d = np.abs(got - want)
    if mask is not None:
        d = d[mask]
    return bool((d[..., [0, 1, 3]] == 0).all() and (d[..., 2] <= DDY_TOL).all())


def test_expected_images_are_asymmetric():
    # What makes the test able to fail: the image is not its own mirror and both faces show.
    want = expected("NONE")
    assert not np.array_equal(want, want[::-1])
    assert (want[..., 3] == 1).sum() > 20 and (want[..., 3] == -1).sum() > 20
    assert (want[0, :, 3] == 1).any() and (want[:, 0, 3] == 1).any()   # edge centres covered


def _target(ctx: moderngl.Context):
    tex = ctx.texture((W, H), 4, dtype="f4")
    return tex, ctx.framebuffer([tex], ctx.depth_renderbuffer((W, H)))


@pytest.mark.parametrize("tech,cull", [("Cull", "CCW"), ("NoCull", "NONE"), ("CullCW", "CW")])
def test_window_origin_draws_upright_culls_the_same_faces(host, tech, cull):
    ctx = host
    rt = Runtime(ctx=ctx)
    assert rt.clip_control            # llvmpipe: GL 4.5 (the exact path)
    t = rt.load(FX / "orient.fx").technique(tech)
    tex, fbo = _target(ctx)
    t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))            # origin="lower-left"
    want = expected(cull)
    assert close(read(tex)[::-1], want)       # shown as a window shows it: GL row 0 at the bottom
    t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0), origin="upper-left")
    assert close(read(tex), want)             # D3D's order: GL row 0 is the top
    assert close(t.render(size=(W, H), mesh=mesh(), format="A32B32G32R32F"), want)   # top first


def test_window_origin_sv_position(host):
    rt = Runtime(ctx=host)
    t = rt.load(FX / "orient.fx").technique("Position")
    tex, fbo = _target(host)
    t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))
    got = read(tex)[::-1]
    r, c = np.mgrid[0:H, 0:W].astype(np.float32)
    m = got[..., 3] == 1
    assert m.sum() > 40
    # SV_Position.xy: the pixel's centre, counted from the image's top-left.
    assert np.array_equal(got[..., 0][m], c[m] + 0.5) and np.array_equal(got[..., 1][m], r[m] + 0.5)
    assert got[0, 0, 3] == 1 and got[-1, -1, 3] == 1 and got[0, -1, 3] == 0


def test_window_origin_without_clip_control(host):
    """GL < 4.5 without ARB_clip_control: the vertex stage keeps y (fxc_PixelAdjust.z = 1) and
    the front face is GL_CW. Orientation, culling, VPOS, ddy and VFACE are the same; a pixel
    centre exactly on a horizontal edge follows GL's fill rule, which owns the other edge
    than D3D's top-left rule there (A's top row), so those rows are left out."""
    rt = Runtime(ctx=host)
    rt.clip_control = False
    t = rt.load(FX / "orient.fx").technique("NoCull")
    tex, fbo = _target(host)
    t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))
    got, want = read(tex)[::-1], expected("NONE")
    off_edge = np.ones((H, W), bool)
    off_edge[0] = False                        # A's top edge runs through row 0's centres
    assert close(got, want, off_edge)
    t2 = rt.load(FX / "orient.fx").technique("Cull")
    t2.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))
    assert close(read(tex)[::-1], expected("CCW"), off_edge)


def test_clip_control_is_handed_back(host):
    """glClipControl is state moderngl hosts cannot set: it is GL's default after a frame,
    with and without restore_state, and a host whose own is UPPER_LEFT gets it back."""
    from fxc.runtime import glstate as G
    for restore in (True, False):
        rt = Runtime(ctx=host, restore_state=restore)
        t = rt.load(FX / "orient.fx").technique("NoCull")
        tex, fbo = _target(host)
        t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))
        assert G._ITEMS["clip_control"].read() == (G.LOWER_LEFT, G.NEGATIVE_ONE_TO_ONE)
    t = Runtime(ctx=host).load(FX / "orient.fx").technique("NoCull")
    G.GL.glClipControl(G.UPPER_LEFT, 0x935F)      # the host's own (restore_state=True)
    try:
        t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))
        assert G._ITEMS["clip_control"].read() == (G.UPPER_LEFT, 0x935F)
    finally:
        G.GL.glClipControl(G.LOWER_LEFT, G.NEGATIVE_ONE_TO_ONE)


def _raw_framebuffer(ctx: moderngl.Context, depth_internal: int):
    """A framebuffer moderngl did not make (as a window's is, or a toolkit's): a float colour
    texture and a depth renderbuffer of ``depth_internal`` (GL_DEPTH_COMPONENT24,
    GL_DEPTH24_STENCIL8, ...; 0: none), wrapped with ``detect_framebuffer``, which knows no attachments.
    Returns (colour texture, framebuffer, delete function)."""
    tex = ctx.texture((W, H), 4, dtype="f4")
    fbo = gl.gen("Framebuffers")
    rb = gl.gen("Renderbuffers")
    G = gl.GL
    G.glBindFramebuffer(gl.FRAMEBUFFER, fbo)
    G.glFramebufferTexture2D(gl.FRAMEBUFFER, 0x8CE0, 0x0DE1, tex.glo, 0)   # COLOR_ATTACHMENT0
    if depth_internal:
        G.glBindRenderbuffer(gl.RENDERBUFFER, rb)
        G.glRenderbufferStorage(gl.RENDERBUFFER, depth_internal, W, H)
        att = gl.DEPTH_STENCIL_ATTACHMENT if depth_internal in (0x88F0, 0x8CAD) \
            else gl.DEPTH_ATTACHMENT
        G.glFramebufferRenderbuffer(gl.FRAMEBUFFER, att, gl.RENDERBUFFER, rb)
    assert G.glCheckFramebufferStatus(gl.FRAMEBUFFER) == gl.FRAMEBUFFER_COMPLETE
    wrapped = ctx.detect_framebuffer(fbo)
    assert wrapped.depth_attachment is None         # moderngl does not know the depth buffer

    def delete() -> None:
        gl.delete("Framebuffers", fbo)
        gl.delete("Renderbuffers", rb)
    return tex, wrapped, delete


# Internal format, the D3D format read back, the glGetFramebufferAttachmentParameteriv calls
# that takes: the depth attachment's type, then its size, its component type only at 32 bits,
# and the stencil attachment's type, then its size only where there is one.
_DEPTH_CASES = [(0, None, 1), (0x81A6, "D24X8", 3), (0x88F0, "D24S8", 4),
                (0x8CAC, "D32F_LOCKABLE", 4), (0x8CAD, "D24FS8", 5)]


@pytest.mark.parametrize("internal,fmt,calls", _DEPTH_CASES)
def test_a_host_depth_buffer_is_read_with_the_glgets_it_needs_and_counted(host, internal, fmt,
                                                                         calls):
    """Wrapping a host framebuffer reads its depth(-stencil) format from GL once, with the
    calls that tell the formats apart (no fixed count: 1 without depth, 3 to 5 with), no GL
    error, and ``counters.gl_gets`` counts exactly the calls made."""
    ctx = host
    tex, fbo, delete = _raw_framebuffer(ctx, internal)
    made = []
    real = gl.GL.glGetFramebufferAttachmentParameteriv
    try:
        rt = Runtime(ctx=ctx)
        gl.clear_errors()
        gl.GL.glGetFramebufferAttachmentParameteriv = lambda *a: (made.append(a), real(*a))[1]
        with rt.active():
            before = rt.counters.snapshot()
            depth = rt.wrap_framebuffer(fbo)[1]
            done = rt.counters.since(before)
            assert gl.GL.glGetError() == 0
            rt.wrap_framebuffer(fbo)                     # cached with the framebuffer
        assert (depth.fmt.name if depth is not None else None) == fmt
        assert len(made) == calls
        assert done.gl_gets == calls + 1                 # and the host's read binding
    finally:
        gl.GL.glGetFramebufferAttachmentParameteriv = real
        delete()


@pytest.mark.parametrize("internal,fmt", [(0x81A6, "D24X8"), (0x88F0, "D24S8")])
def test_render_to_clear_clears_a_depth_buffer_moderngl_does_not_know(host, internal, fmt):
    """``render_to(fbo, clear=...)`` clears the host framebuffer's depth buffer even where
    moderngl lists none (ctx.screen, detect_framebuffer): GL says what is attached."""
    ctx = host
    tex, fbo, delete = _raw_framebuffer(ctx, internal)
    try:
        rt = Runtime(ctx=ctx)
        t = rt.load(FX / "orient.fx").technique("Cull")            # ZEnable, LESSEQUAL, z 0.5
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=0.25)     # the host's depth: nearer than the mesh
        t.render_to(fbo, mesh=mesh())                  # no clear: the depth test hides it all
        assert not read(tex).any()
        t.render_to(fbo, mesh=mesh(), clear=(0, 0, 0, 0))          # clears depth to 1 too
        assert close(read(tex)[::-1], expected("CCW"))
        assert rt.wrap_framebuffer(fbo)[1].fmt.name == fmt        # read from GL, not assumed
    finally:
        delete()


def test_host_stencil_is_used_and_survives(host):
    """A D24S8 host framebuffer: a pass that tests the stencil the host wrote draws only
    where it holds 5, and the host's stencil values are unchanged afterwards."""
    ctx = host
    tex, fbo, delete = _raw_framebuffer(ctx, 0x88F0)
    try:
        rt = Runtime(ctx=ctx)
        t = rt.load(FX / "orient.fx").technique("Stencil")         # no culling: A and B
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        # The host writes stencil 5 into its left half (GL columns 0-7, all rows), 0 elsewhere.
        gl.GL.glStencilMaskSeparate(gl.FRONT, 0xFF)
        gl.GL.glStencilMaskSeparate(gl.BACK, 0xFF)
        gl.clear_stencil(0)
        ctx.scissor = (0, 0, W // 2, H)
        gl.GL.glEnable(0x0C11)
        gl.clear_stencil(5)
        gl.GL.glDisable(0x0C11)
        ctx.scissor = None
        t.render_to(fbo, mesh=mesh())
        want = expected("NONE")
        want[:, W // 2:] = 0                         # the right half failed the stencil test
        assert close(read(tex)[::-1], want)
        assert (want[..., 3] != 0).sum() > 20        # something drew
        stencil = np.zeros((H, W), np.uint8)
        gl.GL.glBindFramebuffer(gl.READ_FRAMEBUFFER, fbo.glo)
        gl.GL.glPixelStorei(gl.PACK_ALIGNMENT, 1)
        gl.GL.glReadPixels(0, 0, W, H, 0x1901, gl.UNSIGNED_BYTE,   # GL_STENCIL_INDEX
                           stencil.ctypes.data_as(gl.ctypes.c_void_p))
        assert (stencil[:, : W // 2] == 5).all() and (stencil[:, W // 2:] == 0).all()
    finally:
        delete()


GAIN = np.array([0.5, 0.25, 2.0, 1.0], np.float32)
OFFSET = np.array([0.125, 0.0, 0.0, 0.0], np.float32)


def test_host_input_in_gl_order_is_read_upright(host):
    """A host texture in GL order (row 0 = the image's bottom) given as ``input=``: the
    effect's own targets hold it top row first (ScriptExternal's copy turns it over), direct
    sampling reads a top-down copy, and the result is upright in a bottom-up destination.
    ``input_origin="upper-left"`` reads the texture as it lies (rows exact: point sampling at
    texel centres)."""
    ctx = host
    img = np.random.default_rng(7).random((H, W, 4)).astype(np.float32)   # top row first
    tex = ctx.texture((W, H), 4, np.ascontiguousarray(img[::-1]).tobytes(), dtype="f4")
    out = ctx.texture((W, H), 4, dtype="f4")
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))
    for _ in range(2):                                    # recorded, then replayed
        fx.technique().render_to(out, input=tex)
        assert np.abs(read(fx.target("ScnMap")) - img).max() == 0     # top row first
        assert np.abs(read(out)[::-1] - (img * GAIN + OFFSET)).max() <= 1e-6
    direct = rt.load(FX / "direct.fx").technique()
    for _ in range(2):
        direct.render_to(out, input=tex)
        assert np.array_equal(read(out)[::-1], img)
    direct.render_to(out, input=tex, input_origin="upper-left")    # as it lies: upside down
    assert np.array_equal(read(out)[::-1], img[::-1])
    direct.render_to(out, input=tex, origin="upper-left", input_origin="upper-left")
    assert np.array_equal(read(out), img[::-1])                   # both as they lie


def test_scene_callback_draws_in_the_hosts_order(host):
    """``scene=``: the host draws ScnMap the GL way (its GL rows 0..H/2-1 are the image's
    bottom half); ScnMap holds it top row first and the window shows it upright."""
    ctx = host
    out = ctx.texture((W, H), 4, dtype="f4")
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))

    def scene(fbo: moderngl.Framebuffer) -> None:
        fbo.clear(0.0, 0.0, 1.0, 1.0)
        fbo.clear(1.0, 0.0, 0.0, 1.0, viewport=(0, 0, W, H // 2))     # the bottom half: red
    want = np.zeros((H, W, 4), np.float32)
    want[: H // 2] = (0.0, 0.0, 1.0, 1.0)
    want[H // 2:] = (1.0, 0.0, 0.0, 1.0)
    for _ in range(2):
        fx.technique().render_to(out, scene=scene)
        assert np.array_equal(read(fx.target("ScnMap")), want)
        assert np.abs(read(out)[::-1] - (want * GAIN + OFFSET)).max() <= 1e-6


@pytest.mark.parametrize("origin", ["lower-left", "upper-left"])
def test_coarse_derivatives_follow_the_images_quads(host, origin):
    """ddx/ddy are D3D's coarse differences: ddx(x * y) at VPOS is the quad's top row index
    (counted from the image's top), ddy its left column index; fwidth their sum. Exact
    (small integers). H is even, so GL's 2x2 quads are D3D's in both row orders."""
    rt = Runtime(ctx=host)
    t = rt.load(FX / "orient.fx").technique("Quad")
    tex, fbo = _target(host)
    t.render_to(fbo, mesh=Mesh("q", {"POSITION0": np.array(
        [(-1, 1, Z), (1, 1, Z), (-1, -1, Z), (1, -1, Z)], np.float32)},
        np.array([[0, 1, 2], [1, 3, 2]], np.uint32)), clear=(0, 0, 0, 0), origin=origin)
    got = read(tex)[::-1] if origin == "lower-left" else read(tex)
    r, c = np.mgrid[0:H, 0:W].astype(np.float32)
    top, left = r - r % 2, c - c % 2
    assert np.array_equal(got[..., 0], top) and np.array_equal(got[..., 1], left)
    assert np.array_equal(got[..., 2], top + left)


# ---- set_texture(host texture, origin=...) --------------------------------------------------
# tests/fx/host/tint.fx adds 0.0625 * Overlay (point-sampled at the scene's texel) to
# Gain * scene + Offset, so each pixel shows which overlay texel it read.
GAIN = np.array([0.5, 0.25, 2.0, 1.0], np.float32)
OFFSET = np.array([0.125, 0.0, 0.0, 0.0], np.float32)
F32 = 1e-6          # float32 texels and targets: one rounding of the sum


def _tint(scene: np.ndarray, overlay: np.ndarray) -> np.ndarray:
    return scene * GAIN + OFFSET + overlay * 0.0625


def test_a_bottom_up_host_texture_is_sampled_upright(host):
    """set_texture(tex) (origin "lower-left", the default) of a texture the host filled the
    GL way (row 0 = the image's bottom) samples the image upright, through a top-down copy
    made once a frame: frame after frame (the host's new texels are seen), one draw more per
    frame than the same image given top-down with origin="upper-left", which is used as is."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    tech = fx.technique()
    rng = np.random.default_rng(21)
    scene = rng.random((16, 16, 4)).astype(np.float32)
    image = rng.random((16, 16, 4)).astype(np.float32)          # top row first
    out = ctx.texture((16, 16), 4, dtype="f4")
    bottom_up = ctx.texture((16, 16), 4, np.ascontiguousarray(image[::-1]).tobytes(), dtype="f4")
    top_down = ctx.texture((16, 16), 4, image.tobytes(), dtype="f4")
    want = _tint(scene, image)

    fx.set_texture("Overlay", bottom_up)
    draws = []
    for _ in range(3):
        before = rt.counters.snapshot()
        tech.render_to(out, input=scene, origin="upper-left")
        draws.append(rt.counters.since(before).draws)
        assert np.abs(read(out) - want).max() <= F32
    assert rt.counters.plans_recorded == 1                      # replayed, copy included
    later = rng.random((16, 16, 4)).astype(np.float32)
    bottom_up.write(np.ascontiguousarray(later[::-1]).tobytes())    # the host draws anew
    tech.render_to(out, input=scene, origin="upper-left")
    assert np.abs(read(out) - _tint(scene, later)).max() <= F32

    fx.set_texture("Overlay", top_down, origin="upper-left")
    before = rt.counters.snapshot()
    tech.render_to(out, input=scene, origin="upper-left")
    assert rt.counters.since(before).draws == draws[-1] - 1      # no copy
    assert np.abs(read(out) - want).max() <= F32
    fx.set_texture("Overlay", bottom_up, origin="upper-left")   # as it lies: upside down
    tech.render_to(out, input=scene, origin="upper-left")
    assert np.abs(read(out) - _tint(scene, later[::-1])).max() <= F32


def test_a_bottom_up_host_texture_next_to_other_samplers_keeps_their_units(host):
    """The copy is drawn before the pass binds its units: ScnMap (unit 0 of TintPS) still
    holds the scene when the Overlay on unit 1 needs its copy."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    rng = np.random.default_rng(22)
    scene = rng.random((16, 16, 4)).astype(np.float32)
    image = rng.random((16, 16, 4)).astype(np.float32)
    fx.set_texture("Overlay", ctx.texture((16, 16), 4, np.ascontiguousarray(image[::-1]).tobytes(),
                                          dtype="f4"))
    out = ctx.texture((16, 16), 4, dtype="f4")
    scene_tex = ctx.texture((16, 16), 4, np.ascontiguousarray(scene[::-1]).tobytes(), dtype="f4")
    fx.technique().render_to(out, input=scene_tex)               # all lower-left: GL order
    assert np.abs(read(out)[::-1] - _tint(scene, image)).max() <= F32


def test_set_texture_origin_errors(host):
    from fxc.diagnostics import FxcError
    rt = Runtime(ctx=host)
    fx = rt.load(FX / "tint.fx")
    for value, kw, words in (
            (host.texture((2, 2), 4), {"origin": "top"}, "origin must be"),
            (np.zeros((2, 2, 4), np.float32), {"origin": "lower-left"}, "top row first"),
            (host.texture_cube((2, 2), 4), {"origin": "lower-left"}, "applies to 2D textures")):
        with pytest.raises(FxcError) as e:
            fx.set_texture("Overlay", value, **kw)
        assert "E0604" in str(e.value) and words in str(e.value), str(e.value)
    # a cube map on this 2D texture is refused (it sampled as incomplete); a cube texture's
    # cube maps are used as they lie: tests/runtime/test_runtime_host_mesh.py
    with pytest.raises(FxcError, match="samples it as a 2D texture"):
        fx.set_texture("Overlay", host.texture_cube((2, 2), 4))


# ---- scene= in a bottom-up frame: colour and depth turned over together ----------------------
_QUAD_VS = """#version 330
in vec2 p; uniform float z;
void main() { gl_Position = vec4(p, z, 1.0); }"""
_RED_FS = """#version 330
out vec4 o; void main() { o = vec4(1.0, 0.0, 0.0, 1.0); }"""


@pytest.mark.parametrize("input_origin", ["lower-left", "upper-left"])
def test_a_scene_drawn_in_the_hosts_order_keeps_its_depth_under_its_colour(host, input_origin):
    """The host's scene callback draws red over the top half of the image, in its own row
    order, at window depth 0.2 (the rest cleared to 1 by the script); tests/fx/host/
    scenedepth.fx then draws white at depth 0.5 with ZFunc=Less. The scene's colour is
    turned over into the effect's top-down ScnMap where the orders differ, and its depth
    with it, so white lands exactly where the scene left no depth: top half red, bottom half
    white (numpy: the two halves), whichever order the host drew in."""
    ctx = host
    w, h = 8, 8
    rt = Runtime(ctx=ctx)
    tech = rt.load(FX / "scenedepth.fx").technique()
    prog = ctx.program(vertex_shader=_QUAD_VS, fragment_shader=_RED_FS)
    # The image's top half, in the host's rows: GL y in [0, 1] when bottom-up, [-1, 0] else.
    y0, y1 = (0.0, 1.0) if input_origin == "lower-left" else (-1.0, 0.0)
    quad = ctx.buffer(np.array([-1, y0, 1, y0, -1, y1, 1, y1], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(quad, "2f", "p")])
    prog["z"].value = -0.6                          # window depth 0.2

    def scene(fbo: moderngl.Framebuffer) -> None:
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        vao.render(moderngl.TRIANGLE_STRIP)
        ctx.disable(moderngl.DEPTH_TEST)

    out = ctx.texture((w, h), 4, dtype="f4")
    want = np.empty((h, w, 4), np.float32)
    want[: h // 2] = (1.0, 0.0, 0.0, 1.0)
    want[h // 2:] = (1.0, 1.0, 1.0, 1.0)
    for _ in range(2):                              # recorded, then replayed
        tech.render_to(out, scene=scene, origin="upper-left", input_origin=input_origin)
        assert np.abs(read(out) - want).max() == 0
    # Frame after frame the turn-over writes no uniform: whether a copy reverses rows is its
    # program's (runtime/copies.py), so the flipped and the plain copy of each plane do not
    # write flip_y over each other every frame (the old copies wrote it 4 times a frame).
    before = rt.counters.snapshot()
    tech.render_to(out, scene=scene, origin="upper-left", input_origin=input_origin)
    done = rt.counters.since(before)
    assert np.abs(read(out) - want).max() == 0
    assert done.uniform_uploads == 0 and done.programs_linked == 0
    assert done.draws == 2 + (4 if input_origin == "lower-left" else 0)   # Over, Out, copies


def test_the_depth_turn_over_scratch_is_released_at_another_size(host):
    """The scratch depth texture a turn-over copies through is the runtime's frame surface of
    its format (one, like the colour one), released when another output size needs it: a
    host resizing its window does not keep one depth texture per size it ever had. The
    pixels stay the two halves (numpy) at each size."""
    ctx = host
    rt = Runtime(ctx=ctx)
    tech = rt.load(FX / "scenedepth.fx").technique()
    prog = ctx.program(vertex_shader=_QUAD_VS, fragment_shader=_RED_FS)
    quad = ctx.buffer(np.array([-1, 0, 1, 0, -1, 1, 1, 1], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(quad, "2f", "p")])
    prog["z"].value = -0.6

    def scene(fbo: moderngl.Framebuffer) -> None:
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        vao.render(moderngl.TRIANGLE_STRIP)
        ctx.disable(moderngl.DEPTH_TEST)

    seen = []
    for n in (8, 16, 8):
        out = ctx.texture((n, n), 4, dtype="f4")
        tech.render_to(out, scene=scene, origin="upper-left", input_origin="lower-left")
        want = np.empty((n, n, 4), np.float32)
        want[: n // 2] = (1.0, 0.0, 0.0, 1.0)
        want[n // 2:] = (1.0, 1.0, 1.0, 1.0)
        assert np.abs(read(out) - want).max() == 0, n
        held = [t for t in rt.frame_targets._surfaces.values() if t.fmt.depth]
        assert len(held) == 1 and held[0].size == (n, n) and not held[0].released, n
        seen.append(held[0])
    assert seen[0].released and seen[1].released and len({id(t) for t in seen}) == 3
