"""Profile limits: what d3dcompiler rejects for a shader profile, checked on one built stage.

Input:  a stage being built (``fxc.ir.builder._StageBuilder`` mixes ``ProfileChecks`` in): its
        ``StageIR`` (reached functions, entry arguments), the checked module, the ``Limits``.
Output: diagnostics only: E0506 (bitwise operators below SM4, tex*lod/tex*grad/ddx/ddy/VPOS/
        VFACE in ps_2_0, ddx_fine/ddy_fine/ddx_coarse/ddy_coarse below SM5, texture fetches in vertex shaders below vs_3_0, more than 32 texture
        instructions in ps_2_0, a loop ps_2_0 must unroll past ``loop-trips``) and W0506 (a
        loop past ``loop-trips`` elsewhere), W0507 (more samplers than the profile's sampler
        registers). ``_trip_count`` / ``_closed_trips``: the
        iteration count of a ``for`` loop with literal bounds, in closed form.
Invariants: nothing here changes the IR; the texture-instruction count is a lower bound, so
        nothing D3D accepts is rejected.
"""

from __future__ import annotations

import math
from itertools import chain
from typing import Any, Callable

from fxc.front import ast
from fxc.sema import intrinsics as I
from fxc.sema.check import CheckedModule, FuncSym
from fxc.diagnostics import Diagnostics
from fxc.limits import Limits, limit_hint
from fxc.sema.types import Numeric, ObjectType
from fxc.ir.stage import StageIR, _sm


def _trip_count(loop: ast.For, cap: int | None = 1024) -> int | None:
    """How many times ``for (int i = a; i <op> b; i += c)`` runs, when a, b, c are literal
    constants and the body does not assign i; else None (also for a loop that never ends, and
    above ``cap`` unless it is None). Computed in closed form: 10^9 iterations cost nothing."""
    from fxc.sema import consteval
    init = loop.init
    var: str | None = None
    start: Any = None
    if isinstance(init, ast.DeclStmt) and len(init.vars) == 1 and init.vars[0].init is not None:
        var, start = init.vars[0].name, init.vars[0].init
    elif isinstance(init, ast.ExprStmt) and isinstance(init.expr, ast.Assign) and \
            init.expr.op == "=" and isinstance(init.expr.target, ast.Ident):
        var, start = init.expr.target.name, init.expr.value
    c, st = loop.cond, loop.step
    if var is None or not isinstance(c, ast.Binary) or not isinstance(c.left, ast.Ident) or \
            c.left.name != var or c.op not in ("<", "<=", ">", ">=", "!="):
        return None
    if isinstance(st, (ast.Postfix, ast.Unary)) and st.op in ("++", "--") and \
            isinstance(st.operand, ast.Ident) and st.operand.name == var:
        step: Any = 1 if st.op == "++" else -1
    elif isinstance(st, ast.Assign) and st.op in ("+=", "-=") and \
            isinstance(st.target, ast.Ident) and st.target.name == var:
        try:
            step = consteval.evaluate(st.value)
        except Exception:
            return None
        step = step if st.op == "+=" else -step
    else:
        return None
    for m in ast.walk(loop.body):
        t = m.target if isinstance(m, ast.Assign) else m.operand \
            if isinstance(m, (ast.Postfix, ast.Unary)) and m.op in ("++", "--") else None
        if isinstance(t, ast.Ident) and t.name == var:
            return None
    try:
        i, end = float(consteval.evaluate(start)), float(consteval.evaluate(c.right))
        step = float(step)
    except Exception:
        return None
    if step == 0:
        return None
    n = _closed_trips(c.op, i, end, step)
    if n is None or (cap is not None and n > cap):
        return None
    return n


def _closed_trips(op: str, i: float, end: float, step: float) -> int | None:
    """Iterations of ``for (x = i; x <op> end; x += step)``; None when it never stops."""
    if not all(math.isfinite(v) for v in (i, end, step)):
        return None
    if op == "!=":
        span = (end - i) / step
        return int(span) if span >= 0 and span == int(span) else None
    up = op in ("<", "<=")
    runs = (i < end or (op == "<=" and i == end)) if up else (i > end or (op == ">=" and i == end))
    if not runs:
        return 0
    if (step > 0) != up:
        return None                      # moving away from the bound
    dist = (end - i) / step              # >= 0 here
    whole = math.floor(dist)
    # '<'/'>' stop when x reaches the bound; '<=' and '>=' run once more on it.
    return int(whole + 1 if (op in ("<=", ">=") or whole != dist) else whole)



