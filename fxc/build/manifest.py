"""The manifest an engine consumes: what ``fxc compile -o DIR`` wrote, and how to bind it.

Input:  the compiled ``Program``s of one effect for one target, the effect model (pass render
        states, sampler states; None in ``-E`` mode) and the stage file names.
Output: plain JSON data. ``program_entry(...)`` is path-free (so it can be cached, as its
        ``programs_text``); ``manifest_text(...)`` is the whole manifest.json: the header with
        the files written and the source path relative to the manifest, then the programs.

Invariants, per program, correct for its target:
- ``attributes``/``outputs``: vertex inputs and fragment outputs with their locations.
- ``uniforms``: every uniform with the effect parameter it comes from (set values by it), and
  its D3D constant registers (``d3d``) for tools that speak fxc.exe's register map.
- glsl330 / essl300: loose uniforms (no block); ``samplers`` have a texture ``unit``: the host
  sets each sampler uniform to its unit (``glUniform1i``), as fxc's runtime does.
- glsl450 / spirv / wgsl / msl: ``uniform_block`` (name, set, binding, size and each member's
  std140 byte ``offset`` and ``size``, and its ``type`` in the target's spelling: GLSL's for
  glsl450 and spirv, as the WGSL or MSL code declares it for wgsl and msl: ``mat4x4<f32>``,
  ``float4x4``, ``packed_float3``), ``textures`` and ``samplers`` with separate set/binding
  (Vulkan and WebGPU bind them separately), all read back from the SPIR-V modules
  (``Program.resources``), found by the names the GLSL writer declared
  (``program.separate_halves``, which its namer spells them with). For msl those bindings
  are the Metal argument indices (fxc/back/tools/spirv_cross.py: the uniform block
  ``[[buffer(b)]]``, a texture ``[[texture(b)]]``, a sampler ``[[sampler(b)]]``, each kind in
  its own Metal index space of each stage function, counted from 0, and each texture and
  sampler lists the ``stages`` that bind it; the set is not used), attribute locations are
  ``[[attribute(n)]]``, each stage has the Metal ``function`` to ask for (the stage's
  ``entry`` is the HLSL function), and ``note`` says so.
- spirv / wgsl / msl: each stage's ``function``, the module's entry point (``main``;
  msl's ``main0``) a pipeline names (the stage's ``entry`` is the HLSL function).
- ``render_states``: the pass's states as written (canonical D3D names); each sampler carries
  its effect sampler's ``states`` (filters, address modes, ...).
- ``parameters`` (a whole effect's compile; not with ``-E``): each effect parameter the
  program's uniforms come from, by name, with its type, semantic, initial value, majority
  and annotations (what a host of a target without uniform initializers must set, and how
  a tool shows it): the same values as ``fxc info --json``.
"""
from __future__ import annotations

import os

from fxc import __version__

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from typing import Any

    from fxc.program import Program, ResourceInfo

FORMAT = 2
BLOCK_TARGETS = ("glsl450", "spirv", "wgsl", "msl")


def _stage(program: "Program", stage: str, files: dict[str, str]) -> dict[str, Any] | None:
    st = program.vertex if stage == "vertex" else program.fragment
    if st is None:
        return None
    out = {"file": files.get(stage), "entry": st.entry, "profile": st.profile}
    if program.target in ("spirv", "wgsl", "msl"):
        out["function"] = st.function
    return out


def _find(resources: "list[ResourceInfo]", name: str, kind: str) -> "ResourceInfo | None":
    return next((r for r in resources if r.name == name and r.kind == kind), None)


def _parameter_of(program: "Program", member: str) -> str | None:
    for u in program.uniforms:
        if u.name == member:
            return u.parameter
    for u in program.uniforms:      # a struct uniform's members are listed as 'Light.pos'
        if u.name.split(".")[0].split("[")[0] == member:
            return u.parameter.split(".")[0].split("[")[0]
    return None


def _parameters(program: "Program", effect: Any) -> dict[str, Any]:
    """What a host needs of each effect parameter the program's uniforms come from, which the
    shader files do not hold (only glsl330's GLSL carries initial values): its HLSL type,
    semantic, initial value (fxc/effect/model.py ``Parameter.initial``: numbers flat, a
    matrix row by row as written), majority and annotations, by parameter name."""
    from fxc.plain import to_plain
    out: dict[str, Any] = {}
    for u in program.uniforms:
        name = (u.parameter or "").split(".")[0].split("[")[0]
        if not name or name in out:
            continue
        try:
            p = effect.parameter(name)
        except KeyError:
            continue
        out[name] = {"type": p.type, "semantic": p.semantic, "initial": to_plain(p.initial),
                     "row_major": p.row_major,
                     "annotations": {a.name: to_plain(a.value) for a in p.annotations}}
    return out


