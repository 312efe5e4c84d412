"""The type checker: symbol tables, expression types, overload resolution, located errors.

Input:  an ``ast.Module`` (parser output) and the ``Diagnostics`` sink.
Output: a ``CheckedModule``: the module's symbols plus *side tables keyed by ``id(node)``* of
        the (frozen) AST nodes, which stay alive as long as ``CheckedModule.module`` does:
        - ``types[id(expr)]``   the HLSL ``Type`` of every checked expression;
        - ``refs[id(ident)]``   the ``VarSym`` an ``Ident`` names;
        - ``calls[id(call)]``   the ``FuncSym`` or ``intrinsics.Intrinsic`` a ``Call`` resolved to,
          with ``sigs[id(call)]`` the chosen signature (param types to convert the args to);
        - ``methods[id(mcall)]`` the ``methods.MethodSig`` of a texture-object method call;
        - ``consts[id(expr)]``  folded values (``Const``) of constant expressions;
        - ``var_syms[id(decl)]`` the ``VarSym`` of each ``ast.Variable``/``ast.Param``;
        - ``func_syms[id(fn)]`` the ``FuncSym`` of each ``ast.Function`` (a prototype and its
          definition share one);
        - ``implicit[id(expr)]`` the type an expression's value is implicitly converted to
          where it is used: operands of binary operators and of ``-``/``~``/``!``, the value
          of an assignment, initializer, return or compile argument, call arguments of ``in``
          parameters (the parameter's type; defaults too; out/inout arguments are lvalues
          converted on copy-in/out), conditions (scalar bool; ``?:``: bool of
          the condition's shape), the branches of ``?:``, array indices and switch values
          (int). It holds the *exact* target (a splat to ``float3`` is ``float3``, a
          truncation to ``float2`` is ``float2``), equal to the expression's own type where
          nothing changes; an expression in no converting context has no entry;
        - ``op_types[id(node)]`` the type a ``Binary`` or compound ``Assign`` computes in
          (``rules.operand_type``; the result of a compound assignment converts back to the
          target's type).
        The AST is never mutated (naga's validator returns a ``ModuleInfo`` the same way).

Invariants for later stages:
- Every function body was checked; an erroneous expression has type ``types.ERROR`` and an
  error was reported for it (so lowering may refuse but need not re-diagnose).
- Constant folding is ``fxc.sema.consteval`` (HLSL's float32/int32 rules, intrinsics through
  their table rows); the checker folds constant and static initialisers, array sizes and
  indices, and keeps every folded sub-expression in ``consts``.
- Recursion (which HLSL forbids) is reported with its cycle; ``FuncSym.callees`` is acyclic
  when no error was reported.
- Compile expressions in techniques (``compile ps_2_0 PS(1, Tint)``) have their arguments
  typed and counted against the entry's ``uniform`` parameters (E0424).
- Integer literals beyond 32 bits wrap (W0402); constant indices are range-checked (E0423);
  a matrix converts to a vector only when it is 1xN/Nx1 or has as many components (X3017).
- No variable, parameter or struct member has type void (E0425, reported once: its type
  becomes ERROR so its uses do not cascade).
- User functions named like intrinsics overload them (the intrinsic answers the calls no user
  overload takes).
- Codes: E04xx (see ``CODES`` below, merged into ``diagnostics.CODES``), W0401 truncation.
"""
from __future__ import annotations

import contextlib
import difflib
import sys
from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator, Sequence


from fxc.front import ast
from fxc.sema import intrinsics as I
from fxc.sema import methods as M
from fxc.sema import overload as Overload
from fxc.sema import restrictions as R
from fxc.sema import rules as Rules
from fxc.sema import types as T
from fxc.diagnostics import CODES as _ALL_CODES
from fxc.diagnostics import Diagnostics
from fxc.sema.consteval import (Const, Folder, const_array, convert_const, make_const,  # noqa: F401
                                wrap_int)
from fxc.sema.types import (BOOL, ERROR, FLOAT, INT, STRING, VOID, ArrayType, ErrorType, Numeric,
                            ObjectType, StructField, StructType, Type, parse_swizzle)

CODES = {
    "E0401": "unknown identifier",
    "E0402": "unknown type",
    "E0403": "redefinition",
    "E0404": "no matching function or overload for the arguments",
    "E0405": "ambiguous call",
    "E0406": "assignment to a const variable",
    "E0407": "assignment to a uniform (global variables are read-only outside D3D9 effects)",
    "E0408": "expression is not an lvalue",
    "E0409": "not all control paths return a value",
    "E0410": "recursive call (HLSL forbids recursion)",
    "E0411": "invalid swizzle",
    "E0412": "wrong number of constructor arguments",
    "E0413": "void value used in an expression",
    "E0414": "break or continue outside a loop",
    "E0415": "undefined struct member",
    "E0416": "cannot convert between types",
    "E0417": "invalid operand types",
    "E0418": "array size must be a positive integer constant",
    "E0419": "wrong return",
    "E0420": "cannot index this type",
    "E0421": "unknown method",
    "E0422": "expression nested too deeply",
    "E0423": "constant index out of bounds",
    "E0424": "compile arguments do not match the entry's uniform parameters",
    "E0425": "variable, parameter or struct member of type void",
    "W0402": "integer literal out of range (truncated to 32 bits)",
    "W0401": "implicit truncation of vector type",
    "W0407": "write to a parameter: a per-invocation copy (D3D9 compatibility)",
}
_ALL_CODES.update(CODES)


# --------------------------------------------------------------------------------------------
# Symbols


@dataclass(eq=False, slots=True)
class VarSym:
    """A global, local or parameter. ``kind``: 'global' (uniform parameter), 'static' (static
    global), 'local', 'param'. Compared by identity."""
    name: str
    type: Type
    kind: str
    decl: Any = None                     # ast.Variable / ast.Param / None (built-ins)
    const: bool = False
    row_major: bool = False
    semantic: str | None = None
    qualifiers: tuple[str, ...] = ()     # params: in/out/inout/uniform
    value: "Const | None" = None         # folded initialiser (const/static const)
    buffer: str | None = None            # cbuffer name

    @property
    def is_uniform(self) -> bool:
        return self.kind == "global"

    @property
    def is_out(self) -> bool:
        return "out" in self.qualifiers or "inout" in self.qualifiers


@dataclass(eq=False, slots=True)
class FuncSym:
    name: str
    decl: ast.Function
    params: tuple[VarSym, ...]
    ret: Type
    callees: list["FuncSym"] = field(default_factory=list)
    globals_used: list[VarSym] = field(default_factory=list)
    intrinsics_used: set[str] = field(default_factory=set)

    def signature(self) -> str:
        ps = ", ".join(f"{'out ' if 'out' in p.qualifiers else ''}"
                       f"{'inout ' if 'inout' in p.qualifiers else ''}{p.type} {p.name}"
                       for p in self.params)
        return f"{self.ret} {self.name}({ps})"


