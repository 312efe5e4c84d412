"""The runtime inside a host program (issue 13): the host's moderngl context, its framebuffers
and textures, frame after frame.

Every test makes its own moderngl context (EGL, llvmpipe here) as a host would, current while
it runs, and gives it to ``Runtime(ctx=...)``. Pixels are compared with numpy computations of
the effect's formula (tolerance stated per test); work is asserted as counts
(``rt.counters``), never as times.
"""
from __future__ import annotations

import ctypes
import os
import subprocess
import sys
from pathlib import Path

import moderngl
import numpy as np
import pytest

from fxc.runtime import Runtime
from fxc.runtime import glstate as G
from fxc.runtime.context import _egl_current
from fxc.runtime.textures import read_image
from hostgl import read

FX = Path(__file__).parents[1] / "fx" / "host"
ROOT = Path(__file__).parents[2]
F32 = 1e-6          # float32 targets, values exactly representable or one rounding away


def host_triangle(ctx: moderngl.Context) -> tuple[moderngl.Program, moderngl.VertexArray]:
    prog = ctx.program(vertex_shader="""#version 330
        in vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }""",
                       fragment_shader="""#version 330
        uniform vec4 color; out vec4 o; void main() { o = color; }""")
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
    return prog, ctx.vertex_array(prog, [(vbo, "2f", "p")])


def tint_effect(ctx: moderngl.Context, rt: Runtime, seed: int):
    """tests/fx/host/tint.fx loaded into ``rt`` with a black Overlay, a random 16x16 float
    scene texture and a 16x16 float destination: (technique, scene, scene texture, out)."""
    fx = rt.load(FX / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))
    scene = np.random.default_rng(seed).random((16, 16, 4)).astype(np.float32)
    scene_tex = ctx.texture((16, 16), 4, scene.tobytes(), dtype="f4")
    return fx.technique(), scene, scene_tex, ctx.texture((16, 16), 4, dtype="f4")


def host_target(ctx: moderngl.Context):
    """The host's own 8x8 float target, cleared and bound, and its triangle:
    (texture, framebuffer, program, vertex array)."""
    mine = ctx.texture((8, 8), 4, dtype="f4")
    fbo = ctx.framebuffer([mine])
    prog, vao = host_triangle(ctx)
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    return mine, fbo, prog, vao


def gl_get(pname: int, n: int = 1) -> tuple[int, ...]:
    return G._ints(pname, n)


GAIN = np.array([0.5, 0.25, 2.0, 1.0], np.float32)
OFFSET = np.array([0.125, 0.0, 0.0, 0.0], np.float32)


def tint(scene: np.ndarray, gain=GAIN, offset=OFFSET, overlay: float = 0.0) -> np.ndarray:
    """tests/fx/host/tint.fx's formula."""
    return scene * gain + offset + overlay * 0.0625


def test_host_draws_interleaved_with_effect_draws_keep_the_host_state(host):
    ctx = host
    before_current = _egl_current()
    rt = Runtime(ctx=ctx)
    tech, scene, scene_tex, out = tint_effect(ctx, rt, 3)
    # The host's own frame: a target, a partial viewport, additive blending, its program, a
    # texture and a sampler object on unit 0, unit 3 active.
    mine, fbo, prog, vao = host_target(ctx)
    ctx.viewport = (0, 0, 4, 4)
    ctx.enable(moderngl.BLEND)
    ctx.blend_func = moderngl.ONE, moderngl.ONE
    host_smp = ctx.sampler()
    scene_tex.use(0)
    host_smp.use(0)
    ctx.screen  # noqa: B018 - moderngl's default framebuffer object exists
    prog["color"].value = (0.25, 0.5, 0.0, 1.0)
    vao.render()
    GL_ACTIVE_TEXTURE, GL_TEXTURE0 = 0x84E0, 0x84C0
    G.GL.glActiveTexture(GL_TEXTURE0 + 3)
    state = {k: it.read() for k, it in G._ITEMS.items()}
    caps = {c: bool(G.GL.glIsEnabled(c)) for c in G.CAPS}

    tech.render_to(out, input=scene_tex)

    assert _egl_current() == before_current          # the host's context is still current
    assert {k: it.read() for k, it in G._ITEMS.items()} == state    # every piece, as it was
    assert {c: bool(G.GL.glIsEnabled(c)) for c in G.CAPS} == caps
    for unit in range(4):                              # units the effect used: host's again
        G.GL.glActiveTexture(GL_TEXTURE0 + unit)
        want_tex = scene_tex.glo if unit == 0 else 0
        assert gl_get(G.TEXTURE_BINDING[0x0DE1])[0] == want_tex, unit
        assert gl_get(G.SAMPLER_BINDING)[0] == (host_smp._glo if unit == 0 else 0), unit
    G.GL.glActiveTexture(GL_TEXTURE0 + 3)
    assert gl_get(GL_ACTIVE_TEXTURE)[0] == GL_TEXTURE0 + 3
    # The host draws again relying on its state: additive, 4x4 viewport, into its target.
    prog["color"].value = (0.25, 0.0, 0.5, 0.0)
    vao.render()
    got = read(mine)
    want = np.zeros((8, 8, 4), np.float32)
    want[:4, :4] = (0.5, 0.5, 0.5, 1.0)               # GL rows 0-3 = the 4x4 viewport
    assert np.array_equal(got, want)                    # exact: sums of dyadic values
    assert np.abs(read(out) - tint(scene)).max() <= F32


