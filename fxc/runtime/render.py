"""The high-level runtime: load effects, set parameters, run techniques, render scenes.

Input:  ``fxc.effect.Effect`` objects (or .fx paths, loaded through ``fxc.api``), parameter
        values, input images, ``scene.Scene`` descriptions.
Output: float32 HxWx4 numpy images, **top row first**, and ``RenderStats``.

Usage::

    rt = Runtime()                      # gpu=None: best device; True: require GPU; False: CPU
    fx = rt.load("blur.fx")
    fx.set("Passes", 3)                 # by name, or "semantic:Diffuse"
    img = fx.technique("Main").render(size=(256, 256), input=photo)

    rt = Runtime(ctx=host_ctx)          # inside a host program: its moderngl context
    tech = rt.load("bloom.fx").technique("Bloom")
    while running:                      # every frame: no readback, nothing reallocated
        tech.render_to(host_fbo, input=scene_texture, time=clock())

Invariants:
- One GL context per process and preference (``context.shared_context``), or the host's
  (``Runtime(ctx=...)``), which is never switched: every entry point draws in the context that
  is current, and GL state is set only where it differs and put back as found (glstate.py).
- Per-effect state persists from frame to frame: render targets (``LoadedEffect.targets``,
  contents kept, FX Composer semantics), GL programs, vertex arrays, sampler objects, uniform
  values (written when they change). ``rt.counters`` counts the work (glstate.Counters).
- ``render_to`` and ``render`` interpret a technique's script on the first frame of a key and
  replay the recorded frame plan afterwards (plan.py; ``Execution.plan_key``): recorded again
  when a value the script reads, the size, the destination/input objects, the meshes or a
  ``set_texture`` binding change. Scenes (scene.py: each object's and post effect's
  technique run) and per-pass captures (``render(passes=...)``) are replayed the same way.
  ``Runtime(plans=False)`` interprets every frame.
- Values bound to a uniform, in priority order: a value set by the host (``set``, scene
  params, LoopGetIndex), the SAS semantic (semantics.py), the parameter's initial value, zeros.
- ``fxc_PixelAdjust.xy`` = (1/W, -1/H) of the bound target for half-pixel (SM2/SM3)
  programs, (0, 0) otherwise; ``.zw`` the target's row order (program.py,
  ``uniforms.pixel_adjust``).
- Row order: the runtime's own targets hold the image's top row at GL row 0; ``render_to``'s
  destination is bottom-up unless ``origin="upper-left"`` (drawn with glClipControl where the
  context has it), and the host's input / scene content is in ``input_origin`` order; a 2D
  host texture given to ``set_texture`` is in its ``origin`` order (lower-left by default:
  sampled through a top-down copy made once a frame).
- Render states: D3D9 defaults at technique start; a pass's states persist into later passes
  of the same technique (states.py).
- Texture files an effect names (``ResourceName``) load only from inside the effect's folder
  or a search path or ``Runtime(limits=...)``'s allowed folders (E0604 otherwise); a file given
  by the host (``textures=``, ``--texture``) is the user's choice and always loads.
- ``ScriptExternal=color`` draws the host's content into the bound targets: the input image
  (post-process effects) or the scene's objects, each with its own effect.
"""
from __future__ import annotations

import contextlib
import os
from typing import Any, Callable

import moderngl
import numpy as np

from fxc.runtime import gl
from fxc.runtime.context import GLContext, host_context, shared_context
from fxc.runtime.copies import CopyDraw
from fxc.runtime.execution import RenderStats
from fxc.runtime.uniforms import GLProgram
from fxc.runtime.errors import Warnings, error
from fxc.runtime.formats import FORMATS, FormatInfo
from fxc.runtime.geometry import Mesh, get_mesh, gpu_arrays, semantic_key
from fxc.runtime.glstate import Counters, GLState
from fxc.runtime.loaded_effect import LoadedEffect
from fxc.runtime.states import SamplerCache
from fxc.runtime.targets import Targets
from fxc.runtime.textures import GpuTexture, to_rgba, upload_array
from fxc.effect.model import Effect
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits


