"""Lowering: one pass (or one entry function) -> a ``Program`` holding only what it reaches.

Input:  an ``api.Compilation`` (``module`` AST, ``checked`` side tables, optionally ``effect``),
        a technique and pass name (``lower_pass``) or an entry name and profile
        (``lower_entry``), a target and a ``Diagnostics`` sink.
Output: ``program.Program``: per-stage GLSL (``fxc.back.glsl``) plus reflection (uniforms with
        their D3D constant registers, samplers with texture units, vertex attributes, outputs).

Invariants (each one is tested):
- Dead-code elimination: a stage holds only the functions its entry reaches (transitively),
  the structs those use, the globals they read, the samplers they sample and the varyings of
  its entry's signature. ``Program.functions`` lists the HLSL functions kept.
- ``compile vs_2_0 VS(1.0, true)``: arguments bind, in order, to the entry's ``uniform``
  parameters as constants; unbound uniform parameters become uniforms named after them.
- Interface (fxc/program.py conventions): vertex inputs are attributes ``a_<SEMANTIC><n>``
  (explicit locations in reflection order; always float vectors, ints converted in main); varyings are ``v_<SEMANTIC><n>``, always ``vec4``
  (``ivec4`` flat for integers) so stages link whatever sizes each side declares (missing
  components read as (0, 0, 0, 1)); POSITION / SV_Position out -> ``gl_Position`` through
  ``fxc_d3d_position``; pixel inputs VPOS -> ``gl_FragCoord.xy - 0.5``, SV_Position/POSITION ->
  ``gl_FragCoord`` with w = 1/gl_FragCoord.w (D3D gives the clip w, GL its reciprocal), VFACE -> ``gl_FrontFacing ? 1 : -1``; outputs COLORn / SV_Targetn ->
  ``layout(location=n) out vec4 o_COLORn``, DEPTH / SV_Depth -> ``gl_FragDepth`` (D3D depth
  [0,1] is GL window depth [0,1] with the default glDepthRange, so the value is written as is).
  A pixel input the pass's vertex stage does not write reads (0, 0, 0, 1) (D3D9 leaves it
  undefined).
- Registers (``UniformInfo.registers``), SM1-3: the used uniforms of a stage are allocated in
  declaration order (then unbound uniform entry parameters), consecutive c# registers: scalars
  and vectors 1, a column_major RxC matrix C (one per column), row_major R (one per row), arrays
  one element after another, structs member by member; bool uniforms go to b# registers. Int
  uniforms are kept in c# (d3dcompiler puts them in i# only as loop counters; not modelled).
  SM4+: cbuffer packing (16-byte registers, no vector straddles a register, arrays and matrices
  start a register per element/column), with ``offset`` the 32-bit component offset. Each stage
  allocates its own (D3D9 vertex and pixel constant files are separate): ``stages`` and
  ``stage_registers`` give every stage's; ``registers`` is the vertex stage's when both read it.
- Samplers: units are assigned over the program in order of first use (vertex stage first);
  an SM4 ``Texture2D.Sample(SamplerState, ...)`` becomes one combined sampler per
  (texture, sampler) pair, named ``<texture>_<sampler>``; ``Load``/``GetDimensions`` use one named
  after the texture (``SamplerInfo.sampler`` is then "").
- Profile limits d3dcompiler enforces are errors (E0506): no bitwise operators below SM4
  (ints are floats), no tex*lod/tex*grad/ddx/ddy/VPOS/VFACE in ps_2_0, only tex*lod in a
  vertex shader and none below vs_3_0.
- SM4 ``Texture*``/``SamplerState`` parameters: every call binds them to globals (d3dcompiler
  inlines all calls), so each distinct binding gets its own copy of the function (``f``,
  ``f_s1``, ...) without those parameters, and its methods use the combined sampler of the
  bound pair. SM2/3 ``sampler2D`` parameters stay GLSL sampler parameters.
- Static locals become globals ``<function>_<name>_s`` (initialised once: they keep their
  value between calls). A pass with ``VertexShader = NULL`` gets a pass-through vertex stage
  (attributes POSITION0 and each varying the pixel shader reads, by semantic); one with
  ``PixelShader = NULL`` outputs the vertex COLOR0 (or white), as D3D9's fixed-function
  pixel stage does with default texture stage states.
- A pass's shaders are the Effect model's binding of it (``fxc.effect.binding``: the shader
  state followed through shader variables, ``CompileShader(...)`` and shader arrays, the entry
  and the bound ``compile`` arguments, resolved once when the Effect is built); lowering only
  reports what compiling finds (E0501, E0503, E0505). A shader-array index
  (``VertexShader = (vsArray[iIndex]);``) folds from constants and the parameter's default
  when the effect is built; D3DX re-evaluates it at each ``BeginPass``, fxc does not.
- ps_2_0 (and SM1) pixel shaders get at most 32 texture instructions after unrolling and
  inlining (a lower bound is counted, so nothing D3D accepts is rejected): E0506.
- ``compile`` arguments may be constants or globals named by identifier (NVIDIA's
  ``std_VS(WorldITXf, WvpXf)``): those bind the entry's uniform parameter to the global.
- Colours: vs_1_x/vs_2_x COLORn outputs are clamped to [0, 1] (D3D9 oD0/oD1); vs_3_0 and
  later are not.
- Integers: SM4+ ints are GLSL ints. In SM2/SM3 D3D emulates ints with floats, so ``int i =
  7/2`` is 3 (folded, or float division truncated on conversion); we use GLSL ints for those
  profiles too, which truncate toward zero the same way for values below 2^24.
"""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace
from typing import Any