def test_render_to_a_host_framebuffer_with_a_scene_callback(host):
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))
    prog, vao = host_triangle(ctx)
    dest = ctx.texture((12, 8), 4, dtype="f4")
    dest_fbo = ctx.framebuffer([dest])
    seen: list[tuple[int, int]] = []

    def draw_scene(target: moderngl.Framebuffer) -> None:
        seen.append(target.size)
        target.clear(0.0, 0.0, 0.0, 0.0)
        ctx.disable(moderngl.BLEND)
        prog["color"].value = (0.5, 1.0, 0.25, 1.0)
        vao.render()

    host_fbo_before = ctx.fbo
    stats = fx.technique().render_to(dest_fbo, scene=draw_scene)
    assert seen == [(12, 8)]                   # drawn once, into ScnMap (the viewport's size)
    assert ctx.fbo is host_fbo_before          # moderngl's record of the bound framebuffer
    assert stats.draws == 2 and rt.counters.readbacks == 0
    want = tint(np.broadcast_to(np.float32([0.5, 1.0, 0.25, 1.0]), (8, 12, 4)))
    assert np.abs(read(dest) - want).max() <= F32


def test_set_texture_accepts_host_textures_arrays_and_paths_and_targets_are_readable(host, tmp_path):
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    tech = fx.technique()
    scene = np.random.default_rng(5).random((16, 16, 4)).astype(np.float32)
    out = ctx.texture((16, 16), 4, dtype="f4")
    from fxc.diagnostics import FxcError
    with pytest.raises(FxcError) as e:
        fx.target("Small")                      # nothing rendered yet
    assert "E0606" in str(e.value)
    ones = ctx.texture((2, 2), 4, np.ones((2, 2, 4), np.float32).tobytes(), dtype="f4")
    for value, overlay in ((ones, 1.0), (np.full((3, 3, 4), 2.0, np.float32), 2.0)):
        fx.set_texture("Overlay", value)
        tech.render_to(out, input=scene, origin="upper-left")     # an array: top row first
        assert np.abs(read(out) - tint(scene, overlay=overlay)).max() <= F32
        tech.render_to(out, input=scene)        # into a bottom-up texture: GL row 0 = bottom
        assert np.abs(read(out)[::-1] - tint(scene, overlay=overlay)).max() <= F32
    png = tmp_path / "half.png"
    from fxc.runtime.textures import write_image
    write_image(str(png), np.full((2, 2, 4), 128 / 255, np.float32))
    fx.set_texture("Overlay", str(png))
    tech.render_to(out, input=scene, origin="upper-left")
    assert np.abs(read(out) - tint(scene, overlay=128 / 255)).max() <= 1e-5   # unorm8 texel
    small = fx.target("Small")
    assert isinstance(small, moderngl.Texture) and small.size == (4, 4)
    with pytest.raises(FxcError) as e:
        fx.set_texture("NoSuch", ones)
    assert "E0604" in str(e.value)
    # A render target is the technique's to write: a host texture bound to it was read by the
    # passes' samplers while the draws went into the runtime's target, silently stale.
    for target in ("ScnMap", "Small"):
        with pytest.raises(FxcError) as e:
            fx.set_texture(target, ones)
        msg = str(e.value)
        assert "E0604" in msg and f"'{target}' is a render target" in msg \
            and f"fx.target('{target}')" in msg and "tint.fx:" in msg, msg
    tech.render_to(out, input=scene, origin="upper-left")   # the refused call changed nothing
    assert np.abs(read(out) - tint(scene, overlay=128 / 255)).max() <= 1e-5


