"""The GLSL back end's driver: a pass (or one entry) lowered to stage IR, named and written
into a ``program.Program`` (per-stage GLSL and the reflection the runtime binds by).

Input:  an ``api.Compilation``, a technique and pass name (``lower_pass``) or an entry name
        and profile (``lower_entry``), a GLSL target (glsl330, glsl450, essl300) and a
        ``Diagnostics`` sink; the IR comes from fxc/ir/lower.py.
Output: ``Program``: the GLSL of each stage (fxc/back/glsl/writer.py) and every name in its
        reflection (uniforms with their D3D constant registers, samplers with texture units,
        vertex attributes, outputs) as the namer (fxc/back/glsl/namer.py) gave them to the
        writer: the runtime and the manifest read names from here, never from the IR.

Invariants (each one is tested):
- Interface (fxc/program.py conventions): vertex inputs are attributes ``a_<SEMANTIC><n>``
  (explicit locations in reflection order; always float vectors, ints converted in main);
  varyings are ``v_<SEMANTIC><n>``, always ``vec4`` (``ivec4`` flat for integers) so stages
  link whatever sizes each side declares (missing components read as (0, 0, 0, 1));
  POSITION / SV_Position out -> ``gl_Position`` through ``fxc_d3d_position``; pixel inputs
  VPOS -> ``gl_FragCoord.xy - 0.5``, SV_Position/POSITION -> ``gl_FragCoord`` with w =
  1/gl_FragCoord.w (D3D gives the clip w, GL its reciprocal), VFACE -> ``gl_FrontFacing ? 1 :
  -1``; outputs COLORn / SV_Targetn -> ``layout(location=n) out vec4 o_COLORn``, DEPTH /
  SV_Depth -> ``gl_FragDepth`` (D3D depth [0,1] is GL window depth [0,1] with the default
  glDepthRange, so the value is written as is).
- Unbound uniform entry parameters become uniforms named after them.
- Samplers: units are assigned over the program in order of first use (vertex stage first);
  an SM4 (texture, sampler) pair is named ``<texture>_<sampler>``; ``Load``/``GetDimensions``
  use one named after the texture (``SamplerInfo.sampler`` is then "").
- SM4 function copies are ``f``, ``f_s1``, ...; static locals are globals
  ``<function>_<name>_s``.
- GLSL 450: both stages declare the same uniform block, the union of the program's uniforms.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from fxc.diagnostics import Diagnostics, FxcError
from fxc.program import AttributeInfo, OutputInfo, Program, SamplerInfo, StageSource, UniformInfo
from fxc.sema.check import CheckedModule, VarSym
from fxc.sema import types as T
from fxc.sema.types import ArrayType, StructType, Type
from fxc.back.glsl import writer as G
from fxc.back.glsl import namer as N
from fxc.ir import lower as L
from fxc.ir import registers as R
from fxc.ir.interface import interface_var
from fxc.ir.stage import IOVar, StageIR, _sm


def write_program(comp: Any, technique: str, pass_name: str, target: str,
                  stages: list[StageIR], diags: Diagnostics, half_pixel: bool,
                  probe: bool = False, source_maps: dict[int, Any] | None = None
                  ) -> tuple[Program, G.SharedBlock]:
    """The ``Program`` of ``stages`` (vertex first) for ``target``, and its uniform block as
    a generated default stage declares it too (GLSL 450); a stage the writer refuses is
    reported (E0501) and left out."""
    cm: CheckedModule = comp.checked
    opts = G.options_for(target)
    prog = Program(technique, pass_name, target, half_pixel=half_pixel)
    names = {id(ir): N.name_stage(ir, opts.separate_samplers) for ir in stages}
    for name, b, unit in N.number_units([(ir, names[id(ir)]) for ir in stages]):
        prog.samplers.append(SamplerInfo(name, b.sampler, b.texture, b.kind, unit, b.shadow,
                                         b.pair))
    by_name: dict[str, UniformInfo] = {}
    buffers: dict[str, list[VarSym]] = {}
    for sym in cm.global_order:
        if sym.buffer is not None and sym.kind == "global":
            buffers.setdefault(sym.buffer, []).append(sym)
    for ir in stages:
        regs = R.allocate_registers(ir.uniforms + ir.param_uniforms, ir.profile,
                                    R._used_elements(ir), R._value_bools(ir), buffers)
        stage_key = "vertex" if ir.stage == "vertex" else "pixel"
        for s in ir.uniforms + ir.param_uniforms:
            rs, first, count, off = regs[id(s)]
            for info in _uniform_infos(names[id(ir)].uniform(s), s.name, s.type, s.row_major,
                                       rs, first, off, _sm(ir.profile), count):
                # One entry per uniform; each stage that reads it adds its own registers.
                kept = by_name.setdefault(info.name, info)
                if kept is info:
                    prog.uniforms.append(info)
                if stage_key not in kept.stages and info.registers is not None:
                    kept.stages.append(stage_key)
                    kept.stage_registers[stage_key] = info.registers
        for f in ir.functions:
            if f.name not in prog.functions:
                prog.functions.append(f.name)
    union: dict[str, VarSym] = {}
    for ir in stages:
        for s in ir.uniforms + ir.param_uniforms:
            union.setdefault(names[id(ir)].uniform(s), s)
    block = [(s, n) for n, s in union.items()]
    for ir in stages:
        try:
            wopts = replace(opts, probe_inputs=True) if probe and ir.stage == "fragment" else opts
            # a generated fixed-function stage has its own module (ir.cm) and source
            code, line_map = _write_stage_once(comp, ir, names[id(ir)], wopts, (
                source_maps or {}).get(id(ir), comp.module.source_map), block)
        except G.EmitError as e:
            diags.error("E0501", str(e), e.span)
            continue
        except RecursionError:
            diags.error("E0501", f"'{ir.entry.name}': an expression is nested too deeply to "
                        "lower", ir.entry.decl.span)
            continue
        src = StageSource(ir.stage, code, ir.entry.name, ir.profile, line_map)
        if probe and ir.stage == "fragment":
            src.probes = N.probe_inputs(ir.inputs)
        if ir.stage == "vertex":
            prog.vertex = src
            # Attributes are declared as float vectors (D3D9 converts UBYTE4/SHORT vertex data
            # to float); the reflection gives the declared type.
            prog.attributes = [_attribute_info(v, opts.version) for v in ir.inputs
                               if v.kind == "attribute"]
        else:
            prog.fragment = src
            prog.outputs = [OutputInfo(N.io_name(v, opts.version), v.semantic, str(v.type),
                                       N.io_location(v)) for v in ir.outputs]
    return prog, G.SharedBlock(block, cm, opts)


def _write_stage_once(comp: Any, ir: StageIR, names: N.StageNames, options: G.GlslOptions,
                      source_map: Any, block: list[tuple[VarSym, str]]
                      ) -> tuple[str, dict[int, tuple[str, int]]]:
    """``G.write_stage``, remembered in ``comp.written``: the passes of a technique mostly
    share their vertex shader (lowered once: fxc.ir.lower ``_lower_stage_once``), and each
    pass wrote it again. The text is a function of what the key holds: the stage, the
    options, the texture units of its samplers (numbered over the program: a pixel stage's
    depend on its vertex stage) and, where the options declare one, the program's uniform
    block; the namer's other names are a function of the stage. The entry holds every object
    whose id is in its key (the stage, its source map, the block's uniforms), so no id is
    reused while it is there; it lives as long as the compilation. Errors are not remembered
    (they raise)."""
    memo: dict[Any, Any] | None = getattr(comp, "written", None)   # None: not a Compilation
    if memo is None:
        return G.write_stage(ir, names, ir.cm, options, source_map, block)
    members = tuple(block) if options.uniform_block else ()
    key = (id(ir), id(source_map), options, tuple(names.units[id(b)] for b in ir.samplers),
           tuple((id(s), n) for s, n in members))
    hit = memo.get(key)
    if hit is None:
        code, line_map = G.write_stage(ir, names, ir.cm, options, source_map, block)
        hit = memo[key] = (code, line_map, (ir, source_map, members))
    return hit[0], dict(hit[1])


# The generated default stages' interface, spelled by the namer like any other stage's.
_FLOAT4 = T.vec("float", 4)
_POSITION = interface_var("in", "POSITION0", "attribute", _FLOAT4, (), location=0)


def _attribute_info(v: IOVar, version: int) -> AttributeInfo:
    """The reflection of vertex attribute ``v`` (the namer's name and location)."""
    return AttributeInfo(N.io_name(v, version), v.semantic, _attribute_type(v),
                         N.io_location(v))


def _attribute_type(v: IOVar) -> str:
    """The reflected type of a vertex attribute: declared as a float vector (D3D9 converts
    UBYTE4/SHORT vertex data to float)."""
    decl = N.io_decl_type(v) or "vec4"
    return "float" if decl == "float" else f"float{decl[3:]}"


def _uniform_infos(name: str, param: str, t: Type, row_major: bool, rs: str, first: int,
                   off: int, sm: int, allocated: int | None = None) -> list[UniformInfo]:
    """Reflection for one uniform; a struct is listed member by member (``L.dir``), as GL
    introspection names them, with the registers each member occupies."""
    if isinstance(t, StructType):
        out: list[UniformInfo] = []
        reg, o = first, off
        for f in t.fields:
            fm = R._field_major(f, row_major)
            if sm >= 4:
                start, end = R._pack_sm4(f.type, fm, o)
                out += _uniform_infos(f"{name}.{N.field_name(f.name)}", f"{param}.{f.name}", f.type,
                                      fm, rs, start // 4, start, sm)
                o = end
            else:
                out += _uniform_infos(f"{name}.{N.field_name(f.name)}", f"{param}.{f.name}", f.type,
                                      fm, rs, reg, reg * 4, sm)
                reg += R._regs_sm3(f.type, fm)
        return out
    if isinstance(t, ArrayType) and isinstance(t.elem, StructType):
        out = []
        per = R._regs_sm3(t.elem, row_major)
        for i in range(max(1, t.size)):          # lights[0].dir, lights[1].dir, ...
            o = (off + i * ((R._pack_sm4(t.elem, row_major, 0)[1] + 3) // 4 * 4)) if sm >= 4 \
                else (first + i * per) * 4
            out += _uniform_infos(f"{name}[{i}]", f"{param}[{i}]", t.elem, row_major, rs,
                                  o // 4, o, sm)
        return out
    arr = 0
    elem: Type = t
    if isinstance(t, ArrayType):
        arr, elem = t.size, t.elem
    count = R._regs_sm3(t, row_major) if sm < 4 else (R._pack_sm4(t, row_major, off)[1] - off + 3) // 4
    if allocated is not None and sm < 4:
        count = allocated
    return [UniformInfo(name, param, str(elem), arr, row_major, (first, max(1, count)), rs,
                        offset=off)]


def lower_pass(comp: Any, technique: str, pass_name: str, target: str,
               diags: Diagnostics, probe: bool = False) -> Program:
    """Lower one pass of ``comp`` and write it for ``target`` (glsl330, glsl450, essl300; the
    other targets get GLSL 450 that fxc.back.targets converts). ``probe``: the fragment stage
    reads its varyings from textures (``GlslOptions.probe_inputs``, listed in
    ``StageSource.probes``) and the vertex stage is one viewport-covering triangle of 3
    vertices without attributes, for the accuracy probe."""
    lp = L.lower_pass_stages(comp, technique, pass_name, diags)
    stages = lp.stages
    prog, block = write_program(comp, technique, pass_name, target, stages, diags,
                                lp.half_pixel, probe, lp.source_maps)
    if diags.has_errors:
        raise FxcError(diags)
    if lp.sampler_states is not None:
        for smp in prog.samplers:    # a stage's Texture[n]: the pass's MinFilter[n] ... apply
            smp.states = dict(lp.sampler_states.get(smp.sampler, {}))
    opts = G.options_for(target)
    if prog.fragment is None and prog.vertex is not None:
        # PixelShader = NULL: D3D9's fixed-function pixel stage with default texture stage
        # states outputs the interpolated diffuse colour (COLOR0), or white without one.
        has_color = any(o.semantic == "COLOR0" for o in stages[0].outputs)
        color_in = interface_var("in", "COLOR0", "varying", _FLOAT4, ()) if has_color else None
        color_out = interface_var("out", "COLOR0", "target", _FLOAT4, ("ret",), location=0)
        prog.fragment = StageSource("fragment", G.default_fragment_shader(
            color_in, color_out, opts), "fxc_default_ps", "ps_" + stages[0].profile[3:])
        prog.outputs = [OutputInfo(N.io_name(color_out, opts.version), "COLOR0", "float4",
                                   N.io_location(color_out))]
    if prog.vertex is None and prog.fragment is not None:
        # VertexShader = NULL (or absent): D3D9's fixed-function vertex stage with identity
        # transforms passes position and the vertex's own texcoords/colours through.
        ps_ir = stages[-1]
        ins = [v for v in ps_ir.inputs if v.kind == "varying" and not v.flat]
        attrs = {v.semantic: interface_var("in", v.semantic, "attribute", _FLOAT4, (),
                                           location=i + 1)
                 for i, v in enumerate(ins)}
        code = G.default_vertex_shader(ins, opts, _POSITION, attrs, block=block)
        prog.vertex = StageSource("vertex", code, "fxc_default_vs", "vs_" + ps_ir.profile[3:])
        prog.attributes = [_attribute_info(a, opts.version)
                           for a in [_POSITION, *attrs.values()]]
    if probe and prog.fragment is not None and prog.vertex is not None:
        prog.vertex = StageSource("vertex", G.probe_vertex_shader(opts), "fxc_probe_vs",
                                  prog.vertex.profile)
        prog.attributes = []
    return prog


def lower_entry(comp: Any, entry: str, profile: str, target: str, diags: Diagnostics,
                default_vs: bool = True, default_entry: bool = False) -> Program:
    """Compile one function like ``fxc.exe -E entry -T profile``. For a pixel entry with
    ``default_vs`` a pass-through vertex shader is added: attribute POSITION0 (vec4) goes to
    gl_Position through fxc_d3d_position; every TEXCOORDn the pixel shader reads gets the D3D
    texture coordinate of the position ((x+1)/2, (1-y)/2, 0, 1), so (0,0) is the top-left of a
    full-screen triangle, and COLORn gets (0, 0, 0, 1). ``default_entry``: ``entry`` is
    fxc.exe's default, main (no -E; ``lower_entry_stage``'s message when it is missing)."""
    ir = L.lower_entry_stage(comp, entry, profile, diags, default_entry=default_entry)
    prog, block = write_program(comp, "", entry, target, [ir], diags, _sm(profile) < 4)
    if diags.has_errors:
        raise FxcError(diags)
    if ir.stage == "fragment" and default_vs:
        opts = G.options_for(target)
        code = G.default_vertex_shader([v for v in ir.inputs if v.kind == "varying"], opts,
                                       _POSITION, block=block)
        prog.vertex = StageSource("vertex", code, "fxc_default_vs", "vs_" + profile[3:])
        prog.attributes = [_attribute_info(_POSITION, opts.version)]
    return prog
