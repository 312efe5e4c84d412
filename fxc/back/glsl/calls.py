"""The GLSL writer's calls: user function calls (with out/inout conversion wrappers),
intrinsic calls and texture/object method calls (fxc/back/glsl/writer.py).

Input:  ``ast.Call``/``ast.MethodCall`` nodes with the checker's resolved targets
        (``cm.calls``) inside an ``ExprWriter``.
Output: ``CallWriter``: GLSL call code; intrinsics and methods are lowered through
        fxc.sema.intrinsics / fxc.sema.methods with this writer as their context.
Invariants: an out/inout argument whose type differs from the parameter's goes through a
wrapper (``f_ow0``) that converts on copy-in/copy-out; a void call comes back marked
``@stmt:`` so that only a statement uses it.
"""
from __future__ import annotations

from typing import Any

from fxc.back.glsl.names import EmitError, paren, split_sampler
from fxc.back.glsl.expr import ExprWriter
from fxc.front import ast
from fxc.sema import intrinsics as I
from fxc.sema import methods as TM
from fxc.sema import types as T
from fxc.sema.check import FuncSym
from fxc.sema.symbols import Convert
from fxc.sema.types import Numeric, ObjectType


class CallWriter(ExprWriter):
    """Calls of one stage."""

    def x_Call(self, e: ast.Call) -> str:
        target = self.cm.calls.get(id(e))
        if isinstance(target, FuncSym):
            callee = self.spec.calls.get(id(e)) if self.spec is not None else None
            bound = callee.binding if callee is not None else {}
            args = []
            mismatched: list[tuple[int, Convert, Convert | None]] = []
            for a, p in zip(e.args, target.params):
                if id(p) in bound:
                    continue                  # bound to a global in the callee's copy
                if isinstance(p.type, ObjectType) and p.type.is_sampler:
                    args.append(split_sampler(self.expr(a)) if self.o.separate_samplers
                                else self.expr(a))
                    continue
                if p.is_out:
                    back = self.cm.copy_back[id(a)]     # the checker's copy-out (and -in)
                    if isinstance(back.dst, Numeric) and isinstance(back.src, Numeric) and \
                            T.glsl_name(back.dst) != T.glsl_name(back.src):
                        mismatched.append((len(args), back, self.cm.implicit.get(id(a))))
                    args.append(self.lvalue(a))
                else:
                    args.append(self.value(a))
            # Parameters with defaults that the call leaves out.
            for p in target.params[len(e.args):]:
                d = p.decl.default
                if d is None:
                    raise EmitError(f"missing argument '{p.name}'", e.span)
                args.append(self.value(d))
            name = self.names.specs[id(callee)] if callee is not None else \
                self.names.symbols[id(target)]
            if mismatched:
                name = self.out_wrapper(name, target, bound, mismatched, len(args))
            return f"{name}({', '.join(args)})"
        if isinstance(target, I.Intrinsic):
            sig = self.cm.sigs[id(e)]
            ts = [self.ty(a) for a in e.args]
            args = []
            for i, (a, pt) in enumerate(zip(e.args, sig.params)):
                if i in sig.outs:
                    args.append(self.lvalue(a))
                elif isinstance(pt, ObjectType):
                    args.append(self.expr(a))
                else:
                    args.append(self.value(a))
            res = sig.result
            if getattr(target.resolve, "componentwise", False) and isinstance(res, Numeric) \
                    and T.glsl_is_mat(res):
                # GLSL's component-wise built-ins take no matrices: one call per row.
                row = T.vec(res.base, res.cols)
                rsig = I.Sig(tuple(row for _ in sig.params), row)
                rows = [target.lower(self, [f"{paren(a)}[{i}]" for a in args], rsig, [row] * len(args))
                        for i in range(res.rows)]
                return f"{T.glsl_name(res)}({', '.join(rows)})"
            code = target.lower(self, args, sig, ts)
            if target.statement:
                return "@stmt:" + code
            return code
        raise EmitError(f"unresolved call '{e.name}'", e.span)

    def out_wrapper(self, name: str, f: FuncSym, bound: dict[int, Any],
                    mismatched: list[tuple[int, Convert, Convert | None]], nargs: int) -> str:
        """A helper calling ``name`` whose out/inout arguments have the caller's types: HLSL
        converts on copy-in/copy-out (the checker's ``cm.implicit`` / ``cm.copy_back`` of the
        argument), GLSL wants the exact parameter type."""
        params = [p for p in f.params if id(p) not in bound][:nargs]
        which = {i: (back, into) for i, back, into in mismatched}
        sig = [f"{'inout' if 'inout' in p.qualifiers else 'out'} {T.glsl_name(which[i][0].dst)}"
               if i in which else self.tname(p.type) for i, p in enumerate(params)]
        key = f"fxc_ow:{name}:{','.join(sig)}"
        if key in self.helpers:
            return self.helpers[key].split(" ", 2)[1].split("(")[0]
        wname = f"{name}_ow{sum(1 for k in self.helpers if k.startswith('fxc_ow:'))}"
        decls, pre, post, call = [], [], [], []
        for i, p in enumerate(params):
            if isinstance(p.type, ObjectType):
                decls.append(f"{self.tname(p.type)} a{i}")
                call.append(f"a{i}")
                continue
            if i in which:
                back, into = which[i]
                decls.append(f"{sig[i]} a{i}")
                pre.append(f"{self.tname(p.type)} t{i}" + (
                    f" = {self.convert(f'a{i}', into.src, into.dst)}" if into is not None
                    else "") + ";")
                post.append(f"a{i} = {self.convert(f't{i}', back.src, back.dst)};")
                call.append(f"t{i}")
            else:
                decls.append(f"{'in' if not p.is_out else 'inout'} {self.decl(p.type, f'a{i}')}")
                call.append(f"a{i}")
        ret = self.tname(f.ret)
        invoke = f"{name}({', '.join(call)})"
        body = " ".join(pre) + (f" {ret} r = {invoke}; " if ret != "void" else f" {invoke}; ") + \
            " ".join(post) + (" return r;" if ret != "void" else "")
        self.helper(key, f"{ret} {wname}({', '.join(decls)}) {{{body} }}")
        return wname

    def x_MethodCall(self, e: ast.MethodCall) -> str:
        sig = self.cm.methods.get(id(e))
        ot = self.ty(e.object)
        if sig is None or not isinstance(ot, ObjectType):
            raise EmitError(f"unresolved method '{e.method}'", e.span)
        # out arguments: the checker's copy-back record (GetDimensions' values)
        backs = [self.cm.copy_back.get(id(a)) for a in e.args]
        rest_args = e.args[1:] if sig.needs_sampler else e.args
        rest_params = sig.params[1:] if sig.needs_sampler else sig.params
        rest_backs = backs[1:] if sig.needs_sampler else backs
        sampler = self.combined_sampler(e.object, e.args[0] if sig.needs_sampler else None,
                                        sig.shadow)
        args = []
        for i, (a, pt) in enumerate(zip(rest_args, rest_params)):
            idx = i + (1 if sig.needs_sampler else 0)
            if idx in sig.outs:
                args.append(self.lvalue(a))
            else:
                args.append(self.value(a))
        code = TM.lower_method(self, ot, e.method, sampler, args, sig, rest_backs)
        if isinstance(sig.result, T.VoidType):
            return "@stmt:" + code
        return code
