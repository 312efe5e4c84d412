"""The GLSL writer's expressions: HLSL expression AST -> GLSL expression code (fxc/back/glsl/writer.py).

Input:  checked expressions inside a ``WriterBase``: their types (``cm.types``) and the
        checker's record of every implicit conversion (``cm.implicit``: the type each operand,
        argument or value is used as; ``cm.op_types``: the type an operator computes in).
Output: ``ExprWriter``: ``expr``/``expr_as`` and one ``x_<Node>`` method per expression node
        (calls in calls.py), lvalues, indexing (arrays of arrays stored flat) and initializer
        lists.
Invariants: the code returned has the checker's type of the node (``expr_as``: the requested
type; ``value``: the type the checker recorded for its use); conversions are the checker's
record, never re-derived here (GLSL spelling only: a scalar operand of a vector operator stays
a scalar, GLSL applies it to every component); operands with side effects keep HLSL's evaluate-everything order for ``&&``, ``||`` and
``?:`` (helper calls ``fxc_and``/``fxc_or``/``fxc_sel``).
"""
from __future__ import annotations

import re
from typing import Any

from fxc.back.glsl import flatten as F
from fxc.back.glsl import lvalue as L
from fxc.back.glsl import matrix as M
from fxc.back.glsl import namer as N
from fxc.back.glsl import padded as P
from fxc.back import intdiv
from fxc.back.glsl.names import (_flat_array, const_code, EmitError, float_lit, paren,
                                 scalar_lit)
from fxc.back.glsl.types import WriterBase
from fxc.front import ast
from fxc.sema import methods as TM
from fxc.sema import types as T
from fxc.sema.check import FuncSym, VarSym, parse_matrix_swizzle
from fxc.sema.consteval import Const, convert_const, wrap_int
from fxc.sema.types import parse_swizzle
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructType, Type


_ERROR = T.ERROR
# The writer method of each expression node class, ``x_<class name>`` (looked up per node).
_X_METHOD: dict[type, str] = {}


def _x_method(cls: type) -> str:
    name = _X_METHOD[cls] = "x_" + cls.__name__
    return name


_CMP_FN = {"<": "lessThan", ">": "greaterThan", "<=": "lessThanEqual", ">=": "greaterThanEqual",
           "==": "equal", "!=": "notEqual"}

def _is_nested_index(w: "ExprWriter", e: ast.Index) -> bool:
    """``e`` indexes the row of an array of arrays (``m[i]`` inside ``m[i][j]``)."""
    o = e.object
    return isinstance(o, ast.Index) and isinstance(w.ty(o.object), ArrayType) and \
        isinstance(w.ty(o.object).elem, ArrayType)  # type: ignore[union-attr]


