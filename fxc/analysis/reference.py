"""A float64 reference of a whole technique: every pass of its script, through its render targets.

Input:  an effect (a ``LoadedEffect``, an ``Effect`` or a path), a technique, a size, parameter
        values, the host input image and the keyword extras below.
Output: ``reference_technique`` -> the float64 back buffer and each pass's colour target;
        ``compare`` -> the GPU image's error against it.
Invariants: each rule shared with the GPU path is taken from its one place (the list below: the
        runtime's script interpreter, target sizes, formats, states; the interpreter on the
        lowered stages; ``raster``, ``texsample``, ``outmerge``), never written again here.

Public API (kept stable; ``fxc tradeoff`` and ``fxc accuracy`` build on it)::

    from fxc.analysis.reference import reference_technique, compare

    ref = reference_technique(effect, "Bloom", size=(256, 256), params={"BloomIntensity": 1.5},
                              input=image_hw4, emulate_formats=False, frames=1)
    ref.image            # (H, W, 4) float64: the final back buffer, top row first
    ref.passes           # [(pass name, (H', W', 4) float64 image of its colour target 0), ...]
    ref.uncertain        # (H, W) bool: back-buffer pixels whose coverage is within rounding
    cmp = compare(gpu_image, ref, threshold=2/255, gpu_passes=[(name, image), ...])
    cmp.max_abs, cmp.psnr, cmp.worst, cmp.first_pass_over, cmp.to_json()

``effect``: what ``Runtime().load(...)`` returns (a ``LoadedEffect``: its values set with
``fx.set`` and its ``--texture`` files are used), an ``fxc.effect.Effect`` (``fxc.load``), or a
path. ``technique``: a name, or None for the one the runtime would choose. ``params``: values
by parameter name or ``semantic:NAME`` (they win over the effect's). ``input``: the host image
``ScriptExternal=color`` draws (HxWxC, top row first, as ``TechniqueRun.render(input=...)``;
rounded to float32 like the runtime's RGBA32F upload).
Keyword extras: ``mesh`` (the object for ``Draw=Geometry``; default as the runtime: the quad
for post effects, else the sphere), ``frame`` (a ``fxc.runtime.semantics.Frame``: camera,
world, lights; default the runtime's ``default_frame``), ``clear`` (the back buffer's clear
colour, default (0, 0, 0, 0) as ``render``), ``back_format`` (the back buffer's D3DFMT,
default A8R8G8B8 as ``render``), ``time``, ``precision`` ("float64"; "float32" to run the
shaders with float32 rounding: the interpreter's GPU-like leg, for experiments; "float16" to
run them in real fp16, every float value rounded after each operation: ``fxc.analysis.fp16``,
the reference side of ``fxc tradeoff``'s ``precision=half``).

What it runs, and which rules it shares with the GPU path (one place for each):
- The technique script: the runtime's SAS interpreter (``fxc.runtime.script.Interpreter``)
  drives this module's ``ScriptHost``, so loops, ``LoopGetIndex``, ``Pass=``, clears and target
  binding have exactly the runtime's semantics and errors.
- Targets: sizes by ``fxc.runtime.targets.target_size`` (Dimensions, ViewportRatio), formats
  by ``fxc.runtime.formats.lookup``; targets start as zeros and keep their contents from frame
  to frame; a colour target without a depth target uses the default depth buffer of its size.
- Shaders: each pass's vertex and pixel entries run in the float64 interpreter
  (``fxc.analysis.interp``) with the compile arguments the lowering binds; uniforms take the
  runtime's values (host value, then SAS semantic from the frame, then initial value).
- Geometry: ``Draw=Buffer`` draws the runtime's full-screen quad, ``Draw=Geometry``/``Scene``
  the mesh, both through ``fxc.analysis.raster`` (D3D9 half-pixel rule for SM2/SM3 programs,
  as ``fxc_PixelAdjust`` sets it; top-left rule; perspective-correct interpolation; culling).
- Output merger: render states accumulated as ``fxc.runtime.states.RenderState`` does; depth
  test (ZEnable, ZFunc, ZWriteEnable), alpha test (8-bit alpha against AlphaRef, as the
  runtime's fragment wrapper), sRGB write, blending (factors and ops of D3D9; unorm targets
  clamp the source colour first, as GL does), ColorWriteEnable. Fragments are resolved per
  pixel in primitive order. Stencil is not modelled (a note says so).
- Sampling: ``fxc.analysis.texsample`` (GL's filtering, addressing, mips, border colour,
  format swizzles); the texture of a sampler is found as ``Execution._texture_for`` finds it:
  render targets, then files (ResourceName or override) or procedural fills, then the input
  image, then the runtime's magenta/black checker.
Formats: by default targets are ideal: float64 with the format's range (unorm targets clamp to
[0, 1], float targets do not) but no rounding. ``emulate_formats=True`` rounds each write to
the declared format (unorm8/unorm16 to the nearest step, fp16 and fp32 to nearest even) and
the depth buffer to 24 bits, so GPU-vs-ideal error splits into "formats" (ideal vs emulated)
and "float32 arithmetic" (emulated vs GPU).
- Derivatives: pixels are shaded in whole 2x2 quads (``raster.rasterise(quads=True)``: the
  uncovered pixels of a quad run as helpers, attributes extrapolated, and write nothing);
  ``ddx``/``ddy`` are the quad's differences (``fxc.analysis.quad``: coarse, as D3D defines
  the plain forms; ``_fine`` per row/column), and the implicit texture level comes from the
  coordinate's coarse derivatives by D3D's rule (``texsample.level_of_detail``).
Not modelled: stencil, cube and volume textures (they read mid-grey, with a note),
multisampling, anisotropic filtering (isotropic level, LINEAR filter), derivatives of values
computed after a lane's ``discard``/``clip`` (the lane stops; a GPU keeps it as a helper).
Errors: ``FxcError`` with a located diagnostic (E0560 for a shader the interpreter cannot run,
the runtime's E06xx for script and target errors), never a traceback.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from fxc.analysis import fp16, raster, texsample
from fxc.analysis.interp import Interpreter, InterpError
from fxc.analysis.interp_sampler import LodArg
from fxc.analysis.stages import hlsl_stages, lowered_pass
from fxc.analysis.texsample import TexImage
from fxc.analysis.outmerge import CMP, blend, enum, readback, srgb_encode, store, unorm_bits
from fxc.analysis.refimage import Comparison, TechniqueReference, compare
from fxc.diagnostics import Diagnostics, FxcError
from fxc.effect.model import Effect, Location, Parameter, Pass, Technique
from fxc.runtime.errors import Warnings, error
from fxc.runtime.formats import DEFAULT_DEPTH, FormatInfo, lookup
from fxc.runtime.geometry import Mesh, get_mesh
from fxc.runtime.script import Interpreter as ScriptInterpreter, choose_technique
from fxc.runtime.semantics import Frame, clear_value, semantic_value
from fxc.runtime.states import RenderState, as_bool, as_int, sampler_states
from fxc.runtime.targets import mip_count, target_size
from fxc.runtime.textures import checker, read_image, to_rgba
from fxc.source import Origin

__all__ = ["reference_technique", "compare", "Comparison", "TechniqueReference"]

CHUNK = 1 << 17          # pixel-shader lanes per interpreter run (bounds memory; 4 | CHUNK)


# --------------------------------------------------------------------------------------------
# Render targets


@dataclass(slots=True)
class _Target:
    name: str
    fmt: FormatInfo
    data: np.ndarray                      # (H, W, 4) float64 stored values
    levels: int = 1
    uncertain: np.ndarray | None = None   # (H, W) bool
    mips: list[np.ndarray] | None = None  # built on first sampling after a write

    @property
    def size(self) -> tuple[int, int]:
        return (self.data.shape[1], self.data.shape[0])


@dataclass(slots=True)
class _Depth:
    data: np.ndarray                      # (H, W) float64
    bits: int = 24

    @property
    def size(self) -> tuple[int, int]:
        return (self.data.shape[1], self.data.shape[0])


def _new_target(name: str, size: tuple[int, int], fmt: FormatInfo, levels: int = 1) -> _Target:
    w, h = size
    return _Target(name, fmt, np.zeros((h, w, 4)), levels, np.zeros((h, w), bool))


# --------------------------------------------------------------------------------------------
# The effect as given


@dataclass(slots=True)
class _Source:
    effect: Effect
    values: dict[str, Any]
    texture_files: dict[str, str]
    base_dir: str
    search_paths: list[str]


def _source(effect: Any) -> _Source:
    if isinstance(effect, (str, os.PathLike)):
        from fxc.api import load
        effect = load(os.fspath(effect))
    if isinstance(effect, Effect):
        base = os.path.dirname(os.path.abspath(effect.path)) if effect.path else "."
        return _Source(effect, {}, {}, base, [])
    inner = getattr(effect, "effect", None)
    if isinstance(inner, Effect):        # a runtime LoadedEffect
        rt = getattr(effect, "rt", None)
        return _Source(inner, dict(getattr(effect, "values", {})),
                       dict(getattr(effect, "texture_files", {})),
                       str(getattr(effect, "base_dir", ".")),
                       list(getattr(rt, "search_paths", []) or []))
    raise TypeError(f"reference_technique: expected an Effect, a LoadedEffect or a path, got "
                    f"{type(effect).__name__}")


def _find(effect: Effect, key: str) -> list[Parameter]:
    if key.lower().startswith("semantic:"):
        return effect.by_semantic(key.split(":", 1)[1])
    for p in effect.parameters:
        if p.name == key:
            return [p]
    return [p for p in effect.parameters if p.name.lower() == key.lower()] \
        or effect.by_semantic(key)


def _loc_origin(loc: Location | None) -> Origin | None:
    return None if loc is None else Origin(loc.file, loc.line, loc.col)


def _interp_error(e: Exception, tech: str, p: Pass, stage: str) -> FxcError:
    d = Diagnostics()
    d.error("E0560", f"{tech}/{p.name} {stage} shader: the reference interpreter cannot "
                     f"evaluate it: {e}", _loc_origin(p.location))
    return FxcError(d)


# --------------------------------------------------------------------------------------------
# One technique run (the ScriptHost the runtime's script interpreter drives)


@dataclass(slots=True)
class _Item:
    mesh: Mesh
    world: np.ndarray


class _Run:
    def __init__(self, src: _Source, technique: Technique, size: tuple[int, int], frame: Frame,
                 items: list[_Item], input_image: np.ndarray | None, emulate: bool,
                 back: _Target, warnings: Warnings, notes: list[str],
                 precision: str = "float64") -> None:
        self.src = src
        self.effect = src.effect
        self.technique = technique
        self.size = size
        self.frame = frame
        self.items = items
        self.input = input_image
        self.emulate = emulate
        self.warnings = warnings
        self.notes = notes
        self.back = back
        self.colors: list[_Target | None] = [back, None, None, None]
        self.depth_name: str | None = None       # None: the default depth of the viewport size
        self.targets: dict[str, _Target] = {}
        self.depths: dict[str, _Depth] = {}
        self.default_depths: dict[tuple[int, int], _Depth] = {}
        self.files: dict[tuple[str, bool], TexImage | None] = {}
        self.clear_values: dict[str, Any] = {"color": (0.0, 0.0, 0.0, 0.0), "depth": 1.0,
                                             "stencil": 0}
        self.state = RenderState()
        self.current: Pass | None = None
        self.passes: list[tuple[str, np.ndarray]] = []
        self.pass_uncertain: list[np.ndarray] = []
        self.pass_targets: list[str] = []
        self.entries: dict[str, Any] = {}
        self.interp = fp16.interpreter(self.effect, sampler=self._sample) \
            if precision == "float16" else \
            Interpreter.for_effect(self.effect, sampler=self._sample, precision=precision)
        self._note_once: set[str] = set()

    # --- helpers ----------------------------------------------------------------------------
    def note(self, msg: str) -> None:
        if msg not in self._note_once:
            self._note_once.add(msg)
            self.notes.append(msg)

    def value_of(self, p: Parameter) -> Any:
        if p.name in self.src.values:
            return self.src.values[p.name]
        v = semantic_value(p, self.frame)
        if v is not None:
            return v
        return p.initial

    def uniforms(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for p in self.effect.parameters:
            v = self.value_of(p)
            if v is None or isinstance(v, (str, dict)):
                continue
            out[p.name] = v
        return out

    def _texture(self, name: str, loc: Location | None) -> Any:
        try:
            return self.effect.texture(name)
        except KeyError:
            names = ", ".join(t.name for t in self.effect.textures) or "none"
            raise error("E0606", f"no texture '{name}' for a render target (textures: {names})",
                        loc) from None

    def color_target(self, tex: Any) -> _Target:
        t = self.targets.get(tex.name)
        if t is None:
            fmt = lookup(tex.format, tex.location)
            if fmt.depth:
                raise error("E0606", f"texture '{tex.name}' has depth format {fmt.name}: it "
                                     f"cannot be a colour target", tex.location)
            size = target_size(tex, self.size)
            levels = 1
            if tex.mip_levels is not None and tex.mip_levels != 1:
                full = mip_count(*size)
                levels = full if tex.mip_levels == 0 else min(full, int(tex.mip_levels))
            t = self.targets[tex.name] = _new_target(tex.name, size, fmt, levels)
        return t

    def depth_target(self, tex: Any) -> _Depth:
        d = self.depths.get(tex.name)
        if d is None:
            fmt = lookup(tex.format, tex.location, default=DEFAULT_DEPTH)
            if not fmt.depth:
                raise error("E0606", f"texture '{tex.name}' (format {fmt.name}) is not a depth "
                                     f"format; RenderDepthStencilTarget needs D24S8, D16, ...",
                            tex.location)
            w, h = target_size(tex, self.size)
            d = self.depths[tex.name] = _Depth(np.zeros((h, w)), 16 if fmt.bytes_per_texel == 2
                                               else 24)
        return d

    @property
    def viewport(self) -> tuple[int, int]:
        c = self.colors[0] or next((c for c in self.colors if c), None)
        if c is not None:
            return c.size
        if self.depth_name is not None and self.depth_name in self.depths:
            return self.depths[self.depth_name].size
        return self.size

    def bound_depth(self) -> _Depth:
        if self.depth_name is not None:
            return self.depths[self.depth_name]
        vp = self.viewport
        d = self.default_depths.get(vp)
        if d is None:
            d = self.default_depths[vp] = _Depth(np.zeros((vp[1], vp[0])))
        return d

    # --- ScriptHost -----------------------------------------------------------------------
    def begin_pass(self, p: Pass) -> None:
        self.current = p
        self.state.update(p.states, self.warnings)

    def end_pass(self, p: Pass) -> None:
        self.current = None
        c = self.colors[0]
        if c is not None:
            self.passes.append((p.name, readback(c.data, c.fmt)))
            self.pass_uncertain.append(c.uncertain.copy() if c.uncertain is not None
                                       else np.zeros(c.data.shape[:2], bool))
            self.pass_targets.append(c.name)

    def set_color_target(self, index: int, texture: str | None, loc: Location | None) -> None:
        if texture is None:
            self.colors[index] = self.back if index == 0 else None
            return
        self.colors[index] = self.color_target(self._texture(texture, loc))

    def set_depth_target(self, texture: str | None, loc: Location | None) -> None:
        if texture is None:
            self.depth_name = None
            return
        tex = self._texture(texture, loc)
        self.depth_target(tex)
        self.depth_name = tex.name

    def set_clear(self, what: str, param: str, loc: Location | None) -> None:
        key, value = clear_value(what, self.param_value(param, loc))
        self.clear_values[key] = value

    def clear(self, what: str, index: int | None, loc: Location | None) -> None:
        if what == "color":
            for i, c in enumerate(self.colors):
                if c is not None and (index is None or index == i):
                    col = np.array(self.clear_values["color"], np.float64)
                    c.data[...] = store(col, c.fmt, self.emulate)[None, None, :]
                    if c.uncertain is not None:
                        c.uncertain[...] = False
                    c.mips = None
        elif what == "depth":
            d = self.bound_depth()
            d.data[...] = self._depth_store(np.array(self.clear_values["depth"]), d)
        else:
            self.note("stencil is not modelled by the reference (Clear=Stencil ignored)")

    def param_value(self, name: str, loc: Location | None) -> Any:
        try:
            p = self.effect.parameter(name)
        except KeyError:
            raise error("E0607", f"no parameter '{name}'", loc) from None
        return self.value_of(p)

    def set_param(self, name: str, value: Any, loc: Location | None) -> None:
        try:
            self.effect.parameter(name)
        except KeyError:
            raise error("E0607", f"no parameter '{name}'", loc) from None
        self.src.values[name] = value

    def external(self, what: str, loc: Location | None) -> None:
        if self.input is None:
            self.warnings.warn("W0603", "ScriptExternal: the host has no scene or input image "
                                        "to draw here", loc)
            return
        # The runtime's blit: the input stretched over the viewport, bilinear, clamped, into
        # colour target 0 only, no blending (fxc/runtime/render.py Runtime.blit).
        c = self.colors[0]
        if c is None:
            return
        w, h = c.size
        uu, vv = np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)
        img = TexImage([np.asarray(self.input, np.float64)])
        st = sampler_states({"MinFilter": "LINEAR", "MagFilter": "LINEAR", "AddressU": "CLAMP",
                             "AddressV": "CLAMP"})
        vals = texsample.sample(img, st, np.stack([uu.ravel(), vv.ravel()], 1)).reshape(h, w, 4)
        c.data[...] = store(vals, c.fmt, self.emulate)
        c.mips = None

    def draw(self, what: str, loc: Location | None) -> None:
        if self.current is None:
            raise error("E0610", f"Draw={what} outside a pass", loc)
        if what == "Buffer":
            items = [_Item(get_mesh("quad"), np.identity(4))]
        else:
            items = self.items
        for item in items:
            self._draw_item(item, loc)

    # --- textures -------------------------------------------------------------------------
    def _file_texture(self, name: str, srgb: bool) -> TexImage | None:
        key = (name, srgb)
        if key in self.files:
            return self.files[key]
        from fxc.limits import resolve_resource
        out: TexImage | None = None
        path = self.src.texture_files.get(name)
        try:
            tex = self.effect.texture(name)
        except KeyError:
            tex = None
        if path is None and tex is not None and not tex.resource_name:
            from fxc import api
            made = api.procedural_texture(self.effect, name)
            if made is not None:
                kind, faces = made
                if kind == "2D":
                    out = TexImage([to_rgba(np.asarray(faces[0])).astype(np.float64)], name=name)
                else:
                    self.note(f"texture '{name}': procedural {kind} textures are not modelled")
                self.files[key] = out
                return out
        if path is None and tex is not None and tex.resource_name:
            path = resolve_resource(tex.resource_name, self.src.base_dir, self.src.search_paths)
        if path is not None and os.path.exists(path):
            img = read_image(path, srgb=srgb, kind_hint=tex.resource_type if tex else "")
            if img.kind != "2D":
                self.note(f"texture '{name}': {img.kind} textures are not modelled (mid-grey)")
            else:
                lv = [np.asarray(l, np.float64) for l in img.faces[0]]
                if img.source_dtype in ("uint8", "uint16"):
                    scale = 255.0 if img.source_dtype == "uint8" else 65535.0
                    lv = [np.rint(np.clip(l, 0, 1) * scale) / scale for l in lv]
                out = TexImage(lv, name=name)
        self.files[key] = out
        return out

    def texture_image(self, name: str | None, srgb: bool = False) -> TexImage | None:
        """The image a sampler of texture ``name`` reads (Execution._texture_for's order)."""
        if name is not None:
            if name in self.targets:
                return self._target_image(self.targets[name])
            if name in self.depths:
                return TexImage([np.repeat(self.depths[name].data[..., None], 4, axis=2)],
                                "RRRR", name)
            f = self._file_texture(name, srgb)
            if f is not None:
                return f
            try:
                t = self.effect.texture(name)
            except KeyError:
                t = None
            if t is not None and (t.render_target or t.dimensions or t.viewport_ratio):
                fmt = lookup(t.format, t.location)
                if fmt.depth:
                    self.depth_target(t)
                    return self.texture_image(name)
                return self._target_image(self.color_target(t))
            if t is not None and t.depth_target:
                self.depth_target(t)
                return self.texture_image(name)
            if self.input is not None:
                return TexImage([np.asarray(self.input, np.float64)], name="<input>")
        self.note(f"texture '{name}' has no image: the runtime's magenta/black checker")
        return TexImage([checker().astype(np.float64)], name="<checker>")

    def _target_image(self, t: _Target) -> TexImage:
        if t.levels > 1:
            if t.mips is None:
                t.mips = texsample.mip_chain(t.data.copy(), t.levels)
            return TexImage(t.mips, t.fmt.swizzle, t.name)
        return TexImage([t.data], t.fmt.swizzle, t.name)

    def _sampler_states(self, sampler: str) -> tuple[dict[str, Any], bool]:
        try:
            states = self.effect.sampler(sampler).states
        except KeyError:
            states = {}
        st = sampler_states(states)
        return st, as_bool(st.get("SRGBTexture", False))

    def _sample(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                lod: LodArg) -> np.ndarray:
        """``texture``: what the interpreter resolved (the model's ``Sampler.texture``, or the
        texture object an SM4 method samples)."""
        st, srgb = self._sampler_states(sampler)
        name = texture
        if kind in ("3D", "CUBE"):
            self.note(f"sampler '{sampler}': {kind} sampling is not modelled (mid-grey)")
            return np.full((coord.shape[0], 4), 0.5)
        img = self.texture_image(name, srgb)
        assert img is not None
        return texsample.sample(img, st, np.asarray(coord, np.float64), lod)

    # --- drawing --------------------------------------------------------------------------
    def _pass_info(self, p: Pass) -> Any:
        key = p.name
        hit = self.entries.get(key)
        if hit is None:
            # the pass's stages as lowering decides them, the records the GLSL writer reads
            lp = lowered_pass(self.effect._compilation, self.technique.name, p.name)
            hit = self.entries[key] = (dict(hlsl_stages(lp)), bool(lp.half_pixel))
        return hit

    def _draw_item(self, item: _Item, loc: Location | None) -> None:
        p = self.current
        assert p is not None
        stages, half_pixel = self._pass_info(p)
        if "vertex" not in stages or "pixel" not in stages:
            raise error("E0617", f"pass '{self.technique.name}/{p.name}' has no vertex or pixel "
                                 f"shader (fixed-function passes are not supported)", p.location)
        self.frame.world = item.world
        self.interp.uniform_values = self.uniforms()
        mesh = item.mesh
        nv = mesh.vertex_count
        vin = {k: np.asarray(a, np.float64) for k, a in mesh.attributes.items()}
        try:
            vres = self.interp.run(stages["vertex"], vin, nv)
        except InterpError as e:
            raise _interp_error(e, self.technique.name, p, "vertex") from None
        pos = vres.outputs.get("POSITION0")
        if pos is None:
            raise error("E0617", f"pass '{self.technique.name}/{p.name}': the vertex shader "
                                 f"writes no POSITION", p.location)
        pos = np.asarray(pos, np.float64)
        if pos.shape[1] < 4:
            pad = np.array([0.0, 0.0, 0.0, 1.0])[pos.shape[1]:]
            pos = np.concatenate([pos, np.broadcast_to(pad, (nv, pad.size))], axis=1)
        v = self.state.values
        cull = enum(v["CullMode"])
        if cull == "BACK":
            cull = "CW" if as_bool(v["FrontCounterClockwise"]) else "CCW"
        elif cull == "FRONT":
            cull = "CCW" if as_bool(v["FrontCounterClockwise"]) else "CW"
        if enum(v["FillMode"]) not in ("SOLID", ""):
            self.note(f"FillMode={v['FillMode']} is drawn solid by the reference")
        if as_bool(v["StencilEnable"]):
            self.note("stencil is not modelled by the reference (StencilEnable ignored)")
        tris = np.asarray(mesh.indices, np.int64).reshape(-1, 3)
        # Whole 2x2 quads (helpers included): ddx/ddy and the implicit texture level need them.
        frags = raster.rasterise(pos, tris, self.viewport, half_pixel=half_pixel, cull=cull,
                                 quads=True)
        if frags.dropped:
            self.note(f"{p.name}: {frags.dropped} triangles with a vertex behind the eye "
                      f"(w <= 0) were not drawn")
        if frags.count == 0:
            return
        outs: dict[str, np.ndarray] = {}
        discarded = np.zeros(frags.count, bool)
        for start in range(0, frags.count, CHUNK):      # CHUNK: whole quads
            sl = slice(start, min(frags.count, start + CHUNK))
            sub = frags.part(sl)
            pin: dict[str, np.ndarray] = {}
            for sem, val in vres.outputs.items():
                if sem in ("POSITION0", "PSIZE0"):
                    continue
                pin[sem] = sub.interpolate(np.asarray(val, np.float64).reshape(nv, -1), tris)
            pin["VPOS0"] = np.stack([sub.x, sub.y], 1).astype(np.float64)
            pin["POSITION0"] = np.stack([sub.x + 0.5, sub.y + 0.5, sub.depth, sub.inv_w], 1)
            pin["VFACE0"] = np.where(sub.front, 1.0, -1.0)[:, None]
            try:
                pres = self.interp.run(stages["pixel"], pin, sub.count, quads=True)
            except InterpError as e:
                raise _interp_error(e, self.technique.name, p, "pixel") from None
            for sem, val in pres.outputs.items():
                outs.setdefault(sem, np.zeros((frags.count, np.asarray(val).reshape(
                    sub.count, -1).shape[1])))[sl] = np.asarray(val, np.float64).reshape(
                        sub.count, -1)
            discarded[sl] = pres.discarded
        keep = ~frags.helper if frags.helper is not None else np.ones(frags.count, bool)
        self._merge(frags.covered(), {k: o[keep] for k, o in outs.items()}, discarded[keep])

    def _depth_store(self, z: np.ndarray, d: _Depth) -> np.ndarray:
        z = np.clip(z, 0.0, 1.0)
        if self.emulate:
            scale = float((1 << d.bits) - 1)
            z = np.rint(z * scale) / scale
        return z

    def _merge(self, frags: raster.Fragments, outs: dict[str, np.ndarray],
               discarded: np.ndarray) -> None:
        v = self.state.values
        vw, vh = self.viewport
        alive = ~discarded
        func, ref, srgb = self.state.fragment_key()
        col0 = outs.get("COLOR0")
        if func != "ALWAYS" and col0 is not None and col0.shape[1] >= 4:
            a = np.floor(np.clip(col0[:, 3], 0.0, 1.0) * 255.0 + 0.5)
            alive &= CMP.get(func, CMP["ALWAYS"])(a, np.full(a.shape, float(round(ref * 255.0))))
        depth = frags.depth
        if "DEPTH0" in outs:
            depth = outs["DEPTH0"][:, 0]
        ztest = as_bool(v["ZEnable"])
        zwrite = as_bool(v["ZWriteEnable"])
        zfunc = CMP.get(enum(v["ZFunc"]), CMP["LESSEQUAL"])
        db = self.bound_depth() if (ztest or zwrite) else None
        if db is not None and db.size != (vw, vh):
            db = None
        targets = [(i, c) for i, c in enumerate(self.colors) if c is not None]
        colors: dict[int, np.ndarray] = {}
        for i, _c in targets:
            o = outs.get(f"COLOR{i}")
            if o is None:
                continue
            o = o[:, :4] if o.shape[1] >= 4 else np.concatenate(
                [o, np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0])[o.shape[1]:],
                                    (o.shape[0], 4 - o.shape[1]))], axis=1)
            if srgb:
                o = o.copy()
                o[:, :3] = srgb_encode(o[:, :3])
            colors[i] = o
        pix = frags.y * vw + frags.x
        idx = np.nonzero(alive)[0]
        order = idx[np.argsort(pix[idx], kind="stable")]
        ps = pix[order]
        first = np.ones(ps.shape[0], bool)
        first[1:] = ps[1:] != ps[:-1]
        start = np.maximum.accumulate(np.where(first, np.arange(ps.shape[0]), 0))
        rank = np.arange(ps.shape[0]) - start
        blending = as_bool(v["AlphaBlendEnable"])
        for r in range(int(rank.max()) + 1 if rank.size else 0):
            sel = order[rank == r]
            x, y = frags.x[sel], frags.y[sel]
            if db is not None and ztest:
                zq = self._depth_store(depth[sel], db)
                ok = zfunc(zq, db.data[y, x])
                sel, x, y = sel[ok], x[ok], y[ok]
            if db is not None and zwrite and sel.size:
                db.data[y, x] = self._depth_store(depth[sel], db)
            for i, c in targets:
                o = colors.get(i)
                if o is None or not sel.size:
                    continue
                src = o[sel]
                if unorm_bits(c.fmt) is not None:
                    src = np.clip(np.nan_to_num(src, nan=0.0), 0.0, 1.0)
                dst = c.data[y, x]
                new = blend(v, src, dst) if blending else src
                m = as_int(v["ColorWriteEnable" if i == 0 else f"ColorWriteEnable{i}"]) & 0xF \
                    if not isinstance(v["ColorWriteEnable" if i == 0 else f"ColorWriteEnable{i}"],
                                      str) else 0xF
                mask = np.array([(m >> k) & 1 for k in range(4)], bool)
                new = np.where(mask[None, :], new, dst)
                c.data[y, x] = store(new, c.fmt, self.emulate)
                if c.uncertain is not None:
                    c.uncertain[y, x] = frags.uncertain[sel]
                c.mips = None