def program_entry(program: "Program", effect: Any, files: dict[str, str]) -> dict[str, Any]:
    """One program's manifest entry (see the module docstring)."""
    from fxc.plain import to_plain      # here: a cache hit writes manifests without it
    target = program.target
    states: list[dict[str, Any]] = []
    sampler_states: dict[str, dict[str, Any]] = {}
    if effect is not None:
        try:
            p = effect.technique(program.technique).pass_(program.pass_name)
            states = [{"name": s.name, "value": to_plain(s.value), **({"index": s.index}
                                                           if s.index is not None else {})}
                      for s in p.states]
        except (KeyError, AttributeError):
            states = []
        sampler_states = {s.name: to_plain(dict(s.states)) for s in effect.samplers}
    out: dict[str, Any] = {
        "technique": program.technique, "pass": program.pass_name, "target": target,
        "stages": {k: v for k in ("vertex", "fragment")
                   if (v := _stage(program, k, files)) is not None},
        "half_pixel_offset": program.half_pixel,
        "attributes": [{"name": a.name, "semantic": a.semantic, "type": a.type,
                        "location": a.location} for a in program.attributes],
        "outputs": [{"name": o.name, "semantic": o.semantic, "type": o.type,
                     "location": o.location} for o in program.outputs],
        "uniforms": [{"name": u.name, "parameter": u.parameter, "type": u.type,
                      "array_size": u.array_size,
                      "d3d": {"register_set": u.register_set,
                              "registers": list(u.registers) if u.registers else None,
                              "stage_registers": {k: list(v) for k, v in
                                                  u.stage_registers.items()}}}
                     for u in program.uniforms],
        "render_states": states,
    }
    if effect is not None:
        out["parameters"] = _parameters(program, effect)
    if target in BLOCK_TARGETS:
        blocks = [r for r in program.resources if r.kind == "uniform_block"]
        out["uniform_block"] = None if not blocks else {
            "name": blocks[0].block, "set": blocks[0].set, "binding": blocks[0].binding,
            "size": blocks[0].size, "stages": list(blocks[0].stages),
            "members": [{"name": m.name, "parameter": _parameter_of(program, m.name),
                         "type": m.type, "offset": m.offset, "size": m.size}
                        for m in blocks[0].members]}
        out["textures"] = []
        out["samplers"] = []
        # (imported here: a cache hit writes the manifest without loading the compiler)
        from fxc.program import separate_halves
        for s in program.samplers:
            # the halves the writer declared for the sampler (its namer's spelling)
            tname, sname = separate_halves(s.name)
            tex = _find(program.resources, tname, "texture")
            smp = _find(program.resources, sname, "sampler")
            out["textures"].append({
                "name": tname, "texture": s.texture, "sampler": s.sampler,
                "dim": tex.dim if tex else s.kind,
                "set": tex.set if tex else None, "binding": tex.binding if tex else None})
            out["samplers"].append({
                "name": sname, "sampler": s.sampler, "texture": s.texture,
                "shadow": s.shadow, "set": smp.set if smp else None,
                "binding": smp.binding if smp else None,
                "states": sampler_states.get(s.sampler, {})})
            if target == "msl":
                # Metal's indices are per stage function (a vertex-only and a fragment-only
                # texture may share one): which functions bind each
                out["textures"][-1]["stages"] = list(tex.stages) if tex else []
                out["samplers"][-1]["stages"] = list(smp.stages) if smp else []
        if target == "msl":
            out["note"] = ("each binding is the resource's Metal argument index in its own "
                           "index space ([[buffer(n)]] for the uniform block, [[texture(n)]], "
                           "[[sampler(n)]]) of each stage function that lists it in its stages "
                           "(a vertex-only and a fragment-only resource may share an index); "
                           "set is not used; attribute locations are [[attribute(n)]]; each "
                           "stage's function is the Metal function to ask for (its entry is the "
                           "HLSL one)")
    else:
        out["samplers"] = [{"name": s.name, "sampler": s.sampler, "texture": s.texture,
                            "dim": s.kind, "shadow": s.shadow, "unit": s.unit,
                            "states": sampler_states.get(s.sampler, {})}
                           for s in program.samplers]
    return out


def programs_text(programs: list[dict[str, Any]]) -> str:
    """``programs`` as the whole manifest's JSON spells them, under ``"programs": `` (one
    level in). Made by the compile that misses and kept in the cache entry, so that a hit
    writes its manifest without json (``manifest_text``). JSON text has no raw newline
    inside a value, so indenting every line break nests it exactly as json.dumps would
    (``json_text.dumps_indent2`` is ``json.dumps(..., indent=2)``, without its pure-Python
    encoder; ``depth=1`` indents as it goes)."""
    from fxc.build.json_text import dumps_indent2      # here: json is not needed on a hit
    return dumps_indent2(programs, depth=1)


def _json_str(s: str) -> str:
    """``json.dumps(s)``: printable ASCII without quote or backslash as it is, anything else
    by json itself."""
    if s.isascii() and s.isprintable() and '"' not in s and "\\" not in s:
        return f'"{s}"'
    import json
    return json.dumps(s)


def manifest_text(programs_json: str, *, target: str, source: str, folder: str,
                  files: list[str]) -> str:
    """The manifest of ``folder`` as ``json.dumps(..., indent=2) + "\n"`` spells it, byte for
    byte, from the programs' ``programs_text`` (tests/build/test_manifest.py compares the
    two): ``source`` is made relative to ``folder`` (with ``/``), so the bytes do not depend
    on the current directory or on how the paths were typed."""
    rel = os.path.relpath(os.path.abspath(source), os.path.abspath(folder)).replace(os.sep, "/")
    names = ("[\n" + ",\n".join(f"    {_json_str(n)}" for n in files) + "\n  ]") \
        if files else "[]"
    return (f'{{\n  "generator": "fxc",\n  "version": {_json_str(__version__)},\n'
            f'  "format": {FORMAT},\n  "source": {_json_str(rel)},\n'
            f'  "target": {_json_str(target)},\n  "files": {names},\n'
            f'  "programs": {programs_json}\n}}\n')

