"""Running one technique: ``fx.technique(name)`` into an image or into the host's target.

Input:  a loaded effect (loaded_effect.LoadedEffect: its runtime, targets, values, programs) and one
        of its techniques; per call a size or a host framebuffer/texture, the host's input
        (texture, array or a ``scene`` callback), a mesh, a Frame, the host's clock.
Output: ``render``: float32 HxWx4, top row first (a readback); ``render_to``: the pixels in
        the host's framebuffer or texture, no readback, and this frame's ``RenderStats``.

Invariants: every call goes through ``rt.active()`` (the runtime's context current only inside
it); the frame is interpreted or replayed by ``execution.Execution`` (plan.py); ``render_to``'s
``origin`` and ``input_origin`` are one of ``ORIGINS``; ``default_frame`` is FX Composer's
starting camera, its matrices made once per size and shared, never written.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

import moderngl
import numpy as np

from fxc.runtime import gl
from fxc.runtime.execution import DrawItem, Execution, RenderStats
from fxc.runtime.frame_ops import clear_all
from fxc.runtime.errors import error
from fxc.runtime.formats import lookup
from fxc.runtime.geometry import Mesh
from fxc.runtime.semantics import Frame, Light, frame_key, look_at_lh, perspective_fov_lh
from fxc.runtime.textures import GpuTexture
from fxc.effect.model import Location, Technique

if TYPE_CHECKING:
    from fxc.runtime.loaded_effect import LoadedEffect

# A host's drawing of the scene at ScriptExternal: called with the bound target's framebuffer.
Scene = Callable[[moderngl.Framebuffer], None]

ORIGINS = ("lower-left", "upper-left")
_IDENTITY = np.identity(4)
_EYE = (0.0, 0.0, -3.0)
_DEFAULT_VIEW = look_at_lh(_EYE, (0, 0, 0), (0, 1, 0))
_DEFAULT_PROJECTIONS: dict[tuple[int, int], np.ndarray] = {}
# semantics.frame_key of default_frame(size): its matrices, eye and light never change.
_DEFAULT_KEYS: dict[tuple[int, int], tuple] = {}


def default_frame(size: tuple[int, int]) -> Frame:
    """The camera FX Composer starts with. Its matrices are made once per size and shared
    (nothing writes into a Frame's arrays), so a frame costs no matrix arithmetic."""
    projection = _DEFAULT_PROJECTIONS.get(size)
    if projection is None:
        projection = perspective_fov_lh(np.radians(45.0), size[0] / size[1], 0.1, 100.0)
        _DEFAULT_PROJECTIONS[size] = projection
    return Frame(world=_IDENTITY, view=_DEFAULT_VIEW, projection=projection, eye=_EYE,
                 viewport=size, lights=[Light()])


class TechniqueRun:
    """``fx.technique(name)``: runs one technique, into an image (``render``) or into the
    host's framebuffer or texture (``render_to``), frame after frame."""

    def __init__(self, fx: LoadedEffect, technique: Technique) -> None:
        self.fx = fx
        self.technique_ = technique
        self.stats = RenderStats(technique=technique.name)

    @property
    def name(self) -> str:
        return self.technique_.name

    def render(self, size: tuple[int, int] | None = None, input: np.ndarray | None = None, *,
               mesh: str | Mesh | None = None, frame: Frame | None = None,
               format: str = "A8R8G8B8", clear: tuple[float, float, float, float] = (0, 0, 0, 0),
               time_s: float = 0.0, passes: list[tuple[str, np.ndarray]] | None = None
               ) -> np.ndarray:
        """Offline: run into the runtime's frame buffer of ``size`` and read it back (float32
        HxWx4, top row first). Render targets persist between calls like ``render_to``'s.
        ``passes``: a list that receives (pass name, colour target 0 after the pass) for every
        pass run (one readback each; for pass-by-pass comparisons)."""
        with self.fx.rt.active():
            return self._render(size, input, mesh=mesh, frame=frame, format=format, clear=clear,
                                time_s=time_s, passes=passes)

    def render_to(self, dest: moderngl.Framebuffer | moderngl.Texture, *,
                  input: moderngl.Texture | np.ndarray | None = None, scene: Scene | None = None,
                  mesh: str | Mesh | None = None, frame: Frame | None = None,
                  time: float | None = None, clear: tuple[float, float, float, float] | None = None,
                  timed: bool = False, origin: str = "lower-left",
                  input_origin: str | None = None) -> RenderStats:
        """Run into the host's framebuffer (drawn as bound: its own depth buffer, if any) or
        texture (with the runtime's depth buffer of its size); no readback, no glFinish.

        ``ScriptExternal`` draws ``input`` (a texture, or an array uploaded into a kept
        texture) or calls ``scene(fbo)`` with the target bound as the moderngl framebuffer
        ``fbo`` (already ``use()``d; draw into it). ``time``: the host's clock in seconds
        (Time; ElapsedTime = the difference from the previous frame). ``clear``: clear the
        destination first (default: keep it). ``timed``: measure GPU time (a timer query and
        a wait: for benchmarks only).

        ``origin``: where ``dest``'s GL row 0 lies in the image. "lower-left" (the default):
        at the bottom, as GL presents a window (``ctx.screen``) and as a host shows its
        framebuffers and textures; the effect's image comes out upright there. "upper-left":
        at the top, D3D's order (the runtime's own targets, ``render()``'s readback).
        ``input_origin`` (default: ``origin``): the same for the host's content, the
        ``input`` texture and what ``scene`` draws; an ``input`` array is top row first."""
        for what, o in (("origin", origin), ("input_origin", input_origin)):
            if o is not None and o not in ORIGINS:
                raise error("E0605", f"render_to: {what} must be 'lower-left' or 'upper-left', "
                                     f"got {o!r}")
        with self.fx.rt.active():
            return self._render_to(dest, input, scene, mesh, frame, time, clear, timed,
                                   origin == "lower-left",
                                   (input_origin or origin) == "lower-left")

    def _render_to(self, dest: Any, input: Any, scene: Scene | None, mesh: str | Mesh | None,
                   frame: Frame | None, time: float | None,
                   clear: tuple[float, float, float, float] | None, timed: bool,
                   bottom_up: bool, input_bottom_up: bool) -> RenderStats:
        rt = self.fx.rt
        self.stats = RenderStats(technique=self.technique_.name)
        if isinstance(dest, moderngl.Framebuffer):
            color, depth = rt.wrap_framebuffer(dest)
        elif isinstance(dest, moderngl.Texture):
            color = rt.wrap_texture(dest, "<host target>")
            depth = rt.frame_targets.default_depth(color.size)
        else:
            raise error("E0605", f"render_to: expected a moderngl.Framebuffer or "
                                 f"moderngl.Texture, got {type(dest).__name__}")
        size = color.size
        input_tex = None
        if isinstance(input, np.ndarray):
            input_tex = rt.array_texture(("<input>", id(self.fx)), input)
            host_bottom_up = input_bottom_up and scene is not None   # arrays: top row first
        elif input is not None:
            input_tex = rt.wrap_texture(input, "<host input>")
            host_bottom_up = input_bottom_up
        else:
            host_bottom_up = input_bottom_up and scene is not None
        ex = self._execution(size, color, depth, input_tex, scene, mesh, frame, time,
                             bottom_up, host_bottom_up)
        # Cleared first inside the frame's run, so the plan replays it (Execution.run).
        ex.first_clear = clear
        if timed:
            ex.run_timed(planned=True)
        else:
            ex.run_planned()
        # The runtime's memory this frame used: the effect's targets of this size and, for a
        # texture destination, the depth buffer the runtime gave it (a host framebuffer's
        # own depth buffer is the host's, not counted).
        self.stats.target_bytes = ex.targets.bytes_used() + \
            (depth.nbytes if depth is not None and isinstance(dest, moderngl.Texture) else 0)
        return self.stats

    def _execution(self, size: tuple[int, int], color: GpuTexture, depth: GpuTexture | None,
                   input_tex: GpuTexture | None, scene: Scene | None, mesh: str | Mesh | None,
                   frame: Frame | None, time: float | None, bottom_up: bool = False,
                   input_bottom_up: bool = False) -> Execution:
        rt = self.fx.rt
        key = None
        if frame is None:
            frame = default_frame(size)
            key = _DEFAULT_KEYS.get(size)
            if key is None:
                key = _DEFAULT_KEYS[size] = frame_key(frame)
        frame.viewport = size
        frame.time, frame.elapsed = self.fx.clock(time)
        if isinstance(mesh, str) or mesh is None:
            mesh = rt.mesh(mesh or ("quad" if self.fx.is_post else "sphere"))
        elif not isinstance(mesh, Mesh):
            raise error("E0615", f"mesh: expected a built-in mesh's name, an .obj path or a "
                                 f"fxc.runtime.geometry.Mesh, got {type(mesh).__name__}")
        external = None
        if scene is not None:
            def external(ex: Execution, _loc: Location | None) -> None:
                fbo = rt.framebuffer_object(ex.bind())
                # moderngl records the bound framebuffer twice (Context.fbo in Python, the C
                # side's for its own clear/read rebinding); both are put back as they were,
                # without GL calls: the GL binding itself is the tracker's (glstate.py).
                prev, prev_c = rt.ctx.fbo, rt.ctx.mglo.fbo
                rt.state.hand_back("clip_control")     # moderngl hosts draw with GL's
                fbo.use()
                try:
                    scene(fbo)
                finally:
                    rt.ctx.fbo = prev
                    rt.ctx.mglo.fbo = prev_c
                    rt.state.forget_all()
                if ex.input_bottom_up != ex.target_bottom_up:
                    # The host drew in its own row order: turn the targets it drew into over,
                    # the depth buffer with them (later passes test against it).
                    rt.flip_rows([c for c in ex.colors if c is not None], ex._bound_depth)
        elif input_tex is not None:
            def external(ex: Execution, _loc: Location | None) -> None:
                ex.bind()
                rt.blit(input_tex, ex.viewport, ex.input_bottom_up != ex.target_bottom_up)
        return Execution(self.fx, self.technique_, self.fx.targets(size), color, depth, frame,
                         [DrawItem(mesh, frame.world)], external, input_tex, self.stats,
                         bottom_up=bottom_up, input_bottom_up=input_bottom_up,
                         frame_key=key)

    def _render(self, size: tuple[int, int] | None, input: np.ndarray | None, *,
                mesh: str | Mesh | None, frame: Frame | None, format: str,
                clear: tuple[float, float, float, float], time_s: float,
                passes: list[tuple[str, np.ndarray]] | None = None) -> np.ndarray:
        rt = self.fx.rt
        self.stats = RenderStats(technique=self.technique_.name)   # this render's numbers
        if size is None:
            size = (input.shape[1], input.shape[0]) if input is not None else (256, 256)
        size = (int(size[0]), int(size[1]))
        if frame is not None and time_s:
            frame.time = time_s
        back = rt.frame_targets.surface("<frame buffer>", size, lookup(format))
        depth = rt.frame_targets.default_depth(size)
        input_tex = rt.array_texture(("<input>", id(self.fx)), input) if input is not None else None
        fbo = rt.frame_targets.framebuffer((back,), depth)
        rt.state.bind_framebuffer(fbo)
        rt.state.viewport(0, 0, *size)
        clear_all(clear, 1.0, 0, 1, rt.state)
        ex = self._execution(size, back, depth, input_tex, None, mesh, frame,
                             frame.time if frame is not None else time_s)
        ex.capture = passes
        ex.run_timed(planned=True)
        rt.state.bind_read_framebuffer(fbo)
        rt.state.set("pack_alignment", 1)
        rt.counters.readbacks += 1
        out = gl.read_rgba_f32(0, *size)
        self.stats.target_bytes = ex.targets.bytes_used() + back.nbytes
        return out
