"""Every compile target of one pass: GLSL 330 / 450 / ES 300, SPIR-V, WGSL, MSL.

Input:  an already emitted GLSL ``Program`` (of ``GLSL_SOURCE[target]``) and a target;
        ``fxc.api.emit_target`` takes a loaded ``Compilation`` and a pass, compiles its GLSL
        and calls ``finish`` (the back end does not reach back into the facade).
Output: a ``Program`` for the target: per-stage code plus the reflection of the GLSL program it
        came from; ``finish`` gives None (with the tool's error in ``diags``) when a stage fails.
Invariants: every target past GLSL starts from the glsl450 program (``GLSL_SOURCE``; wgsl's
        declares the uniform block members WGSL has no type for padded, of the same std140
        bytes: fxc/back/glsl/padded.py); every tool error is located at an .fx line; the back
        end never calls back into the facade (tests/test_architecture.py).

How each target is made (the GLSL writer, fxc/back/glsl/writer.py, is reached through
``fxc.api.compile_pass(comp, technique, pass, glsl_target)``):
- ``glsl330`` / ``essl300``: the writer's GLSL, checked and linked as ``glslangValidator -l``
  does (the ``#version`` line selects desktop or ES rules): in process where the library is
  built (fxc/back/tools/glslang_lib.py), else one glslang process per pass.
- ``glsl450``: Vulkan-flavoured GLSL 4.50 (explicit ``layout(location/set/binding)``, uniforms in
  a std140 block, separate ``texture2D`` + ``sampler``), checked by compiling it with
  ``glslangValidator -V``; it is what the next three targets start from.
- ``spirv``: ``glslangValidator -V --spirv-val --spirv-dis`` of the glsl450 code (one process
  per pass compiles, validates with SPIRV-Tools and disassembles; read as GLSL 4.40 where that
  holds, which halves glslang's start-up: fxc/back/tools/glslang.py ``_as_440``), then the
  vertex-outputs/fragment-inputs location check; ``StageSource.binary`` holds the module and
  ``code`` its disassembly. ``Program.resources`` is read back from the modules (set, binding,
  block layout), for glsl450 (when validated), spirv, wgsl and msl alike.
- ``wgsl``: ``naga`` of that SPIR-V, one module per stage (entry point ``main``), after a check
  that WGSL lays out the uniform block's types as its std140 decorations say
  (``spirv.wgsl_layout``: naga writes no strides), then validated by naga's own WGSL front
  end, both stages in one naga process (``naga.validate_modules``); either failing is E0705.
- ``msl``: ``spirv-cross --msl`` of that SPIR-V, one source per stage, its bindings first
  renumbered to Metal indices, each Metal index space from 0 (fxc/back/tools/spirv_cross.py
  ``metal_indices``; ``Program.resources`` carries those indices); ``StageSource.function``
  is the Metal function's name (``main0``), for spirv and wgsl the module's entry point
  (``main``: Vulkan's ``pName``, WebGPU's ``entryPoint``), read from the module.
- A uniform block member's ``type`` is GLSL's spelling for glsl450 and spirv (the reflection
  of the SPIR-V, as glslang's GLSL names it), and for wgsl and msl the type the code
  declares, read back from it (``_declared_members``: ``mat4x4<f32>``, ``float4x4``).
Every tool error is mapped back to the .fx line through ``StageSource.line_map`` or the code's
``#line`` directives (``#line N S``: S indexes ``SourceMap.files`` in insertion order, the main
file being 0; see fxc/back/tools/glslang.py).
"""
from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

from fxc.diagnostics import Diagnostics
from fxc.program import BlockMemberInfo, Program, ResourceInfo, StageSource
from fxc.back.tools import glslang

if TYPE_CHECKING:
    from fxc.source import Origin

TARGETS = ("glsl330", "glsl450", "essl300", "spirv", "wgsl", "msl")


def not_a_target(where: str, name: str) -> str | None:
    """The one error for a build's target list naming what is not a target (``spriv``,
    ``ps_3_0``), with the choices and a did-you-mean: pybuild's ``[tool.fxc] targets`` and
    CMake's ``fxc_add_effects(TARGETS)`` (which asks ``fxc --targets NAME...``); None for a
    target."""
    if name in TARGETS:
        return None
    from fxc.diagnostics import suggest
    return f"{where}: '{name}' is not a target (targets: {', '.join(TARGETS)})" \
        + suggest(name, TARGETS)
# The GLSL each target starts from.
GLSL_SOURCE = {"glsl330": "glsl330", "essl300": "essl300", "glsl450": "glsl450",
               "spirv": "glsl450", "wgsl": "wgsl", "msl": "glsl450"}


def stages(program: Program) -> list[StageSource]:
    return [s for s in (program.vertex, program.fragment) if s is not None]