# --------------------------------------------------------------------------------------------
# The entry point


def _valid(effect: Effect) -> Any:
    def why(t: Technique) -> str | None:
        if not t.passes:
            return "it has no passes"
        for p in t.passes:
            try:
                prog = effect.compile(t.name, p.name, "glsl330")
            except FxcError as e:
                return f"pass '{p.name}' does not compile ({e})"
            if prog.vertex is None or prog.fragment is None:
                return f"pass '{p.name}' has no vertex or pixel shader"
        return None
    return why


def _is_post(effect: Effect) -> bool:
    sg = effect.standards_global
    return sg is not None and (sg.script_order.lower() == "postprocess"
                               or sg.script_class.lower() == "scene")


def reference_technique(effect: Any, technique: str | None, *, size: tuple[int, int] = (256, 256),
                        params: dict[str, Any] | None = None, input: np.ndarray | None = None,
                        emulate_formats: bool = False, frames: int = 1,
                        mesh: str | Mesh | None = None, frame: Frame | None = None,
                        clear: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
                        back_format: str = "A8R8G8B8", time: float = 0.0,
                        precision: str = "float64",
                        on_frame: Callable[[int, TechniqueReference], None] | None = None,
                        textures: dict[str, str] | None = None) -> TechniqueReference:
    """Run ``technique`` of ``effect`` in float64 (see the module docstring). ``on_frame``:
    called after each of the ``frames`` with its number (1-based) and the reference as it
    stands then (its own copies: the error of a feedback effect frame by frame).
    ``textures``: image files by texture name, over the effect's (``--texture``, a scene's
    ``[objects.textures]``)."""
    src = _source(effect)
    src.texture_files.update(textures or {})
    eff = src.effect
    for k, val in (params or {}).items():
        found = _find(eff, k)
        if not found:
            names = ", ".join(p.name for p in eff.parameters) or "none"
            raise error("E0614", f"no parameter or semantic '{k}' in {eff.path} "
                                 f"(parameters: {names})")
        for p in found:
            src.values[p.name] = np.asarray(val, np.float64) if isinstance(val, (list, tuple)) \
                else val
    warnings = Warnings()
    tech = choose_technique(eff, technique, _valid(eff), warnings)
    size = (int(size[0]), int(size[1]))
    if frame is None:
        from fxc.runtime.technique_run import default_frame
        frame = default_frame(size)
    frame.viewport = size
    frame.time, frame.elapsed = float(time), 0.0
    if isinstance(mesh, str) or mesh is None:
        base = src.base_dir
        mesh = get_mesh(mesh or ("quad" if _is_post(eff) else "sphere"), base)
    inp = None if input is None else to_rgba(np.asarray(input)).astype(np.float64)
    fmt = lookup(back_format)
    back = _new_target("<frame buffer>", size, fmt)
    notes: list[str] = []
    if precision not in ("float64", "float32", "float16"):
        raise ValueError("precision must be 'float64', 'float32' or 'float16'")
    run = _Run(src, tech, size, frame, [_Item(mesh, frame.world)], inp, emulate_formats, back,
               warnings, notes, precision)
    for frame_no in range(1, max(1, int(frames)) + 1):
        run.passes, run.pass_uncertain, run.pass_targets = [], [], []
        back.data[...] = store(np.array(clear, np.float64), fmt, emulate_formats)[None, None, :]
        back.uncertain = np.zeros(back.data.shape[:2], bool)
        run.colors = [back, None, None, None]
        run.depth_name = None
        run.state = RenderState()
        d = run.bound_depth()
        d.data[...] = 1.0
        ScriptInterpreter(eff, tech, run, warnings).run()
        if on_frame is not None:
            on_frame(frame_no, _snapshot(run, back, fmt, emulate_formats))
    return _snapshot(run, back, fmt, emulate_formats)


def _snapshot(run: _Run, back: _Target, fmt: FormatInfo, emulate: bool) -> TechniqueReference:
    assert back.uncertain is not None
    return TechniqueReference(readback(back.data, fmt), list(run.passes), run.technique.name,
                              run.size, emulate, back.uncertain.copy(), list(run.pass_uncertain),
                              list(run.pass_targets), list(run.notes), list(run.warnings.messages))