def test_frame_after_frame_allocates_nothing_and_uploads_only_changes(host):
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "tint.fx")
    tech = fx.technique()
    scene = np.random.default_rng(7).random((32, 32, 4)).astype(np.float32)
    scene_tex = ctx.texture((32, 32), 4, scene.tobytes(), dtype="f4")
    out = ctx.texture((32, 32), 4, dtype="f4")
    # upper-left: used as it lies (a lower-left one is sampled through a copy, a draw a frame).
    fx.set_texture("Overlay", ctx.texture((1, 1), 4, np.zeros(4, np.float32).tobytes(), dtype="f4"),
                   origin="upper-left")
    tech.render_to(out, input=scene_tex)
    c = rt.counters
    frames = []
    for _ in range(3):
        before = c.snapshot()
        tech.render_to(out, input=scene_tex)
        frames.append(c.since(before))
    for f in frames:
        assert f.textures_allocated == f.framebuffers_allocated == 0
        assert f.programs_linked == f.vertex_arrays_allocated == 0
        assert f.samplers_allocated == f.buffers_allocated == f.texture_uploads == 0
        assert f.readbacks == 0
        assert f.uniform_uploads == 0                  # nothing changed since frame 1
        assert f.draws == 3 and f.clears == 1          # the blit, 2 passes; Clear=Color
    assert frames[0].as_dict() == frames[1].as_dict() == frames[2].as_dict()
    fx.set("Gain", [1.0, 1.0, 1.0, 1.0])
    before = c.snapshot()
    tech.render_to(out, input=scene_tex)
    assert c.since(before).uniform_uploads == 1        # Gain, once
    assert np.abs(read(out) - tint(scene, gain=1.0)).max() <= F32


def test_targets_keep_their_contents_and_a_resize_reallocates_only_viewport_sized_ones(host):
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "feedback.fx")
    tech = fx.technique()
    out = ctx.texture((16, 16), 4, dtype="f4")
    for n in (1, 2, 3):
        tech.render_to(out)
        assert np.abs(read(out) - 0.125 * n).max() <= F32   # Acc += Step each frame
    acc, half = fx.target("Acc"), fx.target("Frame")
    assert half.size == (8, 8)
    big = ctx.texture((32, 24), 4, dtype="f4")
    before = rt.counters.snapshot()
    tech.render_to(big)
    d = rt.counters.since(before)
    assert fx.target("Acc") is acc                           # fixed size: kept, with contents
    assert np.abs(read(big) - 0.5).max() <= F32
    assert fx.target("Frame").size == (16, 12)
    # Frame (ViewportRatio 0.5) and the depth buffer of the new destination size; nothing
    # else. Frame gets no default depth buffer: ZEnable = false (set by pass Add, kept by the
    # later passes as D3D9 device state is) makes it unobservable, so it is not attached.
    assert d.textures_allocated == 2, d


def test_time_and_elapsed_time_come_from_the_host_clock(host):
    ctx = host
    rt = Runtime(ctx=ctx)
    tech = rt.load(FX / "clock.fx").technique()
    out = ctx.texture((4, 4), 4, dtype="f4")
    got = []
    for t in (1.5, 2.0, 2.75):
        tech.render_to(out, time=t)
        got.append(tuple(read(out)[0, 0, :2]))
    assert got == [(1.5, 0.0), (2.0, 0.5), (2.75, 0.75)]      # exact in float32