from fxc.sema import entry_restrictions
from fxc.sema.semantics import canonical_semantic, split_semantic  # noqa: F401  (re-exported)
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.limits import DEFAULT as DEFAULT_LIMITS
from fxc.back import glsl as G
from fxc.back import glsl_namer as N
from fxc.program import AttributeInfo, OutputInfo, Program, SamplerInfo, StageSource, UniformInfo
# The pieces of lowering, one concern each; their names stay importable from here.
from fxc.ir.stage import (EntryArg, IOVar, SamplerBinding, Spec, StageIR,  # noqa: F401
                          _sm, _stage_of, varying_location)
from fxc.ir.passes import _entry, model, report_binding, stage_entry
from fxc.effect.binding import SHADER_PROFILES, StageBinding, find_binding
from fxc.ir.registers import (_uniform_infos, _used_elements, _value_bools,  # noqa: F401
                              allocate_registers)
from fxc.ir.builder import _StageBuilder
from fxc.effect.fixed_function import plan as plan_fixed_function



CODES.update({
    "E0501": "cannot lower this construct to the target",
    "E0502": "pass or technique not found",
    "E0503": "shader entry point not found",
    "E0504": "invalid shader interface (semantics)",
    "E0505": "bad compile arguments",
    "E0506": "not supported by the shader profile",
    "W0506": "loop runs more iterations than the loop-trips limit",
    "E0515": "a function the shader calls is declared but never defined",
})



def _lower_stage(comp: Any, effect: Any, entry: FuncSym, profile: str, bound: list[Any],
                 target: str, diags: Diagnostics, vs_outputs: set[str] | None) -> StageIR | None:
    """``effect``: the model whose samplers say which texture each samples (``Texture = <t>``,
    resolved once by fxc.effect.build)."""
    cm: CheckedModule = comp.checked
    # What D3D refuses in the code this stage compiles, at this profile (division by a
    # constant zero, calls of undefined functions, static samplers ...): reported once, here.
    errors = len(diags.errors)
    folded = entry_restrictions.check_entry(cm, entry, profile, diags)
    if len(diags.errors) > errors:
        return None
    opts = G.options_for(target)
    ir = _StageBuilder(cm, entry, profile, diags, bound, opts, vs_outputs,
                       {smp.name: smp for smp in effect.samplers},
                       getattr(comp, "limits", DEFAULT_LIMITS)).build()
    if ir is not None:
        ir.folded = folded
    return ir



