"""The checker's symbols and its output record: variables, functions, the checked module, and
the resolution of type names.

Input:  filled in by the checker (``fxc.sema.check``); ``resolve_typeref`` reads an
        ``ast.TypeRef`` against a module's structs and typedefs.
Output: ``VarSym``, ``FuncSym``, ``CheckedModule`` (the side tables keyed by ``id(node)``,
        described in ``fxc.sema.check``), ``Scope`` (nested name lookup), matrix swizzles.
Invariant: symbols compare by identity; the AST they point to is never mutated.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from fxc.diagnostics import Diagnostics
from fxc.diagnostics import suggest
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.consteval import Const
from fxc.sema.types import ERROR, Numeric, ObjectType, StructField, StructType, Type
from fxc.source import slot_setters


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
    """A checked function: its declaration, parameters, return type and what it calls and reads."""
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


@dataclass(frozen=True, slots=True)
class Convert:
    """One conversion the checker decided: the value of an expression (``CheckedModule.implicit``
    keys it by the expression's id) of type ``src`` used as ``dst``. ``kind`` says which HLSL
    rule put it there (``CONVERT_KINDS``); ``span`` is the converted expression's. Equal types
    are recorded too (the use is still a converting context); ``changes`` says whether the
    value changes type. The writers and the interpreter apply it; they never derive one.
    Made by ``ExprChecker.convert_at`` (and ``copy_back``/``convert_components``/the
    initializer lists) for the program's expressions; a stage's interface variables get
    theirs (kinds 'input'/'output') from ``fxc.ir.interface.interface_var``."""
    src: Type
    dst: Type
    kind: str
    span: Any = None

    def __init__(self, src: Type, dst: Type, kind: str, span: Any = None) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per converted expression
        _c_src(self, src)
        _c_dst(self, dst)
        _c_kind(self, kind)
        _c_span(self, span)

    @property
    def changes(self) -> bool:
        return self.src != self.dst


_c_src, _c_dst, _c_kind, _c_span = slot_setters(Convert)


# Where the checker converts a value (the ``kind`` of a ``Convert``).
CONVERT_KINDS = (
    "operand",       # of a binary operator or of unary -/~/!, at rules.operand_type
    "assignment",    # the value of a = (to the target's type) or of a op= (to the op's type)
    "initializer",   # a variable's initializer (an initializer list: per component slot,
                     # ``CheckedModule.init_lists``)
    "return",        # a return value, to the function's return type
    "argument",      # a call argument of an in parameter (user function, intrinsic, method)
    "default",       # a parameter's default value
    "compile",       # a compile expression's argument, to the entry's uniform parameter
    "cast",          # (T)x: the operand to T (explicit, by T.explicit_cast's rules)
    "constructor",   # T(x): the argument to T; T(a, b, ...): each numeric argument's
                     # components to T's base (arrays/structs give theirs unconverted)
    "condition",     # if/for/while/do condition (scalar bool) and ?:'s (bool of its shape)
    "select",        # the branches of ?:, to the result type
    "index",         # an array/vector/matrix index (int)
    "switch",        # a switch value and its case labels (int)
    "copy-back",     # an out/inout argument: the parameter's final value to the argument's type
    "input",         # a stage input (fxc.ir.interface): its register's type to the entry's view
    "output",        # a stage output: the entry's view to its register's type
)


@dataclass(slots=True)
class CheckedModule:
    """The checker's result for a module: symbols, types and the facts about each expression
    that lowering reads."""
    module: ast.Module
    globals: dict[str, VarSym] = field(default_factory=dict)
    global_order: list[VarSym] = field(default_factory=list)
    # One symbol per constant element of a global object array (``t[1]``), made on demand by
    # fxc.sema.objects.element_sym so that copies and bindings of an element compare equal.
    object_elements: dict[tuple[int, tuple[int, ...]], VarSym] = field(default_factory=dict)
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
    implicit: dict[int, Convert] = field(default_factory=dict)
    # out/inout arguments: id(argument) -> the conversion of the parameter's final value back
    # to the argument's type (copy-in of an inout argument is ``implicit``); the target of a
    # compound assignment (a op= b): the result back to its type (its read is ``implicit``).
    copy_back: dict[int, Convert] = field(default_factory=dict)
    # Initializer lists: id(ast.InitList) -> one conversion per component slot of the
    # destination, in HLSL order (the list flattened: the slot's source component type -> the
    # destination's; span: the item the component comes from).
    init_lists: dict[int, tuple[Convert, ...]] = field(default_factory=dict)
    # Componentwise conversions, one per scalar component in HLSL order (the component's
    # type -> the scalar type it becomes; span: the expression's): id(expr) -> the records of
    # a cast to or from an array or struct and of a constructor argument that is one
    # (id(operand) / id(argument), beside its whole-value ``implicit`` record), and of an
    # assignment to a cast/constructor view (id(ast.Assign): each component of the value,
    # at the view's type, to the type of the variable component it lands in).
    components: dict[int, tuple[Convert, ...]] = field(default_factory=dict)
    op_types: dict[int, Numeric] = field(default_factory=dict)
    pack_row_major: bool = False
    # Facts that are the same for every entry point of the module, made once by the stage
    # that needs them the first time one asks (lowering asks once per stage, and a technique's
    # stages share most functions). Keyed by id(FuncSym) where per function: the symbols
    # live as long as this module, so an id is never reused while its entry is here.
    # The static variables some function body may write (ids of their symbols):
    # fxc.sema.entry_restrictions.
    written_statics: set[int] | None = None
    # id(FuncSym), shader model -> what the entry checks of the function found there
    # (fxc.sema.entry_restrictions: its folded values and errors, the same from every entry).
    entry_checks: dict[tuple[int, float], Any] = field(default_factory=dict)
    # id(FuncSym) -> the nodes of its body in walk order (entry_restrictions._body_nodes)
    body_nodes: dict[int, ast.Nodes] = field(default_factory=dict)
    # shader model -> the propagated values every body starts from (entry_restrictions)
    entry_starts: dict[float, tuple[dict[int, Any], dict[int, bool]]] = \
        field(default_factory=dict)
    # Object variables given a global by some function (fxc.sema.objects.static_aliases of
    # every defined function), and per function the object writes (objects.object_writes).
    static_aliases: dict[int, VarSym] | None = None
    object_writes: dict[int, tuple[tuple[VarSym, Any], ...]] = field(default_factory=dict)

    def type_of(self, expr: object) -> Type:
        return self.types.get(id(expr), ERROR)

    def target_of(self, expr: object) -> Type:
        """The type ``expr``'s value is used as (``implicit``), else its own type."""
        c = self.implicit.get(id(expr))
        return c.dst if c is not None else self.types.get(id(expr), ERROR)

    def function(self, name: str) -> list[FuncSym]:
        return self.functions.get(name, [])

    def entry(self, name: str) -> FuncSym | None:
        """The function a shader named ``name`` compiles (``compile ps_2_0 name(...)``,
        ``-E name``): its first definition with a body; None when there is none."""
        fs = [f for f in self.functions.get(name, []) if f.decl.body is not None]
        return fs[0] if fs else None

    def resolve_type(self, ref: ast.TypeRef, diags: Diagnostics | None = None) -> Type:
        return resolve_typeref(self, ref, diags)

# --------------------------------------------------------------------------------------------
# Type resolution


def resolve_typeref(cm: CheckedModule, ref: ast.TypeRef, diags: Diagnostics | None) -> Type:
    name = ref.name
    t = T.parse_builtin(name)
    if isinstance(t, ObjectType) and t.is_texture and ref.args:
        arg = ref.args[0]
        elem = resolve_typeref(cm, arg, diags) if isinstance(arg, ast.TypeRef) else None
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
        diags.error("E0402", f"unknown type '{name}'{suggest(name, known)}", ref.span)
    return ERROR


def inherit(base: list[StructField], own: list[StructField]) -> list[StructField]:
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
            f = StructField(hidden, f.type, f.semantic, f.interpolation, f.row_major,
                                f.semantic_span)
        out.append(f)
    return out + own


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
# Scopes


class Scope:
    def __init__(self, parent: "Scope | None" = None):
        self.parent = parent
        self.names: dict[str, VarSym] = {}

    def lookup(self, name: str) -> VarSym | None:
        s: Scope | None = self
        while s is not None:
            if name in s.names:
                return s.names[name]
            s = s.parent
        return None

    def all_names(self) -> list[str]:
        out: list[str] = []
        s: Scope | None = self
        while s is not None:
            out.extend(s.names)
            s = s.parent
        return out
