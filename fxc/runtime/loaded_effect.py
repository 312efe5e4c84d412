"""A loaded effect: one ``Effect`` bound to a ``Runtime`` (``Runtime.load`` makes it).

Input:  a ``fxc.runtime.render.Runtime``, an ``fxc.effect.Effect`` and the host's texture
        files by name; afterwards parameter values (``set``), host textures (``set_texture``).
Output: what a technique run reads: parameter values (``value_of``), linked GL programs
        (``gl_program``), textures from files or procedural functions (``file_texture``), host
        textures, the effect's render targets (``targets``), ``TechniqueRun`` s (``technique``).

Invariants:
- Per-effect state persists from frame to frame: render targets (allocated once per effect,
  contents kept; a new size reallocates only the viewport-dependent ones), linked GL programs
  by (technique, pass, fragment key), textures loaded from files by (name, sRGB), the
  validity of each technique (``why_invalid``, computed once).
- A parameter's value in a frame: the host's (``set``), else its SAS semantic's
  (semantics.py), else the file's initial value.
- ``set_texture`` bumps ``textures_version`` (frame plans resolve textures, plan.py) and
  refuses render targets (E0604); a 2D host texture in "lower-left" order (the default) is
  listed in ``bottom_up_textures`` (sampled through a top-down copy made once a frame).
- Texture files the effect names (``ResourceName``) load only from inside the effect's
  folder, the runtime's search paths or its ``limits``' allowed folders (E0604 otherwise);
  a file given by the host (``textures=``, ``set_texture``) always loads.
"""
from __future__ import annotations

import os
import re
import time as _time
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from fxc.runtime.errors import error
from fxc.runtime.folders import LoadedFolder
from fxc.runtime.plan import FramePlan, Values
from fxc.runtime.script import choose_technique
from fxc.runtime.semantics import Frame, SemanticCache, frame_key
from fxc.runtime.states import fragment_wrapper, uses_stencil
from fxc.runtime.targets import Targets
from fxc.runtime.technique_run import ORIGINS, TechniqueRun
from fxc.runtime.textures import GpuTexture, Image, load_texture, upload
from fxc.runtime.uniforms import GLProgram
from fxc.runtime.values import coerce, set_part
from fxc.diagnostics import FxcError
from fxc.effect.model import Effect, Parameter, Pass, Technique
from fxc.limits import path_allowed, resolve_resource
from fxc.program import Program

if TYPE_CHECKING:
    from fxc.runtime.render import Runtime