def finish(glsl: Program, target: str, diags: Diagnostics, *, file: str = "<input>",
           files: list[str] | tuple[str, ...] = (), validate: bool = True,
           disassemble: bool = True) -> Program | None:
    """From the writer's GLSL ``Program`` (of ``GLSL_SOURCE[target]``) to ``target``.

    ``disassemble=False``: a spirv stage's ``code`` is "" instead of the module's
    disassembly, for a caller that only writes the modules (fxc/build/job.py): glslang's
    disassembler was a sixth of a SPIR-V batch. Returns None (with diagnostics) when a tool
    refuses a stage.
    """
    what = f"{glsl.technique}/{glsl.pass_name}"
    if target in ("glsl330", "essl300"):
        ok = glslang.validate_stages(stages(glsl), diags, target=target, file=file,
                                     files=files) if validate else True
        return dataclasses.replace(glsl, target=target) if ok else None
    if target == "glsl450" and not validate:
        return dataclasses.replace(glsl, target=target)
    # SPIR-V's tools, imported by the first program that needs them (not a GLSL target's)
    from fxc.back.tools import naga, spirv, spirv_cross
    # One glslang process per pass: compile, validate (SPIRV-Tools inside glslang) and, for
    # the spirv target, disassemble.
    modules = glslang.compile_spirv_checked(stages(glsl), diags, file=file, files=files,
                                            disassemble=disassemble and target == "spirv",
                                            what=what)
    if modules is None:
        return None
    if len(modules) == 2 and not spirv.check_link(modules["vertex"][0], modules["fragment"][0],
                                                  diags, what=what):
        return None
    resources = _resources(modules)
    if target == "wgsl":
        for spv, _ in modules.values():
            off = spirv.wgsl_layout(spv)
            if off is not None:
                _wgsl_layout_error(glsl, off, diags, what)
                return None
    if target == "glsl450":
        return dataclasses.replace(glsl, target=target, resources=resources)
    metal: dict[tuple[int, int], int] = {}
    if target == "msl":
        over = spirv_cross.too_many(resources)
        if over:
            diags.error("E0708", f"{what}: Metal cannot bind this pass's resources: {over} "
                                 "(msl)")
            return None
        metal = spirv_cross.metal_indices(resources)
        resources = [dataclasses.replace(r, set=0, binding=metal[(r.set, r.binding)])
                     if (r.set, r.binding) in metal else r for r in resources]
    out: dict[str, StageSource] = {}
    for s in stages(glsl):
        spv, text = modules[s.stage]
        binary: bytes | None = spv
        function = ""
        if target == "msl":
            msl = spirv_cross.to_msl(spirv.rebind(spv, metal), diags,
                                     what=f"{what} {s.stage}")
            if msl is None:
                return None
            text, binary, function = msl.text, None, msl.function
        elif target != "spirv":
            translated = naga.translate(spv, target, diags, what=f"{what} {s.stage}")
            if translated is None:
                return None
            text, binary, function = translated, None, naga.entry_function(translated)
        else:
            function = spirv.entry_point_name(spv)
        out[s.stage] = StageSource(s.stage, text, s.entry, s.profile, {}, binary,
                                   function=function)
    if target == "wgsl" and not naga.validate_modules(
            {st.stage: st.code for st in out.values()}, diags, what=what):
        return None
    if target in ("wgsl", "msl"):
        declared = _declared_members(resources, out, target, diags, what)
        if declared is None:
            return None
        resources = declared
    return dataclasses.replace(glsl, target=target, vertex=out.get("vertex"),
                               fragment=out.get("fragment"), resources=resources)


# What to change in the .fx, by the kind of layout difference spirv.wgsl_layout found.
_WGSL_LAYOUT_FIX = {
    "array stride": "declare the array named there with an element WGSL also strides 16 "
                    "bytes apart (double2 or double4 for a double; a float, int, uint or bool "
                    "type, which fxc pads)",
    "offset": "move the member named there so that the one before it ends at a multiple of "
              "16 bytes (first in its block or struct, or after a float4)",
    "matrix column stride": "declare the matrix named there as a float matrix, which fxc "
                            "pads",
}


def _wgsl_layout_error(glsl: Program, off: str, diags: Diagnostics, what: str) -> None:
    """E0705 for a uniform WGSL cannot lay out as std140 does (``off``, spirv.wgsl_layout's
    words: ``d: array stride 16, WGSL's 8``), at the uniform's .fx line where the block
    member's line maps to one (the writer maps them for wgsl)."""
    import re
    member = re.split(r"[.\[:]", off, maxsplit=1)[0]
    kind = next((k for k in _WGSL_LAYOUT_FIX if f": {k} " in off), "offset")
    origin = None
    declared = re.compile(rf"\s+\S+ {re.escape(member)}(\[\d+\])?;")
    for st in stages(glsl):
        for n, line in enumerate(st.code.splitlines(), 1):
            if n in st.line_map and declared.fullmatch(line):
                origin = _column(st.line_map[n], member, diags)
                break
        if origin is not None:
            break
    diags.error("E0705", f"{what}: uniform '{member}': WGSL cannot read it where std140 puts "
                         f"it ({off}) (wgsl)", origin,
                notes=((f"WGSL has no type with this layout; {_WGSL_LAYOUT_FIX[kind]}", None),))