def _program(comp: Any, technique: str, pass_name: str, target: str,
             stages: list[StageIR], diags: Diagnostics, half_pixel: bool,
             probe: bool = False, source_maps: dict[int, Any] | None = None) -> Program:
    cm: CheckedModule = comp.checked
    opts = G.options_for(target)
    prog = Program(technique, pass_name, target, half_pixel=half_pixel)
    unit = 0
    seen_samplers: dict[str, SamplerBinding] = {}
    for ir in stages:
        for b in ir.samplers:
            name = N.sampler_name(b)
            if name in seen_samplers:
                b.unit = seen_samplers[name].unit
                continue
            b.unit = unit
            unit += 1
            seen_samplers[name] = b
            prog.samplers.append(SamplerInfo(name, b.sampler, b.texture, b.kind, b.unit, b.shadow,
                                            b.pair))
    by_name: dict[str, UniformInfo] = {}
    buffers: dict[str, list[VarSym]] = {}
    for sym in cm.global_order:
        if sym.buffer is not None and sym.kind == "global":
            buffers.setdefault(sym.buffer, []).append(sym)
    for ir in stages:
        regs = allocate_registers(ir.uniforms + ir.param_uniforms, ir.profile,
                                  _used_elements(ir), _value_bools(ir), buffers)
        stage_key = "vertex" if ir.stage == "vertex" else "pixel"
        for s in ir.uniforms + ir.param_uniforms:
            rs, first, count, off = regs[id(s)]
            for info in _uniform_infos(ir.names[id(s)], s.name, s.type, s.row_major, rs, first,
                                       off, _sm(ir.profile), count):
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
            union.setdefault(ir.names[id(s)], s)
    for ir in stages:
        ir.block_members = [(s, n) for n, s in union.items()]
    for ir in stages:
        try:
            wopts = replace(opts, probe_inputs=True) if probe and ir.stage == "fragment" else opts
            # a generated fixed-function stage has its own module (ir.cm) and source
            code, line_map = G.write_stage(ir, ir.cm, wopts, (source_maps or {}).get(
                id(ir), comp.module.source_map))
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
            prog.attributes = [AttributeInfo(N.io_name(v, opts.version), v.semantic,
                                             _attribute_type(v), v.location)
                               for v in ir.inputs if v.kind == "attribute"]
        else:
            prog.fragment = src
            prog.outputs = [OutputInfo(N.io_name(v, opts.version), v.semantic, str(v.type),
                                       v.location) for v in ir.outputs]
    return prog



def _attribute_type(v: IOVar) -> str:
    """The reflected type of a vertex attribute: declared as a float vector (D3D9 converts
    UBYTE4/SHORT vertex data to float)."""
    decl = N.io_decl_type(v) or "vec4"
    return "float" if decl == "float" else f"float{decl[3:]}"