class LoadedEffect:
    """An Effect bound to a runtime: parameter values, textures and GL programs."""

    def __init__(self, rt: Runtime, effect: Effect, texture_files: dict[str, str]) -> None:
        self.rt = rt
        self.effect = effect
        self._dir = LoadedFolder(os.path.dirname(effect.path) if effect.path else ".")
        self.values = Values()             # versioned: uploads skip when nothing changed
        # Frame plans of this effect's techniques (plan.py), by Execution.plan_key.
        self.plans: dict[tuple, FramePlan] = {}
        self.textures_version = 0          # bumped by set_texture: plans resolve textures
        self.semantics = SemanticCache()
        self.texture_files = dict(texture_files)
        self._programs: dict[tuple, GLProgram] = {}
        self._files: dict[tuple[str, bool], GpuTexture] = {}
        self._valid: dict[str, str | None] = {}
        self._host_textures: dict[str, GpuTexture] = {}
        # set_texture names whose host texture is bottom-up (origin="lower-left"): sampled
        # through a top-down copy made once a frame (frame_ops.op_top_down).
        self.bottom_up_textures: set[str] = set()
        self._targets: Targets | None = None
        self._t0 = _time.perf_counter()
        self._last_time: float | None = None

    # --- per-effect state kept from frame to frame -------------------------------------------
    @property
    def base_dir(self) -> str:
        """The effect's folder, the one its ResourceName textures are found from (as given
        while the current folder is the one it was loaded in: fxc/runtime/folders.py)."""
        return self._dir.path

    def targets(self, size: tuple[int, int]) -> Targets:
        """The effect's render targets for an output of ``size``: allocated once, contents kept
        between frames; a new size reallocates only the viewport-dependent ones."""
        if self._targets is None:
            self._targets = Targets(self.rt.ctx, size, self.rt.warnings, state=self.rt.state,
                                    limits=self.rt.limits,
                                    stencil=uses_stencil(self.effect.techniques))
        else:
            self._targets.resize(size)
        return self._targets

    def target(self, name: str) -> moderngl.Texture:
        """A render target of the effect, readable by the host (allocated by a render)."""
        try:
            t = self.effect.texture(name)
        except KeyError:
            names = ", ".join(x.name for x in self.effect.textures) or "none"
            raise error("E0606", f"no texture '{name}' in {self.effect.path} (textures: {names})") \
                from None
        got = None
        if self._targets is not None:
            got = self._targets.color.get(name) or self._targets.depth.get(name)
        if got is None:
            raise error("E0606", f"render target '{name}' has not been allocated yet: render a "
                                 f"frame that uses it first", t.location)
        return got.tex  # type: ignore[return-value]

    def clock(self, t: float | None) -> tuple[float, float]:
        """(Time, ElapsedTime) for a frame at host time ``t`` (seconds; None: the runtime's
        monotonic clock since the effect was loaded). ElapsedTime is 0 on the first frame."""
        now = (_time.perf_counter() - self._t0) if t is None else float(t)
        dt = 0.0 if self._last_time is None else now - self._last_time
        self._last_time = now
        return now, dt

    def set_texture(self, name: str, value: Any, *, origin: str | None = None,
                    strict: bool = True) -> bool:
        """Bind an effect texture to a host ``moderngl.Texture``, a numpy array (HxWxC, top
        row first; uploaded now, written in place next time) or an image path (loaded on
        first use). Render targets are refused (E0604): the technique draws them
        (``target(name)`` reads one).

        ``origin`` (a 2D host texture's row order, as ``render_to``'s): "lower-left" (the
        default) means GL row 0 is the image's bottom, as a GL host renders and uploads
        images; the effect then samples a top-down copy of it, made once a frame (level 0).
        "upper-left": row 0 is the image's top (D3D's order), used as is, never copied.
        Cube and 3D textures are used as they lie ("upper-left" only); arrays and paths are
        images, top row first (no ``origin``).

        Returns True, as ``set`` does: the texture took the value. A name the effect does
        not have is E0604, or with ``strict=False`` returns False (a host that binds the same
        textures to several effects); a value it cannot take is always an error."""
        if origin is not None and origin not in ORIGINS:
            raise error("E0604", f"set_texture('{name}'): origin must be 'lower-left' or "
                                 f"'upper-left', got {origin!r}")
        try:
            t = self.effect.texture(name)
        except KeyError:
            if not strict:
                return False
            names = ", ".join(x.name for x in self.effect.textures) or "none"
            raise error("E0604", f"set_texture: no texture '{name}' in {self.effect.path} "
                                 f"(textures: {names})") from None
        if t.render_target or t.depth_target:
            # The passes write the runtime's target; a host texture here would only be read
            # by the samplers, so they would see it and never what the passes drew.
            kind = "RENDERCOLORTARGET" if t.render_target else "RENDERDEPTHSTENCILTARGET"
            raise error("E0604", f"set_texture: '{name}' is a render target ({kind}) that the "
                                 f"technique draws into; read it with fx.target('{name}'), or "
                                 "give the scene with render_to(..., input=texture)", t.location)
        is_host = isinstance(value, (moderngl.Texture, moderngl.TextureCube, moderngl.Texture3D))
        if origin is not None and not is_host:
            raise error("E0604", f"set_texture('{name}', origin=...): origin is a host "
                                 f"texture's row order; a {type(value).__name__} is an image, "
                                 "top row first", t.location)
        if origin == "lower-left" and is_host and not isinstance(value, moderngl.Texture):
            raise error("E0604", f"set_texture('{name}'): a {type(value).__name__} is used as "
                                 "it lies; origin='lower-left' applies to 2D textures",
                        t.location)
        want = (t.resource_type or "2D").upper()
        got = ("CUBE" if isinstance(value, moderngl.TextureCube) else
               "3D" if isinstance(value, moderngl.Texture3D) else
               "2D" if isinstance(value, (moderngl.Texture, np.ndarray)) else None)
        if got is not None and (got == "2D") != (want in ("1D", "2D")) or \
                got in ("CUBE", "3D") and got != want:
            # a 2D texture on a cube or volume sampler's unit samples as incomplete (black,
            # or whatever the driver gives) without a word; a path is checked where it loads
            what = {"CUBE": "a moderngl.TextureCube or a cube image path",
                    "3D": "a moderngl.Texture3D or a volume DDS path"}.get(
                        want, "a moderngl.Texture, an (H, W[, C]) array or an image path")
            given = ("an array (one 2D image)" if isinstance(value, np.ndarray)
                     else f"a moderngl.{type(value).__name__} ({got})")
            raise error("E0604", f"set_texture('{name}'): the effect samples it as a {want} "
                                 f"texture, but {given} was given; give {what}", t.location)
        for k in [k for k in self._files if k[0] == name]:
            del self._files[k]
        self.textures_version += 1
        self.bottom_up_textures.discard(name)
        if is_host:
            self._host_textures[name] = self.rt.wrap_texture(value, name)
            if isinstance(value, moderngl.Texture) and (origin or "lower-left") == "lower-left":
                self.bottom_up_textures.add(name)
        elif isinstance(value, np.ndarray):
            with self.rt.active():
                self._host_textures[name] = self.rt.array_texture((id(self), name), value)
        elif isinstance(value, (str, os.PathLike)):
            self._host_textures.pop(name, None)
            self.texture_files[name] = os.fspath(value)
        else:
            raise error("E0604", f"set_texture('{name}'): expected a moderngl.Texture, a numpy "
                                 f"array or an image path, got {type(value).__name__}", t.location)
        return True

    def host_texture(self, name: str) -> GpuTexture | None:
        return self._host_textures.get(name)

    # --- parameters ----------------------------------------------------------------------
    @property
    def is_post(self) -> bool:
        sg = self.effect.standards_global
        return sg is not None and (sg.script_order.lower() == "postprocess"
                                   or sg.script_class.lower() == "scene")

    def find(self, name_or_semantic: str) -> list[Parameter]:
        key = name_or_semantic
        if key.lower().startswith("semantic:"):
            return self.effect.by_semantic(key.split(":", 1)[1])
        for p in self.effect.parameters:
            if p.name == key:
                return [p]
        return [p for p in self.effect.parameters if p.name.lower() == key.lower()] \
            or self.effect.by_semantic(key)

    def set(self, name_or_semantic: str, value: Any, *, strict: bool = True) -> bool:
        """Give the parameters of that name (or semantic) ``value``, checked and converted
        to their type. Returns True; a name the effect does not have is E0614, or with
        ``strict=False`` returns False (a scene's values for several effects). The same
        contract as ``set_texture``."""
        params = self.find(name_or_semantic)
        if not params and self._set_part(name_or_semantic, value):
            return True
        if not params:
            if strict:
                names = ", ".join(p.name for p in self.effect.parameters) or "none"
                raise error("E0614", f"no parameter or semantic '{name_or_semantic}' in "
                                     f"{self.effect.path} (parameters: {names})")
            return False
        for p in params:
            self.values[p.name] = coerce(value, p, self.value_of(p, None))
        return True

    def _set_part(self, name: str, value: Any) -> bool:
        """Set one element or member of an array or struct parameter by the uniform name the
        manifest lists (``lights[0].position``, ``weights[3]``, ``L.dir``); False if ``name``
        is no such part."""
        m = re.match(r"^\s*(\w+)\s*([\[.].*)$", name)
        if m is None:
            return False
        try:
            p = self.effect.parameter(m.group(1))
        except KeyError:
            return False
        whole = set_part(p, m.group(2).replace(" ", ""), value, self.value_of(p, None))
        if whole is None:
            return False
        self.values[p.name] = whole
        return True

    def get(self, name: str) -> Any:
        p = self.find(name)
        if not p:
            raise error("E0614", f"no parameter '{name}'")
        return self.value_of(p[0], None)

    def value_of(self, p: Parameter, frame: Frame | None, key: tuple | None = None) -> Any:
        """The value a parameter has in ``frame``: the host's, else its semantic's, else the
        file's. ``key``: ``frame_key(frame)``, computed once per frame by the caller."""
        if p.name in self.values:
            return self.values[p.name]
        if frame is not None:
            v = self.semantics.value(p, frame, key if key is not None else frame_key(frame))
            if v is not None:
                return v
        return p.initial

    # --- techniques ----------------------------------------------------------------------
    def program(self, tech: str, pass_name: str) -> Program:
        return self.effect.compile(tech, pass_name, self.rt.program_target)

    def why_invalid(self, t: Technique) -> str | None:
        if t.name not in self._valid:
            why = None
            if not t.passes:
                why = "it has no passes"
            for p in t.passes:
                try:
                    prog = self.program(t.name, p.name)
                    if prog.vertex is None or prog.fragment is None:
                        why = f"pass '{p.name}' has no vertex or pixel shader"
                except FxcError as e:
                    # the first error, on one line: the reason goes into W0605's message
                    # (the whole rendered diagnostic, caret lines and all, went there)
                    first = next((d for d in e.diagnostics.items if d.severity.value == "error"),
                                 None)
                    where = (f"{first.origin.file}:{first.origin.line}:{first.origin.col}: "
                             if first is not None and first.origin else "")
                    why = (f"pass '{p.name}' does not compile ({where}{first.code} "
                           f"{first.message})" if first is not None
                           else f"pass '{p.name}' does not compile ({e})")
                except Exception as e:  # noqa: BLE001 - a compiler bug must not stop selection
                    why = f"pass '{p.name}' does not compile ({type(e).__name__}: {e})"
                if why:
                    break
            self._valid[t.name] = why
        return self._valid[t.name]

    def choose(self, name: str | None = None) -> Technique:
        return choose_technique(self.effect, name, self.why_invalid, self.rt.warnings)

    def technique(self, name: str | None = None) -> "TechniqueRun":
        return TechniqueRun(self, self.choose(name))

    def gl_program(self, tech: Technique, p: Pass, frag_key: tuple) -> GLProgram:
        key = (tech.name, p.name, frag_key)
        if key not in self._programs:
            prog = self.program(tech.name, p.name)
            if prog.vertex is None or prog.fragment is None:
                raise error("E0617", f"pass '{tech.name}/{p.name}' has no vertex or pixel shader "
                                     f"and sets no fixed-function state", p.location)
            outs = [o.name for o in sorted(prog.outputs, key=lambda o: o.location)
                    if o.semantic.upper().startswith("COLOR")]
            fs = fragment_wrapper(prog.fragment.code, outs, frag_key)
            vs = prog.vertex.code
            for edit in self.rt.shader_edits:
                vs, fs = edit("vertex", vs), edit("fragment", fs)
            try:
                self.rt.counters.programs_linked += 1
                self.rt.state.note("program")
                glp = self.rt.ctx.program(vertex_shader=vs, fragment_shader=fs)
            except Exception as e:  # moderngl.Error carries the driver's log
                raise error("E0611", f"pass '{tech.name}/{p.name}': the GL driver rejected the "
                                     f"generated GLSL: {str(e).strip()[:2000]}", p.location) from None
            self._programs[key] = GLProgram(prog, glp)
        return self._programs[key]

    # --- textures ------------------------------------------------------------------------
    def file_texture(self, name: str, srgb: bool) -> GpuTexture | None:
        """A texture from a file (override or ResourceName), or None if it has neither."""
        key = (name, srgb)
        if key not in self._files:
            path = self.texture_files.get(name)
            tex = None
            try:
                tex = self.effect.texture(name)
            except KeyError:
                pass
            loc = tex.location if tex else None
            if path is None and tex is not None and not tex.resource_name:
                # `string function = "fill_fn"`: filled by running that HLSL function over
                # the texels, as D3DX texture shaders did (fxc/analysis/procedural.py)
                from fxc import api
                made = api.procedural_texture(self.effect, name)
                if made is not None:
                    kind, faces = made
                    img = Image(f"<{name}: procedural>", kind, [[f] for f in faces], "float")
                    self._files[key] = upload(self.rt.ctx, name, img)
                    return self._files[key]
            if path is None:
                if tex is None or not tex.resource_name:
                    return None
                wanted = tex.resource_name
                # at the ResourceName annotation (what a missing-file error is about)
                loc = tex.resource_location or tex.location
                roots = [self.base_dir, *self.rt.search_paths]
                path = resolve_resource(wanted, self.base_dir, self.rt.search_paths)
                if path is not None and not path_allowed(path, roots, self.rt.limits):
                    # Never load a file the effect names outside its folder and the search
                    # paths (README, "Untrusted effects"); an explicit --texture is the user's.
                    raise error("E0604", f"texture '{name}': ResourceName '{wanted}' is outside "
                                         f"the effect's folder and the search paths; allow its "
                                         f"folder with --allow-path DIR, or use --allow-any-path",
                                loc)
            else:
                wanted = path
                path = path if os.path.exists(path) else None
            self.rt.state.scratch()
            self.rt.counters.textures_allocated += 1
            self.rt.counters.texture_uploads += 1
            self._files[key] = load_texture(self.rt.ctx, name, path, srgb=srgb,
                                            fallback=self.rt.texture_fallback,
                                            warnings=self.rt.warnings, loc=loc, wanted=wanted,
                                            kind=tex.resource_type if tex else "")
        return self._files[key]
