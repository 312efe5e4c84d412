"""What the save/restore promise costs a replayed frame (fxc/runtime/glstate.py), counted: the
host's state is read once per frame for each piece the frame touches (``queries``; the
glGet/glIsEnabled calls those make: ``gl_gets``), and put back only where the frame left it
different (``restores``). With ``restore_state=False``: no read and no restore at all.

Work is asserted as counts (never times); the host's state after the frame is read back with
moderngl/GL and compared with what it set.
"""
from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest

from fxc.runtime import Runtime, gl
from fxc.runtime.gl import GL
from fxc.runtime.glstate import (ACTIVE_TEXTURE, CURRENT_PROGRAM, DEPTH_FUNC,
                                 DRAW_FRAMEBUFFER_BINDING, TEXTURE_BINDING,
                                 VERTEX_ARRAY_BINDING, _ints)

ROOT = Path(__file__).parents[2]
# The pieces of state a replayed phong frame (render_to(fbo, mesh=..., clear=...)) touches,
# one glGet each: the draw framebuffer (the read binding is left alone: nothing is read back),
# viewport, depth mask (the clear), scissor test, colour mask 0, depth test and function,
# blend, cull face enable / mode / front face, polygon mode (the pass's D3D9 states), program
# and vertex array (moderngl binds them to draw). The fbo's depth texture has no stencil
# plane, so neither the stencil test nor the stencil write mask is read or set. Into a
# bottom-up destination (origin="lower-left", the default) the frame also draws with
# glClipControl: one piece more, read with two calls (origin and depth mode).
TOUCHED = {"upper-left": 14, "lower-left": 15}
GETS = {"upper-left": 14, "lower-left": 16}
ORIGINS = ("upper-left", "lower-left")


def _phong(ctx: moderngl.Context, restore: bool, origin: str):
    rt = Runtime(ctx=ctx, restore_state=restore)
    tech = rt.load(ROOT / "samples" / "phong.fx").technique("Lighting")
    color = ctx.texture((32, 32), 4)
    fbo = ctx.framebuffer([color], ctx.depth_texture((32, 32)))

    def frame():
        before = rt.counters.snapshot()
        tech.render_to(fbo, mesh="teapot", clear=(0.2, 0.2, 0.25, 1.0), origin=origin)
        return rt.counters.since(before)
    frame()
    return rt, fbo, color, frame


@pytest.mark.parametrize("origin", ORIGINS)
def test_a_replayed_frame_reads_each_piece_it_touches_once_and_restores_what_differs(host, origin):
    """A fresh host context (no depth test, no culling, depth func LESS, framebuffer 0,
    viewport 0x0, clip origin lower-left): the frame changes framebuffer, depth test, depth
    func and culling (and the clip origin, into a bottom-up destination); it restores those,
    the viewport and the program and vertex array moderngl bound."""
    ctx = host
    rt, fbo, color, frame = _phong(ctx, True, origin)
    clip = origin == "lower-left"
    for _ in range(3):
        d = frame()
        assert (d.queries, d.gl_gets, d.state_changes, d.restores) == \
            (TOUCHED[origin], GETS[origin], 5 + clip, 7 + clip)
        assert d.script_commands == 0
    assert _ints(DRAW_FRAMEBUFFER_BINDING)[0] == 0 and _ints(DEPTH_FUNC)[0] == 0x0201  # put back
    img = np.frombuffer(color.read(), np.uint8).reshape(32, 32, 4)
    assert (img[16, 16, :3] != (51, 51, 64)).any()                     # the teapot drew


@pytest.mark.parametrize("origin", ORIGINS)
def test_state_the_host_already_has_is_neither_changed_nor_restored(host, origin):
    """The host binds the same framebuffer and enables what the pass enables (depth test
    LEQUAL, back-face culling as the pass sets it): the frame reads the same pieces, changes
    nothing but the clip origin of a bottom-up destination (moderngl cannot set it), and
    restores that and the program and vertex array (moderngl binds them to draw)."""
    ctx = host
    rt, fbo, color, frame = _phong(ctx, True, origin)
    fbo.use()
    ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    ctx.depth_func = "<="
    ctx.front_face = "ccw"
    ctx.cull_face = "back"
    clip = origin == "lower-left"
    for _ in range(2):
        d = frame()
        assert (d.queries, d.gl_gets) == (TOUCHED[origin], GETS[origin])
        assert (d.state_changes, d.restores) == (clip, 2 + clip), d
    assert _ints(DRAW_FRAMEBUFFER_BINDING)[0] == fbo.glo and _ints(DEPTH_FUNC)[0] == 0x0203


