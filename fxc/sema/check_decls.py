"""The checker's declarations: structs, typedefs, globals and cbuffer members, functions and
their overloads, compile expressions of techniques, recursion.

Input:  the items of an ``ast.Module``, in order.
Output: ``cm.structs``, ``cm.typedefs``, ``cm.globals``/``global_order``, ``cm.functions``,
        ``cm.func_syms``, ``cm.var_syms`` of globals and parameters; E0409 (missing returns),
        E0410 (recursion, with its cycle), E0424 (compile arguments).
Invariant: a prototype and its definition share one ``FuncSym``; ``FuncSym.callees`` is
acyclic when no error was reported.
"""
from __future__ import annotations

from fxc.front import ast
from fxc.sema import restrictions as R
from fxc.sema import types as T
from fxc.sema.check_stmts import StmtChecker
from fxc.sema.symbols import FuncSym, Scope, VarSym, inherit
from fxc.sema.types import ERROR, ErrorType, ObjectType, StructField, StructType


class DeclChecker(StmtChecker):
    """Declarations (the fourth layer of ``fxc.sema.check.Checker``)."""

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
        entry = self.cm.entry(ce.entry)
        if entry is None:
            return                            # the effect model reports a missing entry
        for a in ce.args:
            self.expr(a)
        uniform = [p for p in entry.params if "uniform" in p.qualifiers]
        if len(ce.args) > len(uniform):
            self.d.error("E0424", f"'{ce.entry}' has {len(uniform)} uniform parameter"
                         f"{'s' if len(uniform) != 1 else ''} but the compile expression passes "
                         f"{len(ce.args)} argument{'s' if len(ce.args) != 1 else ''}", ce.span,
                         notes=((f"'{ce.entry}' is declared here",
                                 self._origin(entry.decl.name_span or entry.decl.span)),))
            return
        for a, p in zip(ce.args, uniform):
            self.coerce(a, self.cm.types.get(id(a), ERROR), p.type,
                        f"compile argument for '{p.name}'", "compile")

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
            fields.append(StructField(f.name, ft, f.semantic, f.interpolation, rm,
                                      f.semantic_span))
        self.cm.structs[s.name] = StructType(s.name, tuple(inherit(inherited, fields)))

    def global_var(self, v: ast.Variable, buffer: str | None = None) -> None:
        t, maj, storage, const = self.variable_type(v)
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
            elif isinstance(t, ObjectType) and static and isinstance(v.init, (ast.Ident,
                                                                             ast.Index)):
                # static Texture2D t = tex;  resolved so the copy can stand for tex
                # (fxc.sema.objects.static_aliases)
                self.expr(v.init)
            elif not isinstance(t, ObjectType):
                self.initializer(v.init, t)
                sym.value = self.fold_init(v.init, t)
            if kind == "global" and not static:    # a static object's copy is no uniform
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
        self.scope = Scope(self.globals)
        for ps_ in params:
            if ps_.name in self.scope.names:
                self.d.error("E0403", f"redefinition of parameter '{ps_.name}'", ps_.decl.span)
            self.scope.names[ps_.name] = ps_
            if ps_.decl.default is not None:
                self.expr(ps_.decl.default)
                self.convert_at(ps_.decl.default, ps_.type, "default")
                if isinstance(ps_.decl.default, ast.InitList):   # = {1, 2, 3, 4}
                    self.init_list_conversions(ps_.decl.default, ps_.type)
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