@dataclass(slots=True)
class CheckedModule:
    module: ast.Module
    globals: dict[str, VarSym] = field(default_factory=dict)
    global_order: list[VarSym] = field(default_factory=list)
    functions: dict[str, list[FuncSym]] = field(default_factory=dict)
    structs: dict[str, StructType] = field(default_factory=dict)
    typedefs: dict[str, Type] = field(default_factory=dict)
    typedef_majority: dict[str, str] = field(default_factory=dict)   # typedef -> row/column_major
    types: dict[int, Type] = field(default_factory=dict)
    refs: dict[int, VarSym] = field(default_factory=dict)
    calls: dict[int, Any] = field(default_factory=dict)
    sigs: dict[int, Any] = field(default_factory=dict)
    methods: dict[int, Any] = field(default_factory=dict)
    consts: dict[int, Const] = field(default_factory=dict)
    var_syms: dict[int, VarSym] = field(default_factory=dict)
    func_syms: dict[int, FuncSym] = field(default_factory=dict)
    implicit: dict[int, Type] = field(default_factory=dict)
    op_types: dict[int, Numeric] = field(default_factory=dict)
    pack_row_major: bool = False

    def type_of(self, expr: object) -> Type:
        return self.types.get(id(expr), ERROR)

    def target_of(self, expr: object) -> Type:
        """The type ``expr``'s value is used as (``implicit``), else its own type."""
        t = self.implicit.get(id(expr))
        return t if t is not None else self.types.get(id(expr), ERROR)

    def function(self, name: str) -> list[FuncSym]:
        return self.functions.get(name, [])

    def resolve_type(self, ref: ast.TypeRef, diags: Diagnostics | None = None) -> Type:
        return _resolve_typeref(self, ref, diags)


# --------------------------------------------------------------------------------------------
# Type resolution


def _resolve_typeref(cm: CheckedModule, ref: ast.TypeRef, diags: Diagnostics | None) -> Type:
    name = ref.name
    t = T.parse_builtin(name)
    if isinstance(t, ObjectType) and t.is_texture and ref.args:
        arg = ref.args[0]
        elem = _resolve_typeref(cm, arg, diags) if isinstance(arg, ast.TypeRef) else None
        return ObjectType(t.name, t.kind, elem, t.spelled)
    if t is not None:
        return t
    if name in cm.typedefs:
        return cm.typedefs[name]
    if name in cm.structs:
        return cm.structs[name]
    if name.startswith("struct ") and name[7:] in cm.structs:
        return cm.structs[name[7:]]
    if diags is not None:
        known = list(cm.structs) + list(cm.typedefs)
        diags.error("E0402", f"unknown type '{name}'{_suggest(name, known)}", ref.span)
    return ERROR


def _inherit(base: list[StructField], own: list[StructField]) -> list[StructField]:
    """A derived struct's fields: the base's first (HLSL struct inheritance), a base field that
    a field of the derived struct shadows renamed out of the way (still stored, never found
    by name: ``StructType.field`` finds the derived one)."""
    names = {f.name for f in base} | {f.name for f in own}
    out = []
    for f in base:
        if any(g.name == f.name for g in own):
            hidden = f"{f.name}_base"
            while hidden in names:
                hidden += "_"
            names.add(hidden)
            f = StructField(hidden, f.type, f.semantic, f.interpolation, f.row_major)
        out.append(f)
    return out + own


def _suggest(name: str, candidates: Iterable[str]) -> str:
    m = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"; did you mean '{m[0]}'?" if m else ""


def parse_matrix_swizzle(name: str, rows: int, cols: int) -> tuple[tuple[int, int], ...] | None:
    """``_m00_m11`` (zero-based) or ``_11_22`` (one-based) -> (row, col) pairs. One swizzle
    uses one form: ``_11_m00`` is invalid (HLSL "Per-component math": a matrix swizzle is
    either zero-based or one-based)."""
    import re
    if not name.startswith("_"):
        return None
    parts = name.split("_")[1:]
    if len({p.startswith("m") for p in parts}) > 1:
        return None
    out: list[tuple[int, int]] = []
    for p in parts:
        m0 = re.fullmatch(r"m([0-3])([0-3])", p)
        m1 = re.fullmatch(r"([1-4])([1-4])", p)
        if m0:
            r, c = int(m0.group(1)), int(m0.group(2))
        elif m1:
            r, c = int(m1.group(1)) - 1, int(m1.group(2)) - 1
        else:
            return None
        if r >= rows or c >= cols:
            return None
        out.append((r, c))
    return tuple(out) if 1 <= len(out) <= 4 else None


# --------------------------------------------------------------------------------------------
# The checker


class _Scope:
    def __init__(self, parent: "_Scope | None" = None):
        self.parent = parent
        self.names: dict[str, VarSym] = {}

    def lookup(self, name: str) -> VarSym | None:
        s: _Scope | None = self
        while s is not None:
            if name in s.names:
                return s.names[name]
            s = s.parent
        return None

    def all_names(self) -> list[str]:
        out: list[str] = []
        s: _Scope | None = self
        while s is not None:
            out.extend(s.names)
            s = s.parent
        return out


_ARITH = {"+", "-", "*", "/", "%"}
_CMP = {"<", ">", "<=", ">=", "==", "!="}
_BITS = {"&", "|", "^", "<<", ">>"}
_LOGIC = {"&&", "||"}