# moderngl texture (components, dtype) -> the D3D format that describes it.
_HOST_FORMATS = {(4, "f1"): "A8R8G8B8", (4, "f2"): "A16B16G16R16F", (4, "f4"): "A32B32G32R32F",
                 (4, "u2"): "A16B16G16R16", (2, "f2"): "G16R16F", (2, "f4"): "G32R32F",
                 (1, "f2"): "R16F", (1, "f4"): "R32F", (1, "f1"): "L8", (2, "f1"): "G8R8"}


def host_format(tex: Any) -> FormatInfo:
    if getattr(tex, "depth", False):
        return FORMATS["D24X8"]
    name = _HOST_FORMATS.get((int(getattr(tex, "components", 4)), str(getattr(tex, "dtype", "f1"))))
    return FORMATS[name or "A8R8G8B8"]


class Runtime:
    def __init__(self, gpu: bool | None = None, *, ctx: moderngl.Context | None = None,
                 texture_fallback: bool | None = None,
                 search_paths: list[str] | tuple[str, ...] = (),
                 alias_targets: bool | None = None, limits: Limits = DEFAULT_LIMITS,
                 restore_state: bool = True, plans: bool = True) -> None:
        # ctx: a host's context, used while it is current and never switched (context.py).
        # Otherwise not made current here: every entry point runs inside self.active().
        self.gl: GLContext = host_context(ctx) if ctx is not None \
            else shared_context(gpu, current=False)
        self.ctx = self.gl.ctx
        self.warnings = Warnings()
        # restore_state=False: no glGet and no restore; the host finds the state the last
        # pass left (glstate.py lists it). For hosts that set their own state before drawing.
        self.state = GLState(restore=restore_state)
        # plans=False: every frame interprets its scripts (no frame plan recorded or replayed;
        # for comparing replayed frames with interpreted ones, plan.py).
        self.use_plans = plans
        self.counters: Counters = self.state.counters
        # glClipControl (GL 4.5, ARB_clip_control): how bottom-up destinations are drawn
        # exactly (uniforms.BOTTOM_UP_CLIP); without it the vertex stage keeps y instead.
        self.clip_control = self.ctx.version_code >= 450 or \
            "GL_ARB_clip_control" in self.ctx.extensions
        # glBindTextureUnit (GL 4.5, ARB_direct_state_access): the host's textures go back
        # without switching the active unit (glstate.GLState.end).
        self.state.bind_unit = self.ctx.version_code >= 450 or \
            "GL_ARB_direct_state_access" in self.ctx.extensions
        self.samplers = SamplerCache(self.ctx, self.warnings, self.counters)
        # The runtime's frame buffers, input textures and their depth buffers (one per size).
        self.frame_targets = Targets(self.ctx, (0, 0), self.warnings, state=self.state,
                                     limits=limits)
        self._host: dict[int, tuple[Any, GpuTexture]] = {}
        self._arrays: dict[object, GpuTexture] = {}
        self._mgl_fbos: dict[int, moderngl.Framebuffer] = {}
        # Missing texture files: E0604, or a checker + W0601 (FXC_TEXTURE_FALLBACK=1).
        self.texture_fallback = (os.environ.get("FXC_TEXTURE_FALLBACK") == "1"
                                 if texture_fallback is None else texture_fallback)
        self.search_paths = list(search_paths)
        # Work bounds and the path policy for includes and textures (fxc/limits.py).
        self.limits = limits
        # Share storage between colour targets with disjoint lifetimes (targets.py).
        self.alias_targets = (os.environ.get("FXC_ALIAS_TARGETS") == "1"
                              if alias_targets is None else alias_targets)
        self._meshes: dict[tuple[str, str], Mesh] = {}
        # Meshes' GPU buffers by content (Mesh.content_key), least recently used first, at
        # most MESH_SLOTS; vertex arrays by (program, slot serial).
        self._mesh_slots: dict[tuple, _MeshSlot] = {}
        self._mesh_serial = 0
        self._vaos: dict[tuple[int, int], moderngl.VertexArray] = {}
        # The runtime's copy draws by (kind, flip) (copies.py).
        self._copies: dict[tuple[str, bool], CopyDraw] = {}
        self._zero_vbos: dict[int, moderngl.Buffer] = {}
        self._scene_effects: dict[tuple, LoadedEffect] = {}
        self._scene_clock: dict[str, float] = {}
        # Edits applied to every Effect this runtime loads from a file, before any of its
        # targets exist (``fxc tradeoff`` changes a render target's ViewportRatio or Format).
        self.effect_edits: list[Callable[[Effect], None]] = []
        # The GLSL dialect passes are compiled to (essl300 links on desktop GL too), and edits
        # of each stage's code before it links, as (stage, code) -> code ("vertex"/"fragment"):
        # ``fxc tradeoff``'s precision=half runs essl300 with mediump as the default precision.
        self.program_target = "glsl330"
        self.shader_edits: list[Callable[[str, str], str]] = []

    @property
    def renderer(self) -> str:
        return self.gl.describe()

    def active(self) -> "_Active":
        """``with rt.active():`` this runtime's context is current (another context may have
        been made since; a host's context is never switched) and a GL state session is open:
        the GL state the runtime changes inside is put back as it was when the outermost
        ``active`` returns (glstate.py). A plain object, not a generator: it runs every frame."""
        return _Active(self)

    # --- host objects --------------------------------------------------------------------
    def wrap_texture(self, tex: Any, name: str = "<host texture>") -> GpuTexture:
        """A host moderngl texture (2D, cube, 3D) as the runtime's GpuTexture (not owned)."""
        hit = self._host.get(id(tex))
        if hit is not None and hit[0] is tex:
            return hit[1]
        kind = "CUBE" if isinstance(tex, moderngl.TextureCube) else \
            "3D" if isinstance(tex, moderngl.Texture3D) else "2D"
        size = (int(tex.size[0]), int(tex.size[1]))
        levels = max(1, int(getattr(tex, "_levels", 0) or 1))
        g = GpuTexture(name, kind, size, host_format(tex), tex, levels, 0)
        self._host[id(tex)] = (tex, g)      # holding tex keeps id(tex) unique
        return g

    def wrap_framebuffer(self, fbo: moderngl.Framebuffer) -> tuple[GpuTexture, GpuTexture | None]:
        """A host framebuffer as the frame buffer of a run: drawn into as it is bound (its own
        depth buffer, if any, is the default depth)."""
        hit = self._host.get(id(fbo))
        if hit is None or hit[0] is not fbo:
            # A framebuffer moderngl did not make (ctx.detect_framebuffer, a window's) lists
            # no attachments: described by GL below, drawn into only as it is bound.
            atts = list(fbo.color_attachments or ())
            att = atts[0] if atts else None
            size = (int(fbo.size[0]), int(fbo.size[1]))
            fmt = host_format(att) if att is not None else FORMATS["A8R8G8B8"]
            color = GpuTexture("<host framebuffer>", "2D", size, fmt, att, 1, 0,  # type: ignore[arg-type]
                               extra={"fbo": int(fbo.glo)})
            depth = None
            dfmt = self._host_depth_format(int(fbo.glo))
            if dfmt is not None:
                # The host's own depth(-stencil) buffer; ``tex`` may be None (a window's, or a
                # framebuffer moderngl did not make): it is only ever bound with the host's fbo.
                depth = GpuTexture("<host depth>", "2D", size, dfmt,
                                   fbo.depth_attachment, 1, 0)  # type: ignore[arg-type]
            color.extra["depth"] = depth
            self._host[id(fbo)] = (fbo, color)
            hit = self._host[id(fbo)]
        g = hit[1]
        return g, g.extra["depth"]

    def _host_depth_format(self, glo: int) -> FormatInfo | None:
        """The D3D format naming framebuffer ``glo``'s depth buffer as GL reports it (depth
        and stencil bits: D16, D24X8, D24S8, D32, D32F_LOCKABLE, D24FS8), None without one.
        Read once per framebuffer the runtime wraps (cached with it)."""
        st = self.state
        st.bind_read_framebuffer(glo)
        depth, stencil, is_float, gets = gl.depth_stencil_bits(glo)
        st.counters.gl_gets += gets
        if depth == 0:
            return None
        if is_float:
            return FORMATS["D24FS8" if stencil else "D32F_LOCKABLE"]
        if depth <= 16:
            return FORMATS["D15S1" if stencil else "D16"]
        if depth <= 24:
            return FORMATS["D24S8" if stencil else "D24X8"]
        return FORMATS["D24S8" if stencil else "D32"]

    def array_texture(self, key: object, array: np.ndarray) -> GpuTexture:
        """A host array (HxWxC, top row first) in a float texture kept per ``key``: written
        in place when its size is unchanged (one upload, no allocation). Another shape is
        E0604 (it reached moderngl as "data size mismatch")."""
        shape = np.shape(array)
        if len(shape) not in (2, 3) or 0 in shape or (len(shape) == 3 and shape[2] > 4):
            raise error("E0604", f"an image array is (H, W) or (H, W, 1..4), top row first; "
                                 f"got shape {tuple(shape)} (a cube or volume texture: a "
                                 "moderngl.TextureCube / Texture3D, or an image path)")
        a = np.ascontiguousarray(to_rgba(array), dtype=np.float32)
        size = (a.shape[1], a.shape[0])
        t = self._arrays.get(key)
        self.state.scratch()
        if t is None or t.size != size:
            if t is not None:
                t.release()
            t = upload_array(self.ctx, str(key), a)
            self.counters.textures_allocated += 1
            self._arrays[key] = t
        else:
            assert isinstance(t.tex, moderngl.Texture)     # upload_array makes a 2D texture
            t.tex.write(a.tobytes())
        self.counters.texture_uploads += 1
        return t

    def timer_query(self) -> moderngl.Query | None:
        """One GL_TIME_ELAPSED query, made once (None where the driver has none)."""
        if not hasattr(self, "_query"):
            try:
                self._query: moderngl.Query | None = self.ctx.query(time=True)
            except Exception:  # noqa: BLE001 - timer queries are optional
                self._query = None
        return self._query

    def framebuffer_object(self, glo: int) -> moderngl.Framebuffer:
        """moderngl's view of one of the runtime's framebuffers (for ``scene=`` callbacks)."""
        f = self._mgl_fbos.get(glo)
        if f is None:
            f = self.ctx.detect_framebuffer(glo)
            self._mgl_fbos[glo] = f
        return f

    # --- effects -------------------------------------------------------------------------
    def load(self, source: str | os.PathLike | Effect, *, defines: dict[str, str] | None = None,
             include_dirs: list[str] | tuple[str, ...] = (),
             textures: dict[str, str] | None = None) -> "LoadedEffect":
        if isinstance(source, Effect):
            effect = source
        else:
            from fxc import api
            effect = api.load(source, defines=defines, include_dirs=include_dirs,
                              limits=self.limits)
            for edit in self.effect_edits:
                edit(effect)
        return LoadedEffect(self, effect, textures or {})

    # --- meshes --------------------------------------------------------------------------
    def mesh(self, name: str, base_dir: str = ".") -> Mesh:
        key = (name, base_dir if name.lower().endswith(".obj") else "")
        if key not in self._meshes:
            self._meshes[key] = get_mesh(name, base_dir)
        return self._meshes[key]

    def mesh_slot(self, mesh: Mesh) -> "_MeshSlot":
        """The GPU copy of ``mesh``'s content: the same slot for any Mesh of the same arrays and
        version (a host passing a new Mesh object each frame uploads nothing), a new one
        (uploaded at its first draw) when the arrays or the version change. The slot holds
        the arrays, so their ids stay unique while it exists; a new slot releases the slots
        that hold any of its arrays (written in place: their copies are stale) and, past
        MESH_SLOTS, the least recently used one (buffers and vertex arrays)."""
        key = mesh.content_key()
        slots = self._mesh_slots
        slot = slots.get(key)
        if slot is not None:
            slots[key] = slots.pop(key)         # least recently used first
            return slot
        arrays = (mesh.indices, *mesh.attributes.values())
        ids = {id(a) for a in arrays}
        for k in [k for k, s in slots.items() if ids & {id(a) for a in s.arrays}]:
            self._drop_slot(k)
        while len(slots) >= MESH_SLOTS:
            self._drop_slot(next(iter(slots)))
        self._mesh_serial += 1
        slot = slots[key] = _MeshSlot(self._mesh_serial, arrays)
        return slot

    def _drop_slot(self, key: tuple) -> None:
        slot = self._mesh_slots.pop(key)
        for k in [k for k in self._vaos if k[1] == slot.serial]:
            self._vaos.pop(k).release()
        for b in slot.buffers.values():
            b.release()

    def vao(self, prog: GLProgram, mesh: Mesh) -> moderngl.VertexArray:
        slot = self.mesh_slot(mesh)
        key = (id(prog.gl), slot.serial)
        vao = self._vaos.get(key)
        if vao is None:
            self.state.note("vao")          # moderngl binds the new vertex array
            self.counters.vertex_arrays_allocated += 1
            bufs = slot.buffers
            if not bufs:
                arrays, indices = gpu_arrays(mesh)
                bufs.update({s: self.ctx.buffer(a.tobytes()) for s, a in arrays.items()})
                bufs["__index__"] = self.ctx.buffer(indices.tobytes())
                slot.widths = {s: a.shape[1] for s, a in arrays.items()}
                self.counters.buffers_allocated += len(bufs)
            content = []
            for a in prog.program.attributes:
                if prog.gl.get(a.name, None) is None:
                    continue  # optimised out by the GLSL compiler
                sem = semantic_key(a.semantic)
                arr = mesh.attributes.get(sem)
                if arr is None:
                    self.warnings.warn("W0602", f"mesh '{mesh.name}' has no {sem} for vertex "
                                                f"input '{a.name}': zeros bound")
                    vbo = self._zero_vbo(mesh.vertex_count)
                    content.append((vbo, "4f", a.name))
                else:
                    content.append((bufs[sem], f"{slot.widths[sem]}f", a.name))
            vao = self.ctx.vertex_array(prog.gl, content, bufs["__index__"], index_element_size=4)
            self._vaos[key] = vao
        return vao

    def _zero_vbo(self, n: int) -> moderngl.Buffer:
        if n not in self._zero_vbos:
            self._zero_vbos[n] = self.ctx.buffer(np.zeros((n, 4), np.float32).tobytes())
            self.counters.buffers_allocated += 1
        return self._zero_vbos[n]

    def blit(self, src: GpuTexture, dst_size: tuple[int, int], flip: bool = False) -> None:
        """Draw ``src`` over the bound viewport, no state but colour: texel for texel where
        ``dst_size`` (the viewport's size; every caller sets it at (0, 0)) is ``src``'s,
        else stretched (bilinear); ``flip``: rows reversed (a bottom-up image into a
        top-down target, or back). copies.py."""
        kind = "fetch" if tuple(src.size) == tuple(dst_size) else "stretch"
        self._copy(kind, flip).draw(self, src.tex.glo)

    def _copy(self, kind: str, flip: bool) -> CopyDraw:
        c = self._copies.get((kind, flip))
        if c is None:
            c = self._copies[(kind, flip)] = CopyDraw(kind, flip)
        return c

    def flip_rows(self, targets: list[GpuTexture], depth: GpuTexture | None = None) -> None:
        """Reverse the rows of each colour target in place, through a scratch texture of its
        size and format (two copies each; for ``scene=`` content drawn in the other order),
        and those of ``depth`` (a depth texture of the runtime's; its stencil plane, if any,
        is not copied). Leaves a framebuffer of the runtime's bound."""
        ft = self.frame_targets
        if depth is not None and depth.depth_glo:
            self._flip_depth(depth)
        for t in targets:
            if not isinstance(t.tex, moderngl.Texture):
                raise error("E0605", "render_to(scene=...): the host's framebuffer has no colour "
                                     "texture to turn over (give input_origin=origin)")
            scratch = ft.surface(("<flip>", t.fmt.name), t.size, t.fmt)
            self.state.bind_framebuffer(ft.framebuffer((scratch,), None))
            self.state.viewport(0, 0, *t.size)
            self.blit(t, t.size, True)
            self.state.bind_framebuffer(ft.framebuffer((t,), None))
            self.blit(scratch, t.size, False)

    def _flip_depth(self, depth: GpuTexture) -> None:
        """``depth``'s rows reversed: copied flipped into a scratch depth texture of its size
        and format, then back (gl_FragDepth from a texel fetch at the mirrored row: exact).
        The scratch is a surface of ``frame_targets``, like the colour one: one per format,
        released when another size needs it (it was kept for every size ever flipped)."""
        st, ft = self.state, self.frame_targets
        scratch = ft.surface(("<depth flip>", depth.fmt.name), depth.size, depth.fmt)
        for src, dst, flip in ((depth, scratch, True), (scratch, depth, False)):
            st.bind_framebuffer(ft.framebuffer((), dst))
            st.viewport(0, 0, *depth.size)
            self._copy("depth", flip).draw(self, src.depth_glo)

    # --- scenes --------------------------------------------------------------------------
    def render_scene(self, scene: Any, *, size: tuple[int, int] | None = None,
                     variant: str | None = None, time_s: float = 0.0,
                     overrides: dict[str, Any] | None = None, input: np.ndarray | None = None,
                     technique: str | None = None, textures: dict[str, str] | None = None,
                     stats: RenderStats | None = None, format: str | None = None) -> np.ndarray:
        """Render a Scene (or a .toml path). ``format``: the frame buffer's D3DFMT when the
        scene names none (default A8R8G8B8)."""
        from fxc.runtime.scene import SceneRenderer, load_scene
        if isinstance(scene, (str, os.PathLike)):
            scene = load_scene(scene)
        return SceneRenderer(self, scene).render(size=size, variant=variant, time_s=time_s,
                                                 overrides=overrides or {}, input=input,
                                                 technique=technique, textures=textures or {},
                                                 stats=stats, format=format)


