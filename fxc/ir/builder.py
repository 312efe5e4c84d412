"""Building one stage: reachability (functions, function copies, structs, globals, samplers).

Input:  the checked module, the entry ``FuncSym``, the profile, the bound ``compile``
        arguments, the vertex outputs (pixel stage of a pass), the Effect's
        samplers by name and the ``Limits``.
Output: ``_StageBuilder(...).build()`` -> a ``StageIR`` holding only what the entry reaches:
        functions (callees first; SM4 texture/sampler parameters bound to globals give one
        ``Spec`` copy per binding, as ``fxc.sema.reach.ObjectCopies`` walks them),
        the structs and globals they use (``fxc.sema.reach.stage_globals``), statics, written
        parameters and sampler bindings; then the interface (``fxc.ir.interface``) and the
        profile checks (``fxc.ir.profile``).
Invariants: dead-code elimination (nothing unreached is kept); reached order is stable, so
        the GLSL written from it is the same byte for byte on every run; nothing is named for
        a target here (the back end's namer spells what the IR holds).
"""

from __future__ import annotations

from typing import Any

from fxc.front import ast
from fxc.sema import reach as R
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.methods import MethodSig
from fxc.diagnostics import Diagnostics
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits
from fxc.sema.types import ArrayType, ObjectType, StructType, Type
from fxc.sema.preshader import DERIVED
from fxc.sema import objects as O
from fxc.ir.stage import SamplerBinding, Spec, StageIR, _sm, _stage_of
from fxc.ir.profile import ProfileChecks
from fxc.ir.interface import InterfaceBuilder


# A texture property (``t.Length``) reads the texture alone, like ``Load``.
_PROPERTY = MethodSig((), T.VOID, needs_sampler=False)


# The nodes that can write a uniform (``collect_written``), and those that name or sample a
# sampler (``collect_samplers``: ``O.element`` is about an ``Index`` only).
_WRITING = (ast.Assign, ast.Unary, ast.Postfix, ast.Call)
_SAMPLING = (ast.Index, ast.Call)
_VARIABLE = (ast.Variable,)
# The types ``T.add_struct_closure`` finds a struct in.
_MAY_HOLD_STRUCTS = (StructType, ArrayType)


def _object_elem(t: Type) -> ObjectType | None:
    """The object type of an array (of arrays ...) of objects; None for anything else."""
    if not isinstance(t, ArrayType):
        return None
    while isinstance(t, ArrayType):
        t = t.elem
    return t if isinstance(t, ObjectType) else None


def _states(smp: Any) -> dict[str, Any]:
    """A copy of an Effect sampler's resolved states (``SamplerBinding.states``); {} for none."""
    return dict(smp.states) if smp is not None else {}