class ExprWriter(WriterBase):
    """Expressions of one stage."""

    def ty(self, e: object) -> Type:
        return self.types.get(id(e), _ERROR)

    def target(self, e: object) -> Type:
        """The type the checker converts ``e``'s value to where it is used."""
        return self.cm.target_of(e)

    def condition(self, e: ast.Expr) -> str:
        """A condition (if/for/while/do, scalar ``?:``) as the scalar bool the checker
        recorded for it (``cm.implicit``, kind 'condition')."""
        return self.truth(self.expr(e), self.cm.implicit[id(e)])

    def value(self, e: ast.Expr) -> str:
        """``e`` converted as the checker recorded (``cm.implicit``)."""
        return self.expr_as(e, self.target(e))

    def expr_as(self, e: ast.Expr, dst: Type) -> str:
        try:
            return self._expr_as(e, dst)
        except EmitError as err:
            if err.span is None:
                err.span = getattr(e, "span", None)
            raise

    def _expr_as(self, e: ast.Expr, dst: Type) -> str:
        if isinstance(e, ast.InitList):
            return self.init_list(e, dst)
        f = self.folded(e, dst)
        if f is not None:
            return f
        c = self.literal(e)
        if c is not None and isinstance(dst, Numeric) and not dst.is_matrix:
            cc = convert_const(c, dst)
            if cc is not None:
                return const_code(cc, dst)
        return self.convert(self.expr(e), self.ty(e), dst)

    def folded(self, e: ast.Expr, dst: Type) -> str | None:
        """SM 2/3: the value constant propagation folded for the integer expression ``e``
        (``StageIR.folded``), written as ``dst``; None when there is none or ``dst`` cannot
        hold it (an int of 3e9), or when the checker's constant of ``e`` has the same value:
        then the ordinary writer's text stands (``float4(p, 1)`` stays ``vec4(p, 1)``), so
        only the values the SM 2/3 rules change are written differently. A variable is
        replaced only where it converts to float (never an lvalue there)."""
        c = self.folds.get(id(e)) if self.folds else None
        if c is None or not isinstance(dst, Numeric) or dst.is_matrix:
            return None
        same = None if isinstance(e, ast.Ident) else self.literal(e)
        if same is not None and tuple(float(v) for v in same.values) == tuple(c.values):
            return None
        if isinstance(e, ast.Ident) and dst.base not in ("float", "half", "double"):
            return None
        if dst.base in ("int", "uint"):
            lo, hi = (0, 2**32 - 1) if dst.base == "uint" else (-2**31, 2**31 - 1)
            if not all(float(v).is_integer() and lo <= v <= hi for v in c.values):
                return None
        cc = convert_const(c, dst)
        return None if cc is None else const_code(cc, dst)

    def literal(self, e: ast.Expr) -> Const | None:
        """The folded value of ``e`` (literals included), to write converted constants as
        literals (``2`` -> ``2.0``) instead of constructor calls."""
        if isinstance(e, ast.IntLit):
            t = self.ty(e)
            return Const(t, (wrap_int(e.value, isinstance(t, Numeric) and t.base == "uint"),))
        if isinstance(e, ast.FloatLit):
            return Const(self.ty(e), (e.value,))
        if isinstance(e, ast.BoolLit):
            return Const(T.BOOL, (e.value,))
        c = self.cm.consts.get(id(e))
        return c if c is not None and isinstance(c.type, Numeric) else None

    def expr(self, e: ast.Expr) -> str:
        t = self.types.get(id(e), _ERROR)
        if self.folds and not isinstance(e, ast.Ident):
            f = self.folded(e, t)
            if f is not None:
                return f
        c = self.cm.consts.get(id(e))
        if c is not None and isinstance(t, Numeric) and not isinstance(e, ast.Ident):
            try:
                return const_code(c, t)
            except EmitError:
                pass
        cls = type(e)
        m = getattr(self, _X_METHOD.get(cls) or _x_method(cls), None)
        if m is None:
            raise EmitError(f"cannot lower {type(e).__name__} here", getattr(e, "span", None))
        try:
            return m(e)
        except EmitError as err:
            if err.span is None:              # locate at the innermost expression
                err.span = getattr(e, "span", None)
            raise

    def x_IntLit(self, e: ast.IntLit) -> str:
        unsigned = "u" in e.suffix.lower()
        return scalar_lit("uint" if unsigned else "int", wrap_int(e.value, unsigned))

    def x_FloatLit(self, e: ast.FloatLit) -> str:
        return float_lit(e.value)

    def x_BoolLit(self, e: ast.BoolLit) -> str:
        return "true" if e.value else "false"

    def x_Ident(self, e: ast.Ident) -> str:
        sym = self.cm.refs.get(id(e))
        if sym is None:
            raise EmitError(f"unresolved identifier '{e.name}'", e.span)
        if self.padded:
            p = self.padded_place(e)
            if p is not None:
                return P.value(self, *p)
        return self.var_name(sym, e)

    def padded_place(self, e: ast.Expr) -> tuple[str, Type, bool] | None:
        """Where ``e`` is (part of) a uniform the block declares padded (the wgsl target,
        fxc/back/glsl/padded.py): the code of its storage, its HLSL type and whether it is an
        array's element (``w[i]`` is the slot ``w[i]``, read as ``w[i].x``; ``g[i][j]`` of an
        array of arrays the slot ``g[i*3 + j]``); None elsewhere, and for what is read
        through a copy of the whole (a whole array of arrays, an index D3D
        evaluates before its object)."""
        if isinstance(e, ast.Ident):
            sym = self.cm.refs.get(id(e))
            if sym is None:
                return None
            sym = self.binding.get(id(sym), sym)
            if sym.kind != "global" or id(sym) not in self.padded \
                    or id(sym) in self.names.written:
                return None           # an entry's uniform parameter is a parameter inside it
            return self.names.uniform(sym), sym.type, False
        if isinstance(e, ast.Member):
            ot = self.ty(e.object)
            f = ot.field(e.name) if isinstance(ot, StructType) else None
            p = self.padded_place(e.object) if f is not None else None
            if p is None or f is None:
                return None
            return f"{p[0]}.{N.field_name(e.name)}", f.type, False
        if isinstance(e, ast.Index):
            ot = self.ty(e.object)
            if isinstance(ot, ArrayType) and (isinstance(ot.elem, ArrayType)
                                              or _is_nested_index(self, e)):
                # an array of arrays is stored flat: the slot g[i*3 + j], the indices in the
                # order the unpadded code evaluates them (``flat_index``)
                if isinstance(self.ty(e), ArrayType):
                    return None                 # a row: refused as a value by x_Index
                root, lin = self._flat_parts(e)
                p = self.padded_place(root)
                if p is None or not isinstance(p[1], ArrayType):
                    return None
                return f"{p[0]}[{lin}]", _flat_array(p[1])[0], True
            if not isinstance(ot, ArrayType) or not P.one_slot(ot) or self._index_first(e):
                return None
            p = self.padded_place(e.object)
            if p is None:
                return None
            return f"{p[0]}[{self.index_code(e.index)}]", ot.elem, True
        return None

    def var_name(self, sym: VarSym, e: Any = None) -> str:
        sym = self.binding.get(id(sym), sym)     # an object copy: the global it holds
        n = self.names.var(sym)
        if n is not None:
            return n
        if sym.kind in ("global", "static"):
            if isinstance(sym.type, ArrayType) and isinstance(sym.type.elem, ObjectType):
                raise EmitError(f"arrays of samplers or textures ('{sym.name}') are not "
                                "supported", getattr(e, "span", None))
            raise EmitError(f"'{sym.name}' is not available in this stage", getattr(e, "span", None))
        return self.local_names.setdefault(id(sym), N.local_name(sym.name))

    def x_Unary(self, e: ast.Unary) -> str:
        t = self.ty(e)
        ot = self.ty(e.operand)
        if e.op in ("++", "--"):
            return f"{e.op}{self.expr(e.operand)}"
        if e.op == "!":
            # the operand as the checker recorded it (kind 'operand': bool of its shape),
            # then GLSL's not of that bool (scalar) or bvec
            rec = self.cm.implicit[id(e.operand)]
            b = self.truth(self.expr(e.operand), rec)
            if isinstance(rec.dst, Numeric) and rec.dst.base != "bool":
                b = self.bvec(b, rec.dst)          # ! of a value: of its truth
            one = isinstance(rec.dst, Numeric) and rec.dst.size == 1
            return f"!{paren(b)}" if one else f"not({b})"
        code = self.value(e.operand)
        return f"{e.op}{paren(code)}" if e.op != "+" else code

    def x_Postfix(self, e: ast.Postfix) -> str:
        return f"{self.expr(e.operand)}{e.op}"

    def operand(self, e: ast.Expr) -> str:
        t, dst = self.ty(e), self.target(e)
        if isinstance(t, Numeric) and isinstance(dst, Numeric) and t.size == 1 and dst.size > 1:
            # GLSL applies a scalar to every component (matrices included: m * 2.0 is
            # component-wise, while m * mat2(2.0) would be a matrix product).
            return self.expr_as(e, Numeric(dst.base))
        return self.expr_as(e, dst)

    def x_Binary(self, e: ast.Binary) -> str:
        a, b = self.ty(e.left), self.ty(e.right)
        common = self.cm.op_types.get(id(e))      # the checker's operand type
        if not isinstance(a, Numeric) or not isinstance(b, Numeric) or common is None:
            raise EmitError("invalid operands", e.span)
        op = e.op
        if op in ("&&", "||"):
            bt = common
            x, y = self.value(e.left), self.value(e.right)
            if bt.size == 1:
                if self.side_effects(e.right):
                    # HLSL (before 2021) evaluates both operands: a call evaluates each
                    # argument, left to right.
                    fn = "fxc_and" if op == "&&" else "fxc_or"
                    self.helper(f"{fn}:bool", f"bool {fn}(bool a, bool b) {{ return a {op} b; }}")
                    return f"{fn}({x}, {y})"
                return f"({x} {op} {y})"
            n = T.glsl_name(bt)
            fn = "fxc_and" if op == "&&" else "fxc_or"
            comps = ", ".join(f"a.{c} {op} b.{c}" for c in "xyzw"[:bt.size])
            self.helper(f"{fn}:{n}", f"{n} {fn}({n} a, {n} b) {{ return {n}({comps}); }}")
            return f"{fn}({x}, {y})"
        if op in ("/", "%") and common.is_int and not T.glsl_is_mat(common):
            return self.int_div(op, common, self.value(e.left), self.value(e.right))
        if op in _CMP_FN or op == "%":
            # Component-wise functions need both operands at the full common type.
            x, y = self.value(e.left), self.value(e.right)
            if op == "%":
                tn = T.glsl_name(common)
                if common.is_float:
                    self.helper(f"fxc_fmod:{tn}", f"{tn} fxc_fmod({tn} x, {tn} y) "
                                "{ return x - y * trunc(x / y); }")
                    return f"fxc_fmod({x}, {y})"
                # An integer matrix is a float matrix in GLSL (no integer division to trap).
                self.helper(f"fxc_irem:{tn}",
                            f"{tn} fxc_irem({tn} x, {tn} y) {{ return x - y * (x / y); }}")
                return f"fxc_irem({x}, {y})"
            if common.size == 1:
                return f"({x} {op} {y})"
            if T.glsl_is_mat(common):
                raise EmitError("matrix comparisons are not supported", e.span)
            return f"{_CMP_FN[op]}({x}, {y})"
        x, y = self.operand(e.left), self.operand(e.right)
        if op == "*" and a.is_matrix and b.is_matrix and T.glsl_is_mat(common):
            return f"matrixCompMult({x}, {y})"
        return f"({x} {op} {y})"

    def int_div(self, op: str, t: Numeric, x: str, y: str) -> str:
        """Integer ``x / y`` or ``x % y`` (both at type ``t``) with D3D's answers, through a
        helper that never divides by zero or INT_MIN by -1 (fxc/back/intdiv.py says why)."""
        name, defs = intdiv.helper(op, T.glsl_name(t), not self._sm3())
        for key, code in defs:
            self.helper(key, code)
        return f"{name}({x}, {y})"

    def _sm3(self) -> bool:
        p = self.profile
        return len(p) > 3 and p[3] in "123"

    def x_Assign(self, e: ast.Assign) -> str:
        return f"({self.assign_code(e)})"     # inside an expression: (y = f(x)) > 0

    def assign_code(self, e: ast.Assign) -> str:
        if L.is_scatter_target(e.target):
            raise EmitError("an assignment to a cast or constructor is supported as a "
                            "statement only", e.span)
        tt = self.ty(e.target)
        target = self.lvalue(e.target)
        if e.op == "=":
            return f"{target} = {self.value(e.value)}"
        op = e.op[:-1]
        vt = self.ty(e.value)
        work = self.cm.op_types.get(id(e))        # a op= b computes a op b at this type
        if not isinstance(tt, Numeric) or not isinstance(vt, Numeric) or work is None:
            raise EmitError("invalid compound assignment", e.span)
        # The value at the operator's type (a scalar stays a scalar: GLSL splats it).
        rhs_t = Numeric(work.base) if vt.size == 1 and not work.is_matrix else work
        v = self.expr_as(e.value, rhs_t)
        full = self.convert(v, rhs_t, work)       # for the component-wise helpers
        # the target's read and the result's store, as the checker recorded them
        read, back = self.cm.implicit[id(e.target)], self.cm.copy_back[id(e.target)]
        same = T.glsl_name(read.dst) == T.glsl_name(read.src) == T.glsl_name(back.dst)
        lhs = target if same else self.convert(target, read.src, read.dst)
        if op in ("/", "%") and work.is_int and not T.glsl_is_mat(work):
            r = self.int_div(op, work, lhs, full)
        elif op == "%":
            tn = T.glsl_name(work)
            if work.is_float:
                self.helper(f"fxc_fmod:{tn}",
                            f"{tn} fxc_fmod({tn} x, {tn} y) {{ return x - y * trunc(x / y); }}")
                r = f"fxc_fmod({lhs}, {full})"
            else:
                self.helper(f"fxc_irem:{tn}",
                            f"{tn} fxc_irem({tn} x, {tn} y) {{ return x - y * (x / y); }}")
                r = f"fxc_irem({lhs}, {full})"
        elif op == "*" and T.glsl_is_mat(work) and vt.is_matrix:
            r = f"matrixCompMult({lhs}, {v})"
        elif same:
            return f"{target} {e.op} {v}"
        else:
            r = f"({lhs} {op} {v})"
        # The result converts back to the target's type (int i; i += 1.5: i = int(i + 1.5)).
        return f"{target} = {r if same else self.convert(r, back.src, back.dst)}"

    def lvalue(self, e: ast.Expr) -> str:
        if isinstance(e, ast.Member):
            ot = self.ty(e.object)
            if isinstance(ot, Numeric) and ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols)
                if comps and len(comps) == 1:
                    return M.elem(paren(self.lvalue(e.object)), ot, *comps[0])
                raise EmitError("assignment to a multi-component matrix swizzle is not supported",
                                e.span)
            if isinstance(ot, Numeric) and ot.size == 1:
                return self.lvalue(e.object)
        return self.expr(e)

    def x_Conditional(self, e: ast.Conditional) -> str:
        t = self.ty(e)
        # the condition as the checker recorded it: bool of its shape selects per component
        cond_rec = self.cm.implicit.get(id(e.cond))
        ct = cond_rec.dst if cond_rec is not None else self.ty(e.cond)
        if isinstance(ct, Numeric) and T.glsl_is_mat(ct) and isinstance(t, Numeric) \
                and T.glsl_is_mat(t) and (ct.rows, ct.cols) == (t.rows, t.cols):
            # A per-component select on matrices: GLSL's mix takes vectors, so row by row;
            # the record's conversion to bool is the helper's notEqual, row by row (GLSL
            # matrices hold floats, a bool matrix too).
            assert cond_rec is not None and ct.base == "bool", cond_rec
            tn = T.glsl_name(t)
            self.helper(f"fxc_msel:{tn}", f"{tn} fxc_msel({tn} c, {tn} a, {tn} b) {{ for (int i "
                        f"= 0; i < {t.rows}; ++i) a[i] = mix(b[i], a[i], notEqual(c[i], "
                        f"vec{t.cols}(0.0))); return a; }}")
            return f"fxc_msel({self.expr(e.cond)}, {self.value(e.then)}, " \
                   f"{self.value(e.else_)})"
        if isinstance(ct, Numeric) and ct.size > 1 and isinstance(t, Numeric) and t.size > 1:
            a, b = self.value(e.then), self.value(e.else_)
            cond = self.condition(e.cond)         # bool of the condition's shape
            if ct.size != t.size:
                cond = f"{paren(cond)}.{'xyzw'[:t.size]}"
            tn = T.glsl_name(t)
            bn = T.glsl_name(T.vec(ct.base, t.size))   # the recorded condition, t's size
            if t.is_float:
                return f"mix({b}, {a}, {cond})"
            comps = ", ".join(f"c.{x} ? a.{x} : b.{x}" for x in "xyzw"[:t.size])
            self.helper(f"fxc_select:{tn}",
                        f"{tn} fxc_select({bn} c, {tn} a, {tn} b) {{ return {tn}({comps}); }}")
            return f"fxc_select({cond}, {a}, {b})"
        cond = self.condition(e.cond)
        a, b = self.value(e.then), self.value(e.else_)
        if (self.side_effects(e.then) or self.side_effects(e.else_)) \
                and not isinstance(t, ArrayType):
            tn = self.tname(t)                    # both branches are evaluated in HLSL
            self.helper(f"fxc_sel:{tn}", f"{tn} fxc_sel(bool c, {tn} a, {tn} b) "
                        "{ return c ? a : b; }")
            return f"fxc_sel({cond}, {a}, {b})"
        return f"({cond} ? {a} : {b})"

    def side_effects(self, e: object) -> bool:
        """Whether evaluating ``e`` may write something (assignments, ++/--, user calls,
        intrinsics with out arguments)."""
        for n in ast.walk(e):
            if isinstance(n, (ast.Assign, ast.Postfix)):
                return True
            if isinstance(n, ast.Unary) and n.op in ("++", "--"):
                return True
            if isinstance(n, ast.Call):
                target = self.cm.calls.get(id(n))
                if isinstance(target, FuncSym):
                    return True
                sig = self.cm.sigs.get(id(n))
                if sig is not None and sig.outs:
                    return True
        return False

    def x_Comma(self, e: ast.Comma) -> str:
        return "(" + ", ".join(self.expr(x) for x in e.exprs) + ")"
    def x_Constructor(self, e: ast.Constructor) -> str:
        t = self.ty(e)
        if not isinstance(t, Numeric):
            raise EmitError("bad constructor", e.span)
        if len(e.args) == 1:                      # the checker's record: the whole value
            conv = self.cm.implicit[id(e.args[0])]
            if F.is_aggregate(conv.src):          # float4(array of 4): its components
                recs = self.cm.components[id(e.args[0])]
                return f"{F.cast_helper(self, conv.src, conv.dst, recs)}({self.expr(e.args[0])})"
            return self.convert(self.expr(e.args[0]), conv.src, conv.dst)
        parts: list[str] = []
        for a in e.args:
            # GLSL's constructor converts each component to the constructed base, as the
            # checker's record says (kind 'constructor'); a folded SM 2/3 integer is written
            # at that base.
            at = self.ty(a)
            rec = self.cm.implicit.get(id(a))
            f = self.folded(a, rec.dst) if rec is not None and isinstance(at, Numeric) and \
                not at.is_matrix and t.is_float else None
            code = f if f is not None else self.expr(a)
            if F.is_aggregate(at):                # arrays/structs give their components,
                # each as the checker recorded (GLSL's constructor converts a component to
                # the constructed base by itself; any other record is spelled out)
                for (c, ct), r in zip(F.leaves(self, paren(code), at),
                                      self.cm.components[id(a)]):
                    parts.append(c if r.dst == Numeric(t.base) else
                                 self.convert(self.convert(c, ct, r.src), r.src, r.dst))
            elif isinstance(at, Numeric) and at.is_matrix:   # flatten row by row
                parts.extend(M.rows(paren(code), at))
            else:
                parts.append(code)
        return f"{T.glsl_name(t)}({', '.join(parts)})"

    def x_Cast(self, e: ast.Cast) -> str:
        conv = self.cm.implicit[id(e.operand)]    # the checker's record, kind 'cast'
        st, t = conv.src, conv.dst
        if isinstance(t, Numeric) and t.is_float:
            f = self.folded(e.operand, t)        # SM 2/3: an integer folded beyond int range
            if f is not None:
                return f
        code = self.expr(e.operand)
        if (F.is_aggregate(t) or F.is_aggregate(st)) and t != st and not (
                isinstance(st, Numeric) and st.size == 1):
            try:                                  # componentwise: first components in order
                recs = self.cm.components.get(id(e.operand))
                return f"{F.cast_helper(self, st, t, recs)}({code})"
            except F.FlattenError as err:
                raise EmitError(str(err), e.span) from None
        if isinstance(t, Numeric) and isinstance(st, Numeric) and st.size > 1 and t.size > 1 \
                and st.is_vector and t.is_vector and st.size < t.size:
            raise EmitError(f"cannot cast '{st}' to '{t}'", e.span)
        return self.convert(code, st, t)

    def x_Member(self, e: ast.Member) -> str:
        ot = self.ty(e.object)
        if isinstance(ot, ObjectType) and e.name == "Length":
            return TM.lower_length(ot, self.combined_sampler(e.object, None, False))
        if self.padded and isinstance(ot, StructType):
            p = self.padded_place(e)
            if p is not None:
                return P.value(self, *p)
        obj = self.expr(e.object)
        if isinstance(ot, StructType):
            return f"{paren(obj)}.{N.field_name(e.name)}"
        if isinstance(ot, Numeric):
            if ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols) or ()
                parts = [M.elem(paren(obj), ot, r, c) for r, c in comps]
                if len(parts) == 1:
                    if T.glsl_is_mat(ot) and not ot.is_float:     # a mat stores floats
                        return f"{T.glsl_base(ot.base)}({parts[0]})"
                    return parts[0]
                return f"{T.glsl_name(T.vec(ot.base, len(parts)))}({', '.join(parts)})"
            idx = parse_swizzle(e.name, ot.size) or ()
            if ot.size == 1:
                if len(idx) == 1:
                    return obj
                return f"{T.glsl_name(T.vec(ot.base, len(idx)))}({obj})"
            return f"{paren(obj)}.{''.join('xyzw'[i] for i in idx)}"
        raise EmitError(f"member '{e.name}' of '{ot}'", e.span)

    def x_Index(self, e: ast.Index) -> str:
        ot = self.ty(e.object)
        if isinstance(ot, ArrayType) and isinstance(ot.elem, ObjectType):
            # An element of a global sampler array is a GLSL sampler of its own (the builder
            # resolved the element: fxc.sema.objects.element).
            name = self.names.elements.get(self.ir.element_at.get(id(e), ""))
            if name is None:
                raise EmitError(f"'{ot}': an element of a sampler or texture array needs a "
                                "constant index here", e.span)
            return name
        if isinstance(ot, ArrayType) and (isinstance(ot.elem, ArrayType) or _is_nested_index(self, e)):
            if isinstance(self.ty(e), ArrayType):
                raise EmitError("a row of a multi-dimensional array cannot be used as a value "
                                "(index it fully)", e.span)
            if self.padded:
                p = self.padded_place(e)
                if p is not None:
                    return P.value(self, *p)
            base, lin = self.flat_index(e)
            return f"{paren(base)}[{lin}]"
        if isinstance(ot, Numeric) and ot.size == 1 and not ot.is_matrix:
            return self.expr(e.object)          # float1 is a GLSL float: v[0] is v
        if self.padded and isinstance(ot, ArrayType):
            p = self.padded_place(e)
            if p is not None:
                return P.value(self, *p)
        if self._index_first(e):
            # D3D evaluates the index before the object (`f()[f().x]` calls the index's f
            # first); GLSL evaluates `a[i]` object first but a call's arguments left to right,
            # so a helper taking (index, object) keeps D3D's order.
            it = self.target(e.index)
            body = self._element(ot, "v", "i")
            key = f"fxc_ix:{self.tname(it)}:{self.decl(ot, 'v')}"
            if key in self.helpers:
                name = self.helpers[key].split(" ", 2)[1].split("(")[0]
            else:
                name = f"fxc_ix{sum(1 for x in self.helpers if x.startswith('fxc_ix:'))}"
                self.helper(key, f"{self.tname(self.ty(e))} {name}({self.tname(it)} i, "
                                 f"{self.decl(ot, 'v')}) {{ return {body}; }}")
            return f"{name}({self.index_code(e.index)}, {self.expr(e.object)})"
        obj = self.expr(e.object)
        return self._element(ot, obj, self.index_code(e.index))

    def _element(self, ot: Type, obj: str, idx: str) -> str:
        """Element/row ``idx`` of the vector, matrix or array ``obj``."""
        if isinstance(ot, Numeric) and ot.is_matrix:
            row = M.row(paren(obj), ot, idx)
            if T.glsl_is_mat(ot) and not ot.is_float:            # a mat stores floats
                return f"{T.glsl_name(T.vec(ot.base, ot.cols))}({row})"
            return row
        return f"{paren(obj)}[{idx}]"

    def _index_first(self, e: ast.Index) -> bool:
        """Whether ``e.index`` must be evaluated before ``e.object`` by hand: one of them
        writes something (so the order shows) and the object is more than a variable (a
        variable's element is read after its index in GLSL too)."""
        if isinstance(e.object, ast.Ident) or self.literal(e.index) is not None:
            return False
        if not (self.side_effects(e.index) or self.side_effects(e.object)):
            return False
        ot = self.ty(e.object)
        return isinstance(ot, Numeric) or (isinstance(ot, ArrayType)
                                           and not isinstance(ot.elem, ArrayType))

    def index_code(self, ix: ast.Expr) -> str:
        return self.convert(self.expr(ix), self.ty(ix), self.target(ix))

    def flat_index(self, e: ast.Index) -> tuple[str, str]:
        """(flat array code, linear index) of ``a[i][j]...`` on a flattened array of arrays."""
        root, lin = self._flat_parts(e)
        return self.expr(root), lin

    def _flat_parts(self, e: ast.Index) -> tuple[ast.Expr, str]:
        """(the flattened array's expression, linear index code) of ``a[i][j]...``."""
        ot = self.ty(e.object)
        assert isinstance(ot, ArrayType)
        stride = _flat_array(ot.elem)[1] if isinstance(ot.elem, ArrayType) else 1
        idx = self.index_code(e.index)
        term = f"{paren(idx)} * {stride}" if stride != 1 else paren(idx)
        if isinstance(e.object, ast.Index) and isinstance(self.ty(e.object.object), ArrayType):
            root, lin = self._flat_parts(e.object)
            return root, f"{lin} + {term}"
        return e.object, term

    def x_StringLit(self, e: ast.StringLit) -> str:
        raise EmitError("strings cannot be used in shader code", e.span)

    def init_list(self, e: ast.InitList, dst: Type) -> str:
        """``{a, b, c}`` for ``dst``: flatten to scalar components, rebuild ``dst``, each
        component converted as the checker recorded for its slot (``cm.init_lists``)."""
        comps: list[tuple[str, Numeric]] = []
        self._flatten(e, comps)
        slots = self.cm.init_lists.get(id(e))
        if slots is None or len(slots) != len(comps):
            raise EmitError("initializer list without the checker's component record", e.span)
        pos = [0]

        def build(t: Type) -> str:
            if isinstance(t, Numeric):
                vals = []
                for _ in range(t.size):
                    code, ct = comps[pos[0]]       # ct: the component as GLSL stores it
                    cd = slots[pos[0]].dst
                    assert isinstance(cd, Numeric)
                    pos[0] += 1
                    if ct.base != cd.base and re.fullmatch(r"-?\d+u?|true|false|-?[\d.e+-]+", code):
                        code = scalar_lit(T.glsl_base(cd.base), float(code.rstrip("u"))
                                          if code not in ("true", "false") else code == "true")
                        ct = cd
                    vals.append(self.convert(code, ct, cd))
                return vals[0] if t.size == 1 else f"{T.glsl_name(t)}({', '.join(vals)})"
            if isinstance(t, ArrayType):
                leaf, n = _flat_array(t)
                if n == 0:
                    n = len(comps) // max(1, T.flat_size(leaf))
                return f"{self.tname(leaf)}[{n}]({', '.join(build(leaf) for _ in range(n))})"
            if isinstance(t, StructType):
                parts = []
                for f in t.fields:
                    if F.is_object(f.type):        # its slot is taken, nothing is stored
                        pos[0] += T.component_count(f.type)
                    else:
                        parts.append(build(f.type))
                return F.build_struct(self, t, parts)
            raise EmitError(f"cannot initialise '{t}' from a list", e.span)
        if T.component_count(dst) and T.component_count(dst) != len(comps) and not (
                isinstance(dst, ArrayType) and dst.size == 0):
            raise EmitError("initializer size mismatch", e.span)
        return build(dst)

    def _flatten(self, e: ast.Expr, out: list[tuple[str, Numeric]]) -> None:
        if isinstance(e, ast.InitList):
            for x in e.items:
                self._flatten(x, out)
            return
        t = self.ty(e)
        if isinstance(t, ObjectType):
            out.append(("", F.OBJECT))                # an object's slot (fxc.back.glsl.flatten)
            return
        c = self.literal(e)
        if c is not None and isinstance(t, Numeric):
            for v in c.values:                      # literals stay literals
                out.append((scalar_lit(T.glsl_base(t.base), v), Numeric(t.base)))
            return
        code = self.expr(e)
        if isinstance(t, Numeric):
            if t.size == 1:
                out.append((code, Numeric(t.base)))
            elif t.is_matrix:
                stored = Numeric(t.base if M.is_line(t) else "float")
                out.extend((x, stored) for x in M.components(paren(code), t))
            else:
                for k in range(t.cols):
                    out.append((f"{paren(code)}.{'xyzw'[k]}", Numeric(t.base)))
            return
        if F.is_aggregate(t):
            try:
                out.extend(F.leaves(self, paren(code), t))
                return
            except F.FlattenError:
                pass
        raise EmitError(f"cannot flatten '{t}' in an initializer list", e.span)