class Checker:
    def __init__(self, module: ast.Module, diags: Diagnostics):
        self.m = module
        self.d = diags
        self.cm = CheckedModule(module)
        self.cm.pack_row_major = any(p[0] == "pack_matrix" and "row_major" in p[1]
                                     for p in module.pragmas)
        self.globals = _Scope()
        self.scope = self.globals
        self.func: FuncSym | None = None
        self.loop_depth = 0
        self.switch_depth = 0
        self.folder = Folder(lambda e: self.cm.types.get(id(e)), self._const_value,
                             self._call_target, self.cm.consts)
        # A D3D9 effect (a `technique`, not technique10/11): D3DX compiled it with D3D9's
        # rules, which let a shader write a global (W0407). Plain shaders and D3D10+ effects
        # follow d3dcompiler's (X3025, E0407).
        self.d3d9_effect = any(isinstance(i, ast.Technique) and i.kind == "technique"
                               for i in module.items)

    # --- entry --------------------------------------------------------------------------
    def run(self) -> CheckedModule:
        for item in self.m.items:
            try:
                self.decl(item)
            except _Abort:
                pass
        self.check_recursion()
        return self.cm

    def decl(self, item: object) -> None:
        try:
            self._decl(item)
        except RecursionError:
            self.d.error("E0422", "expression nested too deeply to check",
                         getattr(item, "name_span", None) or getattr(item, "span", None))

    def _decl(self, item: object) -> None:
        if isinstance(item, ast.Struct):
            self.struct(item)
        elif isinstance(item, ast.Typedef):
            t = self.typeref(item.type)
            maj = self.majority(item.type, t, f"typedef '{item.name}'")
            if maj is not None and not item.array_dims:
                self.cm.typedef_majority[item.name] = maj
            t = self.with_dims(t, item.array_dims)
            self.cm.typedefs[item.name] = t
        elif isinstance(item, ast.Variable):
            self.global_var(item)
        elif isinstance(item, ast.Buffer):
            for v in item.members:
                self.global_var(v, buffer=item.name)
        elif isinstance(item, ast.Function):
            self.function(item)
        elif isinstance(item, (ast.Technique, ast.FxGroup)):
            # States are the effect model's; the compile expressions' arguments are checked
            # here against the entry's uniform parameters (lowering binds them).
            for n in ast.walk(item):
                if isinstance(n, ast.CompileExpr):
                    self.compile_args(n)

    def compile_args(self, ce: ast.CompileExpr) -> None:
        fs = [f for f in self.cm.functions.get(ce.entry, []) if f.decl.body is not None]
        if not fs:
            return                            # the effect model reports a missing entry
        for a in ce.args:
            self.expr(a)
        uniform = [p for p in fs[0].params if "uniform" in p.qualifiers]
        if len(ce.args) > len(uniform):
            self.d.error("E0424", f"'{ce.entry}' has {len(uniform)} uniform parameter"
                         f"{'s' if len(uniform) != 1 else ''} but the compile expression passes "
                         f"{len(ce.args)} argument{'s' if len(ce.args) != 1 else ''}", ce.span,
                         notes=((f"'{ce.entry}' is declared here",
                                 self._origin(fs[0].decl.name_span or fs[0].decl.span)),))
            return
        for a, p in zip(ce.args, uniform):
            self.coerce(a, self.cm.types.get(id(a), ERROR), p.type,
                        f"compile argument for '{p.name}'")

    def struct(self, s: ast.Struct) -> None:
        if s.name in self.cm.structs:
            self.d.error("E0403", f"redefinition of struct '{s.name}'", s.span)
        fields = []
        seen: set[str] = set()
        inherited: list[StructField] = []
        if s.base is not None:
            base = self.cm.structs.get(s.base)
            if base is None:
                self.d.error("E0402", f"unknown base struct '{s.base}'", s.span)
            else:
                inherited = list(base.fields)
        for f in s.fields:
            if f.name in seen:
                self.d.error("E0403", f"redefinition of member '{f.name}' in struct '{s.name}'",
                             f.span)
            seen.add(f.name)
            ft = self.typeref(f.type)
            maj = self.majority(f.type, ft, f"member '{f.name}'")
            ft = self.with_dims(ft, f.array_dims)
            ft = self.not_void(ft, "struct members", f.name, f.span)
            rm = None if maj is None else maj == "row_major"
            fields.append(StructField(f.name, ft, f.semantic, f.interpolation, rm))
        self.cm.structs[s.name] = StructType(s.name, tuple(_inherit(inherited, fields)))

    def not_void(self, t: Type, what: str, name: str, span: Any) -> Type:
        """``t``, or ERROR (reported once, so uses of the name do not cascade) when it is void
        or an array of void (fxc.exe: "void variables not allowed")."""
        base = t
        while isinstance(base, ArrayType):
            base = base.elem
        if not isinstance(base, T.VoidType):
            return t
        self.d.error("E0425", f"'{name}': void {what} not allowed", span)
        return ERROR

    def typeref(self, ref: ast.TypeRef) -> Type:
        return _resolve_typeref(self.cm, ref, self.d)

    def majority(self, ref: ast.TypeRef, t: Type, what: str) -> str | None:
        """The row_major/column_major written on ``ref`` or carried by the typedef it names
        (checked once, in ``restrictions.majority``)."""
        return R.majority(self.d, ref, t, self.cm.typedef_majority.get(ref.name), what)

    def with_dims(self, t: Type, dims: Sequence[ast.Expr | None]) -> Type:
        for dim in reversed(tuple(dims)):
            size = 0
            if dim is not None:
                self.expr(dim)
                c = self.fold(dim)
                if c is None or not isinstance(c.type, Numeric) or c.type.size != 1 \
                        or not float(c.values[0]).is_integer() or c.values[0] <= 0:
                    self.d.error("E0418", "array size must be a positive integer constant", dim.span)
                else:
                    size = int(c.values[0])
            t = ArrayType(t, size)
        return t

    def global_var(self, v: ast.Variable, buffer: str | None = None) -> None:
        t = self.typeref(v.type)
        maj = self.majority(v.type, t, f"'{v.name}'")
        t = self.with_dims(t, v.array_dims)
        t = self.not_void(t, "variables", v.name, v.name_span or v.span)
        storage = set(v.storage)
        const = "const" in storage or "const" in v.type.modifiers
        static = "static" in storage
        kind = "static" if static else "global"
        if isinstance(t, ObjectType):
            kind = "global"
        row_major = maj == "row_major" or (maj is None and self.pack_row_major_at(v.span.start))
        sym = VarSym(v.name, t, kind, v, const=const or (static and const), row_major=row_major,
                     semantic=v.semantic, buffer=buffer)
        if v.name in self.globals.names:
            prev = self.globals.names[v.name]
            self.d.error("E0403", f"redefinition of '{v.name}'", v.span,
                         notes=(("previous definition is here",
                                 self._origin(prev.decl.span) if prev.decl is not None else None),))
        if isinstance(v.init, ast.CompileExpr):
            self.compile_args(v.init)
        if v.init is not None and not isinstance(v.init, (ast.StateBlock, ast.CompileExpr,
                                                          ast.AsmBlock)):
            if isinstance(t, ObjectType) and t.name == "string" or isinstance(v.init, ast.StringLit):
                self.expr(v.init)
            elif not isinstance(t, ObjectType):
                self.initializer(v.init, t)
                sym.value = self.fold_init(v.init, t)
            if kind == "global":
                R.uniform_initializer(self.d, v, self.cm.refs, self.cm.calls,
                                      lambda c: isinstance(c, FuncSym))
        self.globals.names[v.name] = sym
        self.cm.globals[v.name] = sym
        self.cm.global_order.append(sym)
        self.cm.var_syms[id(v)] = sym

    def pack_row_major_at(self, offset: int) -> bool:
        """Whether the ``#pragma pack_matrix`` in force at ``offset`` says row_major."""
        row = False
        for name, value, span in self.m.pragmas:
            if name.lower() == "pack_matrix" and getattr(span, "start", 0) <= offset:
                row = "row_major" in value.lower()
        return row

    def _origin(self, span: Any) -> Any:
        sm = self.d.source_map
        return sm.origin(span.start) if sm is not None and span is not None else None

    # --- functions ------------------------------------------------------------------------
    def function(self, f: ast.Function) -> None:
        ret = self.typeref(f.return_type)
        self.majority(f.return_type, ret, f"the return type of '{f.name}'")
        R.parameters(self.d, f)
        params = []
        for p in f.params:
            pt = self.typeref(p.type)
            maj = self.majority(p.type, pt, f"parameter '{p.name}'")
            pt = self.with_dims(pt, p.array_dims)
            pt = self.not_void(pt, "parameters", p.name, p.name_span or p.span)
            quals = tuple(p.qualifiers)
            ps = VarSym(p.name, pt, "param", p, const="const" in quals, semantic=p.semantic,
                        qualifiers=quals, row_major=maj == "row_major")
            params.append(ps)
            self.cm.var_syms[id(p)] = ps
        sym = FuncSym(f.name, f, tuple(params), ret)
        overloads = self.cm.functions.setdefault(f.name, [])
        for o in overloads:
            if [T.signature_key(p.type) for p in o.params] == \
                    [T.signature_key(p.type) for p in params]:
                if o.decl.body is not None and f.body is not None:
                    self.d.error("E0403", f"redefinition of function '{f.name}'",
                                 f.name_span or f.span,
                                 notes=(("previous definition is here",
                                         self._origin(o.decl.name_span or o.decl.span)),))
                    return
                if o.decl.body is None:                 # definition after a prototype
                    o.decl = f
                    o.params = tuple(params)
                    self.cm.func_syms[id(f)] = o
                    sym = o
                    break
                self.cm.func_syms[id(f)] = o
                return
        else:
            overloads.append(sym)
            self.cm.func_syms[id(f)] = sym
        if f.body is None:
            return
        self.func = sym
        self.scope = _Scope(self.globals)
        for ps_ in params:
            if ps_.name in self.scope.names:
                self.d.error("E0403", f"redefinition of parameter '{ps_.name}'", ps_.decl.span)
            self.scope.names[ps_.name] = ps_
            if ps_.decl.default is not None:
                self.expr(ps_.decl.default)
                self.cm.implicit[id(ps_.decl.default)] = ps_.type
        self.block(f.body, new_scope=False)
        if not isinstance(ret, (T.VoidType, ErrorType)) and not self.returns(f.body):
            self.d.error("E0409", f"'{f.name}': not all control paths return a value",
                         f.name_span or f.span)
        self.scope = self.globals
        self.func = None

    def returns(self, s: object) -> bool:
        """Whether every path through ``s`` ends in return/discard (fxc.exe X3080)."""
        if isinstance(s, (ast.Return, ast.Discard)):
            return True
        if isinstance(s, ast.Block):
            return any(self.returns(x) for x in s.stmts)
        if isinstance(s, ast.If):
            return s.else_ is not None and self.returns(s.then) and self.returns(s.else_)
        if isinstance(s, ast.Switch):
            has_default = any(None in c.values for c in s.cases)
            return has_default and all(any(self.returns(x) for x in c.body) for c in s.cases
                                       if c.body)
        if isinstance(s, (ast.While, ast.For)):
            cond = s.cond
            return cond is None or (isinstance(cond, (ast.BoolLit, ast.IntLit)) and bool(cond.value)
                                    and not self._has_break(s.body))
        if isinstance(s, ast.DoWhile):
            return self.returns(s.body)
        return False

    def _has_break(self, s: object) -> bool:
        for n in ast.walk(s):
            if isinstance(n, ast.Break):
                return True
        return False

    def check_recursion(self) -> None:
        state: dict[int, int] = {}
        stack: list[FuncSym] = []
        reported: set[int] = set()

        def visit(f: FuncSym) -> None:
            state[id(f)] = 1
            stack.append(f)
            for g in f.callees:
                if state.get(id(g)) == 1:
                    cyc = stack[stack.index(g):] + [g]
                    if id(g) not in reported:
                        reported.add(id(g))
                        path = " -> ".join(x.name for x in cyc)
                        self.d.error("E0410", f"recursive call: {path} (HLSL does not allow "
                                     "recursion)", g.decl.name_span or g.decl.span)
                elif state.get(id(g)) is None:
                    visit(g)
            stack.pop()
            state[id(f)] = 2

        for fs in self.cm.functions.values():
            for f in fs:
                if state.get(id(f)) is None:
                    visit(f)

    # --- statements -------------------------------------------------------------------------
    def block(self, b: ast.Block, new_scope: bool = True) -> None:
        if new_scope:
            self.scope = _Scope(self.scope)
        for s in b.stmts:
            try:
                self.stmt(s)
            except _Abort:
                pass
        if new_scope:
            assert self.scope.parent is not None
            self.scope = self.scope.parent

    def stmt(self, s: object) -> None:
        attrs = getattr(s, "attributes", ())
        if attrs:
            R.attributes(self.d, attrs)
        if isinstance(s, ast.Block):
            self.block(s)
        elif isinstance(s, ast.DeclStmt):
            for v in s.vars:
                self.local_var(v)
        elif isinstance(s, ast.ExprStmt):
            self.expr(s.expr, void_ok=True)
        elif isinstance(s, ast.If):
            self.condition(s.cond)
            self.sub_stmt(s.then)
            if s.else_ is not None:
                self.sub_stmt(s.else_)
        elif isinstance(s, ast.For):
            self.scope = _Scope(self.scope)
            if s.init is not None:
                self.stmt(s.init)
            if s.cond is not None:
                self.condition(s.cond)
            if s.step is not None:
                self.expr(s.step, void_ok=True)
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
            assert self.scope.parent is not None
            self.scope = self.scope.parent
        elif isinstance(s, ast.While):
            self.condition(s.cond)
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
        elif isinstance(s, ast.DoWhile):
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
            self.condition(s.cond)
        elif isinstance(s, ast.Switch):
            t = self.expr(s.expr)
            if isinstance(t, Numeric) and not t.size == 1:
                self.d.error("E0417", f"switch needs a scalar, got '{t}'", s.expr.span)
            self.cm.implicit[id(s.expr)] = INT
            self.switch_depth += 1
            self.scope = _Scope(self.scope)
            for c in s.cases:
                for cv in c.values:
                    if cv is not None:
                        self.expr(cv)
                        self.cm.implicit[id(cv)] = INT
                for x in c.body:
                    self.stmt(x)
            assert self.scope.parent is not None
            self.scope = self.scope.parent
            self.switch_depth -= 1
        elif isinstance(s, ast.Return):
            self.ret(s)
        elif isinstance(s, ast.Break):
            if self.loop_depth == 0 and self.switch_depth == 0:
                self.d.error("E0414", "'break' outside a loop or switch", s.span)
        elif isinstance(s, ast.Continue):
            if self.loop_depth == 0:
                self.d.error("E0414", "'continue' outside a loop", s.span)
        elif isinstance(s, (ast.Discard, ast.Empty)):
            pass

    def sub_stmt(self, s: object) -> None:
        self.scope = _Scope(self.scope)
        self.stmt(s)
        assert self.scope.parent is not None
        self.scope = self.scope.parent

    def condition(self, e: ast.Expr) -> None:
        t = self.expr(e)
        if isinstance(t, (ObjectType, StructType, ArrayType)):
            self.d.error("E0416", f"cannot use '{t}' as a condition", e.span)
        elif isinstance(t, Numeric):
            self.cm.implicit[id(e)] = BOOL

    def ret(self, s: ast.Return) -> None:
        assert self.func is not None
        rt = self.func.ret
        if s.value is None:
            if not isinstance(rt, (T.VoidType, ErrorType)):
                self.d.error("E0419", f"'{self.func.name}' must return a value of type '{rt}'",
                             s.span)
            return
        t = self.expr(s.value)
        if isinstance(rt, T.VoidType):
            if not isinstance(t, T.VoidType):
                self.d.error("E0419", f"void function '{self.func.name}' cannot return a value",
                             s.value.span)
            return
        self.coerce(s.value, t, rt, "return value")

    def local_var(self, v: ast.Variable) -> None:
        t = self.typeref(v.type)
        maj = self.majority(v.type, t, f"'{v.name}'")
        t = self.with_dims(t, v.array_dims)
        t = self.not_void(t, "variables", v.name, v.name_span or v.span)
        storage = set(v.storage)
        const = "const" in storage or "const" in v.type.modifiers
        sym = VarSym(v.name, t, "local", v, const=const, semantic=v.semantic,
                     row_major=maj == "row_major")
        if "static" in storage:
            sym.qualifiers = ("static",)
        if isinstance(t, ArrayType) and t.size == 0 and isinstance(v.init, ast.InitList):
            t = ArrayType(t.elem, len(v.init.items))
            sym.type = t
        if v.init is not None:
            self.initializer(v.init, t)
            if const or "static" in storage:
                sym.value = self.fold_init(v.init, t)
        if v.name in self.scope.names:
            self.d.error("E0403", f"redefinition of '{v.name}'", v.span)
        self.scope.names[v.name] = sym
        self.cm.var_syms[id(v)] = sym

    def initializer(self, init: ast.Expr, t: Type) -> None:
        if isinstance(init, ast.InitList):
            n = 0
            for item in init.items:
                it = self.init_items(item)
                n += it
            want = T.component_count(t)
            if want and n != want and not (isinstance(t, ArrayType) and t.size == 0):
                self.d.error("E0412", f"initializer has {n} components, '{t}' needs {want}",
                             init.span)
            self.cm.types[id(init)] = t
            return
        et = self.expr(init)
        self.coerce(init, et, t, "initializer")

    def init_items(self, item: ast.Expr) -> int:
        if isinstance(item, ast.InitList):
            return sum(self.init_items(x) for x in item.items)
        t = self.expr(item)
        # An object (a texture, a compiled shader) is one component of a list: D3D accepts
        # `float2 p = {5, CompileShader(...)}` and gives p no default value.
        return T.component_count(t) if not isinstance(t, ErrorType) else 0

    def coerce(self, e: ast.Expr, src: Type, dst: Type, what: str) -> None:
        if isinstance(src, ErrorType) or isinstance(dst, ErrorType):
            return
        if isinstance(src, T.VoidType):
            self.d.error("E0413", f"void value used as {what}", e.span)
            return
        c = T.conversion(src, dst)
        if c is None:
            self.d.error("E0416", f"cannot convert from '{src}' to '{dst}' ({what})", e.span)
            return
        if c.truncates:
            self.d.warning("W0401", f"implicit truncation of vector type ('{src}' to '{dst}')",
                           e.span)
        self.cm.implicit[id(e)] = dst

    # --- expressions ----------------------------------------------------------------------
    def expr(self, e: ast.Expr, void_ok: bool = False) -> Type:
        t = self._expr(e)
        self.cm.types[id(e)] = t
        if isinstance(t, Numeric) and t.base in ("int", "uint") and _literals_only(e):
            # d3dcompiler folds integer expressions of literals while it parses, with its own
            # overflow rule (fxc.sema.rules): the writer emits the folded value.
            self.fold(e)
        if isinstance(t, T.VoidType) and not void_ok:
            self.d.error("E0413", "void value used in an expression", e.span)
            return ERROR
        return t

    def _expr(self, e: ast.Expr) -> Type:
        if isinstance(e, ast.IntLit):
            if not -2**31 <= e.value < 2**32:
                self.d.warning("W0402", f"integer literal {e.value} does not fit in 32 bits; "
                               f"it is truncated to {wrap_int(e.value, False)}", e.span)
            return T.UINT if "u" in e.suffix.lower() else INT
        if isinstance(e, ast.FloatLit):
            return T.HALF if e.suffix.lower() == "h" else (T.DOUBLE if e.suffix.lower() == "l" else FLOAT)
        if isinstance(e, ast.BoolLit):
            return BOOL
        if isinstance(e, ast.StringLit):
            return STRING
        if isinstance(e, ast.Ident):
            return self.ident(e)
        if isinstance(e, ast.Unary):
            return self.unary(e)
        if isinstance(e, ast.Postfix):
            ot = self.expr(e.operand)
            self.lvalue(e.operand, "increment/decrement")
            return ot
        if isinstance(e, ast.Binary):
            return self.binary(e)
        if isinstance(e, ast.Assign):
            return self.assign(e)
        if isinstance(e, ast.Conditional):
            return self.conditional(e)
        if isinstance(e, ast.Comma):
            last: Type = ERROR
            for x in e.exprs:
                last = self.expr(x, void_ok=True)
            return last
        if isinstance(e, ast.Call):
            return self.call(e)
        if isinstance(e, ast.MethodCall):
            return self.method(e)
        if isinstance(e, ast.Constructor):
            return self.constructor(e)
        if isinstance(e, ast.Cast):
            return self.cast(e)
        if isinstance(e, ast.Member):
            return self.member(e)
        if isinstance(e, ast.Index):
            return self.index(e)
        if isinstance(e, ast.InitList):
            for x in e.items:
                self.expr(x)
            return ERROR
        return ObjectType("effect_value")       # CompileExpr / StateBlock / AsmBlock

    def ident(self, e: ast.Ident) -> Type:
        sym = self.scope.lookup(e.name)
        if sym is None:
            if e.name in self.cm.functions:
                self.d.error("E0401", f"function '{e.name}' used as a value", e.span)
                return ERROR
            names = self.scope.all_names()
            self.d.error("E0401", f"undeclared identifier '{e.name}'{_suggest(e.name, names)}",
                         e.span)
            return ERROR
        self.cm.refs[id(e)] = sym
        if self.func is not None and sym.kind in ("global", "static") \
                and sym not in self.func.globals_used:
            self.func.globals_used.append(sym)
        return sym.type

    def unary(self, e: ast.Unary) -> Type:
        t = self.expr(e.operand)
        if isinstance(t, ErrorType):
            return t
        if not isinstance(t, Numeric):
            self.d.error("E0417", f"operator '{e.op}' cannot be applied to '{t}'", e.span)
            return ERROR
        if e.op in ("++", "--"):
            self.lvalue(e.operand, "increment/decrement")
            return t
        if e.op == "!":
            self.cm.implicit[id(e.operand)] = t.with_base("bool")
            return t.with_base("bool")
        if e.op == "~":
            if not t.is_int and t.base != "bool":
                self.d.error("E0417", f"operator '~' needs an integer operand, got '{t}'", e.span)
                return ERROR
        r = t.with_base("int") if t.base == "bool" else t
        self.cm.implicit[id(e.operand)] = r
        return r

    def binary(self, e: ast.Binary) -> Type:
        a = self.expr(e.left)
        b = self.expr(e.right)
        if isinstance(a, ErrorType) or isinstance(b, ErrorType):
            return ERROR
        if not isinstance(a, Numeric) or not isinstance(b, Numeric):
            self.d.error("E0417", f"operator '{e.op}' cannot be applied to '{a}' and '{b}'", e.span)
            return ERROR
        common, trunc = T.common_type(a, b)
        if common is None:
            self.d.error("E0417", f"operator '{e.op}': incompatible operand types '{a}' and '{b}'",
                         e.span)
            return ERROR
        if trunc:
            self.d.warning("W0401", f"implicit truncation of vector type ('{a}' {e.op} '{b}')",
                           e.span)
        if e.op in _BITS and common.is_float:
            self.d.error("E0417", f"operator '{e.op}' needs integer operands, got '{a}' and '{b}'",
                         e.span)
            return ERROR
        work = Rules.operand_type(e.op, common)
        self.cm.op_types[id(e)] = work
        self.cm.implicit[id(e.left)] = work
        self.cm.implicit[id(e.right)] = work
        if e.op in _CMP or e.op in _LOGIC:
            return common.with_base("bool")
        return work

    def assign(self, e: ast.Assign) -> Type:
        t = self.expr(e.target)
        v = self.expr(e.value)
        self.lvalue(e.target, "assignment")
        if e.op == "=":
            self.coerce(e.value, v, t, "assignment")
        elif isinstance(t, Numeric) and isinstance(v, Numeric):
            c, _ = T.common_type(t, v)
            if c is None:
                self.d.error("E0417", f"operator '{e.op}': incompatible types '{t}' and '{v}'", e.span)
            else:
                # a op= b is a = a op b: both sides at the operator's type, back to a's type.
                work = Rules.operand_type(e.op[:-1], c)
                self.cm.op_types[id(e)] = work
                self.cm.implicit[id(e.value)] = work
        elif not isinstance(t, ErrorType) and not isinstance(v, ErrorType):
            self.d.error("E0417", f"operator '{e.op}' cannot be applied to '{t}'", e.span)
        return t

    def lvalue(self, e: ast.Expr, what: str) -> bool:
        """Report when ``e`` cannot be written (const, uniform, rvalue, repeated swizzle)."""
        if isinstance(e, ast.Ident):
            sym = self.cm.refs.get(id(e))
            if sym is None:
                return False
            if sym.const:
                self.d.error("E0406", f"{what} to const variable '{sym.name}'", e.span)
                return False
            if sym.kind == "global" and sym.buffer is not None:
                self.d.error("E0407", f"{what} to uniform '{sym.name}' of cbuffer "
                             f"'{sym.buffer}': constant buffers are read-only (declare it "
                             "'static' to write it)", e.span)
                return False
            if sym.kind == "global" and isinstance(sym.type, ObjectType) and \
                    "static" in getattr(sym.decl, "storage", ()):
                return True       # `static Texture2D t; t = real;`: bound by assignment
            if sym.kind == "global" and not self.d3d9_effect:
                self.d.error("E0407", f"{what} to uniform '{sym.name}': global variables are "
                             "read-only (declare it 'static' to write it)", e.span)
                return False
            if sym.kind == "global":
                # D3D9's effect compiler allowed it (later ones: compatibility mode): the
                # shader writes its own copy, which starts as the parameter's value at each
                # invocation; the parameter itself does not change (fxc/ir/lower.py).
                self.d.warning("W0407", f"{what} to parameter '{sym.name}': writes a copy "
                               "local to this shader invocation; the parameter keeps its value",
                               e.span)
                return True
            return True
        if isinstance(e, ast.Member):
            ot = self.cm.types.get(id(e.object))
            if isinstance(ot, Numeric):
                comps = self._swizzle_components(e.name, ot)
                if comps is not None and len(set(comps)) != len(comps):
                    self.d.error("E0408", f"swizzle '.{e.name}' repeats a component and cannot be "
                                 "written", e.span)
                    return False
            return self.lvalue(e.object, what)
        if isinstance(e, ast.Index):
            return self.lvalue(e.object, what)
        if isinstance(e, ast.Cast):
            # `(float2)v = x` writes the components of v the cast keeps (fxc.back.glsl_lvalue);
            # a scalar viewed as more components (`(float3)(float)v`) is that one component
            # each time, so the last of the value's components is the one that stays.
            st, dt = self.cm.types.get(id(e.operand)), self.cm.types.get(id(e))
            if st is not None and dt is not None and T.all_numeric(st) and T.all_numeric(dt) \
                    and (T.flat_size(dt) <= T.flat_size(st) or T.flat_size(st) == 1):
                return self.lvalue(e.operand, what)
        if isinstance(e, ast.Constructor):
            # `float4(a, b) = v` writes a's components, then b's.
            return all([self.lvalue(a, what) for a in e.args])
        if isinstance(self.cm.types.get(id(e)), ErrorType):
            return False
        self.d.error("E0408", f"{what}: expression is not an lvalue", e.span)
        return False

    def _swizzle_components(self, name: str, t: Numeric) -> tuple[Any, ...] | None:
        if t.is_matrix:
            return parse_matrix_swizzle(name, t.rows, t.cols)
        return parse_swizzle(name, t.size)

    def conditional(self, e: ast.Conditional) -> Type:
        c = self.expr(e.cond)
        a = self.expr(e.then)
        b = self.expr(e.else_)
        if any(isinstance(x, ErrorType) for x in (a, b, c)):
            return ERROR
        if isinstance(a, Numeric) and isinstance(b, Numeric):
            common, _ = T.common_type(a, b)
            if common is None:
                self.d.error("E0417", f"'?:' operands '{a}' and '{b}' are incompatible", e.span)
                return ERROR
            if not R.conditional_shape(self.d, c, common, e.cond.span):
                return ERROR
            r = c.with_base(common.base) if isinstance(c, Numeric) and c.size > 1 and \
                common.size == 1 else common
            if isinstance(c, Numeric):
                self.cm.implicit[id(e.cond)] = c.with_base("bool") if c.size > 1 else BOOL
            self.cm.implicit[id(e.then)] = r
            self.cm.implicit[id(e.else_)] = r
            return r
        if a == b:
            if isinstance(c, Numeric):
                self.cm.implicit[id(e.cond)] = BOOL
            return a
        self.d.error("E0417", f"'?:' operands '{a}' and '{b}' are incompatible", e.span)
        return ERROR

    def call(self, e: ast.Call) -> Type:
        ts = [self.expr(a) for a in e.args]
        user = self.cm.functions.get(e.name)
        intr = I.lookup(e.name)
        if user and not (intr is not None and not self._user_match(user, ts)):
            # A user function of an intrinsic's name overloads it; the intrinsic still
            # answers calls no user overload takes.
            return self.user_call(e, user, ts)
        if intr is not None:
            if any(isinstance(t, ErrorType) for t in ts):
                return ERROR
            r = intr.resolve(ts)
            if isinstance(r, str):
                self.d.error("E0404", f"no matching overload of intrinsic '{e.name}' for "
                             f"({', '.join(map(str, ts))}): {r}", e.span)
                return ERROR
            for i in r.outs:
                self.lvalue(e.args[i], f"out argument {i + 1} of '{e.name}'")
            for a, at, pt in zip(e.args, ts, r.params):
                if isinstance(pt, Numeric) and isinstance(at, Numeric) and \
                        at.size > pt.size > 0 and at.size > 1 and e.name not in ("mul",):
                    self.d.warning("W0401", f"implicit truncation of vector type ('{at}' to "
                                   f"'{pt}') in argument of '{e.name}'", a.span)
                elif r.truncates and e.name == "mul" and isinstance(at, Numeric) and \
                        isinstance(pt, Numeric) and at.size > pt.size:
                    self.d.warning("W0401", f"implicit truncation of vector type ('{at}' to "
                                   f"'{pt}') in 'mul'", a.span)
            for i, (a, pt) in enumerate(zip(e.args, r.params)):
                if i not in r.outs and not isinstance(pt, ObjectType):
                    self.cm.implicit[id(a)] = pt
            self.cm.calls[id(e)] = intr
            self.cm.sigs[id(e)] = r
            if self.func is not None:
                self.func.intrinsics_used.add(e.name)
            return r.result
        names = list(self.cm.functions) + list(I.TABLE)
        self.d.error("E0401", f"undeclared function '{e.name}'{_suggest(e.name, names)}", e.span)
        return ERROR

    def _user_match(self, overloads: list[FuncSym], ts: list[Type]) -> bool:
        for f in overloads:
            required = sum(1 for p in f.params if p.decl.default is None
                           and "uniform" not in p.qualifiers)
            if required <= len(ts) <= len(f.params) and all(
                    T.conversion(at, p.type) is not None for at, p in zip(ts, f.params)):
                return True
        return False

    def user_call(self, e: ast.Call, overloads: list[FuncSym], ts: list[Type]) -> Type:
        if any(isinstance(t, ErrorType) for t in ts):
            return ERROR
        best: list[tuple[Overload.Key, FuncSym]] = []
        literals = [isinstance(a, ast.IntLit) and not a.suffix for a in e.args]
        for f in overloads:
            required = sum(1 for p in f.params if p.decl.default is None
                           and "uniform" not in p.qualifiers)
            if not (required <= len(ts) <= len(f.params)):
                continue
            ok = True
            for at, p in zip(ts, f.params):
                if p.is_out:
                    c = T.conversion(p.type, at) if at != p.type else T.Conversion(0)
                else:
                    c = T.conversion(at, p.type)
                if c is None:
                    ok = False
                    break
            if ok:
                outs = ["out" in p.qualifiers for p in f.params]
                best.append((Overload.rank(ts, [p.type for p in f.params], outs, literals), f))
        if not best:
            cands = tuple((f"candidate: {f.signature()}", self._origin(f.decl.span))
                          for f in overloads)
            self.d.error("E0404", f"no overload of '{e.name}' takes ({', '.join(map(str, ts))})",
                         e.span, notes=cands)
            return ERROR
        best.sort(key=lambda x: x[0])
        if len(best) > 1 and best[0][0] == best[1][0]:
            cands = tuple((f"candidate: {f.signature()}", self._origin(f.decl.span))
                          for c, f in best if c == best[0][0])
            self.d.error("E0405", f"ambiguous call to '{e.name}' with ({', '.join(map(str, ts))})",
                         e.span, notes=cands)
            return ERROR
        f = best[0][1]
        for a, at, p in zip(e.args, ts, f.params):
            if p.is_out:
                self.lvalue(a, f"out argument '{p.name}' of '{e.name}'")
            else:
                c = T.conversion(at, p.type)
                if c is not None and c.truncates:
                    self.d.warning("W0401", f"implicit truncation of vector type ('{at}' to "
                                   f"'{p.type}') in argument '{p.name}'", a.span)
                if not isinstance(p.type, ObjectType):
                    self.cm.implicit[id(a)] = p.type
        self.cm.calls[id(e)] = f
        if self.func is not None and f not in self.func.callees:
            self.func.callees.append(f)
        return f.ret

    def method(self, e: ast.MethodCall) -> Type:
        ot = self.expr(e.object)
        ts = [self.expr(a) for a in e.args]
        if isinstance(ot, ErrorType) or any(isinstance(t, ErrorType) for t in ts):
            return ERROR
        if not isinstance(ot, ObjectType):
            self.d.error("E0421", f"type '{ot}' has no method '{e.method}'", e.span)
            return ERROR
        r = M.resolve_method(ot, e.method, ts)
        if isinstance(r, str):
            self.d.error("E0421", r, e.span)
            return ERROR
        for i in r.outs:
            self.lvalue(e.args[i], f"out argument {i + 1} of '{e.method}'")
        for i, (a, pt) in enumerate(zip(e.args, r.params)):
            if i not in r.outs and not isinstance(pt, ObjectType):
                self.cm.implicit[id(a)] = pt
        self.cm.methods[id(e)] = r
        return r.result

    def constructor(self, e: ast.Constructor) -> Type:
        t = self.typeref(e.type)
        ts = [self.expr(a) for a in e.args]
        if isinstance(t, ErrorType) or any(isinstance(x, ErrorType) for x in ts):
            return t
        if not isinstance(t, Numeric):
            self.d.error("E0412", f"'{t}' cannot be constructed like a numeric type", e.span)
            return ERROR
        n = 0
        for a, at in zip(e.args, ts):
            if not isinstance(at, Numeric) and not T.all_numeric(at):
                self.d.error("E0416", f"constructor argument of type '{at}' is not numeric", a.span)
                return ERROR
            n += T.flat_size(at)        # arrays and structs give all their components
        if n != t.size and not (n == 1 and len(ts) == 1):
            self.d.error("E0412", f"'{t}' constructor needs {t.size} components, got {n}", e.span)
        return t

    def cast(self, e: ast.Cast) -> Type:
        t = self.with_dims(self.typeref(e.type), e.array_dims)
        src = self.expr(e.operand)
        if isinstance(t, ErrorType) or isinstance(src, ErrorType):
            return t
        if T.all_numeric(t) and T.all_numeric(src):
            if T.explicit_cast(src, t):
                return t
        elif T.conversion(src, t) is not None or T.object_cast(src, t):
            return t
        self.d.error("E0416", f"cannot cast from '{src}' to '{t}'", e.span)
        return ERROR

    def member(self, e: ast.Member) -> Type:
        ot = self.expr(e.object)
        if isinstance(ot, ErrorType):
            return ot
        if isinstance(ot, StructType):
            f = ot.field(e.name)
            if f is None:
                self.d.error("E0415", f"'{ot.name}' has no member '{e.name}'"
                             f"{_suggest(e.name, [x.name for x in ot.fields])}", e.span)
                return ERROR
            return f.type
        if isinstance(ot, Numeric):
            if ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols)
                if comps is None:
                    parts = e.name.split("_")[1:]
                    why = (" (zero-based _mRC and one-based _RC subscripts cannot be mixed)"
                           if len({p.startswith("m") for p in parts}) > 1 else "")
                    self.d.error("E0411", f"invalid matrix swizzle '.{e.name}' on '{ot}'{why}",
                                 e.span)
                    return ERROR
                return T.Numeric(ot.base) if len(comps) == 1 else T.vec(ot.base, len(comps))
            idx = parse_swizzle(e.name, ot.size)
            if idx is None:
                self.d.error("E0411", f"invalid swizzle '.{e.name}' on '{ot}' (use xyzw or rgba, "
                             "not mixed, within the vector's size)", e.span)
                return ERROR
            return T.Numeric(ot.base) if len(idx) == 1 else T.vec(ot.base, len(idx))
        if isinstance(ot, ObjectType) and e.name == "Length":
            n = M.length_size(ot)
            if n:
                return T.UINT if n == 1 else T.vec("uint", n)
        self.d.error("E0415", f"type '{ot}' has no member '{e.name}'", e.span)
        return ERROR

    def index(self, e: ast.Index) -> Type:
        ot = self.expr(e.object)
        it = self.expr(e.index)
        if isinstance(ot, ErrorType):
            return ot
        if isinstance(it, Numeric) and it.size != 1:
            self.d.error("E0420", f"index must be a scalar, got '{it}'", e.index.span)
        elif isinstance(it, Numeric):
            self.cm.implicit[id(e.index)] = it if it.base in ("int", "uint") else INT
        bound = (ot.size if isinstance(ot, ArrayType) and ot.size else
                 (ot.rows if ot.is_matrix else ot.size) if isinstance(ot, Numeric) and ot.size > 1
                 else None)
        c = self.fold(e.index) if bound is not None else None
        if c is not None and bound is not None and len(c.values) == 1 \
                and not 0 <= float(c.values[0]) < bound:
            # fxc.exe X3504: array index out of bounds.
            self.d.error("E0423", f"index {c.values[0]} is out of bounds for '{ot}' (0 to "
                         f"{bound - 1})", e.index.span)
            return ERROR
        if isinstance(ot, ArrayType):
            return ot.elem
        if isinstance(ot, Numeric) and ot.is_matrix:
            return T.vec(ot.base, ot.cols)
        if isinstance(ot, Numeric) and ot.is_vector:
            return T.Numeric(ot.base)
        self.d.error("E0420", f"cannot index a value of type '{ot}'", e.span)
        return ERROR

    # --- folding (fxc.sema.consteval: the one evaluator) ---------------------------------
    def fold_init(self, init: ast.Expr, t: Type) -> Const | None:
        return self.folder.fold_init(init, t)

    def fold(self, e: ast.Expr) -> Const | None:
        return self.folder.fold(e)

    def _const_value(self, e: ast.Ident) -> Const | None:
        sym = self.cm.refs.get(id(e)) or self.scope.lookup(e.name)
        if sym is not None and sym.value is not None and sym.const:
            return sym.value
        return None

    def _call_target(self, e: ast.Call) -> tuple[Any, Any] | None:
        target, sig = self.cm.calls.get(id(e)), self.cm.sigs.get(id(e))
        return None if target is None or sig is None else (target, sig)