class _Active:
    """``Runtime.active()``: the context current (``GLContext.active``; nothing to do for a
    host's) and, outermost, a GL state session begun and ended (``GLState.begin/end``)."""
    __slots__ = ("rt", "context", "opened")

    def __init__(self, rt: Runtime) -> None:
        self.rt = rt
        self.context: contextlib.AbstractContextManager[None] | None = None
        self.opened = False

    def __enter__(self) -> None:
        rt = self.rt
        if not rt.gl.host:
            self.context = rt.gl.active()
            self.context.__enter__()
        try:
            if not rt.state.active:
                rt.state.begin()
                self.opened = True
        except BaseException:
            self._leave(None, None, None)
            raise

    def __exit__(self, *exc: Any) -> None:
        try:
            if self.opened:
                self.opened = False
                self.rt.state.end()
        finally:
            self._leave(*exc)

    def _leave(self, *exc: Any) -> None:
        if self.context is not None:
            context, self.context = self.context, None
            context.__exit__(*exc)


MESH_SLOTS = 32      # meshes whose GPU buffers a runtime keeps (Runtime.mesh_slot)


class _MeshSlot:
    """One mesh content's GPU buffers (semantic -> buffer, '__index__') and each attribute's
    component count, made at first draw."""
    __slots__ = ("serial", "arrays", "buffers", "widths")

    def __init__(self, serial: int, arrays: tuple) -> None:
        self.serial = serial
        self.arrays = arrays
        self.buffers: dict[str, Any] = {}
        self.widths: dict[str, int] = {}
