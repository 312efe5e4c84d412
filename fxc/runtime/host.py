"""For hosts that only use ``fxc compile`` output: apply a pass's states and upload uniforms the
way the runtime does, with the host's own moderngl programs.

Input:  the effect (``fxc.api.load``: its passes' render states, its samplers' states), the
        compiled ``Program`` of a pass (``effect.compile(...)``, or the JSON manifest ``fxc
        compile`` writes, read back with ``program_from_manifest``), the host's moderngl
        context, program and textures, and parameter values.
Output: GL state set in the current context; uniform bytes written.

Usage (one pass, per frame)::

    prog = effect.compile("Bloom", "BrightPass", "glsl330")      # or program_from_manifest(...)
    glprog = ctx.program(vertex_shader=prog.vertex.code, fragment_shader=prog.fragment.code)
    apply_pass_states(effect, "Bloom", "BrightPass")             # blend, depth, cull, stencil...
    bind_samplers(ctx, effect, prog, glprog, {"ScnMap": scene_texture})
    upload_uniforms(glprog, prog, {"BloomThreshold": 0.7}, target_size=(w, h))
    vao.render()

Invariants (the conventions fxc/program.py states once; these functions implement them):
- Matrices: a value in HLSL's row-vector convention (translation in row 3) is uploaded as its
  C-order float32 bytes, whatever ``row_major``/``column_major`` says (that changes only the
  D3D register map).
- ``fxc_PixelAdjust`` = (1/W, -1/H) of the bound target for SM2/SM3 passes (D3D9's half-pixel
  offset), (0, 0) for SM4+; ``pixel_adjust``.
- Row order (``origin``): "upper-left" (the default here, as before: GL row 0 is the image's
  top, D3D's order, what ``render()`` reads back) or "lower-left" (row 0 at the bottom: a
  window, a framebuffer the host presents). ``fxc_PixelAdjust.zw`` tells the shaders (0, 0)
  or (1, H): the vertex stage flips y only into an upper-left target, VPOS / SV_Position y
  count from the image's top and ``ddy`` points down it either way. Give ``apply_pass_states``
  and ``upload_uniforms`` the same origin.
- Winding: D3D's front faces stay GL's front faces: ``apply_pass_states`` sets
  ``glFrontFace(GL_CCW)`` for an upper-left target (the y flip reverses the winding) and
  ``GL_CW`` for a lower-left one.
- Render states accumulate over a technique's passes from the D3D9 defaults (D3DX does not
  reset between passes): ``apply_pass_states`` of pass k applies passes 0..k's states, and
  leaves them set (nothing is put back: this is the host's draw).
- ``origin`` is "upper-left" or "lower-left"; anything else raises ValueError.
- Sampler objects are made once per (context, sampler state set) and reused; uniforms the
  GLSL compiler removed are skipped, never an error.
"""
from __future__ import annotations

from typing import Any

import moderngl

from fxc.runtime.errors import Warnings
from fxc.runtime.uniforms import BOTTOM_UP, TOP_DOWN, pixel_adjust_values
from fxc.runtime.uniforms import pixel_adjust as _pixel_adjust_bytes
from fxc.runtime.glstate import GLState
from fxc.runtime.semantics import uniform_bytes
from fxc.runtime.states import RenderState, SamplerCache
from fxc.effect.model import Effect
from fxc.program import (PIXEL_ADJUST_UNIFORM, AttributeInfo, OutputInfo, Program, SamplerInfo,
                         StageSource, UniformInfo)

_SAMPLERS: dict[int, SamplerCache] = {}


def pass_states(effect: Effect, technique: str, pass_name: str) -> RenderState:
    """The effective D3D9 render states of a pass: defaults, then every earlier pass of the
    technique, then this pass (states.py)."""
    rs = RenderState()
    for p in effect.technique(technique).passes:
        rs.update(p.states)
        if p.name == pass_name:
            return rs
    raise KeyError(f"no pass '{pass_name}' in technique '{technique}'")