def test_fxc_render_frames_keeps_targets_between_frames(tmp_path):
    out = tmp_path / "fb.exr"
    r = subprocess.run([sys.executable, "-m", "fxc", "render", str(FX / "feedback.fx"),
                        "-o", str(out), "--frames", "3", "--size", "8x8"],
                       capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode == 0, r.stderr
    for i in range(3):
        img = read_image(str(tmp_path / f"fb_{i:04d}.exr")).faces[0][0]
        assert np.abs(img - 0.125 * (i + 1)).max() <= F32, i


def test_a_compile_only_host_renders_a_pass_with_the_helpers(host, tmp_path):
    """No Runtime: the host compiles (manifest JSON, as ``fxc compile`` writes it), links its
    own program, and uses fxc.runtime.host for the states, samplers and uniforms."""
    import json
    from fxc import api
    from fxc.runtime import host as H
    ctx = host
    effect = api.load(FX / "tint.fx")
    manifest = json.loads(json.dumps(effect.compile("T", "Tint", "glsl330").to_json()))
    prog = H.program_from_manifest(manifest)
    glprog = ctx.program(vertex_shader=prog.vertex.code, fragment_shader=prog.fragment.code)
    w, h = 8, 4
    scene = np.random.default_rng(11).random((h, w, 4)).astype(np.float32)
    scn = ctx.texture((w, h), 4, scene.tobytes(), dtype="f4")
    overlay = ctx.texture((1, 1), 4, np.ones(4, np.float32).tobytes(), dtype="f4")
    out = ctx.texture((w, h), 4, dtype="f4")
    fbo = ctx.framebuffer([out])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    # A quad with D3D's UVs: (0, 0) at the top-left; the vertex stage flips y (program.py).
    pos = np.array([[-1, 1, 0, 1], [1, 1, 0, 1], [-1, -1, 0, 1], [1, -1, 0, 1]], np.float32)
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], np.float32)
    by_sem = {a.semantic: a.name for a in prog.attributes}
    vao = ctx.vertex_array(glprog, [(ctx.buffer(pos.tobytes()), "4f", by_sem["POSITION0"]),
                                    (ctx.buffer(uv.tobytes()), "2f", by_sem["TEXCOORD0"])])
    ctx.enable(moderngl.BLEND)                         # the pass says AlphaBlendEnable = false
    H.apply_pass_states(effect, "T", "Tint", has_depth=False)
    H.bind_samplers(ctx, effect, prog, glprog, {"ScnMap": scn, "Overlay": overlay})
    n = H.upload_uniforms(glprog, prog, {"Gain": GAIN, "Offset": OFFSET, "VP": (w, h)},
                          target_size=(w, h))
    assert n == 4                                      # fxc_PixelAdjust, Gain, Offset, VP
    assert not G.GL.glIsEnabled(G.gl.BLEND)
    assert H.pixel_adjust(prog, (w, h)) == (1 / w, -1 / h, 0.0, 0.0)
    assert H.pixel_adjust(prog, (w, h), "lower-left") == (1 / w, -1 / h, 1.0, float(h))
    vao.render(moderngl.TRIANGLE_STRIP)
    assert np.abs(read(out) - tint(scene, overlay=1.0)).max() <= F32
    ctx.clear_samplers(0, 4)


def test_the_runtimes_own_context_is_left_as_found_too():
    """Runtime() (its own context, shared with the test helpers): after a render no sampler
    object stays bound and blending/viewport/framebuffer are what they were, so code that
    shares the context (tests/execgl.py) sees no state of the runtime's.

    The state it starts from is the test's own, set here: the context is shared, and what
    earlier tests left in it is no fixed start. tests/execgl.py and the accuracy probe
    release their program while it is current, which GL only flags for deletion; the
    runtime's first glUseProgram deletes it for good, so no restore can bind it again
    (glUseProgram of a deleted name is GL_INVALID_VALUE), and this test failed when it ran
    after them."""
    rt = Runtime()
    fx = rt.load(FX / "tint.fx")
    with rt.gl.active():
        G.gl.clear_errors()
        found = (G._ITEMS["viewport"].read(), G._ITEMS["blend_func"].read())
        prog, vao = host_triangle(rt.ctx)
        G.GL.glUseProgram(prog.glo)
        G.GL.glBlendFuncSeparate(moderngl.ONE, moderngl.ONE, moderngl.SRC_ALPHA, moderngl.ZERO)
        G.GL.glViewport(1, 2, 3, 4)
        G.GL.glEnable(G.gl.BLEND)
        before = {k: G._ITEMS[k].read() for k in ("fbo", "viewport", "blend_func", "program")}
        assert before["program"] == prog.glo and before["viewport"] == (1, 2, 3, 4)
        caps = {c: bool(G.GL.glIsEnabled(c)) for c in G.CAPS}
    try:
        fx.technique().render(input=np.zeros((8, 8, 4), np.float32))
        with rt.gl.active():
            assert {k: G._ITEMS[k].read() for k in before} == before
            assert {c: bool(G.GL.glIsEnabled(c)) for c in G.CAPS} == caps
            for unit in range(8):
                G.GL.glActiveTexture(0x84C0 + unit)
                assert gl_get(G.SAMPLER_BINDING)[0] == 0, unit
            G.GL.glActiveTexture(0x84C0)
            assert G.GL.glGetError() == 0          # no error of the runtime's left behind
    finally:
        with rt.gl.active():
            G.GL.glDisable(G.gl.BLEND)       # what the context's other users expect
            G.GL.glViewport(*found[0])
            G.GL.glBlendFuncSeparate(*found[1])
            G.GL.glUseProgram(0)
            vao.release()
            prog.release()