class _Abort(Exception):
    pass


# Expressions are checked (and lowered, and emitted) recursively, about three frames per
# operand: a long generated sum needs more than Python's default depth of 1000 (3.11 frames
# cost no C stack). Deeper still is E0422 (here) or E0501 (lowering), not a crash.
RECURSION_LIMIT = 20000


@contextlib.contextmanager
def deep_recursion(limit: int = RECURSION_LIMIT) -> Iterator[None]:
    """Raise Python's recursion limit to at least ``limit`` inside the block; the previous
    limit is restored on the way out (for lowering and emitting as well as checking)."""
    old = sys.getrecursionlimit()
    if old < limit:
        sys.setrecursionlimit(limit)
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def check(module: ast.Module, diags: Diagnostics) -> CheckedModule:
    """Check ``module``; every problem goes to ``diags``; returns the side tables.

    The recursion limit stays raised after the check (process-wide) because lowering and
    emitting recurse over the same expressions and do not raise it themselves yet: once
    ``lower.lower_pass`` runs inside ``deep_recursion()``, this can run inside it too."""
    sys.setrecursionlimit(max(sys.getrecursionlimit(), RECURSION_LIMIT))
    return Checker(module, diags).run()


def _literals_only(e: object) -> bool:
    """``e`` is an operator or cast tree over number literals (``3000000000 + 3000000000``,
    ``-2147483648``, ``(uint)-1``), not a lone literal."""
    def leaf_ok(x: object) -> bool:
        if isinstance(x, (ast.IntLit, ast.FloatLit, ast.BoolLit)):
            return True
        return _literals_only(x)
    if isinstance(e, ast.Unary) and e.op in ("-", "+", "~", "!"):
        return leaf_ok(e.operand)
    if isinstance(e, ast.Binary):
        return leaf_ok(e.left) and leaf_ok(e.right)
    if isinstance(e, ast.Cast):
        return leaf_ok(e.operand)
    return False