def _bottom_up(origin: str) -> bool:
    if origin not in ("lower-left", "upper-left"):
        raise ValueError(f"origin must be 'lower-left' or 'upper-left', got {origin!r}")
    return origin == "lower-left"


def apply_pass_states(effect: Effect, technique: str, pass_name: str, *, color_targets: int = 1,
                      has_depth: bool = True, origin: str = "upper-left") -> None:
    """Set the pass's render states (depth, blend, cull, fill, stencil, colour write masks)
    in the current GL context. ``has_depth``: the bound framebuffer has a depth buffer (D3D
    ignores depth and stencil states without one). Alpha test and sRGB writes have no GL core
    state: the runtime emulates them in the fragment shader (``states.fragment_wrapper``);
    a compile-only host must do the same or do without. The state is left set (this is the
    host's draw). ``origin``: the target's row order (module docstring)."""
    st = GLState()
    st.begin()
    pass_states(effect, technique, pass_name).apply(color_targets, has_depth, st,
                                                    _bottom_up(origin))
    st.active = False                # no end(): the states stay for the host's draw


def sampler_object(ctx: moderngl.Context, effect: Effect, sampler: str,
                   mipmapped: bool = False) -> moderngl.Sampler:
    """A moderngl sampler object with the effect sampler's states (filters, address modes,
    border colour, LOD bias, max mip level, anisotropy), made once per state set."""
    cache = _SAMPLERS.get(id(ctx))
    if cache is None or cache.ctx is not ctx:
        cache = _SAMPLERS[id(ctx)] = SamplerCache(ctx, Warnings())
    try:
        states = effect.sampler(sampler).states
    except KeyError:
        states = {}
    return cache.get(states, mipmapped)


def bind_samplers(ctx: moderngl.Context, effect: Effect, program: Program,
                  glprog: moderngl.Program, textures: dict[str, Any]) -> None:
    """Bind each sampler of ``program`` to its unit (``SamplerInfo.unit``): the texture named
    by the effect texture, effect sampler or GLSL sampler name in ``textures``, and a sampler
    object with the effect sampler's states; sets the sampler uniform to the unit."""
    for s in program.samplers:
        tex = None
        for key in (s.texture, s.sampler, s.name):
            if key is not None and key in textures:
                tex = textures[key]
        if tex is None:
            try:
                t = effect.sampler(s.sampler).texture
            except KeyError:
                t = None
            tex = textures.get(t) if t else None
        if tex is None:
            raise KeyError(f"no texture for sampler '{s.sampler}' (texture '{s.texture}')")
        if s.name in glprog:
            member = glprog[s.name]
            assert isinstance(member, moderngl.Uniform)
            member.value = s.unit
        tex.use(s.unit)
        sampler_object(ctx, effect, s.sampler, mipmapped=_has_mips(tex)).use(s.unit)


def _has_mips(tex: Any) -> bool:
    f = getattr(tex, "filter", (0, 0))
    return f[0] in (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.LINEAR_MIPMAP_NEAREST,
                    moderngl.NEAREST_MIPMAP_LINEAR, moderngl.LINEAR_MIPMAP_LINEAR)


def pixel_adjust(program: Program, target_size: tuple[int, int],
                 origin: str = "upper-left") -> tuple[float, float, float, float]:
    """``fxc_PixelAdjust`` for a target of ``target_size``: xy = (1/W, -1/H) for SM2/SM3
    (D3D9's half-pixel rule), (0, 0) for SM4+; zw = (0, 0) for an upper-left target, (1, H)
    for a lower-left one (module docstring)."""
    return pixel_adjust_values(program, target_size,
                               BOTTOM_UP if _bottom_up(origin) else TOP_DOWN)