def test_steady_frames_reuse_semantic_values_and_a_changed_world_recomputes_them(host):
    """The per-frame matrices (World, WorldView, WorldViewProjection, ...) are computed once
    while the frame's inputs stay equal, and again as soon as they change, even when the host
    mutates its array in place (the cache compares bytes, not objects)."""
    from fxc.runtime.semantics import Frame, Light, look_at_lh, perspective_fov_lh
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(ROOT / "samples" / "phong.fx")
    tech = fx.technique("Lighting")
    color = ctx.texture((32, 32), 4, dtype="f4")
    fbo = ctx.framebuffer([color], ctx.depth_texture((32, 32)))
    world = np.identity(4)
    frame = Frame(world=world, view=look_at_lh((0.0, 0.0, -3.0), (0, 0, 0), (0, 1, 0)),
                  projection=perspective_fov_lh(np.radians(45.0), 1.0, 0.1, 100.0),
                  eye=(0.0, 0.0, -3.0), lights=[Light()])
    tech.render_to(fbo, mesh="teapot", frame=frame, clear=(0, 0, 0, 1))
    first = read(color).copy()
    assert fx.semantics.computed > 0
    uploads = rt.counters.uniform_uploads
    n = fx.semantics.computed
    for _ in range(2):
        tech.render_to(fbo, mesh="teapot", frame=frame, clear=(0, 0, 0, 1))
    assert fx.semantics.computed == n                     # nothing recomputed
    assert rt.counters.uniform_uploads == uploads         # nothing re-uploaded
    assert np.array_equal(read(color), first)
    world[3, :3] = (0.5, 0.0, 0.0)                         # in place: move the object right
    tech.render_to(fbo, mesh="teapot", frame=frame, clear=(0, 0, 0, 1))
    assert fx.semantics.computed > n
    assert rt.counters.uniform_uploads > uploads
    moved = read(color)
    cols = lambda img: np.nonzero(img[..., :3].sum(axis=(0, 2)) > 0)[0]   # noqa: E731
    assert cols(moved).mean() > cols(first).mean()         # the teapot moved right


def test_restore_state_off_reads_no_gl_state_and_renders_the_same(host):
    """``Runtime(ctx=..., restore_state=False)``: no glGet, no restore; the host finds the
    state the last pass left (here: blending off) and sets its own before drawing."""
    ctx = host
    rt = Runtime(ctx=ctx, restore_state=False)
    tech, scene, scene_tex, out = tint_effect(ctx, rt, 5)
    mine, fbo, prog, vao = host_target(ctx)
    for frame in range(3):
        # The host's draw, with its state set first (additive blend, a 4x4 viewport).
        fbo.use()
        ctx.viewport = (0, 0, 4, 4)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        prog["color"].value = (0.125, 0.0, 0.25, 0.0)
        vao.render()
        before = rt.counters.snapshot()
        tech.render_to(out, input=scene_tex)
        d = rt.counters.since(before)
        # Nothing read; put back only the clip control (moderngl hosts cannot set it).
        assert d.queries == 0 and d.restores == 1, d
        assert d.state_changes > 0                       # it set what it needs, unread
        assert np.abs(read(out) - tint(scene)).max() <= F32, frame
        assert not G.GL.glIsEnabled(0x0BE2)               # left: the passes' blending (off)
    got = read(mine)
    want = np.zeros((8, 8, 4), np.float32)
    want[:4, :4] = (0.375, 0.0, 0.75, 0.0)                # three additive host draws, exact
    assert np.array_equal(got, want)