def _column(where: tuple[str, int], name: str, diags: Diagnostics) -> Origin:
    """The .fx position of ``name`` on the mapped line (column 1 where it is not there)."""
    import re
    from fxc.source import Origin       # here: a GLSL target's compile needs none of this
    file, line = where
    source = diags.files.get(file) or (diags.source_map.files.get(file)
                                       if diags.source_map is not None else None)
    lines = source.splitlines() if source else []
    hit = re.search(rf"\b{re.escape(name)}\b", lines[line - 1]) if 0 < line <= len(lines) \
        else None
    return Origin(file, line, hit.start() + 1 if hit else 1)


def _declared_members(resources: list[ResourceInfo], out: dict[str, StageSource],
                      target: str, diags: Diagnostics, what: str) -> list[ResourceInfo] | None:
    """``resources`` as the WGSL or MSL code declares them: each uniform block member's type
    as that code spells it (``vec4<f32>``, ``float4x4``, ``packed_float3``), where the SPIR-V
    reflection spells it in GLSL (``vec4``), read from the first stage whose code declares
    the block's struct with as many members, in order (naga renames members); the block's
    ``stages`` only those whose code declares it, and no block where none does. spirv-cross
    leaves out a buffer the Metal function never reads (a pixel shader whose block holds only
    ``fxc_PixelAdjust``, which the vertex stage reads), so the manifest names no buffer a
    function does not bind. None (E0705) where a stage's code declares the block but not as
    fxc reads it: an fxc bug."""
    from fxc.back.tools import naga, spirv_cross
    found: list[ResourceInfo] = []
    for r in resources:
        if r.kind != "uniform_block":
            found.append(r)
            continue
        read: dict[str, list[str]] = {}
        for st in (out.get("vertex"), out.get("fragment")):
            if st is None:
                continue
            try:
                types = naga.block_member_types(st.code) if target == "wgsl" else \
                    spirv_cross.block_member_types(st.code, r.binding)
            except ValueError:
                types = []              # declared, unreadable: E0705 below
            if types is not None:
                read[st.stage] = types
        if not read:
            continue                    # no stage's code declares it: the program has none
        types = next((t for t in read.values() if len(t) == len(r.members)), None)
        if types is None:
            diags.error("E0705", f"{what}: the uniform block {r.block or r.name!r} of "
                                 f"{len(r.members)} members is not declared so in the {target} "
                                 "code", notes=(("back-end error: fxc could not read the "
                                                 "block's member types back from the code; "
                                                 "this is an fxc bug", None),))
            return None
        found.append(dataclasses.replace(
            r, members=[dataclasses.replace(m, type=t) for m, t in zip(r.members, types)],
            stages=[s for s in r.stages if s in read] if r.stages else r.stages))
    return found


def _resources(modules: dict[str, tuple[bytes, str]]) -> list[ResourceInfo]:
    """The program's descriptor bindings: each stage's, merged by (set, binding)."""
    from fxc.back import layout
    from fxc.back.tools import spirv
    merged: dict[tuple[int, int], ResourceInfo] = {}
    for stage, (spv, _) in modules.items():
        for r in spirv.reflect(spv):
            key = (r.set, r.binding)
            if key not in merged:
                merged[key] = ResourceInfo(
                    r.name, r.kind, r.set, r.binding, r.dim, r.block, r.size,
                    [BlockMemberInfo(m.name, m.type, m.offset, m.size) for m in r.members
                     if not layout.is_padding(m.name)])
            merged[key].stages.append(stage)
    return [merged[k] for k in sorted(merged)]


FILE_SUFFIX = {"glsl330": ("vert", "frag"), "glsl450": ("vert", "frag"),
               "essl300": ("vert", "frag"), "spirv": ("vert.spv", "frag.spv"),
               "wgsl": ("vert.wgsl", "frag.wgsl"), "msl": ("vert.metal", "frag.metal")}


def stage_files(program: Program, stem: str) -> dict[str, bytes]:
    """File name -> contents for writing ``program`` out (``stem.vert``, ``stem.frag.spv``, ...).

    SPIR-V stages also get their disassembly as ``stem.vert.spvasm``.
    """
    vs_suffix, fs_suffix = FILE_SUFFIX[program.target]
    files: dict[str, bytes] = {}
    for s, suffix in ((program.vertex, vs_suffix), (program.fragment, fs_suffix)):
        if s is None:
            continue
        if s.binary is not None:
            files[f"{stem}.{suffix}"] = s.binary
            files[f"{stem}.{suffix.removesuffix('.spv')}.spvasm"] = s.code.encode("utf-8")
        else:
            files[f"{stem}.{suffix}"] = s.code.encode("utf-8")
    return files