def uniform_data(u: UniformInfo, value: Any, nbytes: int | None = None) -> bytes:
    """The bytes to upload for one uniform: C-order float32 (int32 for ints and bools) of the
    value in HLSL's conventions, arrays flattened and zero-padded; ``nbytes``: the GL
    uniform's size (``len(glprog[name].read())``), to pad or cut to."""
    data = uniform_bytes(value if value is not None else 0.0, u.type, u.array_size)
    return data if nbytes is None else data[:nbytes].ljust(nbytes, b"\0")


def upload_uniforms(glprog: moderngl.Program, program: Program, values: dict[str, Any], *,
                    target_size: tuple[int, int], origin: str = "upper-left") -> int:
    """Write ``fxc_PixelAdjust`` for ``target_size`` and ``origin`` (the target's row order,
    module docstring) and every uniform whose effect parameter
    (``UniformInfo.parameter``: 'Light.pos' for a struct member) is in ``values``; returns the
    number written. Uniforms the GLSL compiler removed are skipped."""
    n = 0
    member = glprog.get(PIXEL_ADJUST_UNIFORM, None)
    if isinstance(member, moderngl.Uniform):
        member.write(_pixel_adjust_bytes(program, target_size, len(member.read()),
                                         BOTTOM_UP if _bottom_up(origin) else TOP_DOWN))
        n += 1
    for u in program.uniforms:
        if u.parameter not in values:
            continue
        target = glprog.get(u.name, None)
        if not isinstance(target, moderngl.Uniform):
            continue
        target.write(uniform_data(u, values[u.parameter], len(target.read())))
        n += 1
    return n


def program_from_manifest(data: dict, folder: str | None = None) -> Program:
    """A ``Program`` from a manifest: one entry of ``programs`` in the manifest.json that
    ``fxc compile -o FOLDER`` writes (its code is read from the stage files in ``folder``),
    or ``Program.to_json()`` (code inline): the reflection these functions need (uniforms,
    samplers, attributes, outputs, code)."""
    import os

    def stage(name: str, d: dict | None) -> StageSource | None:
        if not d:
            return None
        if "code" in d:
            return StageSource(d["stage"], d["code"], d.get("entry", ""), d.get("profile", ""))
        if folder is None:
            raise ValueError("an fxc compile manifest names its stage files: pass folder=")
        with open(os.path.join(folder, d["file"]), encoding="utf-8") as f:
            return StageSource(name, f.read(), d.get("entry", ""), d.get("profile", ""))

    def uni(d: dict) -> UniformInfo:
        reg = d.get("registers", (d.get("d3d") or {}).get("registers"))
        return UniformInfo(d["name"], d["parameter"], d["type"], int(d.get("array_size", 0)),
                           bool(d.get("row_major", False)), tuple(reg) if reg else None)  # type: ignore[arg-type]

    stages = data.get("stages") or {}
    return Program(
        technique=data.get("technique", ""),
        pass_name=data.get("pass_name", data.get("pass", "")),
        target=data.get("target", "glsl330"),
        vertex=stage("vertex", stages.get("vertex", data.get("vertex"))),
        fragment=stage("fragment", stages.get("fragment", data.get("fragment"))),
        uniforms=[uni(d) for d in data.get("uniforms", [])],
        samplers=[SamplerInfo(d["name"], d["sampler"], d.get("texture"),
                              d.get("kind", d.get("dim", "2D")),
                              int(d.get("unit") or 0), bool(d.get("shadow", False)))
                  for d in data.get("samplers", [])],
        attributes=[AttributeInfo(d["name"], d["semantic"], d["type"], int(d.get("location", 0)))
                    for d in data.get("attributes", [])],
        outputs=[OutputInfo(d["name"], d["semantic"], d["type"], int(d.get("location", 0)))
                 for d in data.get("outputs", [])],
        half_pixel=bool(data.get("half_pixel", data.get("half_pixel_offset", True))))


__all__ = ["pass_states", "apply_pass_states", "sampler_object", "bind_samplers", "pixel_adjust",
           "uniform_data", "upload_uniforms", "program_from_manifest"]
