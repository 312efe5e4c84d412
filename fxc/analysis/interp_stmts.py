"""Statements and control flow of the interpreter, executed for all lanes at once.

Input:  checked statements (``fxc.front.ast``) of a function with a body, and the current
        lane mask.
Output: the effects on the frame's variables, the return value, and the lanes removed by
        ``return``/``discard``/``break``/``continue``.

Control flow is executed with lane masks (SIMT, like a GPU): ``if`` runs both branches under
complementary masks, ``return``/``discard``/``break``/``continue`` remove lanes from the
current mask. Loops run while any lane is active, up to ``iteration_cap`` iterations (default
1024); lanes still looping at the cap stop there and a ``loop_capped`` note is recorded.
Invariant: a statement is executed only when some lane is active; lanes that returned or
stopped (discarded, where the lanes are not quads: ``Statements.discard``) never become active
again in the frame.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from fxc.analysis.interp_exprs import Expressions
from fxc.analysis.interp_intrinsics import InterpError
from fxc.analysis.interp_values import Frame, ObjectRef
from fxc.front import ast
from fxc.ir.stage import Spec, StageIR
from fxc.sema.check import FuncSym
from fxc.sema.types import ObjectType


@dataclass(slots=True)
class _Jump:
    """A loop or switch: lanes that left by break (and, for loops, by continue)."""
    broken: np.ndarray
    continued: np.ndarray
    is_loop: bool


class Statements(Expressions):
    """Statement execution and function calls over ``Expressions``."""
    cap: int                                 # iteration cap of a loop
    quads: bool                              # lanes are 2x2 pixel quads (fxc.analysis.interp)
    notes: list[str]
    jumps: list[_Jump]
    # Called after each loop iteration as hook(loop, k, lanes that ran it, False) and once
    # when the loop ends as hook(loop, k, lanes that entered it, True) (fxc.analysis.iterations)
    loop_hook: Callable[[Any, int, np.ndarray, bool], None] | None
    stage: StageIR | None                    # the stage being run (fxc.analysis.interp)
    reached: set[int]                        # id() of the functions it reaches

    # --- functions ----------------------------------------------------------------------
    def call_values(self, f: FuncSym, args: list[Any], spec: Spec | None = None
                    ) -> tuple[Any, dict[int, Any]]:
        """Call ``f`` with argument values (already of the parameter types) under the current
        mask, as the function copy ``spec`` (``StageIR.specs``: its object parameters bound
        to globals; the caller's copy says which); returns the return value and the final
        values of out/inout parameters. ``f`` must be one the stage reaches."""
        if self.stage is not None and id(f) not in self.reached:
            raise InterpError(f"function '{f.name}' is not one the stage reaches")
        if f.decl.body is None:
            defs = [g for g in self.cm.function(f.name) if g.decl.body is not None
                    and [p.type for p in g.params] == [p.type for p in f.params]]
            if not defs:
                raise InterpError(f"function '{f.name}' has no body")
            f = defs[0]
        frame = Frame(f, {p: a for p, a in zip(f.params, args)}, self.zero(f.ret),
                      np.zeros(self.n, bool))
        if spec is not None:
            for p in f.params:      # an object parameter of this copy: the global it is
                g = spec.binding.get(id(p))
                if g is not None and isinstance(p.type, ObjectType):
                    frame.env[p] = ObjectRef(g.name, p.type)
        saved_mask, saved_jumps, saved_spec = self.mask, self.jumps, self.spec
        self.frames.append(frame)
        self.jumps = []
        self.spec = spec
        body = f.decl.body
        assert body is not None
        try:
            self.exec_block(body.stmts)
        finally:
            self.frames.pop()
            self.jumps = saved_jumps
            self.spec = saved_spec
            self.mask = saved_mask & ~self.stopped
        outs = {i: frame.env[p] for i, p in enumerate(f.params) if p.is_out}
        return frame.ret, outs

    # --- statements -----------------------------------------------------------------------
    def exec_block(self, stmts: Sequence[object]) -> None:
        for s in stmts:
            if not self.mask.any():
                return
            self.exec(s)

    def exec(self, s: object) -> None:
        if isinstance(s, ast.Block):
            self.exec_block(s.stmts)
        elif isinstance(s, ast.DeclStmt):
            for v in s.vars:
                sym = self.cm.var_syms.get(id(v))
                if sym is None:
                    raise InterpError(f"unchecked local '{v.name}'")
                env = self.frames[-1].env
                if v.init is not None:
                    val = self.init_value(v.init, sym.type)
                else:
                    val = self.zero(sym.type)
                if "static" in sym.qualifiers and sym in self.statics:
                    continue                     # static locals keep their value
                old = env.get(sym)
                env[sym] = val if old is None else self.select(self.mask, val, old)
        elif isinstance(s, ast.ExprStmt):
            self.ev(s.expr)
        elif isinstance(s, ast.If):
            c = self.truth(s.cond)
            saved = self.mask
            self.mask = saved & c
            if self.mask.any():
                self.exec(s.then)
            then_mask = self.mask
            self.mask = saved & ~c
            if s.else_ is not None and self.mask.any():
                self.exec(s.else_)
            self.mask = then_mask | self.mask
        elif isinstance(s, (ast.For, ast.While, ast.DoWhile)):
            self.loop(s)
        elif isinstance(s, ast.Switch):
            self.switch(s)
        elif isinstance(s, ast.Return):
            fr = self.frames[-1]
            if s.value is not None:
                v = self.value(s.value)
                fr.ret = self.select(self.mask, v, fr.ret)
            fr.returned |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Break):
            j = self.jumps[-1]
            j.broken |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Continue):
            j = next(x for x in reversed(self.jumps) if x.is_loop)
            j.continued |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Discard):
            self.discard(self.mask.copy())
        elif isinstance(s, ast.Empty):
            pass
        else:
            raise InterpError(f"statement {type(s).__name__} is not interpreted")

    def discard(self, lanes: np.ndarray) -> None:
        """``discard`` (or ``clip``) on the active ``lanes``: their output is dropped
        (``discarded``). With quads they go on running as helper lanes, as on a GPU (D3D's
        discard demotes the pixel: its neighbours' derivatives, and texture levels, still
        read the values it computes after it); otherwise they stop."""
        self.discarded |= lanes
        if not self.quads:
            self.stopped |= lanes
            self.mask = self.mask & ~lanes

    def _alive(self, entry: np.ndarray) -> np.ndarray:
        return entry & ~self.frames[-1].returned & ~self.stopped

    def loop(self, s: ast.For | ast.While | ast.DoWhile) -> None:
        if isinstance(s, ast.For) and s.init is not None:
            self.exec(s.init)
        entry = self.mask
        j = _Jump(np.zeros(self.n, bool), np.zeros(self.n, bool), True)
        self.jumps.append(j)
        it = 0
        first = True
        while True:
            cond = s.cond if not isinstance(s, ast.DoWhile) else (None if first else s.cond)
            if cond is not None:
                self.mask = self.mask & self.truth(cond)
            first = False
            if not self.mask.any():
                break
            if it >= self.cap:
                self.notes.append(f"loop_capped: a loop at {self.sm.origin(s.span.start)} ran "
                                  f"{self.cap} iterations on {int(self.mask.sum())} lanes")
                break
            ran = self.mask
            self.exec(s.body)
            self.mask = (self.mask | j.continued) & ~j.broken
            self.mask = self._alive(self.mask)
            j.continued = np.zeros(self.n, bool)
            if isinstance(s, ast.For) and s.step is not None and self.mask.any():
                self.ev(s.step)
            it += 1
            if self.loop_hook is not None:
                self.loop_hook(s, it, ran, False)
        if self.loop_hook is not None:
            self.loop_hook(s, it, entry, True)
        self.jumps.pop()
        self.mask = self._alive(entry)
        outer = next((x for x in reversed(self.jumps) if x.is_loop), None)
        if outer is not None:
            self.mask &= ~outer.continued & ~outer.broken

    def switch(self, s: ast.Switch) -> None:
        v = self._cast_base(np.asarray(self.ev(s.expr)).reshape(self.n, -1)[:, 0], "int")
        entry = self.mask
        labels = [self._cast_base(np.asarray(self.ev(x)).reshape(self.n, -1)[:, 0], "int")
                  for c in s.cases for x in c.values if x is not None]
        any_label = np.zeros(self.n, bool)
        for lab in labels:
            any_label |= v == lab
        j = _Jump(np.zeros(self.n, bool), np.zeros(self.n, bool), False)
        self.jumps.append(j)
        matched = np.zeros(self.n, bool)
        self.mask = np.zeros(self.n, bool)
        for c in s.cases:
            here = np.zeros(self.n, bool)
            for x in c.values:
                if x is None:
                    here |= ~any_label
                else:
                    here |= v == self._cast_base(np.asarray(self.ev(x)).reshape(self.n, -1)[:, 0],
                                                 "int")
            new = entry & here & ~matched
            matched |= new
            self.mask = self.mask | new
            self.exec_block(c.body)
        self.jumps.pop()
        self.mask = self._alive(entry)
        outer = next((x for x in reversed(self.jumps) if x.is_loop), None)
        if outer is not None:
            self.mask &= ~outer.continued & ~outer.broken