@pytest.mark.parametrize("origin", ORIGINS)
@pytest.mark.parametrize("frames", [1, 3])
def test_restore_state_false_reads_and_restores_nothing(host, frames, origin):
    """No glGet; nothing put back but the clip control of a bottom-up destination, which
    moderngl hosts cannot set (glstate.HOST_DEFAULTS: GL's default)."""
    ctx = host
    rt, fbo, color, frame = _phong(ctx, False, origin)
    for _ in range(frames):
        d = frame()
        assert (d.queries, d.gl_gets, d.restores) == (0, 0, int(origin == "lower-left"))
        assert d.draws == 1 and d.clears == 2


@pytest.mark.parametrize("origin", ORIGINS)
def test_a_host_program_and_vertex_array_are_put_back(host, origin):
    """The host draws with its own program and vertex array between frames: a replayed frame
    uploads no uniform, so its draw is the first thing that binds a program; the host's are
    read before it (``GLState.before_draw``) and put back, and GL reports the host's
    afterwards. (Before, they were read after moderngl had bound the runtime's, and the
    'restore' left the runtime's program and vertex array bound.)"""
    ctx = host
    rt, fbo, color, frame = _phong(ctx, True, origin)
    prog = ctx.program(vertex_shader="#version 330\nvoid main() { gl_Position = vec4(0.0); }",
                       fragment_shader="#version 330\nout vec4 c; void main() { c = vec4(1.0); }")
    vao = ctx.vertex_array(prog, [])
    clip = origin == "lower-left"
    for _ in range(2):
        vao.render(moderngl.POINTS, vertices=1)        # the host's draw binds its own
        d = frame()
        assert (d.queries, d.gl_gets) == (TOUCHED[origin], GETS[origin])
        assert (d.state_changes, d.restores) == (5 + clip, 7 + clip), d
        assert _ints(CURRENT_PROGRAM)[0] == prog.glo
        assert _ints(VERTEX_ARRAY_BINDING)[0] == vao.glo


@pytest.mark.parametrize("bind_unit", [True, False])
def test_bloom_puts_back_the_host_units_with_few_unit_switches(host, bind_unit):
    """bloom binds units 0 and 1 and ends with unit 1 active, the host had its own 2D
    textures there (and a cube map on unit 0) and unit 3 active. ``end()`` puts back unit
    1's bindings before switching units (one glActiveTexture less a frame: 23 -> 22 state
    calls), and with GL 4.5's glBindTextureUnit (``GLState.bind_unit``) the host's textures go
    back without visiting the units (22 -> 21; GL 3.3 contexts: the switches). The host finds
    its own textures on both units, the cube map untouched and its own active unit."""
    ctx = host
    rt = Runtime(ctx=ctx)
    rt.state.bind_unit = bind_unit and rt.state.bind_unit
    tech = rt.load(ROOT / "samples" / "bloom.fx").technique("Bloom")
    scene = ctx.texture((32, 18), 4, np.full((18, 32, 4), 200, np.uint8).tobytes())
    dest = ctx.texture((32, 18), 4)
    mine = [ctx.texture((4, 4), 4) for _ in range(2)]
    cube = ctx.texture_cube((4, 4), 4)
    for _ in range(3):
        cube.use(0)
        for unit, t in enumerate(mine):
            t.use(unit)                    # the host's textures on units 0 and 1
        GL.glActiveTexture(gl.TEXTURE0 + 3)
        before = rt.counters.snapshot()
        tech.render_to(dest, input=scene)
        d = rt.counters.since(before)
        assert _ints(ACTIVE_TEXTURE)[0] == gl.TEXTURE0 + 3
        for unit, t in enumerate(mine):
            GL.glActiveTexture(gl.TEXTURE0 + unit)
            assert _ints(TEXTURE_BINDING[gl.TEXTURE_2D])[0] == t.glo
        GL.glActiveTexture(gl.TEXTURE0)
        assert _ints(TEXTURE_BINDING[0x8513])[0] == cube.glo           # GL_TEXTURE_CUBE_MAP
        GL.glActiveTexture(gl.TEXTURE0 + 3)
    assert d.script_commands == 0
    assert (d.state_changes, d.restores) == (21 if rt.state.bind_unit else 22, 11), d
    if bind_unit:
        assert rt.state.bind_unit                       # llvmpipe and the GPUs here: GL 4.5
