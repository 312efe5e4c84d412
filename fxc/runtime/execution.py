"""Running one technique with GL: the ScriptHost that the SAS interpreter drives.

Input:  a LoadedEffect (``fxc.runtime.loaded_effect``), its Technique, the render targets and
        the frame buffer textures.
Output: draws into those targets; counts in ``RenderStats``; a frame plan recorded on the first
        frame of a key and replayed on later ones (``run_planned``, plan.py).

Invariants:
- GL state goes through the runtime's ``GLState`` (glstate.py): set only when it changes,
  restored for the host at the end of the session.
- Uniforms are written only when their bytes change (uniforms.GLProgram); a sampler's
  texture/state lookup is computed once per program.
- Whatever a replay must do again is recorded as an op of frame_ops.py at the point the
  interpreted frame did it; the plan key (``plan_key``) names every object a plan resolved.
- ``Execution`` owns no GL object beyond one technique run; ``fxc.runtime.render`` (the Runtime
  and its loaded effects) and ``fxc.runtime.scene`` (scenes of several objects) both build on
  it, so neither needs the other.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import moderngl
import numpy as np

from fxc.runtime import gl
from fxc.runtime.errors import error
from fxc.runtime.formats import lookup
from fxc.runtime.frame_ops import (build_mips, op_clear_destination, op_color, op_depth,
                                   op_draw, op_external, op_mark_mips, op_param, op_read_pass,
                                   op_top_down, op_upload, open_for_clear)
from fxc.runtime.geometry import Mesh
from fxc.runtime.gl import GL
from fxc.runtime.glstate import LOWER_LEFT, NEGATIVE_ONE_TO_ONE, SCISSOR_TEST, UPPER_LEFT
from fxc.runtime.plan import MAX_PLANS, FramePlan, Recorder, call
from fxc.runtime.script import Interpreter
from fxc.runtime.values import member_slice
from fxc.runtime.semantics import Frame, clear_value, frame_key, type_shape, uniform_bytes
from fxc.runtime.semantics import frame_key as _frame_key   # __init__'s argument hides it
from fxc.runtime.states import RenderState, as_bool, sampler_states
from fxc.runtime.targets import Targets
from fxc.runtime.textures import GpuTexture, load_texture
from fxc.runtime.uniforms import (BOTTOM_UP, BOTTOM_UP_CLIP, TOP_DOWN, UNIT_BYTES, GLProgram,
                                  pixel_adjust, plain_uniform, reads_time, same_conversion,
                                  struct_root)
from fxc.effect.model import Location, Pass, Technique
from fxc.program import PIXEL_ADJUST_UNIFORM

if TYPE_CHECKING:
    from fxc.runtime.loaded_effect import LoadedEffect


@dataclass(slots=True)
class RenderStats:
    passes: int = 0
    draws: int = 0
    wall_ms: float = 0.0
    gpu_ms: float | None = None
    target_bytes: int = 0
    technique: str = ""
    clears: int = 0


@dataclass(slots=True)
class DrawItem:
    mesh: Mesh
    world: np.ndarray


_TARGET = {"2D": gl.TEXTURE_2D, "CUBE": 0x8513, "3D": 0x806F}   # GL_TEXTURE_CUBE_MAP, _3D


class Execution:
    """Runs one technique (a ScriptHost for script.Interpreter) with GL."""

    def __init__(self, fx: LoadedEffect, technique: Technique, targets: Targets,
                 frame_color: GpuTexture, frame_depth: GpuTexture | None, frame: Frame,
                 items: list[DrawItem], external: Callable[["Execution", Location | None], None] | None,
                 input_tex: GpuTexture | None, stats: RenderStats,
                 scene_items: list[DrawItem] | None = None, bottom_up: bool = False,
                 input_bottom_up: bool = False, frame_key: tuple | None = None) -> None:
        self.fx = fx
        self.rt = fx.rt
        self.technique = technique
        self.targets = targets
        self.frame_color = frame_color
        self.frame_depth = frame_depth
        self.frame = frame
        # Once per run (semantic values are cached by it); given where the caller knows it.
        self.frame_key = frame_key if frame_key is not None else _frame_key(frame)
        self.items = items
        self.scene_items = scene_items or items
        self.external_fn = external
        self.input_tex = input_tex
        self.stats = stats
        # The row order of the frame's destination (``frame_color``) and of the host's
        # content (the input texture, what ``scene=`` draws): True = GL row 0 is the image's
        # bottom (render_to's origin="lower-left"). The runtime's own targets are top-down.
        self.bottom_up = bottom_up
        self.input_bottom_up = input_bottom_up
        # This frame's top-down copies made (frame_ops.op_top_down): of bottom-up
        # set_texture textures by name, of a bottom-up input as None.
        self.copied: set[str | None] = set()
        self.colors: list[GpuTexture | None] = [frame_color, None, None, None]
        self.depth: GpuTexture | None = frame_depth
        self.depth_is_default = True
        self.clear_values: dict[str, Any] = {"color": (0.0, 0.0, 0.0, 0.0), "depth": 1.0, "stencil": 0}
        self.state = RenderState()
        self.current: Pass | None = None
        self._bound_depth: GpuTexture | None = None
        # When a list: each pass appends (pass name, its colour target 0 read back as float32
        # RGBA, top row first) when it ends (``TechniqueRun.render(passes=...)``; a readback
        # per pass, for analyses that compare pass by pass, never for frame loops).
        self.capture: list[tuple[str, np.ndarray]] | None = None
        if self.rt.alias_targets and not targets.color:
            targets.aliases = self._plan_aliases()
        self.recorder: Recorder | None = None     # recording a frame plan (plan.py)
        # render_to(clear=...): the destination's colour, cleared with its depth(-stencil)
        # buffer before the script runs (part of the frame plan).
        self.first_clear: tuple[float, float, float, float] | None = None

    def _plan_aliases(self) -> dict[str, str]:
        from fxc.runtime.targets import plan_aliases, target_size

        def reads(p: Pass) -> list[str]:
            try:
                prog = self.fx.program(self.technique.name, p.name)
            except Exception:  # noqa: BLE001 - a pass that does not compile fails later, located
                return []
            out = []
            for s in prog.samplers:
                name = s.texture
                if name is None:
                    try:
                        name = self.fx.effect.sampler(s.sampler).texture
                    except KeyError:
                        name = None
                if name:
                    out.append(name)
            return out

        def key(name: str) -> tuple | None:
            try:
                t = self.fx.effect.texture(name)
            except KeyError:
                return None
            fmt = lookup(t.format, t.location)
            if fmt.depth or t.resource_name or (t.mip_levels not in (None, 1)):
                return None
            return (target_size(t, self.targets.output), fmt.name)

        return plan_aliases(self.technique, reads, key)

    # --- running -------------------------------------------------------------------------
    def run_timed(self, planned: bool = False) -> None:
        t0 = time.perf_counter()
        query = self.rt.timer_query()
        run = self.run_planned if planned else self.run
        if query is not None:
            with query:
                run()
            try:
                self.stats.gpu_ms = (self.stats.gpu_ms or 0.0) + query.elapsed / 1e6
            except Exception:  # noqa: BLE001
                self.stats.gpu_ms = None
        else:
            run()
        GL.glFinish()
        self.stats.wall_ms += (time.perf_counter() - t0) * 1000.0

    def run(self) -> None:
        if self.first_clear is not None:
            self.clear_destination()
        interp = Interpreter(self.fx.effect, self.technique, self, self.rt.warnings,
                             limits=self.rt.limits)
        try:
            interp.run()
        finally:
            self.rt.counters.script_commands += interp.commands_run

    def plan_key(self) -> tuple:
        """What a frame plan of this run is recorded for (plan.py): the objects it resolved
        (by id; id(None) names none)."""
        slot = self.rt.mesh_slot
        items = self.items
        meshes = (slot(items[0].mesh).serial,) if len(items) == 1 else \
            tuple([slot(i.mesh).serial for i in items])
        scene = meshes if self.scene_items is items else \
            tuple([slot(i.mesh).serial for i in self.scene_items])
        return (self.technique.name, self.targets.output, self.targets.generation,
                id(self.frame_color), id(self.frame_depth), id(self.input_tex),
                self.external_fn is None, meshes, scene,
                self.fx.textures_version, self.capture is not None,
                self.bottom_up, self.input_bottom_up, self.first_clear is None)

    def run_planned(self) -> None:
        """Run as a replay of this key's frame plan where it is valid, else interpret the
        script and record the plan (plan.py). ``Runtime(plans=False)``: always interpreted
        (the reference the plan tests compare replayed frames with)."""
        if not self.rt.use_plans:
            self.run()
            return
        plans: dict[tuple, FramePlan] = self.fx.plans
        key = self.plan_key()
        plan = plans.get(key)
        if plan is not None and plan.valid(self):
            plans[key] = plans.pop(key)       # least recently used first (MAX_PLANS)
            plan.replay(self)
            return
        rec = self.recorder = self.rt.state.recorder = Recorder(self.rt.state)
        try:
            self.run()
        finally:
            self.recorder = self.rt.state.recorder = None
        plans.pop(key, None)
        if len(plans) >= MAX_PLANS:
            del plans[next(iter(plans))]
        plan = plans[key] = rec.finish()
        plan.keep = (self.frame_color, self.frame_depth, self.input_tex)
        self.rt.counters.plans_recorded += 1

    def clear_destination(self) -> None:
        """``render_to(clear=...)``: colour target 0 of the destination to ``first_clear``,
        its depth buffer to 1 and stencil to 0 (the masks opened as D3D's Clear does; the
        stencil mask only where the depth buffer has a stencil plane)."""
        assert self.first_clear is not None
        self.bind()
        bound = self._bound_depth
        has_depth = bound is not None
        has_stencil = bound is not None and bool(bound.fmt.stencil)
        open_for_clear(self.rt.state, 1, has_depth, has_stencil)
        op_clear_destination(self, has_depth, has_stencil)
        if self.recorder is not None:
            self.recorder.op(op_clear_destination, has_depth, has_stencil)

    @property
    def target_bottom_up(self) -> bool:
        """The bound colour target 0 is the frame's destination and that is bottom-up."""
        return self.bottom_up and self.colors[0] is self.frame_color

    @property
    def viewport(self) -> tuple[int, int]:
        c = self.colors[0] or next((c for c in self.colors if c), None) or self.depth
        return c.size if c is not None else self.frame_color.size

    def bind(self, needs_depth: bool = True) -> int:
        """Bind the current targets (and set the viewport); returns the GL framebuffer.

        ``needs_depth=False`` (a draw whose states neither test nor write depth or stencil):
        the runtime's default depth buffer is left off the framebuffer, as hand-written code
        would; nothing can observe it, and a depth attachment costs bandwidth on some drivers.
        A depth target the script names stays attached."""
        st = self.rt.state
        host_fbo = self.frame_color.extra.get("fbo")
        if host_fbo is not None and self.colors[0] is self.frame_color \
                and not any(self.colors[1:]) and self.depth_is_default:
            # The host's own framebuffer, with its own depth buffer (if it has one).
            fbo, depth = int(host_fbo), self.frame_depth
        else:
            if any(c is not None and not isinstance(c.tex, moderngl.Texture) for c in self.colors):
                raise error("E0605", "the host framebuffer has no colour texture, so it cannot be "
                                     "bound together with other render targets (render_to a "
                                     "moderngl.Texture, or a framebuffer whose attachment 0 is "
                                     "a texture)")
            depth = self.depth
            if self.depth_is_default and not needs_depth:
                depth = None
            elif self.depth_is_default:
                # The default depth buffer has the size of colour target 0 (one per size).
                depth = self.frame_depth if (self.frame_depth and self.frame_depth.size == self.viewport
                                             and "fbo" not in self.frame_color.extra) \
                    else self.targets.default_depth(self.viewport)
            fbo = self.targets.framebuffer(tuple(self.colors), depth)
        st.bind_framebuffer(fbo)
        w, h = self.viewport
        st.viewport(0, 0, w, h)
        self._bound_depth = depth
        return fbo

    # --- ScriptHost ----------------------------------------------------------------------
    def begin_pass(self, p: Pass) -> None:
        self.current = p
        self.state.update(p.states, self.rt.warnings)
        self.stats.passes += 1
        if self.recorder is not None:
            self.recorder.passes += 1

    def end_pass(self, p: Pass) -> None:
        self.current = None
        if self.capture is not None and self.colors[0] is not None:
            self.bind()
            self.rt.state.set("pack_alignment", 1)
            op_read_pass(self, p.name)
            if self.recorder is not None:
                self.recorder.op(op_read_pass, p.name)

    def _texture(self, name: str, loc: Location | None):
        try:
            return self.fx.effect.texture(name)
        except KeyError:
            names = ", ".join(t.name for t in self.fx.effect.textures) or "none"
            raise error("E0606", f"no texture '{name}' for a render target (textures: {names})",
                        loc) from None

    def set_color_target(self, index: int, texture: str | None, loc: Location | None) -> None:
        self._mark_mips()
        if texture is None:
            self.colors[index] = self.frame_color if index == 0 else None
        else:
            self.colors[index] = self.targets.color_target(self._texture(texture, loc))
        if self.recorder is not None:
            # Replayed so that an external op (ScriptExternal) binds the same targets.
            self.recorder.op(op_color, index, self.colors[index])

    def set_depth_target(self, texture: str | None, loc: Location | None) -> None:
        if texture is None:
            self.depth, self.depth_is_default = self.frame_depth, True
        else:
            self.depth = self.targets.depth_target(self._texture(texture, loc))
            self.depth_is_default = False
        if self.recorder is not None:
            self.recorder.op(op_depth, self.depth, self.depth_is_default)

    def set_clear(self, what: str, param: str, loc: Location | None) -> None:
        key, value = clear_value(what, self.param_value(param, loc))
        self.clear_values[key] = value

    def clear(self, what: str, index: int | None, loc: Location | None) -> None:
        self.bind()
        st = self.rt.state
        rec = self.recorder
        st.enable(SCISSOR_TEST, False)
        if what == "color":
            for i, c in enumerate(self.colors):
                if c is not None and (index is None or index == i):
                    st.color_mask(i, 1, 1, 1, 1)
                    value = self.clear_values["color"]
                    gl.clear_color(i, value)
                    st.counters.clears += 1
                    self.stats.clears += 1
                    if rec is not None:
                        rec.op(call, gl.clear_color, i, value)
                        rec.clears += 1
        elif self._bound_depth is not None:
            fn: Callable[[Any], None]
            if what == "depth":
                st.set("depth_mask", 1)
                fn, value = gl.clear_depth, self.clear_values["depth"]
            elif self._bound_depth.fmt.stencil:
                st.set("stencil_mask", (0xFFFFFFFF, 0xFFFFFFFF))
                fn, value = gl.clear_stencil, self.clear_values["stencil"]
            else:
                return
            fn(value)
            masked = int(self._bound_depth.fmt.stencil)
            st.counters.masked_clears += masked
            st.counters.clears += 1
            self.stats.clears += 1
            if rec is not None:
                rec.op(call, fn, value)
                rec.clears += 1
                rec.masked_clears += masked

    def param_value(self, name: str, loc: Location | None) -> Any:
        try:
            p = self.fx.effect.parameter(name)
        except KeyError:
            raise error("E0607", f"no parameter '{name}'", loc) from None
        v = self.fx.value_of(p, self.frame, self.frame_key)
        if self.recorder is not None:
            self.recorder.read(name, v)
        return v

    def read_param(self, name: str) -> Any:
        """A parameter's value in this frame (a plan's validity check: the name exists)."""
        return self.fx.value_of(self.fx.effect.parameter(name), self.frame, self.frame_key)

    def set_param(self, name: str, value: Any, loc: Location | None) -> None:
        try:
            self.fx.effect.parameter(name)
        except KeyError:
            raise error("E0607", f"no parameter '{name}'", loc) from None
        self.fx.values[name] = value
        if self.recorder is not None:
            self.recorder.written.add(name)
            self.recorder.op(op_param, name, value)

    def external(self, what: str, loc: Location | None) -> None:
        if self.external_fn is None:
            self.rt.warnings.warn("W0603", "ScriptExternal: the host has no scene or input image "
                                           "to draw here", loc)
            return
        if self.recorder is None:
            self.external_fn(self, loc)
            return
        with self.recorder.opaque():
            self.external_fn(self, loc)
        self.recorder.op(op_external, loc)

    def draw(self, what: str, loc: Location | None) -> None:
        if self.current is None:
            raise error("E0610", f"Draw={what} outside a pass", loc)
        if what == "Buffer":
            items = [DrawItem(self.rt.mesh("quad"), np.identity(4))]
            source = ""
        elif what == "Scene":
            items, source = self.scene_items, "scene_items"
        else:
            items, source = self.items, "items"
        for i, item in enumerate(items):
            self._draw_item(item, loc, source, i)

    # --- drawing -------------------------------------------------------------------------
    def _mark_mips(self) -> None:  # noqa: D401 - a render into a mip-mapped target
        marked = tuple(c for c in self.colors if c is not None and c.levels > 1)
        for c in marked:
            c.mips_dirty = True
        if marked and self.recorder is not None:
            self.recorder.op(op_mark_mips, marked)

    def _draw_item(self, item: DrawItem, loc: Location | None, source: str = "",
                   index: int = 0) -> None:
        assert self.current is not None
        prog = self.fx.gl_program(self.technique, self.current, self.state.fragment_key())
        if item.world is not self.frame.world:
            self.frame.world = item.world
            self.frame_key = frame_key(self.frame)   # this object's World* values differ
        # Samplers first: sampling a target not rendered yet allocates (and clears) it through
        # a framebuffer of its own, which would leave the pass's framebuffer unbound.
        self._bind_samplers(prog)
        self.bind(self.state.uses_depth())
        rec = self.recorder
        viewport = self.viewport
        st = self.rt.state
        orient = TOP_DOWN
        if self.bottom_up:
            flip = self.target_bottom_up
            if self.rt.clip_control:
                # Into the bottom-up destination the y flip is undone by the clip origin, so
                # GL's rasteriser sees D3D's top edge where it sees its own (pixel centres on
                # a half-pixel-moved quad's edge are covered as D3D covers them); into the
                # effect's own targets, GL's default.
                st.set("clip_control", (UPPER_LEFT if flip else LOWER_LEFT, NEGATIVE_ONE_TO_ONE))
                orient = BOTTOM_UP_CLIP if flip else TOP_DOWN
            elif flip:
                orient = BOTTOM_UP
        if rec is None:
            self.upload(prog, viewport, None, orient)
        else:
            # Replayed with the replaying frame's item (source, index) or this constant world
            # (Draw=Buffer's quad); its bytes once, for the frame key.
            slot = object()
            world = None if source else item.world
            with rec.opaque():
                self.upload(prog, viewport, slot, orient)
            rec.op(op_upload, prog, viewport, source, index, world,
                   world.tobytes() if world is not None else b"", slot, orient)
        n = sum(1 for c in self.colors if c is not None)
        bound = self._bound_depth
        if bound is None and source and as_bool(self.state.values["ZEnable"]):
            # Geometry that tests depth, into a host framebuffer without a depth buffer (the
            # runtime attaches its own everywhere else): GL then passes every fragment, so
            # the farthest triangle drawn last wins, a different image from D3D's, which had
            # the device's depth buffer. Recorded frames only (a replay draws the same).
            p = self.current
            self.rt.warnings.warn(
                "W0606", f"pass '{self.technique.name}/{p.name}' tests depth (ZEnable) but the "
                         "host framebuffer it draws into has no depth buffer: drawn without "
                         "the depth test (attach a depth buffer, or render_to its colour "
                         "texture to use one of the runtime's)", p.location)
        self.state.apply(n, bound is not None, st, orient == BOTTOM_UP,
                         bound is not None and bound.fmt.stencil)
        vao = self.rt.vao(prog, item.mesh)
        if rec is None:
            op_draw(self, vao)
        else:
            with rec.opaque():
                op_draw(self, vao)
            rec.op(op_draw, vao)
            rec.draws += 1
        st.counters.draws += 1
        self.stats.draws += 1

    def upload(self, prog: GLProgram, viewport: tuple[int, int], slot: object | None,
               orient: int = TOP_DOWN) -> None:
        """Write the program's uniforms for a draw into a target of ``viewport`` (``orient``:
        how its rows are drawn, ``pixel_adjust``). ``slot``: the
        plan op doing it (plan.py); when that op wrote them last and nothing they depend on
        changed (the host's values, the frame's matrices/eye/lights/viewport, its time if a
        uniform reads it), nothing is evaluated; where plan.Values.state cannot tell, all is."""
        key = None
        if slot is not None:
            values = self.fx.values.state()
            if values is not None:
                if prog.uses_time is None:
                    prog.uses_time = reads_time(self.fx, prog)
                key = (values, self.frame_key,
                       (self.frame.time, self.frame.elapsed) if prog.uses_time else None)
                if prog.owner is slot and prog.owner_key == key:
                    return
        self._bind_uniforms(prog, viewport, orient)
        prog.owner, prog.owner_key = (slot, key) if key is not None else (None, None)

    def _bind_uniforms(self, prog: GLProgram, viewport: tuple[int, int],
                       orient: int = TOP_DOWN) -> None:
        g = prog.gl
        counters = self.rt.state
        member = g.get(PIXEL_ADJUST_UNIFORM, None)
        if member is not None:
            adj = plain_uniform(member, PIXEL_ADJUST_UNIFORM)   # program.py: a vec2/vec4 uniform
            size = prog.uniform_size(PIXEL_ADJUST_UNIFORM, adj)   # vec2 or vec4 (.xy used)
            prog.write(PIXEL_ADJUST_UNIFORM, adj,
                       pixel_adjust(prog.program, viewport, size, orient), counters)
        if prog.plan is None:
            prog.plan = []
            cursor: dict[str, int] = {}      # struct parameter -> components its members used
            for u in prog.program.uniforms:
                member_of = struct_root(u.parameter)
                start = cursor.get(member_of, 0) if member_of else 0
                if member_of:
                    _, r, c = type_shape(u.type)
                    cursor[member_of] = start + r * c * max(1, u.array_size)
                target = g.get(u.name, None)
                if target is None or isinstance(target, moderngl.UniformBlock):
                    continue
                # GLSL uniforms share one namespace with attributes/varyings: no other kind.
                t = plain_uniform(target, u.name)
                prog.plan.append((u, t, prog.uniform_size(u.name, t), member_of, start))
        for u, target, nbytes, member_of, start in prog.plan:
            value = self._uniform_value(u.parameter, u.type)
            if value is None and member_of:
                # A struct (or array of structs) parameter's initialiser is one flat list in
                # member order, the order lowering lists the members in (Wave waves[2] =
                # {{1, .5}, {2, .25}} -> waves[0].f, waves[0].a, waves[1].f, ...).
                value = self._member_initial(member_of, start, u)
            hit = prog.converted.get(u.name)
            if hit is not None and same_conversion(hit[0], value):
                data = hit[1]
            else:
                data = uniform_bytes(value if value is not None else 0.0, u.type,
                                     u.array_size)[:nbytes].ljust(nbytes, b"\0")
                prog.converted[u.name] = (tuple(value) if isinstance(value, list) else value, data)
            prog.write(u.name, target, data, counters)

    def _member_initial(self, root: str, start: int, u: Any) -> Any:
        try:
            p = self.fx.effect.parameter(root)
        except KeyError:
            return None
        v = self.fx.value_of(p, self.frame, self.frame_key)
        if not isinstance(v, list):
            return None
        _, r, c = type_shape(u.type)
        # Where the member lies by the struct's type (values.member_slice), which counts the
        # members a pass does not read too; the running count of the members the program
        # lists (start) only where the effect model has no members for it.
        where = member_slice(p, u.parameter)
        if where is not None:
            start = where[0]
        part = v[start:start + r * c * max(1, u.array_size)]
        return part if len(part) > 1 or u.array_size else (part[0] if part else None)

    def _uniform_value(self, parameter: str, type_: str) -> Any:
        name, _, member = parameter.partition(".")
        try:
            p = self.fx.effect.parameter(name)
        except KeyError:
            return None
        v = self.fx.value_of(p, self.frame, self.frame_key)
        if member:
            if isinstance(v, dict):
                return v.get(member)
            if not isinstance(v, list):
                self.rt.warnings.warn("W0604", f"struct parameter '{parameter}' has no host "
                                      "value: zeros")
            return None
        if isinstance(v, str):
            return None
        return v

    def _bind_samplers(self, prog: GLProgram) -> None:
        st = self.rt.state
        # Textures first, then the units: making a texture may draw (a top-down copy of a
        # bottom-up host texture binds unit 0 to copy from), which must not undo a binding.
        bound: list[tuple[int, GpuTexture, dict, dict]] = []
        for unit, s in enumerate(prog.program.samplers):
            plan = prog.samplers.get((unit, s.name))
            if plan is None:
                member = prog.gl.get(s.name, None)
                if member is None:
                    prog.samplers[(unit, s.name)] = (None, {}, None, False, {})
                    continue
                try:
                    es = self.fx.effect.sampler(s.sampler)
                    states, tex_name = es.states, s.texture or es.texture
                except KeyError:     # a fixed-function stage's texture: the pass's states
                    states, tex_name = dict(s.states), s.texture
                srgb = as_bool(sampler_states(states).get("SRGBTexture", False))
                plan = (plain_uniform(member, s.name), states, tex_name, srgb, {})
                prog.samplers[(unit, s.name)] = plan
            u, states, tex_name, srgb, objects = plan
            if u is None:
                continue
            tex = self._texture_for(tex_name, srgb)
            rec = self.recorder
            if rec is None:
                build_mips(self, tex)
                prog.write(s.name, u, UNIT_BYTES[unit], st)
            else:
                with rec.opaque():
                    build_mips(self, tex)
                    # The unit never changes for a program: written once, never replayed.
                    prog.write(s.name, u, UNIT_BYTES[unit], st)
                if tex.levels > 1:
                    rec.op(build_mips, tex)
            bound.append((unit, tex, states, objects))
        for unit, tex, states, objects in bound:
            st.bind_texture(unit, _TARGET[tex.kind], tex.tex.glo)
            mips = tex.levels > 1
            glo = objects.get(mips)
            if glo is None:
                glo = objects[mips] = self.rt.samplers.get(states, mips)._glo  # type: ignore[attr-defined]  # noqa: SLF001
            st.bind_sampler(unit, glo)

    def _top_down(self, name: str | None) -> GpuTexture:
        """frame_ops.op_top_down, done again by a replay of this frame's plan."""
        rec = self.recorder
        if rec is None:
            return op_top_down(self, name)
        with rec.opaque():
            copy = op_top_down(self, name)
        rec.op(op_top_down, name)
        return copy

    def _texture_for(self, name: str | None, srgb: bool) -> GpuTexture:
        if name is not None:
            h = self.fx.host_texture(name)
            if h is not None:
                if name not in self.fx.bottom_up_textures:
                    return h
                # set_texture(origin="lower-left"): the shaders read row 0 as the image's
                # top, so they sample a top-down copy, made once a frame (one copy draw).
                return self._top_down(name)
            if name in self.targets.color:
                return self.targets.color[name]
            if name in self.targets.depth:
                return self.targets.depth[name]
            f = self.fx.file_texture(name, srgb)
            if f is not None:
                return f
            try:
                t = self.fx.effect.texture(name)
            except KeyError:
                t = None
            if t is not None and (t.render_target or t.dimensions or t.viewport_ratio):
                fmt = lookup(t.format, t.location)
                return self.targets.depth_target(t) if fmt.depth else self.targets.color_target(t)
            if t is not None and t.depth_target:
                return self.targets.depth_target(t)
            if self.input_tex is not None:
                if not self.input_bottom_up:
                    return self.input_tex
                # Sampled by the effect's shaders, which read row 0 as the top: a top-down
                # copy, made once a frame (one copy draw).
                return self._top_down(None)
        loc = None
        if name is not None:
            try:
                loc = self.fx.effect.texture(name).location
            except KeyError:
                pass
        self.rt.warnings.warn("W0601", f"texture '{name}' has no image (no ResourceName, not a "
                                       f"render target): using a magenta/black checker", loc)
        f = self.fx._files.get(("<checker>", False))
        if f is None:
            self.rt.state.scratch()
            f = load_texture(self.rt.ctx, "<checker>", None, fallback=True)
            self.fx._files[("<checker>", False)] = f
        return f


