"""The GL work a frame plan replays (plan.py ops, each ``fn(ex, *args)`` on the replaying
``Execution``) and the clear of a bound framebuffer.

Input:  the ``Execution`` of the frame being run or replayed (execution.py), and the arguments
        recorded with each op.
Output: GL calls (clears, draws, copies, mipmap builds, uniform uploads) and the Execution's
        per-frame state set as the recorded frame set it (colour/depth targets, parameters).

Invariants:
- An op does on replay what the interpreted frame did at that point, reading what may change
  between frames from ``ex`` (the destination's clear colour, the frame's world matrices, the
  host's input texture), never from values captured at recording.
- Work the state tracker cannot see (moderngl binding a program or vertex array to draw, a
  mipmap build) is followed by the tracker's ``forget``/``note`` calls, as in the interpreted
  frame.
- Clears are counted in ``rt.counters`` (``clears``) where they are issued.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from fxc.runtime import gl
from fxc.runtime.gl import GL
from fxc.runtime.glstate import SCISSOR_TEST, Counters, GLState
from fxc.runtime.semantics import frame_key
from fxc.runtime.textures import GpuTexture
from fxc.runtime.uniforms import GLProgram
from fxc.effect.model import Location

if TYPE_CHECKING:
    from fxc.runtime.execution import Execution


def clear_all(color: tuple[float, ...], depth: float, stencil: int, n: int, st: GLState,
              has_depth: bool = True, has_stencil: bool = True) -> None:
    """Clear colour buffers 0..n-1 and the depth(-stencil) buffer of the bound framebuffer.
    ``has_stencil=False`` (the depth buffer has no stencil plane): the stencil write mask is
    neither read nor set, so the host's is not touched."""
    open_for_clear(st, n, has_depth, has_stencil)
    clear_planes(st.counters, color, depth, stencil, n, has_depth, has_stencil)


def open_for_clear(st: GLState, n: int, has_depth: bool, has_stencil: bool) -> None:
    """The state a whole-buffer clear needs (D3D's Clear ignores the write masks and the
    scissor; GL's respects them): colour masks of buffers 0..n-1, the depth mask, the stencil
    mask where there is a stencil plane, all open; the scissor test off."""
    if has_depth:
        st.set("depth_mask", 1)
        if has_stencil:
            st.set("stencil_mask", (0xFFFFFFFF, 0xFFFFFFFF))
    st.enable(SCISSOR_TEST, False)
    for i in range(n):
        st.color_mask(i, 1, 1, 1, 1)


def clear_planes(counters: Counters, color: tuple[float, ...], depth: float, stencil: int,
                 n: int, has_depth: bool, has_stencil: bool) -> None:
    """The clears themselves (``open_for_clear`` made them whole), counted."""
    rgba = tuple(map(float, color))
    for i in range(n):
        gl.clear_color(i, rgba)  # type: ignore[arg-type]
        counters.clears += 1
    if has_depth:
        if has_stencil:
            GL.glClearBufferfi(gl.DEPTH_STENCIL, 0, float(depth), int(stencil))
        else:
            gl.clear_depth(float(depth))
        counters.clears += 1


# ---- frame plan ops (plan.py): fn(ex, *args) ----------------------------------------------

def op_clear_destination(ex: Execution, has_depth: bool, has_stencil: bool) -> None:
    """The clears of ``Execution.clear_destination``, counted in ``rt.counters`` and in the
    run's stats (a host budgets its frame by them: they are this frame's GL work). Counted
    here, not in the plan's totals, because this op runs both interpreted and replayed."""
    assert ex.first_clear is not None         # the plan key says whether there is a clear
    before = ex.rt.counters.clears
    clear_planes(ex.rt.counters, ex.first_clear, 1.0, 0, 1, has_depth, has_stencil)
    ex.stats.clears += ex.rt.counters.clears - before


def op_color(ex: Execution, index: int, tex: GpuTexture | None) -> None:
    ex.colors[index] = tex


def op_depth(ex: Execution, tex: GpuTexture | None, is_default: bool) -> None:
    ex.depth, ex.depth_is_default = tex, is_default


def op_param(ex: Execution, name: str, value: Any) -> None:
    ex.fx.values[name] = value


def op_external(ex: Execution, loc: Location | None) -> None:
    assert ex.external_fn is not None        # the plan key says whether there is one
    ex.external_fn(ex, loc)


def op_read_pass(ex: Execution, name: str) -> None:
    """A pass's colour target 0 read back into ``ex.capture`` (bound by the ops before)."""
    assert ex.capture is not None            # the plan key says whether there is a capture
    w, h = ex.viewport
    ex.rt.state.bind_read_framebuffer(ex.bind())
    ex.rt.counters.readbacks += 1
    ex.capture.append((name, gl.read_rgba_f32(0, w, h)))


def op_top_down(ex: Execution, name: str | None) -> GpuTexture:
    """A bottom-up texture of the host's turned top-down into a kept surface of its size and
    format (level 0: the copy has no mip chain), once per frame: the one bound to texture
    ``name`` (``set_texture(..., origin="lower-left")``), or with None the input
    (``render_to(input=...)``)."""
    src = ex.input_tex if name is None else ex.fx.host_texture(name)
    assert src is not None          # the plan key says whether there is an input, and its
    ft = ex.rt.frame_targets        # textures_version which textures are bound
    copy = ft.surface(("<top-down>", id(ex.fx), name), src.size, src.fmt)
    if name not in ex.copied:
        ex.rt.state.bind_framebuffer(ft.framebuffer((copy,), None))
        ex.rt.state.viewport(0, 0, *src.size)
        ex.rt.blit(src, src.size, True)
        ex.copied.add(name)
    return copy


def op_mark_mips(ex: Execution, textures: tuple[GpuTexture, ...]) -> None:
    for t in textures:
        t.mips_dirty = True


def build_mips(ex: Execution, tex: GpuTexture) -> None:
    if tex.mips_dirty:
        ex.rt.state.scratch()
        tex.tex.build_mipmaps(0, tex.levels - 1)
        tex.mips_dirty = False


def op_upload(ex: Execution, prog: GLProgram, viewport: tuple[int, int], source: str,
               index: int, world: np.ndarray | None, world_bytes: bytes, slot: object,
               orient: int) -> None:
    if source:
        w = getattr(ex, source)[index].world
        if w is not ex.frame.world:
            ex.frame.world = w
            ex.frame_key = frame_key(ex.frame)
    elif world is not ex.frame.world:
        assert world is not None
        ex.frame.world = world
        ex.frame_key = (world_bytes, *ex.frame_key[1:])    # frame_key's first item: World
    ex.upload(prog, viewport, slot, orient)


def op_draw(ex: Execution, vao: moderngl.VertexArray) -> None:
    st = ex.rt.state
    st.before_draw()
    vao.render(moderngl.TRIANGLES)
