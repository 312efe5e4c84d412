"""The checker's expressions: the type of every expression, the conversions at each use, and
the types written in declarations.

Input:  expressions of a checked module (``fxc.front.ast``) under the current scope.
Output: ``cm.types`` (each expression's type), ``cm.refs`` (what a name is), ``cm.implicit``
        (the type a value converts to where it is used; ``coerce``), ``cm.op_types`` (the
        type an operator computes in, ``rules.operand_type``), ``cm.consts`` (folds).
Invariants: an erroneous expression has type ``ERROR`` and was reported once; its users do not
report it again. ``?:`` selects numeric values (its condition's shape checked by
``restrictions.conditional_shape``) or objects of one type; struct and array operands are
E0417 whatever the condition (fxc.exe's X3020), a vector condition over them E0448.
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

from fxc.diagnostics import Diagnostics
from fxc.front import ast
from fxc.sema import methods as M
from fxc.sema import restrictions as R
from fxc.sema import rules as Rules
from fxc.sema import types as T
from fxc.sema.consteval import Const, Folder, wrap_int
from fxc.sema.symbols import (CONVERT_KINDS, CheckedModule, Convert, FuncSym, Scope,
                              parse_matrix_swizzle, resolve_typeref, suggest)
from fxc.sema.types import (BOOL, ERROR, FLOAT, INT, STRING, ArrayType, ErrorType, Numeric,
                            ObjectType, StructType, Type, parse_swizzle)

_ARITH = {"+", "-", "*", "/", "%"}
_CMP = {"<", ">", "<=", ">=", "==", "!="}
_BITS = {"&", "|", "^", "<<", ">>"}
_LOGIC = {"&&", "||"}


class ExprChecker:
    """Expressions and declared types (the first layer of ``fxc.sema.check.Checker``)."""
    m: ast.Module
    d: Diagnostics
    cm: CheckedModule
    globals: Scope
    scope: Scope
    func: FuncSym | None                     # the function whose body is being checked
    loop_depth: int
    switch_depth: int
    folder: Folder
    d3d9_effect: bool                        # a D3D9 effect: shaders may write globals (W0407)

    # Defined by the calls (fxc.sema.check_calls).
    def call(self, e: ast.Call) -> Type:
        raise NotImplementedError

    def method(self, e: ast.MethodCall) -> Type:
        raise NotImplementedError

    # --- declared types -----------------------------------------------------------------
    def typeref(self, ref: ast.TypeRef) -> Type:
        return resolve_typeref(self.cm, ref, self.d)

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

    def _origin(self, span: Any) -> Any:
        sm = self.d.source_map
        return sm.origin(span.start) if sm is not None and span is not None else None
    def variable_type(self, v: ast.Variable) -> tuple[Type, str | None, set[str], bool]:
        """A global or local variable's declared type (with its array dimensions; ERROR for
        void), the row/column_major written on it, its storage classes and whether it is
        const (``const`` as a storage class or a type modifier)."""
        t = self.typeref(v.type)
        maj = self.majority(v.type, t, f"'{v.name}'")
        t = self.with_dims(t, v.array_dims)
        t = self.not_void(t, "variables", v.name, v.name_span or v.span)
        storage = set(v.storage)
        return t, maj, storage, "const" in storage or "const" in v.type.modifiers

    # --- conversions at a use -----------------------------------------------------------
    def convert_at(self, e: ast.Expr, dst: Type, kind: str, src: Type | None = None) -> None:
        """Record that ``e``'s value is used as ``dst`` (the one place a conversion is
        decided; ``kind`` is one of ``symbols.CONVERT_KINDS``)."""
        assert kind in CONVERT_KINDS, kind
        if src is None:
            src = self.cm.types.get(id(e), ERROR)
        self.cm.implicit[id(e)] = Convert(src, dst, kind, getattr(e, "span", None))

    def convert_components(self, e: ast.Expr, srcs: list[Type], dsts: list[Type], kind: str,
                           key: object | None = None) -> None:
        """Record the componentwise conversion of ``e``'s value (its components' types
        ``srcs``; one component gives every slot) into components of types ``dsts``, in HLSL
        order (``cm.components``, keyed by ``key``, else ``e``)."""
        assert kind in CONVERT_KINDS, kind
        if len(srcs) == 1:
            srcs = srcs * len(dsts)
        if len(srcs) < len(dsts):
            return
        span = getattr(e, "span", None)
        self.cm.components[id(e if key is None else key)] = tuple(
            Convert(s, d, kind, span) for s, d in zip(srcs, dsts))

    def coerce(self, e: ast.Expr, src: Type, dst: Type, what: str, kind: str) -> None:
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
        self.convert_at(e, dst, kind, src)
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
        # One handler per node class (``_EXPR_HANDLERS``): an expression is looked up once
        # instead of tested against each class in turn (the node classes are final).
        name = _EXPR_HANDLERS.get(type(e))
        if name is None:
            return ObjectType("effect_value")       # CompileExpr / StateBlock / AsmBlock
        handler: Callable[[Any], Type] = getattr(self, name)
        return handler(e)

    def int_lit(self, e: ast.IntLit) -> Type:
        if not -2**31 <= e.value < 2**32:
            self.d.warning("W0402", f"integer literal {e.value} does not fit in 32 bits; "
                           f"it is truncated to {wrap_int(e.value, False)}", e.span)
        return T.UINT if "u" in e.suffix.lower() else INT

    def float_lit(self, e: ast.FloatLit) -> Type:
        return T.HALF if e.suffix.lower() == "h" else (T.DOUBLE if e.suffix.lower() == "l" else FLOAT)

    def bool_lit(self, e: ast.BoolLit) -> Type:
        return BOOL

    def string_lit(self, e: ast.StringLit) -> Type:
        return STRING

    def postfix(self, e: ast.Postfix) -> Type:
        ot = self.expr(e.operand)
        self.lvalue(e.operand, "increment/decrement")
        return ot

    def comma(self, e: ast.Comma) -> Type:
        last: Type = ERROR
        for x in e.exprs:
            last = self.expr(x, void_ok=True)
        return last

    def init_list(self, e: ast.InitList) -> Type:
        for x in e.items:
            self.expr(x)
        return ERROR

    def ident(self, e: ast.Ident) -> Type:
        sym = self.scope.lookup(e.name)
        if sym is None:
            if e.name in self.cm.functions:
                self.d.error("E0401", f"function '{e.name}' used as a value", e.span)
                return ERROR
            names = self.scope.all_names()
            self.d.error("E0401", f"undeclared identifier '{e.name}'{suggest(e.name, names)}",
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
            self.convert_at(e.operand, t.with_base("bool"), "operand")
            return t.with_base("bool")
        if e.op == "~":
            if not t.is_int and t.base != "bool":
                self.d.error("E0417", f"operator '~' needs an integer operand, got '{t}'", e.span)
                return ERROR
        r = t.with_base("int") if t.base == "bool" else t
        self.convert_at(e.operand, r, "operand")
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
        self.convert_at(e.left, work, "operand")
        self.convert_at(e.right, work, "operand")
        if e.op in _CMP or e.op in _LOGIC:
            return common.with_base("bool")
        return work

    def assign(self, e: ast.Assign) -> Type:
        t = self.expr(e.target)
        v = self.expr(e.value)
        self.lvalue(e.target, "assignment")
        if e.op == "=":
            self.coerce(e.value, v, t, "assignment", "assignment")
            lands = self.view_components(e.target)
            if lands is not None and T.all_numeric(t):
                # a cast/constructor view: each value component (at the view's type) into
                # the variable component it lands in, at that component's type
                self.convert_components(e.value, T.component_types(t), lands, "assignment",
                                        key=e)
        elif isinstance(t, Numeric) and isinstance(v, Numeric):
            c, _ = T.common_type(t, v)
            if c is None:
                self.d.error("E0417", f"operator '{e.op}': incompatible types '{t}' and '{v}'", e.span)
            else:
                # a op= b is a = a op b: both sides at the operator's type, back to a's type.
                work = Rules.operand_type(e.op[:-1], c)
                self.cm.op_types[id(e)] = work
                self.convert_at(e.value, work, "assignment")
                # the target read as the operator's left operand, and the result stored
                # back at the target's type (i += 1.5: i = int(i + 1.5))
                self.convert_at(e.target, work, "operand", t)
                self.cm.copy_back[id(e.target)] = Convert(work, t, "assignment", e.target.span)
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
            # `(float2)v = x` writes the components of v the cast keeps (fxc.back.glsl.lvalue);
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

    def view_components(self, e: ast.Expr) -> list[Type] | None:
        """The type of each variable component a cast/constructor view designates, in
        componentwise order (``types.view_positions``; a swizzle of a view picks its
        components); None when ``e`` is no view."""
        if isinstance(e, ast.Cast):
            inner = self._view_or_own(e.operand)
            st, dt = self.cm.types.get(id(e.operand), ERROR), self.cm.types.get(id(e), ERROR)
            if inner is None or not T.all_numeric(st) or not T.all_numeric(dt):
                return None
            pos = T.view_positions(st, dt)
            return [inner[i] for i in pos] if all(i < len(inner) for i in pos) else None
        if isinstance(e, ast.Constructor):
            parts = [self._view_or_own(a) for a in e.args]
            return None if any(p is None for p in parts) else [c for p in parts if p for c in p]
        if isinstance(e, ast.Member):
            ot = self.cm.types.get(id(e.object))
            inner = self.view_components(e.object)
            if inner is not None and isinstance(ot, StructType):
                at = 0
                for f in ot.fields:
                    if f.name == e.name:
                        return inner[at:at + T.flat_size(f.type)]
                    at += T.flat_size(f.type)
            if inner is None or not isinstance(ot, Numeric):
                return None
            comps = self._swizzle_components(e.name, ot)
            if comps is None:
                return None
            idx = [r * ot.cols + c for r, c in comps] if ot.is_matrix else list(comps)
            return [inner[i] for i in idx] if all(i < len(inner) for i in idx) else None
        return None

    def _view_or_own(self, e: ast.Expr) -> list[Type] | None:
        v = self.view_components(e)
        if v is not None:
            return v
        t = self.cm.types.get(id(e), ERROR)
        return T.component_types(t) if T.all_numeric(t) else None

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
                self.convert_at(e.cond, c.with_base("bool") if c.size > 1 else BOOL,
                                "condition")
            self.convert_at(e.then, r, "select")
            self.convert_at(e.else_, r, "select")
            return r
        if a == b:
            if isinstance(c, Numeric) and c.size > 1:
                # fxc.exe (X3020) takes no struct or array operands; a condition of more than
                # one component selects per component, which only numeric operands have
                self.d.error("E0448", f"the condition of '?:' is '{c}' but its operands are "
                             f"'{a}': a condition of more than one component selects per "
                             "component, so the operands must be numeric", e.cond.span)
                return ERROR
            if isinstance(a, (StructType, ArrayType)):
                # fxc.exe (X3020 "type mismatch between conditional values", even for two
                # values of one struct type and a scalar condition: DXC's -HV 2018 verify
                # tests, checked against fxc.exe) selects numeric values and objects only
                self.d.error("E0417", f"'?:' cannot select values of type '{a}': its operands "
                             "must be numeric (scalar, vector or matrix) or objects", e.span)
                return ERROR
            if isinstance(c, Numeric):
                self.convert_at(e.cond, BOOL, "condition")
            return a
        self.d.error("E0417", f"'?:' operands '{a}' and '{b}' are incompatible", e.span)
        return ERROR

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
        if len(ts) == 1:                  # float4(x), float4(m), float4(arr): the whole value
            self.convert_at(e.args[0], t, "constructor", ts[0])
            if _aggregate(ts[0]):         # an array's/struct's components, in order
                self.convert_components(e.args[0], T.component_types(ts[0]),
                                        T.component_types(t), "constructor")
            return t
        for a, at in zip(e.args, ts):     # each component to the constructed base, in order
            if isinstance(at, Numeric):
                self.convert_at(a, at.with_base(t.base), "constructor", at)
            else:                         # an array or struct: each of its components
                self.convert_components(a, T.component_types(at),
                                        [T.Numeric(t.base)] * T.flat_size(at), "constructor")
        return t

    def cast(self, e: ast.Cast) -> Type:
        t = self.with_dims(self.typeref(e.type), e.array_dims)
        src = self.expr(e.operand)
        if isinstance(t, ErrorType) or isinstance(src, ErrorType):
            return t
        if T.all_numeric(t) and T.all_numeric(src):
            if T.explicit_cast(src, t):
                self.convert_at(e.operand, t, "cast", src)
                if _aggregate(src) or _aggregate(t):    # componentwise, in order
                    self.convert_components(e.operand, T.component_types(src),
                                            T.component_types(t), "cast")
                return t
        elif T.conversion(src, t) is not None or T.object_cast(src, t):
            self.convert_at(e.operand, t, "cast", src)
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
                             f"{suggest(e.name, [x.name for x in ot.fields])}", e.span)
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
            self.convert_at(e.index, it if it.base in ("int", "uint") else INT, "index")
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

def _aggregate(t: Type) -> bool:
    return isinstance(t, (ArrayType, StructType))


# ExprChecker._expr's handler (method name) of each expression class.
_EXPR_HANDLERS: dict[type, str] = {
    ast.IntLit: "int_lit", ast.FloatLit: "float_lit", ast.BoolLit: "bool_lit",
    ast.StringLit: "string_lit", ast.Ident: "ident", ast.Unary: "unary",
    ast.Postfix: "postfix", ast.Binary: "binary", ast.Assign: "assign",
    ast.Conditional: "conditional", ast.Comma: "comma", ast.Call: "call",
    ast.MethodCall: "method", ast.Constructor: "constructor", ast.Cast: "cast",
    ast.Member: "member", ast.Index: "index", ast.InitList: "init_list",
}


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