class _StageBuilder(ProfileChecks, InterfaceBuilder):
    def __init__(self, cm: CheckedModule, entry: FuncSym, profile: str, diags: Diagnostics,
                 bound: list[Any], vs_outputs: set[str] | None,
                 samplers: dict[str, Any], limits: Limits = DEFAULT_LIMITS):
        self.cm = cm
        self.samplers = samplers          # the Effect's, by name (texture, states)
        self.limits = limits
        self.d = diags
        self.ir = StageIR(_stage_of(profile), profile, entry, cm)
        self.bound = bound
        self.vs_outputs = vs_outputs

    def build(self) -> StageIR:
        self.reach()
        self.collect_structs()
        self.collect_globals()
        self.collect_written()
        self.collect_samplers()
        self.interface()
        self.profile_check()
        return self.ir

    # --- reachability ---------------------------------------------------------------------
    def reach(self) -> None:
        """The functions the stage reaches, as copies per SM4 object binding (``Spec``),
        callees first, from the one (function, object binding) walk
        (``fxc.sema.reach.ObjectCopies``): the entry, the functions the preshader arguments
        call, and those called by the initialisers of the statics main() assigns."""
        copies = R.ObjectCopies(self.cm, self.d)
        copies.add(self.ir.entry)
        for a in self._derived_args():
            for _, g in R.call_sites(self.cm, a):
                copies.add(g)
        # Static globals whose initialiser does not fold are assigned at the start of main():
        # the functions those initialisers call are reached too (until nothing new is found,
        # since such a function may read further statics).
        walked: set[int] = set()
        functions = copies.functions()
        while True:
            used = self._used_globals(functions)
            todo = [g for g in used if id(g) not in walked]
            walked.update(id(g) for g in todo)
            for g in R.static_init_calls(self.cm, todo):
                copies.add(g)
            now = copies.functions()            # (the walk only appends)
            if len(now) == len(functions):
                # No function was added, so the globals are those just found (asking again
                # would find nothing new): they are the stage's (``_used_globals()``).
                self._stage_globals = used
                break
            functions = now
        self.ir.functions = functions
        order = copies.order
        specs = {id(c): Spec(c.func, c.binding) for c in order}
        for c in order:
            specs[id(c)].calls = {call: specs[id(callee)] for call, callee in c.calls.items()}
        self.ir.specs = [specs[id(c)] for c in order]

    def collect_structs(self) -> None:
        wanted: set[str] = set()

        def add(t: Type | None) -> None:
            T.add_struct_closure(t, wanted)
        types = self.cm.types
        var_syms = self.cm.var_syms
        for f in self.ir.functions:
            add(f.ret)
            for p in f.params:
                add(p.type)
            nodes = ast.nodes(f.decl)
            # The types of the function's nodes, each distinct one once (by identity: most
            # are the shared numeric types), gathered in C: ``wanted`` is a set, so the
            # order they are met in does not matter.
            typed = list(map(types.get, map(id, nodes.all)))
            for t in dict(zip(map(id, typed), typed)).values():
                if isinstance(t, _MAY_HOLD_STRUCTS):     # (most nodes' types are numeric)
                    add(t)
            for n in nodes.of(_VARIABLE):
                s = var_syms.get(id(n))
                if s is not None:
                    add(s.type)
        for g in self._used_globals():
            add(g.type)
        self.ir.structs = [st for n, st in self.cm.structs.items() if n in wanted]

    def _bound_objects(self) -> list[VarSym]:
        """Globals passed by name as compile arguments to uniform parameters (samplers, and
        parameters as in ``compile vs_3_0 std_VS(WorldITXf, WvpXf)``)."""
        out = []
        uparams = [p for p in self.ir.entry.params if "uniform" in p.qualifiers]
        for p, (expr, value) in zip(uparams, self.bound):
            if isinstance(expr, ast.Ident) and value is None:
                g = self.cm.globals.get(expr.name)
                if g is not None:
                    out.append(g)
        return out

    def _derived_args(self) -> list[ast.Expr]:
        """Compile arguments that are expressions of uniforms (D3DX preshaders)."""
        return [expr for expr, value in self.bound if value is DERIVED]

    _stage_globals: list[VarSym] | None = None

    def _used_globals(self, functions: list[FuncSym] | None = None) -> list[VarSym]:
        """The globals the stage declares (``fxc.sema.reach.stage_globals``); without
        ``functions``, of the reached ones (found once: they are fixed after ``reach``)."""
        if functions is not None:
            return R.stage_globals(self.cm, functions, self._bound_objects(),
                                   self._derived_args())
        if self._stage_globals is None:
            self._stage_globals = R.stage_globals(self.cm, self.ir.functions,
                                                  self._bound_objects(), self._derived_args())
        return self._stage_globals

    def collect_globals(self) -> None:
        # Static locals keep their value between calls: they live as globals, initialised once.
        for f in self.ir.functions:
            for n in ast.nodes(f.decl).of(_VARIABLE):
                if "static" in n.storage:
                    sym = self.cm.var_syms.get(id(n))
                    if sym is not None and not isinstance(sym.type, ObjectType):
                        self.ir.statics.append(sym)
                        self.ir.static_owner[id(sym)] = f
        for g in self._used_globals():
            if isinstance(g.type, ObjectType) or _object_elem(g.type) is not None:
                continue
            if g.kind == "static":
                self.ir.statics.append(g)
            else:
                self.ir.uniforms.append(g)

    def collect_written(self) -> None:
        """Uniforms this stage writes: each gets a per-invocation copy (``StageIR.written``)."""
        uniforms = {id(g) for g in self.ir.uniforms}
        written: set[int] = set()
        for n in self._nodes_of(_WRITING):
            targets: list[ast.Expr] = []
            if isinstance(n, ast.Assign):
                targets.append(n.target)
            elif isinstance(n, (ast.Unary, ast.Postfix)) and n.op in ("++", "--"):
                targets.append(n.operand)
            elif isinstance(n, ast.Call):
                f = self.cm.calls.get(id(n))
                if isinstance(f, FuncSym):
                    targets += [a for a, p in zip(n.args, f.params) if p.is_out]
                else:
                    sig = self.cm.sigs.get(id(n))
                    outs = getattr(sig, "outs", ()) or ()
                    targets += [a for i, a in enumerate(n.args) if i in outs]
            for t in targets:
                while isinstance(t, (ast.Member, ast.Index)):
                    t = t.object
                sym = self.cm.refs.get(id(t)) if isinstance(t, ast.Ident) else None
                if sym is not None and id(sym) in uniforms and id(sym) not in written:
                    written.add(id(sym))
                    self.ir.written.append(sym)

    def collect_samplers(self) -> None:
        nodes = self._nodes_of(_SAMPLING)
        kinds: dict[int, str] = {}
        # id(sampler array) -> the elements the code names -> the kind each is sampled as
        elements: dict[int, dict[tuple[int, ...], str]] = {}
        for n in nodes:
            el = O.element(self.cm, n)
            if el is not None:
                self.ir.element_at[id(n)] = O.element_name(*el)
                elements.setdefault(id(el[0]), {}).setdefault(el[1], "")
            if isinstance(n, ast.Call):
                sig = self.cm.sigs.get(id(n))
                if sig is not None and getattr(sig, "sampler_kind", None) and n.args:
                    s = self.cm.refs.get(id(n.args[0]))
                    if s is not None:
                        kinds.setdefault(id(s), sig.sampler_kind)
                    el = O.element(self.cm, n.args[0])
                    if el is not None:
                        elements.setdefault(id(el[0]), {})[el[1]] = sig.sampler_kind
        # Elements sampled through a copy or a parameter (sampler s = arr[1]; tex3D(s, ...)).
        owner = {id(v): k for k, v in self.cm.object_elements.items()}
        for sp in self.ir.specs:
            for n in self._function_nodes(sp.func, (ast.Call,)):
                sig = self.cm.sigs.get(id(n))
                if sig is not None and getattr(sig, "sampler_kind", None) and n.args:
                    g = O.resolve(self.cm, n.args[0], sp.binding)
                    k = owner.get(id(g)) if g is not None else None
                    if k is not None:
                        elements.setdefault(k[0], {})[k[1]] = sig.sampler_kind
                # f(s[0]) with f sampling its sampler parameter x as 3D: s[0] is 3D
                fn = self.cm.calls.get(id(n))
                for a, p in zip(n.args, fn.params) if isinstance(fn, FuncSym) else ():
                    el = O.element(self.cm, a)
                    if el is not None and id(p) in kinds:
                        elements.setdefault(id(el[0]), {})[el[1]] = kinds[id(p)]
        self.ir.sampler_kinds = kinds
        for g in self._used_globals():
            t = g.type
            elem = _object_elem(t)
            if elem is not None and elem.is_sampler:
                self._sampler_array(g, elem, elements.get(id(g), {}))
            if isinstance(t, ObjectType) and t.is_sampler:
                kind = t.kind or kinds.get(id(g), "2D")
                smp = self.samplers.get(g.name)
                b = SamplerBinding(g.name, smp.texture if smp is not None else None, kind,
                                   symbol=g, states=_states(smp))
                self.ir.samplers.append(b)
        # SM4 texture objects: one combined sampler per (texture, sampler) pair used.
        for sp in self.ir.specs:
            for n in self._function_nodes(sp.func, (ast.MethodCall, ast.Member)):
                if isinstance(n, ast.MethodCall) or isinstance(
                        self.cm.types.get(id(n.object)), ObjectType):
                    self._combine(n, sp.binding)

    def _function_nodes(self, f: FuncSym, classes: tuple[type, ...]) -> tuple[Any, ...]:
        """The nodes of ``f`` that are instances of ``classes``, in walk order (kept with its
        walk: a function's copies (``Spec``) and other stages share them)."""
        return ast.nodes(f.decl).of(classes)

    def _sampler_array(self, g: VarSym, elem: ObjectType,
                       used: dict[tuple[int, ...], str]) -> None:
        """One sampler per element of sampler array ``g`` that the code indexes, of the
        dimension it is sampled with. SM 4 binds one texture type to the whole array: its
        elements may not be sampled with different dimensions (1D and 2D count as one)."""
        kinds = {i: elem.kind or k or "2D" for i, k in used.items()}
        if _sm(self.ir.profile) >= 4 and len({"2D" if k == "1D" else k
                                              for k in kinds.values()}) > 1:
            self.d.error("E0506", f"the elements of sampler array '{g.name}' are sampled with "
                         f"different dimensions ({', '.join(sorted(set(kinds.values())))}), "
                         f"which {self.ir.profile} does not support", g.decl.span)
        smp = self.samplers.get(g.name)
        for i in sorted(kinds):
            name = O.element_name(g, i)
            b = SamplerBinding(name, smp.texture if smp is not None else None, kinds[i],
                               symbol=O.element_sym(self.cm, g, i), element=True,
                               states=_states(smp))
            self.ir.samplers.append(b)

    def _combine(self, n: ast.MethodCall | ast.Member, binding: dict[int, VarSym]) -> None:
        sig = self.cm.methods.get(id(n)) if isinstance(n, ast.MethodCall) else _PROPERTY
        if sig is None:
            return
        tname = O.resource_name(self.cm, n.object, binding)
        if tname is None:
            self.d.error("E0501", "texture methods are supported on global textures (or "
                         "parameters bound to them) only", n.span)
            return
        sname = ""
        if sig.needs_sampler and isinstance(n, ast.MethodCall):
            sname = O.resource_name(self.cm, n.args[0], binding) or ""
            if not sname:
                self.d.error("E0501", "the sampler state must be a global variable (or a "
                             "constant element of a global sampler array)", n.span)
                return
        key = (tname, sname, bool(sig.shadow))
        if key in self.ir.combined:
            return
        tt = self.cm.types.get(id(n.object))
        kind = (tt.kind if isinstance(tt, ObjectType) and tt.kind in ("1D", "2D", "3D", "CUBE")
                else "2D")
        # the sampler state's own record (an element of a SamplerState array: its array's)
        state = self.samplers.get(sname) or self.samplers.get(sname.partition("[")[0])
        b = SamplerBinding(sname, tname, kind, shadow=bool(sig.shadow), pair=True,
                           states=_states(state))
        self.ir.combined[key] = b
        self.ir.samplers.append(b)