def lower_pass(comp: Any, technique: str, pass_name: str, target: str,
               diags: Diagnostics, probe: bool = False) -> Program:
    """Lower one pass of ``comp`` for ``target`` (glsl330, glsl450, essl300; the other targets
    get GLSL 450 that fxc.back.targets converts). ``probe``: the fragment stage reads its
    varyings from textures (``GlslOptions.probe_inputs``, listed in ``StageSource.probes``),
    for the accuracy probe."""
    cm: CheckedModule | None = comp.checked
    if cm is None:
        from fxc.sema.check import check
        cm = comp.checked = check(comp.module, diags)
    effect = model(comp)
    pb = find_binding(effect, technique, pass_name)
    if pb is None:
        diags.error("E0502", f"no pass '{pass_name}' in technique '{technique}'")
        raise FxcError(diags)
    p = pb.node
    shaders = report_binding(pb, diags)
    ff = _fixed_function_plan(comp, technique, pass_name)
    stages: list[StageIR] = []
    source_maps: dict[int, Any] = {}
    vs_outputs: set[str] | None = None
    half_pixel = True
    generated: Any = None
    for stage in ("vertex", "fragment"):
        if ff is not None and (ff.vertex if stage == "vertex" else ff.pixel):
            # A fixed-function stage: the equivalent HLSL, lowered by the normal path
            if generated is None:
                ps_reads = _pixel_reads(comp, effect, cm, shaders.get("pixel"), target) \
                    if stage == "vertex" else None
                generated = _fixed_function_module(comp, ff, p, f"{technique}/{pass_name}",
                                                   ps_reads, vs_outputs, diags)
                if generated is None:
                    break
            gen, gcomp = generated
            gcm = gcomp.checked
            from fxc.ir import fixed_function as FF   # only a fixed-function pass needs it
            name = FF.VS_ENTRY if stage == "vertex" else FF.PS_ENTRY
            entry = _entry(gcm, name, None, diags)
            profile = "vs_3_0" if stage == "vertex" else "ps_3_0"
            ir = _lower_stage(gcomp, model(gcomp), entry, profile, [], target, diags,
                              vs_outputs if stage == "fragment" else None) if entry else None
            if ir is None:
                continue
            source_maps[id(ir)] = gcomp.module.source_map
        else:
            sb = shaders.get("vertex" if stage == "vertex" else "pixel")
            ce = sb.compile if sb is not None else None
            if sb is None or ce is None:
                continue
            entry = stage_entry(sb, diags)
            if entry is None:
                continue
            if _sm(ce.profile) >= 4:
                half_pixel = False
            ir = _lower_stage(comp, effect, entry, ce.profile, list(sb.args), target, diags,
                              vs_outputs if stage == "fragment" else None)
            if ir is None:
                continue
        if stage == "vertex":
            vs_outputs = {o.semantic for o in ir.outputs}
        stages.append(ir)
    if len(stages) == 2:
        # D3D interpolates as the pixel shader's input declares; GLSL 330 wants both sides
        # to say the same, so the vertex outputs take the pixel inputs' qualifiers.
        ps_interp = {v.semantic: v.interpolation for v in stages[1].inputs}
        for v in stages[0].outputs:
            v.interpolation = ps_interp.get(v.semantic, v.interpolation)
    if diags.has_errors:
        raise FxcError(diags)
    prog = _program(comp, technique, pass_name, target, stages, diags, half_pixel, probe,
                    source_maps)
    if diags.has_errors:
        raise FxcError(diags)
    if generated is not None:
        for smp in prog.samplers:    # a stage's Texture[n]: the pass's MinFilter[n] ... apply
            smp.states = dict(generated[0].sampler_states.get(smp.sampler, {}))
    if prog.fragment is None and prog.vertex is not None:
        # PixelShader = NULL: D3D9's fixed-function pixel stage with default texture stage
        # states outputs the interpolated diffuse colour (COLOR0), or white without one.
        has_color = any(o.semantic == "COLOR0" for o in stages[0].outputs)
        prog.fragment = StageSource("fragment", G.default_fragment_shader(has_color,
                                                                          G.options_for(target)),
                                    "fxc_default_ps", "ps_" + stages[0].profile[3:])
        prog.outputs = [OutputInfo("o_COLOR0", "COLOR0", "float4", 0)]
    if prog.vertex is None and prog.fragment is not None:
        # VertexShader = NULL (or absent): D3D9's fixed-function vertex stage with identity
        # transforms passes position and the vertex's own texcoords/colours through.
        ps_ir = stages[-1]
        ins = [v for v in ps_ir.inputs if v.kind == "varying" and not v.flat]
        code = G.default_vertex_shader(ins, G.options_for(target), from_attributes=True,
                                       block=ps_ir.block_decls)
        prog.vertex = StageSource("vertex", code, "fxc_default_vs", "vs_" + ps_ir.profile[3:])
        prog.attributes = [AttributeInfo("a_POSITION0", "POSITION0", "float4", 0)] + [
            AttributeInfo(f"a_{v.semantic}", v.semantic, "float4", i + 1) for i, v in enumerate(ins)]
    return prog


def _fixed_function_plan(comp: Any, technique: str, pass_name: str) -> Any:
    """The pass's fixed-function configuration when it generates a stage, else None."""
    effect = comp.effect
    if effect is None:
        return None
    try:
        mp = effect.technique(technique).pass_(pass_name)
    except KeyError:
        return None
    ff = plan_fixed_function(mp)
    return ff if ff.vertex or ff.pixel else None


