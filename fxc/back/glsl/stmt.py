"""The GLSL writer's statements and functions: HLSL statements -> GLSL lines (fxc/back/glsl/writer.py).

Input:  checked statements and the lowered function specs (``StageIR``) inside a ``CallWriter``.
Output: ``StmtWriter``: lines appended to ``body`` (indented), each statement's .fx line in
        ``body_map``, prototypes of the functions written.
Invariants: one GLSL statement per line starting at the current indent; a ``@stmt:`` call is
only written as a statement.
"""
from __future__ import annotations

from typing import Any

from fxc.back.glsl import lvalue as L
from fxc.back.glsl import matrix as M
from fxc.back.glsl import namer as N
from fxc.back.glsl.names import const_code, EmitError, paren
from fxc.back.glsl.calls import CallWriter
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import FuncSym, parse_matrix_swizzle
from fxc.sema.types import ArrayType, Numeric, ObjectType, Type


class StmtWriter(CallWriter):
    """Statements and functions of one stage."""

    def line(self, text: str, span: Any = None) -> None:
        if span is not None and self.sm is not None:
            o = self.sm.origin(span.start)
            self.body_map[len(self.body)] = (o.file, o.line)
        self.body.append("    " * self.indent + text)

    def stmt(self, s: object) -> None:
        m = getattr(self, "s_" + type(s).__name__)
        m(s)

    def s_Block(self, s: ast.Block) -> None:
        self.line("{", s.span)
        self.indent += 1
        for x in s.stmts:
            self.stmt(x)
        self.indent -= 1
        self.line("}")

    def block_body(self, s: object) -> None:
        """A statement as the body of if/for/while: always braced."""
        if isinstance(s, ast.Block):
            self.s_Block(s)
        else:
            self.line("{")
            self.indent += 1
            self.stmt(s)
            self.indent -= 1
            self.line("}")

    def s_DeclStmt(self, s: ast.DeclStmt) -> None:
        for v in s.vars:
            sym = self.cm.var_syms.get(id(v))
            if sym is not None and "static" in v.storage and id(sym) in self.names.symbols:
                continue                      # a static local: declared as a global
            if sym is not None and isinstance(sym.type, ObjectType):
                continue                      # an object copy: its uses name the global
            self.line(self.local_decl(v) + ";", v.span)

    def local_decl(self, v: ast.Variable) -> str:
        sym = self.cm.var_syms[id(v)]
        name = self.local_names.setdefault(id(sym), N.local_name(sym.name))
        d = self.decl(sym.type, name)
        if sym.const and sym.value is not None and isinstance(sym.type, (Numeric, ArrayType)):
            try:
                return f"const {d} = {const_code(sym.value, sym.type)}"
            except EmitError:
                pass
        if v.init is not None:
            return f"{d} = {self.value(v.init)}"
        return d

    def s_ExprStmt(self, s: ast.ExprStmt) -> None:
        e = s.expr
        if isinstance(e, ast.Assign) and isinstance(self.ty(e.target), ObjectType):
            return                            # an object copy (fxc.sema.objects): nothing to run
        if isinstance(e, ast.Assign) and e.op == "=" and L.is_scatter_target(e.target):
            self.line(L.assign(self, e), s.span)   # (float2)p = v;
            return
        if isinstance(e, ast.Assign) and e.op == "=" and isinstance(e.target, ast.Member):
            ot = self.ty(e.target.object)
            comps = parse_matrix_swizzle(e.target.name, ot.rows, ot.cols) \
                if isinstance(ot, Numeric) and ot.is_matrix else None
            if comps and len(comps) > 1:
                # A matrix write mask (m._m00_m11 = v): one element at a time via a temporary.
                assert isinstance(ot, Numeric)
                tt = self.ty(e.target)
                tmp = self.tmp()
                m = self.lvalue(e.target.object)
                self.line(f"{{ {T.glsl_name(tt)} {tmp} = {self.value(e.value)}; " +
                          " ".join(f"{M.elem(paren(m), ot, r, c)} = {tmp}.{'xyzw'[i]};"
                                   for i, (r, c) in enumerate(comps)) + " }", s.span)
                return
        code = self.assign_code(e) if isinstance(e, ast.Assign) else self.expr(e)
        if code.startswith("@stmt:"):
            self.line(code[6:], s.span)
        else:
            self.line(code + ";", s.span)

    def s_If(self, s: ast.If) -> None:
        self.line(f"if ({self.condition(s.cond)})", s.span)
        self.block_body(s.then)
        if s.else_ is not None:
            self.line("else")
            self.block_body(s.else_)

    def s_For(self, s: ast.For) -> None:
        # Written as a block with the init outside, so a DeclStmt with several variables works.
        self.line("{", s.span)
        self.indent += 1
        if s.init is not None:
            self.stmt(s.init)
        cond = self.condition(s.cond) if s.cond is not None else ""
        step = "" if s.step is None else (self.assign_code(s.step) if isinstance(s.step, ast.Assign)
                                          else self.expr(s.step))
        self.line(f"for (; {cond}; {step})", s.span)
        self.block_body(s.body)
        self.indent -= 1
        self.line("}")

    def s_While(self, s: ast.While) -> None:
        self.line(f"while ({self.condition(s.cond)})", s.span)
        self.block_body(s.body)

    def s_DoWhile(self, s: ast.DoWhile) -> None:
        self.line("do", s.span)
        self.block_body(s.body)
        self.line(f"while ({self.condition(s.cond)});")

    def s_Switch(self, s: ast.Switch) -> None:
        t = self.ty(s.expr)
        self.line(f"switch ({self.convert(self.expr(s.expr), t, self.target(s.expr))})", s.span)
        self.line("{")
        self.indent += 1
        for c in s.cases:
            for v in c.values:
                if v is None:
                    self.line("default:", c.span)
                else:
                    self.line(f"case {self.value(v)}:", c.span)
            self.indent += 1
            for x in c.body:
                self.stmt(x)
            self.indent -= 1
        self.indent -= 1
        self.line("}")

    def s_Return(self, s: ast.Return) -> None:
        if s.value is None:
            self.line("return;", s.span)
            return
        self.line(f"return {self.value(s.value)};", s.span)

    def s_Break(self, s: ast.Break) -> None:
        self.line("break;", s.span)

    def s_Continue(self, s: ast.Continue) -> None:
        self.line("continue;", s.span)

    def s_Discard(self, s: ast.Discard) -> None:
        self.line("discard;", s.span)

    def s_Empty(self, s: ast.Empty) -> None:
        pass

    # --- functions ----------------------------------------------------------------------
    def function(self, spec: Any) -> None:
        f: FuncSym = spec.func
        self.spec = spec
        self.binding = spec.binding
        self.local_names = {}
        params = []
        for p in f.params:
            if id(p) in spec.binding:
                continue
            q = "inout " if "inout" in p.qualifiers else ("out " if "out" in p.qualifiers else "")
            name = self.local_names.setdefault(id(p), N.local_name(p.name))
            if isinstance(p.type, ObjectType) and p.type.is_sampler:
                t = self.param_sampler_type(p)
                if self.o.separate_samplers:
                    # Vulkan GLSL: combined samplers are built at the point of use, so a
                    # sampler parameter travels as its texture and sampler halves.
                    tt = t.replace("sampler", "texture")
                    params.append(f"{tt} {name}_t, sampler {name}_s")
                    self.local_names[id(p)] = f"{t}({name}_t, {name}_s)"
                else:
                    params.append(f"{t} {name}")
                continue
            params.append(q + self.decl(p.type, name))
        header = f"{self.tname(f.ret)} {self.names.specs[id(spec)]}({', '.join(params)})"
        self.prototypes.append(header + ";")
        self.line(header, f.decl.span)
        assert f.decl.body is not None
        self.s_Block(f.decl.body)
        self.line("")
