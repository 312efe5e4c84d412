"""The checker's statements: blocks and scopes, control flow, locals and their initializers.

Input:  the statements of a function body.
Output: local ``VarSym``s (``cm.var_syms``), the conversions of conditions (scalar bool),
        switch values (int), return values and initializers (``cm.implicit``).
Invariant: ``break``/``continue`` only inside a loop (or switch); every scope opened is closed;
the condition of an if/for/while/do is a scalar (E0426).
"""
from __future__ import annotations

from fxc.front import ast
from fxc.sema import restrictions as R
from fxc.sema import types as T
from fxc.sema.check_calls import CallChecker
from fxc.sema.symbols import Convert, Scope, VarSym
from fxc.sema.types import (BOOL, ERROR, INT, ArrayType, ErrorType, Numeric, ObjectType,
                            StructType, Type)


class StmtChecker(CallChecker):
    """Statements (the third layer of ``fxc.sema.check.Checker``)."""

    def block(self, b: ast.Block, new_scope: bool = True) -> None:
        if new_scope:
            self.scope = Scope(self.scope)
        for s in b.stmts:
            self.stmt(s)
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
            self.condition(s.cond, "if")
            self.sub_stmt(s.then)
            if s.else_ is not None:
                self.sub_stmt(s.else_)
        elif isinstance(s, ast.For):
            self.scope = Scope(self.scope)
            if s.init is not None:
                self.stmt(s.init)
            if s.cond is not None:
                self.condition(s.cond, "for")
            if s.step is not None:
                self.expr(s.step, void_ok=True)
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
            assert self.scope.parent is not None
            self.scope = self.scope.parent
        elif isinstance(s, ast.While):
            self.condition(s.cond, "while")
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
        elif isinstance(s, ast.DoWhile):
            self.loop_depth += 1
            self.sub_stmt(s.body)
            self.loop_depth -= 1
            self.condition(s.cond, "do-while")
        elif isinstance(s, ast.Switch):
            t = self.expr(s.expr)
            if isinstance(t, Numeric) and not t.size == 1:
                self.d.error("E0417", f"switch needs a scalar, got '{t}'", s.expr.span)
            self.convert_at(s.expr, INT, "switch")
            self.switch_depth += 1
            self.scope = Scope(self.scope)
            for c in s.cases:
                for cv in c.values:
                    if cv is not None:
                        self.expr(cv)
                        self.convert_at(cv, INT, "switch")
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
        self.scope = Scope(self.scope)
        self.stmt(s)
        assert self.scope.parent is not None
        self.scope = self.scope.parent

    def condition(self, e: ast.Expr, statement: str) -> None:
        """The condition of an if/for/while/do statement: a scalar, used as bool. D3D's compiler
        refuses a vector or matrix there (X3019 "if statement conditional expressions must
        evaluate to a scalar"; only ``?:`` takes one, componentwise), so neither the GLSL
        writer nor the interpreter has to give a vector condition a meaning."""
        t = self.expr(e)
        if isinstance(t, (ObjectType, StructType, ArrayType)):
            self.d.error("E0416", f"cannot use '{t}' as a condition", e.span)
        elif isinstance(t, Numeric):
            if t.size > 1:
                self.d.error("E0426", f"{statement} statement conditional expressions must "
                             f"evaluate to a scalar, not '{t}'", e.span)
            self.convert_at(e, BOOL, "condition")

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
        self.coerce(s.value, t, rt, "return value", "return")

    def local_var(self, v: ast.Variable) -> None:
        t, maj, storage, const = self.variable_type(v)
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
            elif want == n:
                self.init_list_conversions(init, t)
            self.cm.types[id(init)] = t
            return
        et = self.expr(init)
        self.coerce(init, et, t, "initializer", "initializer")

    def init_list_conversions(self, init: ast.InitList, t: Type) -> None:
        """Record the conversion of each component of a flattened initializer list to the
        destination's component in the same slot (``cm.init_lists``)."""
        srcs: list[tuple[ast.Expr, Type]] = []

        def walk(e: ast.Expr) -> None:
            if isinstance(e, ast.InitList):
                for x in e.items:
                    walk(x)
                return
            for c in T.component_types(self.cm.types.get(id(e), ERROR)):
                srcs.append((e, c))

        walk(init)
        dsts = T.component_types(t)
        if len(srcs) == len(dsts):
            self.cm.init_lists[id(init)] = tuple(
                Convert(s, d, "initializer", e.span) for (e, s), d in zip(srcs, dsts))

    def init_items(self, item: ast.Expr) -> int:
        if isinstance(item, ast.InitList):
            return sum(self.init_items(x) for x in item.items)
        t = self.expr(item)
        # An object (a texture, a compiled shader) is one component of a list: D3D accepts
        # `float2 p = {5, CompileShader(...)}` and gives p no default value.
        return T.component_count(t) if not isinstance(t, ErrorType) else 0
