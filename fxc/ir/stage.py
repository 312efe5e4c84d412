"""The stage IR: the records one lowered stage is made of, and the small profile/semantic
helpers every lowering module shares.

Input:  nothing (pure data definitions; filled by ``fxc.ir.builder``, read by ``fxc.back.glsl.writer``).
Output: ``StageIR`` (one stage: reached functions, structs, uniforms, samplers, interface
        variables, entry arguments, function copies), ``IOVar``, ``SamplerBinding``,
        ``EntryArg``, ``Spec``; ``_stage_of`` (profile -> 'vertex' / 'fragment'), ``_sm`` (profile -> shader model).
What the IR holds: the checked functions a stage reaches (their bodies stay the checked AST;
        every implicit conversion in them is the checker's record, ``cm.implicit`` /
        ``cm.copy_back`` / ``cm.components`` / ``cm.init_lists`` / ``cm.op_types``, which the
        writers and the interpreter read; a compile argument naming a global carries its
        record in ``EntryArg.conv``, an interface variable the conversion between its
        register and the entry's view in ``IOVar.conv``), the globals, samplers
        and interface variables by semantic, kind and type (an attribute's index in the vertex
        input signature, a colour target's render-target index), and the entry's arguments by
        value. No target names: functions, globals, structs, samplers
        and interface variables are held by their source identity (the checker's symbols,
        HLSL names, semantics and roles); a back end spells them with its namer (GLSL:
        fxc/back/glsl/namer.py ``name_stage``), so one IR can feed several writers.
Invariants: the records hold no behaviour and no target decision: no target spelling
        (tests/test_architecture.py checks every string an IR holds), no texture unit and no
        varying location (varyings link by semantic, as in D3D; a back end numbers them, GLSL:
        ``glsl.namer.io_location``); a writer reads the IR and never changes it (a test
        compares an IR before and after writing it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from fxc.front import ast
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.symbols import Convert
from fxc.sema.consteval import Const
from fxc.sema.entry_restrictions import shader_model
from fxc.sema.types import StructType, Type


@dataclass(slots=True)
class IOVar:
    """One interface variable of a stage (attribute, varying, built-in or colour target), by
    role and semantic; its name and declaration in a target are the namer's."""
    semantic: str                 # canonical: 'POSITION0', 'TEXCOORD1', 'COLOR0', 'DEPTH0', 'VPOS0'
    kind: str                     # 'attribute' (vertex input), 'varying' (vertex output or
                                  # pixel input), 'target' (pixel colour output), 'builtin'
    type: Type                    # the HLSL type of the entry's view of it
    path: tuple[Any, ...]         # (param index | 'ret', field names / row indices ...)
    builtin: str = ""             # kind 'builtin': 'vertex_id', 'instance_id', 'position',
                                  # 'point_size', 'depth', 'frag_position', 'vpos', 'vface',
                                  # 'front_facing', 'sample_index'
    # kind 'attribute': its index in the vertex input signature; kind 'target': the render
    # target index (COLORn / SV_Targetn); none for a varying (it links by semantic).
    location: int = 0
    flat: bool = False
    missing: bool = False         # pixel input no vertex output provides: reads (0,0,0,1)
    interpolation: str = ""       # mode: 'flat' (nointerpolation), 'noperspective',
                                  # 'centroid', 'sample', '' (perspective-correct)
    # The conversion between the interface's register and the entry's view (kind 'input':
    # register -> ``type``; 'output': ``type`` -> register), decided once by
    # ``fxc.ir.interface.interface_var``; the writers apply it.
    conv: Convert | None = None
    # An output register that saturates to [0, 1] as it is written: vs_1_x / vs_2_x COLORn
    # (D3D9's oD0/oD1 colour registers); decided by ``fxc.ir.interface`` only.
    saturate: bool = False
    # Where its semantic is written (a Span; None where not known): a diagnostic about the
    # semantic (a profile's, a missing vertex output) is reported there.
    span: Any = field(default=None, compare=False, repr=False)


