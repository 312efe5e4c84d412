"""Pass bindings: what each pass of the effect compiles, resolved once when the Effect is built.

Input:  the effect builder (``fxc.effect.build``: the module's globals and functions, folded
        initial values, the checked module when the checker ran) and each pass's shader
        states as it meets them.
Output: ``ShaderRef`` records for the Effect model (``Pass.shaders``) and, kept beside the
        model in ``Pass._binding`` (private: not serialised), a ``PassBinding`` per pass:
        - ``stages``: per stage ('vertex', 'pixel') a ``StageBinding``: the state, the shader
          value it resolves to (a ``compile`` expression, an asm block, or None for NULL), the
          defined entry function, and the bound ``compile`` arguments (``BoundArg``);
        - ``unsupported``: geometry/hull/domain/compute states with a ``compile`` value;
        - ``reached``: the names of the globals (parameters, textures, samplers) the pass's
          programs read, which is what ``used_by`` lists.
        ``find_binding`` looks a pass up by the names lowering and the analyses accept.
Invariants (the one place each rule lives):
- A shader state's value is followed as D3DX does: a shader variable (``VertexShader = (vs);``),
  an element of a shader array (``vsArray[i]``, i folded from constants and parameter
  defaults: W0302 when a parameter picks it), ``CompileShader(...)``/``ConstructGSWithSO(...)``;
  the last assignment of a stage wins (W0304). Problems are E0305/E0306/E0312/E0315/W0580 here;
  lowering reports what only compiling finds (E0501 asm and other stages, E0503, E0505).
- The entry function is the checked module's ``CheckedModule.entry`` (the first definition,
  with a body, of the named function).
- ``compile`` arguments bind in order: a global named by identifier that is an object or not
  ``const`` binds as that global (value None); an expression of parameters is a preshader
  (value ``DERIVED``); anything else is folded by the one constant evaluator, and an argument
  that does not fold gets 0.0 and an E0505 message (reported when the pass is lowered).
- ``reached``: the globals the pass's entries and compile arguments read, by the one walk
  (``fxc.sema.reach.used_globals``: the functions they call as the checker resolved them,
  parameter defaults and the initialisers of the value globals read; ``used_names``, every
  overload of a called name, when the module was not checked); what a fixed-function pass's
  states name; and the texture of every sampler reached.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol, TypeGuard

from fxc.diagnostics import Diagnostics, suggest
from fxc.effect import states
from fxc.effect.model import Effect, Location, Pass, ShaderRef
from fxc.front import ast
from fxc.sema import consteval, preshader, reach
from fxc.sema.check import CheckedModule, FuncSym
from fxc.sema.consteval import NotConstant
from fxc.sema.preshader import DERIVED
from fxc.sema.types import ObjectType
from fxc.source import NO_SPAN, Span

# Shader profiles d3dcompiler knows ("Shader Models vs Shader Profiles"); fx_* profiles name
# whole effects and cannot compile one shader (fxc.exe: X3000 unrecognized profile).
_LEVEL9 = ("4_0_level_9_1", "4_0_level_9_3")
SHADER_PROFILES: dict[str, tuple[str, ...]] = {
    "vs": ("vs_1_1", "vs_2_0", "vs_2_a", "vs_2_sw", "vs_3_0", "vs_3_sw", "vs_4_0",
           *(f"vs_{x}" for x in _LEVEL9), "vs_4_1", "vs_5_0"),
    "ps": ("ps_1_1", "ps_1_2", "ps_1_3", "ps_1_4", "ps_2_0", "ps_2_a", "ps_2_b", "ps_2_sw",
           "ps_3_0", "ps_3_sw", "ps_4_0", *(f"ps_{x}" for x in _LEVEL9), "ps_4_1", "ps_5_0"),
    "gs": ("gs_4_0", "gs_4_1", "gs_5_0"),
    "hs": ("hs_5_0",),
    "ds": ("ds_5_0",),
    "cs": ("cs_4_0", "cs_4_1", "cs_5_0"),
}
_ALL_PROFILES = {p for ps in SHADER_PROFILES.values() for p in ps}


# The functional form, whose field types are objects: the class form's annotations are strings
# here (``from __future__ import annotations``), each a typing.ForwardRef (tests/cli/test_startup.py
# says why not).
BoundArg = NamedTuple("BoundArg", [("expr", ast.Expr), ("value", Any)])
BoundArg.__doc__ = """One ``compile`` argument: the expression and its value (None: the global it
names; ``DERIVED``: a preshader computed from the current uniforms; else the folded constant)."""


@dataclass(slots=True)
class StageBinding:
    """The shader one stage of a pass compiles."""
    stage: str                                   # 'vertex' or 'pixel'
    state: ast.StateAssign = field(repr=False)
    shader: ast.CompileExpr | ast.AsmBlock | None = field(repr=False)   # None: NULL
    # the defined entry (None: not defined, or the module was not checked)
    entry: FuncSym | None = field(default=None, repr=False)
    args: list[BoundArg] = field(default_factory=list)
    arg_errors: list[tuple[Span, str]] = field(default_factory=list)   # E0505, at lowering

    @property
    def compile(self) -> ast.CompileExpr | None:
        return self.shader if isinstance(self.shader, ast.CompileExpr) else None


@dataclass(slots=True)
class PassBinding:
    """A pass as bound for compilation: its stages' entries and arguments, what they reach and
    the states left unsupported."""
    technique: str
    name: str
    node: ast.Pass = field(repr=False)
    index: int                                   # the pass's index in its technique
    stages: dict[str, StageBinding] = field(default_factory=dict)
    unsupported: list[ast.StateAssign] = field(default_factory=list)
    reached: set[str] = field(default_factory=set)
    # What the reach starts from besides the entries (filled while the pass is built).
    entries: list[str] = field(default_factory=list)
    arg_exprs: list[ast.Expr] = field(default_factory=list)
    fixed_function: set[str] = field(default_factory=set)   # read by a generated stage
    # The pass's fixed-function configuration (fxc.effect.fixed_function.plan of the built
    # pass, made once by the builder; lowering generates its stages from it)
    ff_plan: Any = field(default=None, repr=False, compare=False)

    @property
    def key(self) -> str:
        return f"{self.technique}/{self.name}"


def find_binding(effect: Effect, technique: str, pass_name: str) -> PassBinding | None:
    """The binding of ``technique``/``pass_name``: the model's names (``technique<i>``,
    ``p<i>`` for unnamed ones), and for an unnamed pass also ``P<i>`` and ``<i>``."""
    for t in effect.techniques:
        if t.name != technique:
            continue
        for p in t.passes:
            b = p._binding
            if b is None:
                continue
            if p.name == pass_name or (b.node.name is None and
                                       pass_name in (f"P{b.index}", str(b.index))):
                return b
        return None
    return None


def bind_args(cm: CheckedModule, args: tuple[ast.Expr, ...]
              ) -> tuple[list[BoundArg], list[tuple[Span, str]]]:
    """The bound ``compile`` arguments (module docstring) and the E0505 messages."""
    def lookup(name: str) -> Any:
        g = cm.globals.get(name)
        if g is not None and g.value is not None:
            vals = list(g.value.values)
            return vals[0] if len(vals) == 1 else vals
        return None
    out: list[BoundArg] = []
    errors: list[tuple[Span, str]] = []
    for a in args:
        g = cm.globals.get(a.name) if isinstance(a, ast.Ident) else None
        if g is not None and (isinstance(g.type, ObjectType) or not g.const):
            out.append(BoundArg(a, None))           # a global passed by name
            continue
        if preshader.is_derived(cm, a):
            out.append(BoundArg(a, DERIVED))
            continue
        try:
            out.append(BoundArg(a, consteval.evaluate(a, lookup)))
        except Exception as e:  # NotConstant and anything odd in the argument text
            errors.append((a.span, f"compile argument is not a constant: {e}"))
            out.append(BoundArg(a, 0.0))
    return out, errors


def is_null(e: object) -> TypeGuard[ast.Ident | ast.IntLit]:
    """``NULL`` (any case) or ``0``: no shader / no state object."""
    return (isinstance(e, ast.Ident) and e.name.upper() == "NULL") or (
        isinstance(e, ast.IntLit) and e.value == 0)


class Builder(Protocol):
    """What the binder reads of the effect builder (``fxc.effect.build._Builder``)."""
    diags: Diagnostics
    checked: Any
    globals: dict[str, ast.Variable]
    functions: dict[str, list[ast.Function]]
    effect: Effect

    def kind_of(self, var: ast.Variable) -> str: ...
    def lookup_value(self, name: str) -> Any: ...
    def loc(self, span: Span | None) -> Location | None: ...
    def text(self, span: Span) -> str: ...


class Binder:
    """Resolves the shader states of each pass as the builder meets them, then the reach."""

    def __init__(self, b: Builder):
        self.b = b
        self.bindings: list[PassBinding] = []

    def begin(self, node: ast.Pass, technique: str, name: str, index: int, out: Pass
              ) -> PassBinding:
        pb = PassBinding(technique, name, node, index)
        self.bindings.append(pb)
        out._binding = pb
        return pb

    # --- shader states -----------------------------------------------------------------------
    def shader_state(self, sa: ast.StateAssign, stage: str, out: Pass, pb: PassBinding) -> None:
        b = self.b
        if sa.index is not None:
            b.diags.error("E0309", f"'{sa.name}' takes no index", sa.span)
        if stage not in ("vertex", "pixel") and isinstance(sa.value, ast.CompileExpr):
            pb.unsupported.append(sa)
        ref, node = self.shader_ref(sa.value, stage, sa.name, set(), pb)
        if stage in ("vertex", "pixel"):
            shader = node if isinstance(node, (ast.CompileExpr, ast.AsmBlock)) else None
            sb = StageBinding(stage, sa, shader)
            ce = sb.compile
            if ce is not None and isinstance(b.checked, CheckedModule):
                sb.entry = b.checked.entry(ce.entry)
                sb.args, sb.arg_errors = bind_args(b.checked, ce.args)
            pb.stages[stage] = sb
        if ref is None:
            return
        if ref.location is None:
            ref.location = b.loc(sa.value.span)
        if stage in out.shaders:
            b.diags.warning("W0304", f"{stage} shader set twice in this pass; the last wins",
                            sa.span)
        out.shaders[stage] = ref
        if ref.entry is not None:
            pb.entries.append(ref.entry)

    def shader_ref(self, e: object, stage: str, state_name: str, seen: set[str],
                   pb: PassBinding) -> tuple[ShaderRef | None, object]:
        """The model's record of a shader value and the value it resolves to."""
        b = self.b
        if isinstance(e, ast.CompileExpr):
            return self.compile_ref(e, stage, pb), e
        if isinstance(e, ast.AsmBlock):
            words = e.text.split()
            profile = words[0].replace(".", "_").lower() if words else ""
            b.diags.warning("W0580", "asm shaders are not supported; this pass cannot be "
                            "compiled", e.span)
            return ShaderRef(stage, profile, None, asm=True, location=b.loc(e.span)), e
        if is_null(e):
            return ShaderRef(stage, "", None, location=b.loc(e.span)), None
        if isinstance(e, ast.Call) and e.name.lower() in ("constructgswithso",
                                                          "constructgswithso2"):
            return self.shader_ref(e.args[0], stage, state_name, seen, pb) if e.args \
                else (None, None)
        target: object | None = None
        if isinstance(e, ast.Ident):
            var = b.globals.get(e.name)
            if var is not None and b.kind_of(var) == "shader" and e.name not in seen:
                seen.add(e.name)
                target = var.init
                if target is None:
                    b.diags.error("E0306", f"shader variable '{e.name}' has no value", e.span)
                    return None, None
        elif isinstance(e, ast.Index) and isinstance(e.object, ast.Ident):
            var = b.globals.get(e.object.name)
            if var is not None and b.kind_of(var) == "shader" and isinstance(
                    var.init, ast.InitList):
                target = self.shader_element(e, var.init, state_name)
                if target is None:
                    return None, None
        if target is not None:
            ref, node = self.shader_ref(target, stage, state_name, seen, pb)
            if ref is not None:
                ref.location = b.loc(getattr(target, "span", NO_SPAN))
            return ref, node
        b.diags.error("E0306", f"{state_name} takes 'compile <profile> Entry(...)', "
                      "CompileShader(...), NULL or a shader variable", getattr(e, "span", None))
        return None, None

    def shader_element(self, e: ast.Index, init: ast.InitList, state_name: str) -> object | None:
        """``vsArray[i]``: the element the folded index picks (E0306 when it does not fold)."""
        b = self.b
        assert isinstance(e.object, ast.Ident)
        used: list[str] = []

        def lookup(name: str) -> Any:
            g = b.globals.get(name)
            if g is not None and b.kind_of(g) == "value" and \
                    "static" not in {s.lower() for s in g.storage} and \
                    "const" not in {s.lower() for s in g.storage} and name not in used:
                used.append(name)
            return b.lookup_value(name)
        try:
            i = int(consteval.evaluate(e.index, lookup))
            target = init.items[i]
        except (NotConstant, TypeError, ValueError, OverflowError, IndexError):
            b.diags.error("E0306", "shader array index must be a constant in range",
                          e.index.span)
            return None
        for p in used:
            # D3DX picks the element again at every BeginPass; fxc picks it once.
            b.diags.warning("W0302", f"{state_name} = {e.object.name}[...] uses "
                            f"parameter '{p}': its initial value picks element {i} "
                            "(not re-evaluated when the parameter changes)", e.index.span)
        return target

    def compile_ref(self, e: ast.CompileExpr, stage: str, pb: PassBinding) -> ShaderRef | None:
        b = self.b
        want = states.STAGE_PREFIX[stage]
        prof = e.profile.lower()
        if prof not in _ALL_PROFILES:
            what = ("is an effect profile, not a shader profile" if prof.startswith("fx_")
                    else "is not a shader profile")
            b.diags.error("E0315", f"'{e.profile}' {what}; {stage} shader profiles: "
                          f"{', '.join(SHADER_PROFILES[want])}", e.span)
        elif not prof.startswith(want + "_"):
            b.diags.error("E0312", f"profile '{e.profile}' cannot compile a {stage} shader "
                          f"(expected {want}_*)", e.span)
        if e.entry not in b.functions:
            hint = suggest(e.entry, b.functions)
            b.diags.error("E0305", f"entry point '{e.entry}' is not a function of this "
                          f"effect{hint}", e.span)
            return None
        args = [b.text(a.span).strip() for a in e.args]
        ref = ShaderRef(stage, e.profile, e.entry, args, location=b.loc(e.span))
        if b.checked is not None:
            ref.derived = [i for i, a in enumerate(e.args)
                           if preshader.is_derived(b.checked, a)]
        pb.arg_exprs.extend(e.args)
        return ref

    # --- reach and used_by -------------------------------------------------------------------
    def used_by(self) -> None:
        users: dict[str, list[str]] = {}
        # what each entry and compile argument reaches, found once for all the passes
        # (``reach.used_globals``' memo; the roots live as long as the checked module)
        memo: dict[int, set[str]] = {}
        for pb in self.bindings:
            pb.reached = self.reached(pb, memo)
            for g in sorted(pb.reached):
                users.setdefault(g, []).append(pb.key)
        effect = self.b.effect
        for p in effect.parameters:
            p.used_by = users.get(p.name, [])
        for s in effect.samplers:
            s.used_by = users.get(s.name, [])
        for t in effect.textures:
            t.used_by = users.get(t.name, [])

    def reached(self, pb: PassBinding, memo: dict[int, set[str]] | None = None) -> set[str]:
        """Globals reached from a pass's entry points and compile arguments
        (``fxc.sema.reach``: resolved when the checker ran, by name when it did not), what
        its fixed-function stages read, and the texture of every sampler reached."""
        b = self.b
        if isinstance(b.checked, CheckedModule):
            cm = b.checked
            entries = [f for f in map(cm.entry, pb.entries) if f is not None]
            found = reach.used_globals(cm, entries, pb.arg_exprs, memo)
        else:
            found = reach.used_names(b.globals, b.functions,
                                     lambda var: b.kind_of(var) == "value", pb.entries,
                                     pb.arg_exprs)
        found |= pb.fixed_function
        # A sampler used means its texture is used.
        for s in b.effect.samplers:
            if s.name in found and s.texture:
                found.add(s.texture)
        return found