def _pixel_reads(comp: Any, effect: Any, cm: CheckedModule, sb: StageBinding | None,
                 target: str) -> list[str] | None:
    """The inputs of the pass's HLSL pixel shader (what a generated vertex stage must write);
    lowered once on the side, its diagnostics dropped (the real lowering reports them)."""
    ce = sb.compile if sb is not None else None
    if sb is None or ce is None or sb.entry is None:
        return None
    scratch = Diagnostics()
    ir = _lower_stage(comp, effect, sb.entry, ce.profile, list(sb.args), target, scratch, None)
    return [v.semantic for v in ir.inputs] if ir is not None else None


def _fixed_function_module(comp: Any, ff: Any, p: Any, where: str, ps_reads: list[str] | None,
                           vs_outputs: set[str] | None, diags: Diagnostics) -> Any:
    """(Generated, a compilation-like record of its checked module), or None after E0501."""
    from fxc.ir import fixed_function as FF
    gen = FF.generate(ff, comp.effect, ps_reads, vs_outputs)
    module, gcm, errors = FF.compile_source(gen, where)
    for msg in gen.problems:
        diags.warning("W0301", f"fixed-function pass '{where}': {msg}", p.span)
    if errors or gcm is None:
        diags.error("E0501", f"fixed-function pass '{where}': the generated shader does not "
                    f"compile (an fxc bug): {errors[0] if errors else 'no module'}", p.span)
        return None
    return gen, SimpleNamespace(checked=gcm, module=module, effect=None,
                                limits=getattr(comp, "limits", DEFAULT_LIMITS))


def _check_entry_profile(profile: str, diags: Diagnostics) -> None:
    """E0315 unless ``profile`` is a vertex or pixel profile d3dcompiler knows: the profile of
    ``-E`` comes from the command line, not through an effect's ``compile`` (binding.py checks
    those), and without this ``ps_9_9`` compiled as if it were ps_3_0."""
    p = profile.lower()
    if p in SHADER_PROFILES["vs"] or p in SHADER_PROFILES["ps"]:
        return
    known = [q for qs in SHADER_PROFILES.values() for q in qs]
    if p in known:
        why = "fxc compiles vertex and pixel shaders only (vs_*, ps_*)"
    elif p.startswith("fx_"):
        why = "it is an effect profile, not a shader profile (compile the effect without -E)"
    else:
        why = ("it is not a shader profile; vertex: " + ", ".join(SHADER_PROFILES["vs"])
               + "; pixel: " + ", ".join(SHADER_PROFILES["ps"]))
    diags.error("E0315", f"cannot compile an entry point with profile '{profile}': {why}")
    raise FxcError(diags)


def lower_entry(comp: Any, entry: str, profile: str, target: str, diags: Diagnostics,
                default_vs: bool = True) -> Program:
    """Compile one function like ``fxc.exe -E entry -T profile``. For a pixel entry with
    ``default_vs`` a pass-through vertex shader is added: attribute POSITION0 (vec4) goes to
    gl_Position through fxc_d3d_position; every TEXCOORDn the pixel shader reads gets the D3D
    texture coordinate of the position ((x+1)/2, (1-y)/2, 0, 1), so (0,0) is the top-left of a
    full-screen triangle, and COLORn gets (0, 0, 0, 1)."""
    _check_entry_profile(profile, diags)
    cm: CheckedModule | None = comp.checked
    if cm is None:
        from fxc.sema.check import check
        cm = comp.checked = check(comp.module, diags)
    f = _entry(cm, entry, None, diags)
    if f is None:
        raise FxcError(diags)
    ir = _lower_stage(comp, model(comp), f, profile, [], target, diags, None)
    if diags.has_errors or ir is None:
        raise FxcError(diags)
    prog = _program(comp, "", entry, target, [ir], diags, _sm(profile) < 4)
    if diags.has_errors:
        raise FxcError(diags)
    if ir.stage == "fragment" and default_vs:
        opts = G.options_for(target)
        code = G.default_vertex_shader([v for v in ir.inputs if v.kind == "varying"], opts,
                                       block=ir.block_decls)
        prog.vertex = StageSource("vertex", code, "fxc_default_vs", "vs_" + profile[3:])
        prog.attributes = [AttributeInfo("a_POSITION0", "POSITION0", "float4", 0)]
    return prog