@dataclass(slots=True)
class SamplerBinding:
    """A sampler the stage samples through: an effect sampler, or (``pair``) an SM4 texture
    object with the sampler state a method call names. Source names only: ``sampler`` and
    ``texture`` as HLSL spells them (``s[1]`` for an element of a sampler array)."""
    sampler: str                  # effect sampler name ('' for none)
    texture: str | None
    kind: str
    shadow: bool = False
    pair: bool = False
    # The symbol the code names it by (a sampler global, or the ``fxc.sema.objects.element_sym``
    # of a sampler-array element); None for a (texture, sampler state) pair.
    symbol: VarSym | None = None
    element: bool = False         # an element of a sampler array
    # The sampler state it samples with: the Effect's ``Sampler.states`` as fxc.effect.build
    # resolves them (canonical D3D9 names: MinFilter, AddressU...; a SamplerState keeps its
    # D3D10 names), of the sampler, of its array for an element, of the SamplerState for a
    # pair; empty where the effect declares none. The interpreter samples with these.
    states: dict[str, Any] = field(default_factory=dict)


@dataclass(slots=True)
class EntryArg:
    """How one parameter of the entry function is supplied: a compile-time constant, a uniform,
    a derived expression or a stage input/output."""
    kind: str                     # 'const', 'uniform', 'derived', 'in', 'out', 'inout'
    param: VarSym
    value: Const | None = None    # const: the folded compile argument
    source: VarSym | None = None  # const: the global a compile argument names
    expr: ast.Expr | None = None  # derived: the compile argument, written into main()
    conv: Convert | None = None   # const with a source: the checker's conversion of the
                                  # compile argument to the parameter (kind 'compile')


@dataclass(eq=False, slots=True)
class Spec:
    """One emitted copy of a function: SM4 texture/sampler parameters bound to globals (one
    per ``fxc.sema.reach.Copy`` the stage's walk meets)."""
    func: FuncSym
    binding: dict[int, VarSym]                   # id(param) -> global
    calls: dict[int, "Spec"] = field(default_factory=dict)    # id(ast.Call) -> callee copy


@dataclass(slots=True)
class StageIR:
    """One stage lowered for emission: the reached functions and structs, uniforms, samplers,
    inputs and outputs, and the entry's arguments."""
    stage: str
    profile: str
    entry: FuncSym
    cm: CheckedModule
    functions: list[FuncSym] = field(default_factory=list)
    structs: list[StructType] = field(default_factory=list)
    uniforms: list[VarSym] = field(default_factory=list)
    param_uniforms: list[VarSym] = field(default_factory=list)
    statics: list[VarSym] = field(default_factory=list)
    samplers: list[SamplerBinding] = field(default_factory=list)
    inputs: list[IOVar] = field(default_factory=list)
    outputs: list[IOVar] = field(default_factory=list)
    args: list[EntryArg] = field(default_factory=list)
    # Static locals (kept as globals, in ``statics``): id(sym) -> the function declaring them.
    static_owner: dict[int, FuncSym] = field(default_factory=dict)
    sampler_kinds: dict[int, str] = field(default_factory=dict)
    # Constant elements of global sampler/texture arrays: id(ast.Index) -> the element's HLSL
    # name (``s[1]``, ``t[0][1]``); each element is a resource of its own.
    element_at: dict[int, str] = field(default_factory=dict)
    combined: dict[tuple[str, str, bool], SamplerBinding] = field(default_factory=dict)
    specs: list[Spec] = field(default_factory=list)          # callee copies first
    # Parameters the shader writes (D3D9 allowed it, W0407), in the order first written: each
    # gets a per-invocation copy, a plain global that main() first sets from the uniform.
    written: list[VarSym] = field(default_factory=list)
    # SM 2/3: integer expressions folded after constant propagation (id(expr) -> Const of
    # float64 numbers; fxc.sema.entry_restrictions / consteval.LegacyFolder): the writer emits
    # these values, since integers are floats there and D3D folds them exactly.
    folded: dict[int, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# Profiles


def _stage_of(profile: str) -> str:
    p = profile.lower()
    if p.startswith("vs"):
        return "vertex"
    if p.startswith("ps"):
        return "fragment"
    return p.split("_")[0]


def _sm(profile: str) -> int:
    """The shader model's major number of ``vs_3_0``, ``ps_4_0_level_9_1``, ... (3 for what
    has none): the profile read by sema's one rule, ``shader_model``."""
    return int(shader_model(profile))
