"""Expression evaluation of the interpreter: every expression of a checked function, all
lanes at once, and stores to lvalues.

Input:  checked expressions (``fxc.front.ast``) with the checker's record: ``cm.types`` (each
        expression's type), ``cm.implicit`` (the type each operand, argument or value is used
        as), ``cm.op_types`` (the type an operator computes in), ``cm.refs``/``cm.calls``/
        ``cm.sigs``/``cm.methods`` (what names and calls resolve to), ``cm.consts`` (folds).
Output: the expression's value (``fxc.analysis.interp_values``' model).
Stores to casts and constructors (``(float2)p = v``, ``float4(a, b) = v``) write the
components ``types.view_positions`` designates, the GLSL writer's rule.

Conversions are the checker's record, the same record the GLSL writer reads, so the two cannot
disagree about where a conversion goes. ``?:`` evaluates both operands (each under its own
mask) and selects; ``&&``/``||`` evaluate both sides (HLSL before 2021). Intrinsics and
texture methods are ``fxc.analysis.interp_intrinsics``.
Invariant: an expression evaluated under a mask changes variables only on the mask's lanes.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np

from fxc.analysis import interp_intrinsics as II
from fxc.analysis.interp_intrinsics import InterpError
from fxc.analysis.interp_track import Tracking
from fxc.analysis.interp_values import StructValue
from fxc.front import ast
from fxc.sema import rules as R
from fxc.sema import types as T
from fxc.sema.check import FuncSym, VarSym, parse_matrix_swizzle, parse_swizzle
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructType, Type
from fxc.ir.stage import Spec, StageIR

if TYPE_CHECKING:
    from fxc.analysis.interp import Interpreter


def _is_view(e: ast.Expr) -> bool:
    """A cast or constructor used as an lvalue, or a swizzle of one."""
    return isinstance(e, (ast.Cast, ast.Constructor)) or (
        isinstance(e, ast.Member) and _is_view(e.object))


def _sm_major(profile: str) -> int:
    """``ps_3_0`` -> 3 (4 when the profile does not say)."""
    p = profile.lower()
    return int(p[3]) if len(p) > 3 and p[3].isdigit() else 4


class Expressions(Tracking):
    """Expression evaluation (``ev``) and stores (``store``) over ``Tracking``."""
    profile: str
    statics: dict[VarSym, Any]               # static and const globals' values
    uniforms: dict[VarSym, Any]              # uniforms read so far
    discarded: np.ndarray                    # (N,) lanes that executed discard / clip
    stopped: np.ndarray                      # (N,) of those, the lanes that stopped running
    spec: Spec | None                        # the function copy being run (StageIR.specs)
    stage: StageIR | None
    held: set[int]                           # id() of the globals the stage holds

    # Defined by the statements (fxc.analysis.interp_stmts) and the interpreter's setup.
    def call_values(self, f: FuncSym, args: list[Any], spec: Spec | None = None
                    ) -> tuple[Any, dict[int, Any]]:
        raise NotImplementedError

    def _uniform_value(self, g: VarSym) -> Any:
        raise NotImplementedError

    def _whole(self) -> "Interpreter":
        # The intrinsics read the interpreter's sampler and texture bindings too: this layer
        # only ever runs as part of an Interpreter.
        return cast("Interpreter", self)

    # --- types and conversions at a use ------------------------------------------------
    def type_of(self, e: object) -> Type:
        return self.cm.types.get(id(e), T.ERROR)

    def target(self, e: object) -> Type:
        """The type the checker converts ``e``'s value to where it is used (``cm.implicit``)."""
        return self.cm.target_of(e)

    def value(self, e: ast.Expr) -> Any:
        """``e`` evaluated and converted as the checker recorded."""
        return self.convert(self.ev(e), self.type_of(e), self.target(e))

    def init_value(self, init: ast.Expr, t: Type) -> Any:
        if isinstance(init, ast.InitList):
            parts: list[np.ndarray] = []
            self._init_flat(init, parts)
            slots = self.cm.init_lists.get(id(init))
            if slots is not None:
                # each component converted as the checker recorded for its slot
                # (cm.init_lists), before the value is rebuilt; the columns are float64
                # at most, which holds every int, uint and bool component exactly
                cols = np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0))
                parts = [self._cast_base(cols[:, k:k + 1], s.dst.base)
                         if isinstance(s.dst, Numeric) else cols[:, k:k + 1]
                         for k, s in enumerate(slots)]
            flat = np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
            if isinstance(t, ArrayType) and t.size == 0:
                k = T.flat_size(t.elem)
                t = ArrayType(t.elem, flat.shape[1] // max(k, 1))
            if flat.shape[1] < T.flat_size(t):
                flat = np.concatenate([flat, np.zeros((self.n, T.flat_size(t) - flat.shape[1]),
                                                      self.f)], axis=1)
            return self.unflatten(flat, t)
        return self.value(init)

    def _init_flat(self, e: ast.Expr, out: list[np.ndarray]) -> None:
        if isinstance(e, ast.InitList):
            for x in e.items:
                self._init_flat(x, out)
            return
        v, t = self.ev(e), self.type_of(e)
        # a numeric item keeps its own dtype (ints exact) until its slot's conversion
        out.append(np.asarray(v).reshape(self.n, -1) if isinstance(t, Numeric)
                   else self.flatten(v, t))

    # --- variables and stores -----------------------------------------------------------
    def _lookup_env(self, sym: VarSym) -> dict[VarSym, Any]:
        fr = self.frames[-1] if self.frames else None
        if fr is not None and sym in fr.env:
            return fr.env
        if sym in self.statics:
            return self.statics
        if sym.kind == "global":
            if sym not in self.uniforms:
                if self.stage is not None and id(sym) not in self.held and \
                        not isinstance(sym.type, ObjectType):
                    raise InterpError(f"global '{sym.name}' is not one the stage holds")
                self.uniforms[sym] = self._uniform_value(sym)
            return self.uniforms
        if fr is not None:
            return fr.env
        return self.statics

    def components(self, v: Any, t: Type, recs: tuple[Any, ...]) -> np.ndarray:
        """(N, len(recs)): ``v``'s components (of type ``t``; one component fills every
        slot) each converted as the checker recorded (``cm.components``). Float64 columns
        hold every int, uint and bool component exactly."""
        flat = self.flatten(v, t)
        if flat.shape[1] == 1 and len(recs) > 1:
            flat = np.repeat(flat, len(recs), axis=1)
        cols = [self._cast_base(flat[:, k:k + 1], r.dst.base) if isinstance(r.dst, Numeric)
                else flat[:, k:k + 1] for k, r in enumerate(recs)]
        return np.concatenate(cols, axis=1).astype(self.f) if cols else flat[:, :0]

    def store(self, e: ast.Expr, val: Any, mask: np.ndarray | None,
              comps: tuple[Any, ...] | None = None) -> None:
        """``val`` into lvalue ``e``; ``comps``: an assignment's componentwise records, for a
        cast/constructor view (``cm.components``)."""
        if _is_view(e):
            self._store_view(e, val, mask, comps)
            return
        if isinstance(e, ast.Ident):
            sym = self.cm.refs.get(id(e))
            if sym is None:
                raise InterpError(f"unresolved name '{e.name}'")
            env = self._lookup_env(sym)
            old = env.get(sym)
            env[sym] = val if old is None else self.select(mask, val, old)
            return
        if isinstance(e, ast.Member):
            ot = self.type_of(e.object)
            cur = self.ev(e.object, track=False)
            if isinstance(ot, StructType):
                new = StructValue(cur)
                new[e.name] = self.select(mask, val, cur[e.name])
                self.store(e.object, new, None)
                return
            if isinstance(ot, Numeric):
                arr = np.array(cur)
                val = np.asarray(val).reshape(self.n, -1)
                if ot.is_matrix:
                    comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols) or ()
                    for j, (r, c) in enumerate(comps):
                        arr[:, r, c] = self._where(mask, val[:, j], cur[:, r, c])
                else:
                    comp_idx = parse_swizzle(e.name, ot.size) or ()
                    for j, i in enumerate(comp_idx):
                        arr[:, i] = self._where(mask, val[:, j], cur[:, i])
                self.store(e.object, arr, None)
                return
        if isinstance(e, ast.Index):
            ot = self.type_of(e.object)
            idx = self._index(e.index, ot)          # D3D: the index before the object
            cur = self.ev(e.object, track=False)
            m = np.ones(self.n, bool) if mask is None else mask
            if isinstance(cur, list):
                new_l = list(cur)
                for k in range(len(cur)):
                    mk = m & (idx == k)
                    if mk.any():
                        new_l[k] = self.select(mk, val, cur[k])
                self.store(e.object, new_l, None)
                return
            arr = np.array(cur)
            for k in range(arr.shape[1]):
                mk = m & (idx == k)
                if mk.any():
                    if arr.ndim == 3:
                        arr[:, k, :] = np.where(mk[:, None], np.asarray(val).reshape(self.n, -1),
                                                cur[:, k, :])
                    else:
                        arr[:, k] = np.where(mk, np.asarray(val).reshape(self.n), cur[:, k])
            self.store(e.object, arr, None)
            return
        raise InterpError("assignment to an expression that is not an lvalue")

    def _view_leaves(self, e: ast.Expr) -> list[tuple[ast.Expr, int]]:
        """The components a cast/constructor target designates, in componentwise order, each
        as (the plain lvalue holding it, its index among that lvalue's components): the rule
        of ``types.view_positions``, as the GLSL writer (fxc.back.glsl.lvalue) applies it."""
        if isinstance(e, ast.Cast):
            inner = self._view_leaves(e.operand)
            return [inner[i] for i in T.view_positions(self.type_of(e.operand), self.type_of(e))]
        if isinstance(e, ast.Constructor):
            return [x for a in e.args for x in self._view_leaves(a)]
        ot = self.type_of(e.object) if isinstance(e, ast.Member) else None
        if isinstance(e, ast.Member) and isinstance(ot, Numeric) and _is_view(e.object):
            inner = self._view_leaves(e.object)
            if ot.is_matrix:
                return [inner[r * ot.cols + c]
                        for r, c in parse_matrix_swizzle(e.name, ot.rows, ot.cols) or ()]
            return [inner[i] for i in parse_swizzle(e.name, ot.size) or ()]
        if isinstance(e, ast.Member) and isinstance(ot, StructType) and _is_view(e.object):
            inner = self._view_leaves(e.object)
            at = 0
            for f in ot.fields:
                if f.name == e.name:
                    return inner[at:at + T.flat_size(f.type)]
                at += T.flat_size(f.type)
        if _is_view(e):
            raise InterpError("assignment to a view that is not a numeric component")
        return [(e, k) for k in range(T.flat_size(self.type_of(e)))]

    def _store_view(self, e: ast.Expr, val: Any, mask: np.ndarray | None,
                    comps: tuple[Any, ...] | None) -> None:
        """``(float2)p = v``, ``float4(a, b) = v``: each component of the value, in order,
        into the component it lands in, converted as the checker recorded (``comps``: to
        that component's type; a later write to the same component wins). Values go through
        the working float dtype."""
        src = self.flatten(val, self.type_of(e)) if comps is None else \
            self.components(val, self.type_of(e), comps)
        groups: dict[int, tuple[ast.Expr, list[tuple[int, int]]]] = {}
        for j, (leaf, k) in enumerate(self._view_leaves(e)):
            groups.setdefault(id(leaf), (leaf, []))[1].append((j, k))
        for leaf, writes in groups.values():
            lt = self.type_of(leaf)
            cur = self.flatten(self.ev(leaf, track=False), lt)
            for j, k in writes:
                cur[:, k] = src[:, j]
            self.store(leaf, self.unflatten(cur, lt), mask)

    def _index(self, e: ast.Expr, ot: Type) -> np.ndarray:
        v = self.ev(e)
        i = self._cast_base(np.asarray(v).reshape(self.n, -1)[:, 0], "int")
        size = ot.size if isinstance(ot, ArrayType) else (
            ot.rows if isinstance(ot, Numeric) and ot.is_matrix else
            (ot.size if isinstance(ot, Numeric) else 1))
        return np.clip(i, 0, max(size - 1, 0))   # out-of-range reads clamp (not D3D's 0)

    # --- expressions ----------------------------------------------------------------------
    def truth(self, e: ast.Expr) -> np.ndarray:
        """A condition's lanes, converted to bool as the checker recorded (``cm.implicit``,
        kind 'condition': a scalar bool)."""
        return np.asarray(self.value(e)).reshape(self.n).astype(bool)

    def ev(self, e: ast.Expr, track: bool = True) -> Any:
        # The checker's folded float constants (cm.consts) are float32; the reference
        # re-evaluates them. Folded integers are exact, and are what the compiled shader holds
        # (d3dcompiler's folding differs from run-time arithmetic on overflow): taken as folded.
        c = self.cm.consts.get(id(e))
        if c is not None and not isinstance(e, ast.Ident):
            t = self.type_of(e)
            if isinstance(t, Numeric) and t.base in R.INT_BASES and not t.is_matrix:
                return np.tile(np.array(c.values, np.int64), (self.n, 1))
        fn = getattr(self, "ev_" + type(e).__name__, None)
        if fn is None:
            raise InterpError(f"expression {type(e).__name__} is not interpreted")
        saved = self.track
        self.track = saved and track
        try:
            v = fn(e)
            if self.record is not None:
                self._record(e, v)
            return v
        finally:
            self.track = saved

    def ev_IntLit(self, e: ast.IntLit) -> Any:
        return np.full((self.n, 1), e.value, np.int64)

    def ev_FloatLit(self, e: ast.FloatLit) -> Any:
        return np.full((self.n, 1), e.value, self.f)

    def ev_BoolLit(self, e: ast.BoolLit) -> Any:
        return np.full((self.n, 1), e.value, bool)

    def ev_Ident(self, e: ast.Ident) -> Any:
        sym = self.cm.refs.get(id(e))
        if sym is None:
            raise InterpError(f"unresolved name '{e.name}'")
        env = self._lookup_env(sym)
        if sym not in env:
            env[sym] = self.zero(sym.type)
        return env[sym]

    def ev_Unary(self, e: ast.Unary) -> Any:
        t = self.type_of(e)
        if e.op in ("++", "--"):
            old = self.ev(e.operand)
            new = old + 1 if e.op == "++" else old - 1
            self.store(e.operand, new.astype(old.dtype), self.mask)
            self._track(e, new, [old])
            return new
        if e.op == "!":                # not of the operand as recorded (bool of its shape)
            return np.asarray(self.value(e.operand)) == 0
        v = self.value(e.operand)
        if isinstance(t, Numeric) and t.base in R.INT_BASES and e.op in ("-", "~"):
            return R.unary(e.op, R.convert(v, t.base), t.base).astype(np.int64)
        return R.unary(e.op, np.asarray(v), t.base if isinstance(t, Numeric) else "float")

    def ev_Postfix(self, e: ast.Postfix) -> Any:
        old = self.ev(e.operand)
        new = old + 1 if e.op == "++" else old - 1
        self.store(e.operand, new.astype(old.dtype), self.mask)
        self._track(e, new, [old])
        return old

    def binop(self, op: str, a: np.ndarray, b: np.ndarray, t: Numeric) -> np.ndarray:
        """``a op b`` by ``fxc.sema.rules`` (the constant folder's rules): integers in 32 bits,
        floats at the interpreter's precision; int lanes come back as int64."""
        if t.base in R.INT_BASES:
            r = R.binary(op, R.convert(a, t.base), R.convert(b, t.base), t.base, fold=False,
                         sm4=_sm_major(self.profile) >= 4)
            return r.astype(np.int64) if r.dtype != np.bool_ else r
        try:
            return R.binary(op, a, b, t.base, fold=False)
        except ValueError:
            raise InterpError(f"operator '{op}'") from None

    def ev_Binary(self, e: ast.Binary) -> Any:
        if e.op in ("&&", "||"):
            a = self.ev(e.left)
            la = np.asarray(a).reshape(self.n, -1) != 0
            saved = self.mask
            # HLSL (before 2021) evaluates both sides; track the right one only where it
            # decides the result, as a short-circuiting GPU compiler would run it.
            self.mask = saved & (la[:, 0] if e.op == "&&" else ~la[:, 0])
            b = self.ev(e.right)
            self.mask = saved
            # each operand as the checker recorded it (kind 'operand': bool of the common
            # shape), then the operator on the bools
            ra, rb = self.cm.implicit[id(e.left)], self.cm.implicit[id(e.right)]
            ab = np.asarray(self.convert(a, ra.src, ra.dst)) != 0
            bb = np.asarray(self.convert(b, rb.src, rb.dst)) != 0
            return (ab & bb) if e.op == "&&" else (ab | bb)
        work = self.cm.op_types.get(id(e))      # the checker's operand type
        if work is None:
            raise InterpError(f"operator '{e.op}' on non-numeric operands")
        ca, cb = self.value(e.left), self.value(e.right)
        r = self.binop(e.op, ca, cb, work)
        self._track(e, r, [ca, cb])
        return r

    def ev_Assign(self, e: ast.Assign) -> Any:
        v = self.value(e.value)
        if e.op == "=":
            new = v
        else:
            old = self.ev(e.target, track=False)
            work = self.cm.op_types[id(e)]      # a op= b: a op b at the checker's type
            read, back = self.cm.implicit[id(e.target)], self.cm.copy_back[id(e.target)]
            ca = self.convert(old, read.src, read.dst)
            r = self.binop(e.op[:-1], ca, v, work)
            self._track(e, r, [ca, v])
            new = self.convert(r, back.src, back.dst)
        self.store(e.target, new, self.mask, self.cm.components.get(id(e)))
        return new

    def ev_Conditional(self, e: ast.Conditional) -> Any:
        t = self.type_of(e)
        saved = self.mask
        # the condition as the checker recorded it: bool of its shape, or one bool
        cv = np.asarray(self.value(e.cond)).reshape(self.n, -1).astype(bool)
        if isinstance(t, Numeric) and cv.shape[1] > 1 and t.size == cv.shape[1]:
            lane_any, lane_none = cv.any(axis=1), ~cv.all(axis=1)
        else:
            cv = cv[:, :1]
            lane_any, lane_none = cv[:, 0], ~cv[:, 0]
        self.mask = saved & lane_any
        a = self.value(e.then)
        self.mask = saved & lane_none
        b = self.value(e.else_)
        self.mask = saved
        if isinstance(t, Numeric):
            a, b = np.asarray(a), np.asarray(b)
            m = cv.reshape((self.n,) + (cv.shape[1],) * 1) if cv.shape[1] > 1 else cv[:, 0]
            if m.ndim == 1:
                m = m.reshape((self.n,) + (1,) * (a.ndim - 1))
            elif a.ndim == 3:
                m = m.reshape(a.shape)
            return np.where(m, a, b)
        return self.select(cv[:, 0], a, b)

    def ev_Comma(self, e: ast.Comma) -> Any:
        v: Any = None
        for x in e.exprs:
            v = self.ev(x)
        return v

    def ev_Member(self, e: ast.Member) -> Any:
        ot = self.type_of(e.object)
        v = self.ev(e.object)
        if isinstance(ot, StructType):
            return v[e.name]
        if isinstance(ot, Numeric):
            a = np.asarray(v)
            if ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols)
                assert comps is not None
                return np.stack([a[:, r, c] for r, c in comps], axis=1)
            idx = parse_swizzle(e.name, ot.size)
            assert idx is not None
            return a.reshape(self.n, -1)[:, list(idx)]
        raise InterpError(f"member '.{e.name}' of '{ot}'")

    def ev_Index(self, e: ast.Index) -> Any:
        ot = self.type_of(e.object)
        # D3D evaluates the index first: `f()[f().x]` calls the index's f before the other.
        i = self._index(e.index, ot)
        v = self.ev(e.object)
        if isinstance(v, list):
            if (i == i[0]).all():
                return v[int(i[0])]
            out = v[0]
            for k in range(1, len(v)):
                out = self.select(i == k, v[k], out)
            return out
        a = np.asarray(v)
        if a.ndim == 3:
            return a[np.arange(self.n), i, :]
        return a[np.arange(self.n), i][:, None]

    def ev_Constructor(self, e: ast.Constructor) -> Any:
        """``T(x)`` converts the whole value, ``T(a, b, ...)`` each numeric argument's
        components to T's base (the checker's records, kind 'constructor'); arrays and
        structs give their components in order."""
        if len(e.args) == 1:
            conv = self.cm.implicit[id(e.args[0])]
            recs = self.cm.components.get(id(e.args[0]))
            v = self.ev(e.args[0])
            if recs is not None:                  # an array/struct: component by component
                return self.unflatten(self.components(v, conv.src, recs), conv.dst)
            return self.convert(v, conv.src, conv.dst)
        parts = []
        for a in e.args:
            v = self.ev(a)
            rec = self.cm.implicit.get(id(a))
            if rec is not None:
                parts.append(np.asarray(self.convert(v, rec.src, rec.dst)).reshape(self.n, -1))
            else:                                 # an array/struct: its components' records
                parts.append(self.components(v, self.type_of(a), self.cm.components[id(a)]))
        return self.unflatten(np.concatenate(parts, axis=1), self.type_of(e))

    def ev_Cast(self, e: ast.Cast) -> Any:
        conv = self.cm.implicit[id(e.operand)]    # the checker's record, kind 'cast'
        st, t = conv.src, conv.dst
        v = self.ev(e.operand)
        recs = self.cm.components.get(id(e.operand))
        if recs is not None:                      # to or from an array/struct: componentwise
            return self.unflatten(self.components(v, st, recs), t)
        if isinstance(t, Numeric) and isinstance(st, Numeric):
            if st.is_vector and t.is_matrix and not st.size == 1:
                flat = np.asarray(v).reshape(self.n, -1)[:, :t.size]
                return self.unflatten(self._cast_base(flat, t.base), t)
            return self.convert(v, st, t)
        return self.convert(v, st, t)

    def ev_InitList(self, e: ast.InitList) -> Any:
        # a parameter's default {..} has no type of its own: it is built as its record's
        return self.init_value(e, self.target(e))

    def ev_StringLit(self, e: ast.StringLit) -> Any:
        return None

    def ev_Call(self, e: ast.Call) -> Any:
        target = self.cm.calls.get(id(e))
        if isinstance(target, FuncSym):
            return self.user_call(e, target)
        if target is None:
            raise InterpError(f"unresolved call '{e.name}'")
        return II.call(self._whole(), e, target, self.cm.sigs[id(e)])

    def ev_MethodCall(self, e: ast.MethodCall) -> Any:
        return II.method(self._whole(), e, self.cm.methods[id(e)])

    def user_call(self, e: ast.Call, f: FuncSym) -> Any:
        args = []
        for i, p in enumerate(f.params):
            if i < len(e.args):
                a = e.args[i]
                if "out" in p.qualifiers and "inout" not in p.qualifiers:
                    args.append(self.zero(p.type))
                else:
                    args.append(self.value(a))
            elif p.decl.default is not None:
                args.append(self.value(p.decl.default))
            else:
                args.append(self._uniform_value(p))
        mask = self.mask
        # the callee's copy for this call site (StageIR.specs: its object bindings)
        spec = self.spec.calls.get(id(e)) if self.spec is not None else None
        ret, outs = self.call_values(f, args, spec)
        for i, v in outs.items():
            if i < len(e.args):
                a = e.args[i]
                back = self.cm.copy_back[id(a)]      # the checker's copy-out conversion
                self.store(a, self.convert(v, back.src, back.dst), mask & ~self.stopped)
        return ret