# The nodes ``profile_check`` looks at (every test in its loop is about one of these).
_LOOPS = frozenset((ast.For, ast.While, ast.DoWhile))
_CHECKED = (ast.Discard, ast.Call, ast.For, ast.While, ast.DoWhile, ast.Binary, ast.Unary,
            ast.Assign, ast.Member)


class ProfileChecks:
    """The profile checks of ``_StageBuilder`` (its ``profile_check`` step)."""
    cm: CheckedModule
    d: Diagnostics
    ir: StageIR
    limits: Limits

    # The subsets of the reached functions' nodes each step reads, by node classes
    # (``_nodes_of``), found once per build (the functions are fixed once reached).
    _subsets: dict[tuple[type, ...], list[Any]] | None = None

    def _nodes_of(self, classes: tuple[type, ...]) -> list[Any]:
        """The nodes of the reached functions (after ``reach``) that are instances of
        ``classes``, in walk order, function after function: each function's are kept with
        its walk (``ast.Nodes.of``), so a step that looks at a few kinds of node does not
        visit every node, and other stages reaching the function share them."""
        if self._subsets is None:
            self._subsets = {}
        got = self._subsets.get(classes)
        if got is None:
            got = self._subsets[classes] = list(chain.from_iterable(
                [ast.nodes(f.decl).of(classes) for f in self.ir.functions]))
        return got

    def _dynamic(self, cond: ast.Expr) -> bool:
        """Whether a loop condition reads a uniform or a varying (cannot unroll)."""
        # d3dcompiler inlines every call, so a helper's parameter may be constant at each call
        # site: only uniforms and the entry's non-constant parameters count as dynamic.
        const_params = {id(a.param) for a in self.ir.args if a.kind == "const"}
        entry_params = {id(p) for p in self.ir.entry.params}
        for n in ast.walk(cond):
            s = self.cm.refs.get(id(n)) if isinstance(n, ast.Ident) else None
            if s is None or s.const:
                continue
            if s.kind == "global" or (id(s) in entry_params and id(s) not in const_params):
                return True
        return False

    def _trips_check(self, loop: ast.For, must_unroll: bool) -> None:
        """A constant trip count above ``loop-trips``: ps_2_0 must unroll the loop, so it is
        an error there (d3dcompiler stops at 1024 too, X3511); elsewhere the loop runs on the
        GPU, so a warning (10^9 iterations per pixel would hang the driver, or trip its
        watchdog), named so the user can raise the limit."""
        trips = _trip_count(loop, cap=None)
        cap = self.limits.loop_trips
        if trips is None or trips <= cap:
            return
        hint = limit_hint("loop_trips", self.limits)
        if must_unroll:
            self.d.error("E0506", f"loop runs {trips} times: {self.ir.profile} must unroll it, "
                         f"and that is more than {cap} iterations ({hint})", loop.span)
        else:
            self.d.warning("W0506", f"loop runs {trips} times per shader invocation, more than "
                           f"{cap} ({hint}); a GPU may hang or reset on it", loop.span)

    # --- profile limits (what d3dcompiler rejects for the profile) -------------------------
    def profile_check(self) -> None:
        prof = self.ir.profile.lower()
        sm = _sm(prof)
        ps2 = self.ir.stage == "fragment" and (sm < 2 or prof in ("ps_2_0", "ps_2_b"))
        vs = self.ir.stage == "vertex"
        reported: set[str] = set()

        def bad(what: str, span: Any) -> None:
            if what not in reported:
                reported.add(what)
                self.d.error("E0506", f"{what} is not supported by {self.ir.profile}", span)
        # (the node classes are final, generated from ast.cfg: ``type(n) is`` is ``isinstance``)
        for n in self._nodes_of(_CHECKED):
            tn = type(n)
            if vs and (tn is ast.Discard or tn is ast.Call and n.name == "clip"
                       and isinstance(self.cm.calls.get(id(n)), I.Intrinsic)):
                # Only pixels can be discarded (fxc.exe: X4532 / "discard ... pixel shader").
                bad("'discard' / 'clip' in a vertex shader (only a pixel shader can discard)",
                    n.span)
            if tn is ast.For:
                self._trips_check(n, ps2)
            if ps2 and tn in _LOOPS and n.cond is not None \
                    and self._dynamic(n.cond):
                # ps_2_0 has no flow control: loops must unroll, so their bound must be
                # a compile-time constant (X3511).
                bad("a loop whose bound is not a compile-time constant (ps_2_0 cannot "
                    "unroll it)", n.span)
            if sm < 4 and (tn is ast.Binary and n.op in ("&", "|", "^", "<<", ">>")
                           or tn is ast.Unary and n.op == "~"
                           or tn is ast.Assign and n.op in ("&=", "|=", "^=", "<<=", ">>=")):
                # SM2/SM3 have no integer instructions (ints are floats): X3535.
                bad(f"bitwise operator '{n.op}' (needs shader model 4)", n.span)
            if sm < 4 and tn is ast.Member and n.name == "Length" and isinstance(
                    self.cm.types.get(id(n.object)), ObjectType):
                bad("the texture property '.Length' (needs shader model 4)", n.span)
            if sm >= 4 and tn is ast.Assign and self._base_changing_view(n.target):
                # `(int2)f = ...` on a float: a cast target views the same components, which
                # SM4 allows only without a base change (SM2/3 ints are floats anyway).
                bad("an assignment through a cast that changes the component type", n.span)
            if tn is not ast.Call or not isinstance(self.cm.calls.get(id(n)), I.Intrinsic):
                continue
            name = n.name
            lod = name.endswith(("lod", "grad")) or (name.startswith("tex") and len(n.args) == 4)
            deriv = name in ("ddx", "ddy", "fwidth") or name.startswith(("ddx_", "ddy_"))
            if ps2 and (lod or deriv):
                bad(f"'{name}' (texldl/texldd/dsx/dsy need ps_3_0)", n.span)
            elif sm < 5 and name in ("ddx_fine", "ddy_fine", "ddx_coarse", "ddy_coarse"):
                # D3D has the fine and coarse forms from shader model 5 only (X3004 below it);
                # ddx/ddy/fwidth are the SM2-4 spelling.
                bad(f"'{name}' (needs shader model 5, e.g. ps_5_0; below it write "
                    f"'{name.split('_')[0]}')", n.span)
            if vs and sm < 4 and (deriv or (name.startswith("tex") and not name.endswith("lod"))):
                bad(f"'{name}' in a vertex shader (only tex*lod can sample there)", n.span)
            if vs and sm < 3 and name.startswith("tex"):
                bad(f"'{name}' (vertex texture fetch needs vs_3_0)", n.span)
        if ps2:
            for v in self.ir.inputs:
                if v.semantic.startswith(("VPOS", "VFACE")):
                    bad(f"input semantic {v.semantic[:-1]} (needs ps_3_0)",
                        v.span or self.ir.entry.decl.span)
        if self.ir.stage == "fragment" and (prof == "ps_2_0" or sm < 2):
            self._texture_slots_check()
        self._sampler_registers_check(sm, vs)

    def _sampler_registers_check(self, sm: float, vs: bool) -> None:
        """A stage that samples through more samplers than its profile has registers (SM2/3
        pixel shaders s0-s15, vs_3_0 s0-s3: D3DVERTEXTEXTURESAMPLER0-3; SM4+ 16 sampler
        states and 128 textures) gets W0507 at the first sampler past them. d3dcompiler
        refuses that (X4509) only for samplers that survive its optimisation: an uber-shader
        whose extra sampler sits in a branch a compile argument or a static const turns off
        compiles there, and fxc counts the samplers of every branch it reaches, so this is a
        warning, not an error (a target with its own limit, Metal's, refuses it: E0708). At
        SM2/3 a texture object sampled with a SamplerState takes one combined sampler per
        (texture, state) pair, as D3D9 binds them."""
        limits: list[tuple[str, int, Callable[[Any], str]]]
        if sm >= 4:
            limits = [("sampler states", 16, lambda b: b.sampler),
                      ("textures", 128, lambda b: (b.texture or "") if b.pair else b.sampler)]
        else:
            limits = [("samplers", 4 if vs else 16,
                       lambda b: f"{b.texture}, {b.sampler}" if b.pair else b.sampler)]
        for what, limit, key in limits:
            seen: dict[str, Any] = {}
            for b in self.ir.samplers:
                k = key(b)
                if k and k not in seen:       # "": a texture method with no sampler state
                    seen[k] = b
            if len(seen) > limit:
                first = list(seen.values())[limit]
                # its declaration: the sampler's symbol, or (a texture object's pair) the
                # global its sampler state or texture is
                sym = first.symbol or self.cm.globals.get(first.sampler.partition("[")[0]) \
                    or self.cm.globals.get((first.texture or "").partition("[")[0])
                span = sym.decl.span if sym is not None and getattr(sym, "decl", None) \
                    is not None else self.ir.entry.decl.span
                self.d.warning("W0507", f"{len(seen)} {what} sampled by the {self.ir.stage} "
                               f"shader; {self.ir.profile} has {limit} (the first past them: "
                               f"'{key(first)}'): d3dcompiler refuses this unless the extra "
                               "ones are in code its optimisation removes", span)

    def _base_changing_view(self, e: ast.Expr) -> bool:
        while isinstance(e, ast.Member):
            e = e.object
        if not isinstance(e, ast.Cast):
            return False
        dt, st = self.cm.types.get(id(e)), self.cm.types.get(id(e.operand))
        if isinstance(dt, Numeric) and isinstance(st, Numeric) and dt.base != st.base:
            return True
        return self._base_changing_view(e.operand)

    # ps_2_0 has 32 texture instruction slots (D3D9 "ps_2_0" reference: texld/texldp/texldb
    # count against 32, and ps_2_0 has no flow control, so loops unroll and inlined calls
    # repeat). d3dcompiler rejects more (X5609). We count a lower bound, so content D3D accepts
    # is never rejected: identical fetches count once (d3dcompiler merges them), a loop
    # multiplies its body's fetches by its trip count only when init/cond/step fold and the
    # fetch's coordinates mention a variable the loop assigns; otherwise the body counts once.
    PS20_TEXTURE_SLOTS = 32

    def _texture_slots_check(self) -> None:
        # Without a for loop every fetch counts once (only a loop multiplies), so the count
        # is at most the number of texture calls in the reached code: at most 32, nothing
        # to find, and the walk through the calls below is not made.
        checked = self._nodes_of(_CHECKED)
        if not any(type(n) is ast.For for n in checked) and sum(
                1 for n in checked if type(n) is ast.Call and n.name.startswith("tex")
                and not n.name.endswith(("lod", "grad"))) <= self.PS20_TEXTURE_SLOTS:
            return
        fetches: dict[Any, int] = {}
        where: dict[Any, Any] = {}      # the fetch node of each key, to locate the error

        def key(n: Any) -> Any:
            if isinstance(n, tuple):
                return tuple(key(x) for x in n)
            if not hasattr(n, "__dataclass_fields__"):
                return n
            return (type(n).__name__,) + tuple(key(getattr(n, f)) for f in n.__dataclass_fields__
                                               if f != "span")

        def assigned(body: Any) -> set[str]:
            out: set[str] = set()
            for m in ast.walk(body):
                t = m.target if isinstance(m, ast.Assign) else m.operand \
                    if isinstance(m, (ast.Postfix, ast.Unary)) and m.op in ("++", "--") else None
                while isinstance(t, (ast.Index, ast.Member)):
                    t = t.object
                if isinstance(t, ast.Ident):
                    out.add(t.name)
                if isinstance(m, ast.Variable):
                    out.add(m.name)
            return out

        def visit(n: Any, mult: int, loop_vars: set[str], depth: int) -> None:
            if depth > 64:
                return
            if isinstance(n, ast.For):
                trips = _trip_count(n)
                inner = assigned(n) if trips else set()
                for c in ast.children(n):
                    visit(c, mult * (trips or 1) if c is n.body else mult, loop_vars | inner,
                          depth)
                return
            if isinstance(n, ast.Call):
                g = self.cm.calls.get(id(n))
                if isinstance(g, I.Intrinsic) and n.name.startswith("tex") and \
                        not n.name.endswith(("lod", "grad")):
                    names = {m.name for m in ast.walk(n) if isinstance(m, ast.Ident)}
                    k = key(n)
                    times = mult if names & loop_vars else 1
                    if times > fetches.get(k, 0):
                        where[k] = n
                    fetches[k] = max(fetches.get(k, 0), times)
                elif isinstance(g, FuncSym) and g.decl is not None:
                    # inside the callee, a parameter varies per iteration when its argument does
                    inner = set()
                    for a, prm in zip(n.args, g.decl.params):
                        visit(a, mult, loop_vars, depth)
                        if {m.name for m in ast.walk(a) if isinstance(m, ast.Ident)} & loop_vars:
                            inner.add(prm.name)
                    visit(g.decl.body, mult, inner, depth + 1)
                    return
            for c in ast.children(n):
                visit(c, mult, loop_vars, depth)

        visit(self.ir.entry.decl, 1, set(), 0)
        total = sum(fetches.values())
        if total > self.PS20_TEXTURE_SLOTS:
            worst = max(fetches, key=lambda k: fetches[k])     # the fetch a loop repeats most
            self.d.error("E0506", f"at least {total} texture instructions (after unrolling loops "
                         f"and inlining calls); {self.ir.profile} allows "
                         f"{self.PS20_TEXTURE_SLOTS} (use ps_2_a, ps_2_b or ps_3_0)",
                         where[worst].span)
