"""The checker's calls: user functions (D3D's overload ranking), intrinsics (the one table) and
texture-object methods.

Input:  ``ast.Call`` / ``ast.MethodCall`` with their arguments.
Output: ``cm.calls`` (the ``FuncSym`` or ``intrinsics.Intrinsic`` a call resolved to),
        ``cm.sigs`` (the chosen signature), ``cm.methods``, the arguments' ``cm.implicit``
        (the parameter types of ``in`` arguments), the callee and intrinsic lists of the
        calling function.
Invariant: a user overload that takes the arguments answers before an intrinsic of the same
name; out/inout arguments are lvalues.
"""
from __future__ import annotations

from fxc.front import ast
from fxc.front.typenames import type_name_candidates
from fxc.sema import intrinsics as I
from fxc.sema import methods as M
from fxc.sema import overload as Overload
from fxc.sema import types as T
from fxc.sema.check_exprs import ExprChecker
from fxc.diagnostics import suggest
from fxc.sema.symbols import Convert, FuncSym
from fxc.sema.types import ERROR, ErrorType, Numeric, ObjectType, Type


class CallChecker(ExprChecker):
    """Calls (the second layer of ``fxc.sema.check.Checker``)."""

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
                # The table computes every out value at the first parameter's type
                # (sincos, modf, frexp); it is stored converted to the argument's type.
                self.copy_back(e.args[i], r.params[0], ts[i])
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
                    self.convert_at(a, pt, "argument")
            self.cm.calls[id(e)] = intr
            self.cm.sigs[id(e)] = r
            if self.func is not None:
                self.func.intrinsics_used.add(e.name)
            return r.result
        # a type's name too: flaot4(1, 1, 1, 1) is a misspelt constructor
        names = list(self.cm.functions) + list(I.TABLE) + \
            type_name_candidates([*self.cm.structs, *self.cm.typedefs])
        self.d.error("E0401", f"undeclared function '{e.name}'{suggest(e.name, names)}", e.span)
        return ERROR

    def copy_back(self, a: ast.Expr, param: Type, at: Type) -> None:
        """Record that out/inout argument ``a`` receives the parameter's final value (of type
        ``param``) converted to its own type ``at`` (``cm.copy_back``)."""
        self.cm.copy_back[id(a)] = Convert(param, at, "copy-back", a.span)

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
                if not isinstance(p.type, ObjectType):
                    if "inout" in p.qualifiers:           # copy-in: the argument's value
                        self.convert_at(a, p.type, "argument")
                    self.copy_back(a, p.type, at)
            else:
                c = T.conversion(at, p.type)
                if c is not None and c.truncates:
                    self.d.warning("W0401", f"implicit truncation of vector type ('{at}' to "
                                   f"'{p.type}') in argument '{p.name}'", a.span)
                if not isinstance(p.type, ObjectType):
                    self.convert_at(a, p.type, "argument")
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
            # the method's out value (GetDimensions: of its out parameter's type) is stored
            # converted to the argument's type
            self.copy_back(e.args[i], r.params[i], ts[i])
        for i, (a, pt) in enumerate(zip(e.args, r.params)):
            if i not in r.outs and not isinstance(pt, ObjectType):
                self.convert_at(a, pt, "argument")
        self.cm.methods[id(e)] = r
        return r.result
