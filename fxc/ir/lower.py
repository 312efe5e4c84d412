"""Lowering: one pass (or one entry function) -> the stage IR of what it reaches.

Input:  an ``api.Compilation`` (``module`` AST, ``checked`` side tables, optionally ``effect``),
        a technique and pass name (``lower_pass_stages``), an entry name and profile
        (``lower_entry_stage``) or a D3DX texture fill function (``lower_fill_stage``,
        profile tx_1_0, run by fxc/analysis/procedural.py) and a ``Diagnostics`` sink.
Output: ``LoweredPass`` (the pass's ``StageIR``s, vertex first, and what the back end needs
        besides: source maps of generated stages, the half-pixel rule, fixed-function
        sampler states) or one ``StageIR``. Nothing here depends on the target: the GLSL
        back end (fxc/back/glsl/program.py ``lower_pass`` / ``lower_entry``) names and writes
        them into a ``program.Program``; the float64 interpreter (fxc/analysis/interp.py)
        runs the same records.

Invariants (each one is tested):
- Dead-code elimination: a stage holds only the functions its entry reaches (transitively),
  the structs those use, the globals they read, the samplers they sample and the varyings of
  its entry's signature. ``Program.functions`` lists the HLSL functions kept.
- ``compile vs_2_0 VS(1.0, true)``: arguments bind, in order, to the entry's ``uniform``
  parameters as constants; unbound uniform parameters become uniforms of their own.
- Interface: vertex inputs are attributes, pixel outputs colour targets, between them
  varyings located by semantic alone; POSITION / SV_Position out, VPOS, VFACE, DEPTH ... are
  built-ins (``IOVar.builtin``). A pixel input the pass's vertex stage does not write is
  ``missing`` (reads (0, 0, 0, 1); D3D9 leaves it undefined). Both stages of a pass get the
  pixel inputs' interpolation modes.
- A shader is lowered once per compilation: passes that compile the same entry with the same
  profile and no bound arguments (a vertex shader shared by every pass), or with bound
  arguments that fold to the same values and name the same globals (``_bound_key``; a
  lowering that reported anything is not shared), share one ``StageIR`` and replay its
  diagnostics (``_lower_stage_once``); a shared ``StageIR`` is never mutated (the
  interpolation modes above go on a copy).
- Registers (``UniformInfo.registers``), SM1-3: the used uniforms of a stage are allocated in
  declaration order (then unbound uniform entry parameters), consecutive c# registers: scalars
  and vectors 1, a column_major RxC matrix C (one per column), row_major R (one per row), arrays
  one element after another, structs member by member; bool uniforms go to b# registers. Int
  uniforms are kept in c# (d3dcompiler puts them in i# only as loop counters; not modelled).
  SM4+: cbuffer packing (16-byte registers, no vector straddles a register, arrays and matrices
  start a register per element/column), with ``offset`` the 32-bit component offset. Each stage
  allocates its own (D3D9 vertex and pixel constant files are separate): ``stages`` and
  ``stage_registers`` give every stage's; ``registers`` is the vertex stage's when both read it.
- Samplers: an SM4 ``Texture2D.Sample(SamplerState, ...)`` becomes one combined sampler per
  (texture, sampler) pair; ``Load``/``GetDimensions`` use one for the texture alone.
- Profile limits d3dcompiler enforces are errors (E0506): no bitwise operators below SM4
  (ints are floats), no tex*lod/tex*grad/ddx/ddy/VPOS/VFACE in ps_2_0, only tex*lod in a
  vertex shader and none below vs_3_0.
- SM4 ``Texture*``/``SamplerState`` parameters: every call binds them to globals (d3dcompiler
  inlines all calls), so each distinct binding gets its own copy of the function (``Spec``)
  without those parameters, and its methods use the combined sampler of the bound pair.
  SM2/3 ``sampler2D`` parameters stay sampler parameters.
- Static locals become globals (initialised once: they keep their value between calls). A
  pass with ``VertexShader = NULL`` gets a pass-through vertex stage (attributes POSITION0
  and each varying the pixel shader reads, by semantic); one with ``PixelShader = NULL``
  outputs the vertex COLOR0 (or white), as D3D9's fixed-function pixel stage does with
  default texture stage states (both written by the back end).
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
- Colours: vs_1_x/vs_2_x COLORn outputs are clamped to [0, 1] (D3D9 oD0/oD1;
  ``IOVar.saturate``, which the writer and the interpreter read); vs_3_0 and later are not.
- Integers: SM4+ ints are GLSL ints. In SM2/SM3 D3D emulates ints with floats, so ``int i =
  7/2`` is 3 (folded, or float division truncated on conversion); we use GLSL ints for those
  profiles too, which truncate toward zero the same way for values below 2^24.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import SimpleNamespace
from typing import Any

from fxc.sema import entry_restrictions
from fxc.sema.check import CheckedModule, FuncSym
from fxc.diagnostics import CODES, Diagnostics, FxcError, suggest
from fxc.limits import DEFAULT as DEFAULT_LIMITS
# The pieces of lowering, one concern each (import their names from them, not from here).
from fxc.ir.stage import IOVar, Spec, StageIR, _sm
from fxc.ir.passes import _entry, model, report_binding, stage_entry
from fxc.effect.binding import SHADER_PROFILES, StageBinding, find_binding
from fxc.ir.builder import _StageBuilder
from fxc.sema.preshader import DERIVED
from fxc.front import ast
from fxc.effect.fixed_function import plan as plan_fixed_function



CODES.update({
    "E0501": "cannot lower this construct to the target",
    "E0502": "pass or technique not found",
    "E0503": "shader entry point not found",
    "E0504": "invalid shader interface (semantics)",
    "E0505": "bad compile arguments",
    "E0506": "not supported by the shader profile",
    "W0506": "loop runs more iterations than the loop-trips limit",
    "W0507": "more samplers than the profile's sampler registers",
    "W0508": "pixel shader input that no vertex shader output of the pass writes",
    "E0515": "a function the shader calls is declared but never defined",
})


@dataclass(slots=True)
class LoweredPass:
    """The stages of one pass (vertex first; either may be absent) and what writing them
    needs besides the IR."""
    technique: str
    pass_name: str
    stages: list[StageIR] = field(default_factory=list)
    # id(StageIR) -> the source map of a generated fixed-function stage (its own module)
    source_maps: dict[int, Any] = field(default_factory=dict)
    half_pixel: bool = True                  # D3D9 rasterisation (no SM4+ stage)
    # A generated fixed-function stage's sampler states, by its sampler name (else None)
    sampler_states: dict[str, Any] | None = None


def _lower_stage(comp: Any, effect: Any, entry: FuncSym, profile: str, bound: list[Any],
                 diags: Diagnostics, vs_outputs: set[str] | None) -> StageIR | None:
    """``effect``: the model whose samplers say which texture each samples (``Texture = <t>``,
    resolved once by fxc.effect.build)."""
    cm: CheckedModule = comp.checked
    # What D3D refuses in the code this stage compiles, at this profile (division by a
    # constant zero, calls of undefined functions, static samplers ...): reported once, here.
    errors = len(diags.errors)
    folded = entry_restrictions.check_entry(cm, entry, profile, diags)
    if len(diags.errors) > errors:
        return None
    ir = _StageBuilder(cm, entry, profile, diags, bound, vs_outputs,
                       {smp.name: smp for smp in effect.samplers},
                       getattr(comp, "limits", DEFAULT_LIMITS)).build()
    if ir is not None:
        ir.folded = folded
    return ir


def _lower_stage_once(comp: Any, effect: Any, entry: FuncSym, profile: str, bound: list[Any],
                      diags: Diagnostics, vs_outputs: set[str] | None) -> StageIR | None:
    """``_lower_stage``, remembered in ``comp.stages``: a technique's passes mostly share
    their vertex shader, and lowering (with the entry checks) was a fifth of a batch's lowering
    done again. The result depends only on the key (the compilation's checked module and
    effect model are fixed), and the diagnostics it made are replayed into each caller's
    ``diags`` so every pass reports what it did before. Bound ``compile`` arguments are AST
    expressions of the pass: the stage reads of them only their folded values and the names
    of the globals they pass (``_bound_key``), so those are the key; a stage whose lowering
    reported something (which may be located at the pass's own arguments) or whose
    arguments are preshaders (lowered as expressions) is lowered each time."""
    memo: dict | None = getattr(comp, "stages", None)      # None: a generated module
    args = _bound_key(bound) if memo is not None else None
    if memo is None or args is None:
        return _lower_stage(comp, effect, entry, profile, bound, diags, vs_outputs)
    key = (id(entry), profile, None if vs_outputs is None else frozenset(vs_outputs), args)
    hit = memo.get(key)
    if hit is None:
        made = Diagnostics(source_map=diags.source_map)
        ir = _lower_stage(comp, effect, entry, profile, bound, made, vs_outputs)
        if bound and made.items:
            diags.extend(made)
            return ir
        hit = memo[key] = (ir, made, entry)       # entry: keeps id(entry) from being reused
    diags.extend(hit[1])
    return hit[0]


_PLAIN = (bool, int, float, str)


def _bound_key(bound: list[Any]) -> tuple[Any, ...] | None:
    """What lowering reads of bound ``compile`` arguments: per argument the global an
    identifier names and the folded value, exactly (type and repr: 0.0 and -0.0, 1 and 1.0
    differ); None where an argument is a preshader (``DERIVED``) or its value is not a
    plain number, string or list of them."""
    out = []
    for expr, value in bound:
        if value is DERIVED:
            return None
        if value is not None and not isinstance(value, _PLAIN) and not (
                type(value) is list and all(isinstance(x, _PLAIN) for x in value)):
            return None
        out.append((expr.name if isinstance(expr, ast.Ident) else None,
                    type(value).__name__, repr(value)))
    return tuple(out)


def _checked(comp: Any, diags: Diagnostics) -> CheckedModule:
    cm: CheckedModule | None = comp.checked
    if cm is None:
        from fxc.sema.check import check
        cm = comp.checked = check(comp.module, diags)
    return cm


def lower_pass_stages(comp: Any, technique: str, pass_name: str,
                      diags: Diagnostics) -> LoweredPass:
    """The stage IR of one pass of ``comp``; raises ``FxcError`` after any error."""
    cm = _checked(comp, diags)
    effect = model(comp)
    pb = find_binding(effect, technique, pass_name)
    if pb is None:
        diags.error("E0502", f"no pass '{pass_name}' in technique '{technique}'")
        raise FxcError(diags)
    p = pb.node
    shaders = report_binding(pb, diags)
    ff = _fixed_function_plan(comp, technique, pass_name)
    out = LoweredPass(technique, pass_name)
    stages = out.stages
    vs_outputs: set[str] | None = None
    own_vs: StageIR | None = None       # the pass's HLSL vertex shader (not a generated one)
    generated: Any = None
    for stage in ("vertex", "fragment"):
        if ff is not None and (ff.vertex if stage == "vertex" else ff.pixel):
            # A fixed-function stage: the equivalent HLSL, lowered by the normal path
            if generated is None:
                ps_reads = _pixel_reads(comp, effect, cm, shaders.get("pixel")) \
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
            ir = _lower_stage(gcomp, model(gcomp), entry, profile, [], diags,
                              vs_outputs if stage == "fragment" else None) if entry else None
            if ir is None:
                continue
            out.source_maps[id(ir)] = gcomp.module.source_map
        else:
            sb = shaders.get("vertex" if stage == "vertex" else "pixel")
            ce = sb.compile if sb is not None else None
            if sb is None or ce is None:
                continue
            entry = stage_entry(sb, diags)
            if entry is None:
                continue
            if _sm(ce.profile) >= 4:
                out.half_pixel = False
            ir = _lower_stage_once(comp, effect, entry, ce.profile, list(sb.args), diags,
                                   vs_outputs if stage == "fragment" else None)
            if ir is None:
                continue
            if stage == "vertex":
                own_vs = ir
        if stage == "vertex":
            vs_outputs = {o.semantic for o in ir.outputs}
        stages.append(ir)
    if own_vs is not None and len(stages) == 2:
        _unwritten_inputs(own_vs, stages[1], f"{technique}/{pass_name}", diags)
    if len(stages) == 2:
        # D3D interpolates as the pixel shader's input declares; GLSL 330 wants both sides
        # to say the same, so the vertex outputs take the pixel inputs' qualifiers.
        ps_interp = {v.semantic: v.interpolation for v in stages[1].inputs}
        vs = stages[0]
        outs = [v if ps_interp.get(v.semantic, v.interpolation) == v.interpolation
                else replace(v, interpolation=ps_interp[v.semantic]) for v in vs.outputs]
        if any(a is not b for a, b in zip(outs, vs.outputs)):
            # A copy: the vertex stage may be shared with other passes (_lower_stage_once)
            stages[0] = replace(vs, outputs=outs)
            if id(vs) in out.source_maps:
                out.source_maps[id(stages[0])] = out.source_maps.pop(id(vs))
    if generated is not None:
        out.sampler_states = generated[0].sampler_states
    if diags.has_errors:
        raise FxcError(diags)
    return out


def _unwritten_inputs(vs: StageIR, ps: StageIR, where: str, diags: Diagnostics) -> None:
    """W0508 at each pixel input's semantic that the pass's own vertex shader does not write
    (a misspelt semantic on either side, most often): it reads (0, 0, 0, 1). A generated
    vertex stage (no VertexShader, or NULL) writes every TEXCOORDn the pixel shader reads, so
    it is never asked."""
    writes = ", ".join(o.semantic for o in vs.outputs)
    for v in ps.inputs:
        # An SV_ value (SV_PrimitiveID, SV_Coverage, ...) comes from the pipeline, not from a
        # vertex shader output. "declares": the input may be one the shader never reads
        # (nothing here knows which are read).
        if v.missing and not v.semantic.startswith("SV_"):
            as_d3d9 = ", as D3D9 does for a texture coordinate" \
                if v.semantic.startswith("TEXCOORD") else ""
            diags.warning("W0508", f"pass {where}: no vertex shader output of the pass writes "
                          f"{v.semantic}, which pixel shader '{ps.entry.name}' declares: fxc "
                          f"feeds it (0, 0, 0, 1){as_d3d9} "
                          f"(vertex shader '{vs.entry.name}' writes {writes})",
                          v.span or ps.entry.decl.span)


def _fixed_function_plan(comp: Any, technique: str, pass_name: str) -> Any:
    """The pass's fixed-function configuration when it generates a stage, else None."""
    effect = comp.effect
    if effect is None:
        return None
    try:
        mp = effect.technique(technique).pass_(pass_name)
    except KeyError:
        return None
    # the builder's plan of the pass (the binding's, like its shaders), else made here
    pb = mp._binding
    ff = pb.ff_plan if pb is not None and pb.ff_plan is not None else plan_fixed_function(mp)
    return ff if ff.vertex or ff.pixel else None


def _pixel_reads(comp: Any, effect: Any, cm: CheckedModule,
                 sb: StageBinding | None) -> list[str] | None:
    """The inputs of the pass's HLSL pixel shader (what a generated vertex stage must write);
    lowered once on the side, its diagnostics dropped (the real lowering reports them)."""
    ce = sb.compile if sb is not None else None
    if sb is None or ce is None or sb.entry is None:
        return None
    scratch = Diagnostics()
    ir = _lower_stage(comp, effect, sb.entry, ce.profile, list(sb.args), scratch, None)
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


def lower_entry_stage(comp: Any, entry: str, profile: str, diags: Diagnostics, *,
                      default_entry: bool = False) -> StageIR:
    """The stage IR of one function compiled like ``fxc.exe -E entry -T profile`` (with
    ``default_entry``, ``entry`` is main, fxc.exe's when -E is not given); raises
    ``FxcError`` after any error."""
    _check_entry_profile(profile, diags)
    cm = _checked(comp, diags)
    f = cm.entry(entry)
    if f is None:
        have = [n for n, fs in cm.functions.items() if any(x.decl.body is not None for x in fs)]
        path = getattr(comp, "path", "the effect")
        if default_entry:
            # nothing on the command line names main: the effect lacks what fxc.exe's default
            # asks of it, so the error is the effect's, at its top
            from fxc.source import Origin
            diags.error("E0503", f"no function '{entry}', the entry point when /E is not given "
                                 "(as fxc.exe's): name one with /E (functions: "
                                 f"{', '.join(have) or 'none'})", Origin(path, 1, 1))
            raise FxcError(diags)
        # -E names a function from the command line: no caret to show, so the message says
        # which file was searched and what it does define (the nearest name first).
        hint = suggest(entry, have)
        diags.error("E0503", f"shader entry point '{entry}' is not defined in {path} (functions: "
                             f"{', '.join(have) or 'none'}){hint}")
        raise FxcError(diags)
    ir = _lower_stage(comp, model(comp), f, profile, [], diags, None)
    if diags.has_errors or ir is None:
        raise FxcError(diags)
    return ir


def lower_fill_stage(comp: Any, entry: str, diags: Diagnostics) -> StageIR:
    """The stage IR of a D3DX texture fill function (``texture t < string function = "f"; >``:
    D3DXFillTexture runs it on the CPU per texel, profile ``tx_1_0``): its inputs POSITION
    (the texel centre) and PSIZE (the texel size), its output COLOR. Raises ``FxcError``
    after any error."""
    cm = _checked(comp, diags)
    f = cm.entry(entry)
    if f is None:
        diags.error("E0503", f"texture fill function '{entry}' is not defined")
        raise FxcError(diags)
    ir = _lower_stage(comp, model(comp), f, "tx_1_0", [], diags, None)
    if diags.has_errors or ir is None:
        raise FxcError(diags)
    return ir
