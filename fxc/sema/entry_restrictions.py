"""Rules D3D's compiler applies to what one entry point reaches, some only at some profiles.

Input:  a ``CheckedModule`` (the checker's output), the entry ``FuncSym`` a pass or ``-E``
        compiles, its profile (``ps_2_0``, ``vs_3_0``, ``ps_4_0`` ...) and the ``Diagnostics``
        sink. Lowering calls ``check_entry`` once per stage before it builds anything.
Output: located errors (codes E0451-E0454); ``check_entry`` returns, at SM 2/3, the integer
        values the propagation folded (id(expr) -> ``Const`` of float64 numbers, see
        ``consteval.LegacyFolder``): the GLSL writer emits them, as d3dcompiler's code holds
        its folded constants (integers are floats there, and D3D folds them exactly). (A
        call of a function that is declared but never defined is lowering's E0515, found as
        it walks the same calls.)
Invariants: only code the entry reaches is checked, and only at the profiles each rule names (a
        function no pass compiles is never reported); the folded values returned are the ones
        D3D folds, exactly. What one function's checks find depends on the function and the
        shader model only (each body is propagated from the module's globals alone), so it is
        found once per module and shader model (``CheckedModule.entry_checks``) and its
        errors are reported again to every entry that reaches the function.

Why here and not in the checker: an effect holds functions for several profiles, and D3D
reports these problems only for the code a shader really compiles (a function no pass uses
may divide by zero), after it has propagated constants: ``int y = 0; x / y`` is a
division by the constant zero although ``y`` is a variable.

The rules (HLSL as fxc.exe applies it, SM 2.0 to 5.x):
- E0451: integer ``/`` and ``%`` (and ``/=`` ``%=``) by a constant zero are errors (every
  profile before SM 6; at SM 2/3 integers are floats, and the compiler still refuses it).
- E0452: at SM 2/3, a floating-point division of two constants by zero is an error (the
  folded value would be infinite; SM 4 folds it to inf).
- E0453: at SM 2/3, a constant negative integer cannot initialise or be assigned to a uint
  (integers are floats there, and the compiler checks that a uint constant is positive).
- E0454: a static sampler cannot be used to sample (tex2D or a texture method), and a static
  texture cannot be sampled where the value is used (D3D drops an unused sample first).

Constant propagation (``_Propagate``) follows one function body in order: a local keeps the
constant value it was given until a statement that may write it; branches merge (a value
survives only where both sides agree), loops and switches forget what their bodies write; a
static global that no function writes has its initial value (zero when it has none). Branches
whose condition is a constant are followed on their taken side only (dead code is not compiled).
Folding is the one constant evaluator's (``fxc.sema.consteval.Folder``), with the propagated
values for names.
"""
from __future__ import annotations

import functools
import re
from typing import Any, Iterable, Iterator

from fxc.diagnostics import CODES as _ALL_CODES
from fxc.diagnostics import Diagnostics
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.consteval import Const, Folder, LegacyFolder, convert_const, legacy_value
from fxc.sema.types import Numeric, ObjectType
from fxc.sema.reach import reachable
from fxc.source import Span

CODES = {
    "E0451": "integer division or remainder by a constant zero",
    "E0452": "floating-point division by a constant zero (SM 2/3)",
    "E0453": "negative constant converted to uint (SM 2/3)",
    "E0454": "static sampler or static texture used to sample",
}
_ALL_CODES.update(CODES)

# What the checks of ``_Propagate`` look at, named once: the checks' gates read ``_DIVIDES``
# and ``_INTEGERS``, and ``_inert`` reads them too, to let a body with none of it skip the
# propagation. ``error`` refuses a code missing from ``_LOOKS_AT``, so a new check cannot
# report anything until it is declared here; that it is then also looked for by ``_inert``
# is not enforced by the code: tests/sema/test_entry_restrictions.py runs the full
# propagation on the bodies ``_inert`` skips, over the corpus, and must find nothing.
_DIVIDES = frozenset({"/", "%", "/=", "%="})   # a Binary's or an Assign's operator
_INTEGERS = ("int", "uint")                    # the types D3D holds as floats at SM 2/3
_LOOKS_AT = {
    "E0451": "a division (_DIVIDES)",
    "E0452": "a division (_DIVIDES)",
    "E0453": "at SM 2/3, an expression or variable of an integer type (_INTEGERS)",
    "E0454": "an object that holds no resource (binding is False)",
    # (and ``record``'s folded values: at SM 2/3, an expression of an integer type)
}


# Asked for every entry checked and (fxc/ir/stage.py) every uniform and stage written; a
# process sees a few dozen profiles.
@functools.lru_cache(maxsize=256)
def shader_model(profile: str) -> float:
    """``ps_2_0`` -> 2.0, ``vs_4_0_level_9_3`` -> 4.0, ``ps_2_a`` -> 2.0; 3.0 when unknown."""
    m = re.match(r"^[a-z]+_(\d)(?:_(\d))?", profile.lower())
    if not m:
        return 3.0
    return float(f"{m.group(1)}.{m.group(2) or 0}")


def check_entry(cm: CheckedModule, entry: FuncSym, profile: str,
                diags: Diagnostics) -> dict[int, Const]:
    """Report, into ``diags``, what D3D refuses in the code ``entry`` compiles to at
    ``profile``; return the SM 2/3 integer values folded on the way (empty from SM 4)."""
    sm = shader_model(profile)
    written = _written_statics(cm)
    values: dict[int, Const] = {}
    for f in reachable(entry).functions:
        body = f.decl.body
        if body is None:
            continue
        found = cm.entry_checks.get((id(f), sm))
        if found is None:
            found = cm.entry_checks[(id(f), sm)] = _check_function(cm, sm, written, f, body)
        values.update(found[0])
        for code, message, span in found[1]:
            diags.error(code, message, span)
    return values


def _check_function(cm: CheckedModule, sm: float, written: set[int], f: FuncSym,
                    body: ast.Block) -> tuple[dict[int, Const], tuple[tuple[str, str, Span], ...]]:
    """What the checks of ``f``'s ``body`` find at ``sm``: (folded values, errors)."""
    start = _starts(cm, sm, written)
    nodes = _body_nodes(cm, f)
    if _inert(cm, sm, start[1], nodes):
        return {}, ()
    p = _Propagate(cm, sm)
    p.begin(start, _read_locals(cm, nodes))
    p.run(body)
    return p.values, tuple(p.errors)


def _starts(cm: CheckedModule, sm: float,
            written: set[int]) -> tuple[dict[int, Const], dict[int, bool]]:
    """The propagated values and object bindings every body starts from at ``sm`` (the
    module's globals alone): found once per shader model."""
    start = cm.entry_starts.get(sm)
    if start is None:
        p = _Propagate(cm, sm)
        p._start(written)
        start = cm.entry_starts[sm] = (dict(p.env), dict(p.bound))
    return start


def _inert(cm: CheckedModule, sm: float, bound: dict[int, bool], nodes: ast.Nodes) -> bool:
    """Whether propagating a body (``nodes``: its walk) cannot find anything, so it need not
    run: none of what the checks look at (``_LOOKS_AT``) is in the body. An object holds no
    resource only where a static object is declared without a value, or where a static of
    the module's globals is bound to none (``bound``), where such values start.
    (The node classes are final, generated from ast.cfg: ``type(n) is`` is ``isinstance``.
    One loop over every node, which stops at the first that may find something: most bodies
    at SM 2/3 have an integer early, and asking ``nodes.of`` for each test costs more.)"""
    if any(b is False for b in bound.values()):
        return False
    legacy = sm < 4
    types = cm.types
    var_syms = cm.var_syms
    for n in nodes.all:
        tn = type(n)
        if tn is ast.Binary or tn is ast.Assign:
            if n.op in _DIVIDES:
                return False
        elif tn is ast.Variable:
            s = var_syms.get(id(n))
            if s is not None:
                if isinstance(s.type, ObjectType) and _is_static(s):
                    return False
                if legacy and isinstance(s.type, Numeric) and s.type.base in _INTEGERS:
                    return False
        if legacy:
            t = types.get(id(n))
            if isinstance(t, Numeric) and t.base in _INTEGERS:
                return False
    return True


_ASSIGN = (ast.Assign,)
_IDENT = (ast.Ident,)


def _body_nodes(cm: CheckedModule, f: FuncSym) -> ast.Nodes:
    """The nodes of ``f``'s body in walk order: a slice of the walk of its whole declaration,
    which ``ast.nodes`` keeps for the function's later walks (lowering's), where a walk of the
    body alone would be made anew each time. The walk is pre-order over the fields in
    ``ast.cfg``'s order, and the body is the last child but the attributes: its nodes run
    from the body itself to the first attribute. Kept in ``cm.body_nodes`` (the statics'
    writes and each shader model's checks read it, by node classes)."""
    got = cm.body_nodes.get(id(f))
    if got is not None:
        return got
    nodes = ast.nodes(f.decl).all
    body = f.decl.body
    start = next(i for i, n in enumerate(nodes) if n is body)
    attrs = f.decl.attributes
    if not attrs:
        got = ast.Nodes(nodes[start:])
    else:
        first = attrs[0]
        end = next(i for i in range(start, len(nodes)) if nodes[i] is first)
        got = ast.Nodes(nodes[start:end])
    cm.body_nodes[id(f)] = got
    return got


# --------------------------------------------------------------------------------------------
# What may be written


def _root(e: object) -> ast.Ident | None:
    """The variable an lvalue expression writes (``a`` of ``a.x``, ``a[i].y``)."""
    while isinstance(e, (ast.Member, ast.Index)):
        e = e.object
    return e if isinstance(e, ast.Ident) else None


def _targets(cm: CheckedModule, node: object) -> Iterator[ast.Ident]:
    """Every variable reference under ``node`` that may be written: assignment targets,
    ++/--, and arguments passed to out/inout parameters."""
    return _targets_in(cm, ast.walk(node))


# The node classes that may write a variable (``_targets_in``), and those without child
# nodes that ``_Propagate.expr`` meets (the classes are final: generated from ast.cfg).
_WRITER_CLASSES = (ast.Assign, ast.Postfix, ast.Unary, ast.Call, ast.MethodCall)
_WRITERS = frozenset(_WRITER_CLASSES)
_LEAVES = frozenset((ast.Ident, ast.IntLit, ast.FloatLit, ast.BoolLit, ast.StringLit))


def _targets_in(cm: CheckedModule, nodes: Iterable[object]) -> Iterator[ast.Ident]:
    """``_targets`` of the nodes of a walk."""
    writers = _WRITERS
    for n in nodes:
        if type(n) not in writers:
            continue
        target: object = None
        if isinstance(n, ast.Assign):
            target = n.target
        elif isinstance(n, ast.Postfix) or (isinstance(n, ast.Unary) and n.op in ("++", "--")):
            target = n.operand
        elif isinstance(n, (ast.Call, ast.MethodCall)):
            for i in _out_args(cm, n):
                r = _root(n.args[i])
                if r is not None:
                    yield r
            continue
        r = _root(target) if target is not None else None
        if r is not None:
            yield r


def _out_args(cm: CheckedModule, call: ast.Call | ast.MethodCall) -> list[int]:
    if isinstance(call, ast.MethodCall):
        sig = cm.methods.get(id(call))
        return list(getattr(sig, "outs", ()))
    f = cm.calls.get(id(call))
    if isinstance(f, FuncSym):
        return [i for i, p in enumerate(f.params) if p.is_out and i < len(call.args)]
    sig = cm.sigs.get(id(call))
    return list(getattr(sig, "outs", ()))


def _written_statics(cm: CheckedModule) -> set[int]:
    if cm.written_statics is not None:
        return cm.written_statics
    out: set[int] = set()
    for fs in cm.functions.values():
        for f in fs:
            if f.decl.body is not None:
                out.update(id(cm.refs.get(id(r))) for r in _targets_in(
                    cm, _body_nodes(cm, f).of(_WRITER_CLASSES)))
    cm.written_statics = out
    return out


# --------------------------------------------------------------------------------------------
# Constant propagation through one body


def _folder(cm: CheckedModule, env: dict[int, Const], sm: float) -> Folder:
    """The one constant folder (``fxc.sema.consteval``; at SM 2/3 its ``LegacyFolder``),
    reading the propagated values for names; its cache is its own (the values hold at one
    point of one function only) and is cleared whenever ``env`` changes."""
    def value_of(e: ast.Ident) -> Const | None:
        sym = cm.refs.get(id(e))
        if sym is None:
            return None
        if id(sym) in env:
            return env[id(sym)]
        return sym.value if sym.value is not None and sym.const else None

    def call_of(e: ast.Call) -> tuple[Any, Any] | None:
        target, sig = cm.calls.get(id(e)), cm.sigs.get(id(e))
        return None if target is None or sig is None else (target, sig)

    if sm < 4:
        return LegacyFolder(lambda e: cm.types.get(id(e)), value_of, call_of, {}, cm.consts,
                            cm.module.source_map.text)
    return Folder(lambda e: cm.types.get(id(e)), value_of, call_of, {})


class _Propagate:
    """The checks of one function body at one shader model: ``values`` (SM 2/3 folded
    integers) and ``errors`` ((code, message, span), in the order found) once ``run``."""

    def __init__(self, cm: CheckedModule, sm: float):
        self.cm = cm
        self.errors: list[tuple[str, str, Span]] = []
        self.sm = sm
        self.env: dict[int, Const] = {}
        self.folder = _folder(cm, self.env, sm)
        self.values: dict[int, Const] = {}          # SM 2/3: folded integer expressions
        self.used: set[int] = set()
        # Objects: whether a sampler or texture variable holds a real (uniform) resource:
        # True, False (a static never given one), absent (not known here).
        self.bound: dict[int, bool] = {}

    def begin(self, start: tuple[dict[int, Const], dict[int, bool]], used: set[int]) -> None:
        """Every body starts from the module's globals alone (``_starts``); ``used``: the
        variables the body reads."""
        self.env.update(start[0])       # (the folder reads this very dict)
        self.bound.update(start[1])
        self.used = used

    def _start(self, written: set[int]) -> None:
        """The values of the statics no function writes, and what the static objects hold."""
        sm = self.sm
        for sym in self.cm.global_order:
            if isinstance(sym.type, ObjectType) and _is_static(sym) and id(sym) not in written:
                init = sym.decl.init if sym.decl is not None else None
                b = self.binding(init) if init is not None else False
                if b is not None:
                    self.bound[id(sym)] = b
            if sym.kind == "static" and id(sym) not in written and isinstance(sym.type, Numeric):
                value = sym.value
                if value is None and sym.decl is not None and sym.decl.init is None:
                    value = Const(sym.type, tuple([0] * sym.type.size))
                if value is not None:
                    self.env[id(sym)] = legacy_value(value) if sm < 4 and \
                        sym.type.base in _INTEGERS else value

    def error(self, code: str, message: str, span: Span) -> None:
        assert code in _LOOKS_AT, f"{code}: say what its check looks at in _LOOKS_AT"
        self.errors.append((code, message, span))

    # --- values ---------------------------------------------------------------------------
    def fold(self, e: ast.Expr) -> Const | None:
        return self.folder.fold(e)

    def set(self, sym: VarSym | None, value: Const | None) -> None:
        self.folder.cache.clear()
        if sym is None:
            return
        if value is not None and isinstance(sym.type, Numeric):
            if isinstance(self.folder, LegacyFolder) and sym.type.base in _INTEGERS:
                value = self.folder.to_int(value, sym.type)
            else:
                value = convert_const(value, sym.type)
        if value is None:
            self.env.pop(id(sym), None)
        else:
            self.env[id(sym)] = value

    def forget(self, node: object) -> None:
        for r in _targets(self.cm, node):
            self.set(self.cm.refs.get(id(r)), None)

    def fork(self) -> dict[int, Const]:
        return dict(self.env)

    def merge(self, *envs: dict[int, Const]) -> None:
        keep = {k: v for k, v in envs[0].items() if all(e.get(k) == v for e in envs[1:])}
        self.env.clear()
        self.env.update(keep)
        self.folder.cache.clear()

    # --- statements -----------------------------------------------------------------------
    def run(self, body: ast.Block) -> None:
        self.stmt(body)

    def stmts(self, ss: Iterable[object]) -> None:
        for s in ss:
            self.stmt(s)

    def stmt(self, s: object) -> None:
        if isinstance(s, ast.Block):
            self.stmts(s.stmts)
        elif isinstance(s, ast.DeclStmt):
            for v in s.vars:
                self.declare(v)
        elif isinstance(s, ast.ExprStmt):
            self.expr(s.expr)
        elif isinstance(s, ast.Return):
            if s.value is not None:
                self.expr(s.value)
        elif isinstance(s, ast.If):
            self.expr(s.cond)
            c = self.fold(s.cond)
            if c is not None and len(c.values) == 1:
                taken = s.then if c.values[0] else s.else_
                if taken is not None:
                    self.stmt(taken)
                return
            before = self.fork()
            self.stmt(s.then)
            after_then = self.fork()
            self.env.clear()
            self.env.update(before)
            if s.else_ is not None:
                self.stmt(s.else_)
            self.merge(after_then, self.fork())
        elif isinstance(s, (ast.For, ast.While, ast.DoWhile)):
            if isinstance(s, ast.For) and s.init is not None:
                self.stmt(s.init)
            self.forget(s)
            if isinstance(s, ast.For):
                for part in (s.cond, s.step):
                    if part is not None:
                        self.expr(part)
            else:
                self.expr(s.cond)
            self.stmt(s.body)
            self.forget(s)
        elif isinstance(s, ast.Switch):
            self.expr(s.expr)
            self.forget(s)
            before = self.fork()
            for case in s.cases:
                self.env.clear()
                self.env.update(before)
                self.stmts(case.body)
            self.env.clear()
            self.env.update(before)
            self.forget(s)

    def binding(self, e: object) -> bool | None:
        """Whether the object expression ``e`` holds a real resource (None: not known)."""
        if isinstance(e, ast.StateBlock):
            return True
        r = _root(e)
        if r is None:
            return None
        sym = self.cm.refs.get(id(r)) or self.cm.globals.get(r.name)
        if sym is None:
            return None
        if id(sym) in self.bound:
            return self.bound[id(sym)]
        return True if sym.kind in ("global", "param") and not _is_static(sym) else None

    def bind(self, sym: VarSym | None, value: object) -> None:
        if sym is None or not isinstance(sym.type, ObjectType):
            return
        b = self.binding(value) if value is not None else (False if _is_static(sym) else None)
        if b is None:
            self.bound.pop(id(sym), None)
        else:
            self.bound[id(sym)] = b

    def declare(self, v: ast.Variable) -> None:
        sym = self.cm.var_syms.get(id(v))
        if sym is not None and isinstance(sym.type, ObjectType):
            self.bind(sym, v.init)
        if v.init is None or sym is None:
            self.set(sym, None)
            return
        if sym.decl is v and id(sym) not in self.used:
            # D3D drops an initialiser nobody reads before it checks what it samples.
            self.expr(v.init, dead=True)
        else:
            self.expr(v.init)
        value = None
        if isinstance(sym.type, Numeric):
            if isinstance(v.init, ast.InitList):
                value = self.folder.fold_init(v.init, sym.type)
            else:
                value = self.fold(v.init)
                self.to_uint(v.init, sym.type)
        self.set(sym, value)

    # --- expressions ----------------------------------------------------------------------
    def expr(self, e: object, dead: bool = False) -> None:
        """Visit ``e`` in evaluation order: check what it divides and samples, then apply what
        it writes to the propagated values."""
        if type(e) in _LEAVES:      # (most nodes): nothing below, divided or sampled
            if not dead and self.sm < 4:
                self.record(e)
            return
        if isinstance(e, ast.Assign):
            self.expr(e.value, dead)
            for part in _index_parts(e.target):
                self.expr(part, dead)
            ttype = self.cm.types.get(id(e.target))
            if e.op in _DIVIDES:
                self.division(e, e.target, e.value, ttype, e.op[0])
            target = _root(e.target)
            sym = self.cm.refs.get(id(target)) if target is not None else None
            if e.op == "=" and target is e.target and sym is not None:
                self.bind(sym, e.value)
                if isinstance(ttype, Numeric):
                    self.to_uint(e.value, ttype)
                self.set(sym, self.fold(e.value))
            else:
                self.set(sym, None)
            return
        if isinstance(e, (ast.Postfix, ast.Unary)) and e.op in ("++", "--"):
            self.expr(e.operand, dead)
            r = _root(e.operand)
            self.set(self.cm.refs.get(id(r)) if r is not None else None, None)
            return
        if isinstance(e, ast.Conditional):
            self.expr(e.cond, dead)
            c = self.fold(e.cond)
            pick = None
            if c is not None and len(c.values) == 1:
                pick = e.then if c.values[0] else e.else_
            for side in (e.then, e.else_):
                self.expr(side, dead or (pick is not None and side is not pick))
            return
        if isinstance(e, ast.Binary) and e.op in ("&&", "||"):
            self.expr(e.left, dead)
            self.expr(e.right, dead)
            return
        for child in ast.children(e):
            if isinstance(child, (ast.TypeRef, ast.StateBlock, ast.CompileExpr)):
                continue
            self.expr(child, dead)
        if not dead:
            self.record(e)
        if isinstance(e, ast.Binary) and e.op in _DIVIDES:
            self.division(e, e.left, e.right, self.cm.types.get(id(e)), e.op)
        elif isinstance(e, (ast.Call, ast.MethodCall)):
            self.sample(e, dead)
            for i in _out_args(self.cm, e):
                r = _root(e.args[i])
                self.set(self.cm.refs.get(id(r)) if r is not None else None, None)

    def record(self, e: object) -> None:
        """SM 2/3: keep the folded value of an integer expression (not a call: the writer
        keeps calls, which may have effects) for the GLSL writer."""
        if self.sm >= 4 or isinstance(e, (ast.Call, ast.MethodCall, ast.Assign)):
            return
        t = self.cm.types.get(id(e))
        if isinstance(t, Numeric) and t.base in _INTEGERS and not t.is_matrix:
            c = self.fold(e)         # type: ignore[arg-type]
            if c is not None:
                self.values[id(e)] = c

    def division(self, e: ast.Expr, left: ast.Expr, right: ast.Expr, t: Any, op: str) -> None:
        if not isinstance(t, Numeric):
            return
        rc = self.fold(right)
        if rc is None or not any(v == 0 for v in rc.values):
            return
        what = "division" if op == "/" else "remainder"
        if t.base in ("int", "uint", "bool") and self.sm < 6:
            self.error("E0451", f"integer {what} by zero: the divisor is the constant "
                         f"{_show(rc)}", right.span)
        elif t.is_float and self.sm < 4 and self.fold(left) is not None:
            self.error("E0452", f"floating-point {what} by zero in a constant expression "
                         f"(refused before SM 4): the divisor is the constant {_show(rc)}",
                         right.span)

    def to_uint(self, value: ast.Expr, dst: Numeric) -> None:
        if dst.base != "uint" or self.sm >= 4:
            return
        src = self.cm.types.get(id(value))
        if not isinstance(src, Numeric) or src.base not in ("int", "float", "half", "double"):
            return
        text = self.cm.module.source_map.text
        if any(isinstance(n, ast.IntLit) and text[n.span.start:n.span.start + 2].lower()
               in ("0x", "00", "01", "02", "03", "04", "05", "06", "07")
               for n in ast.walk(value)):
            return          # hex and octal literals read as unsigned (0xfffffffe is fine)
        c = self.fold(value)
        if c is not None and any(float(v) < 0 for v in c.values):
            self.error("E0453", f"a uint cannot hold the negative constant {_show(c)} before "
                         "SM 4 (integers are floats there)", value.span)

    def sample(self, e: ast.Call | ast.MethodCall, dead: bool) -> None:
        objs: list[tuple[ast.Expr, bool]] = []     # (expression, is the texture of a method)
        if isinstance(e, ast.MethodCall):
            objs.append((e.object, True))
            objs.extend((a, False) for a in e.args)
        elif e.args and isinstance(self.cm.types.get(id(e.args[0])), ObjectType):
            objs.append((e.args[0], False))
        for obj, is_texture in objs:
            t = self.cm.types.get(id(obj))
            r = _root(obj)
            sym = self.cm.refs.get(id(r)) if r is not None else None
            if not isinstance(t, ObjectType) or sym is None or self.binding(obj) is not False:
                continue
            if t.is_sampler or t.is_sampler_state:
                self.error("E0454", f"'{sym.name}' holds no sampler (a static sampler is "
                             "never bound): a sampler used to sample must be a uniform",
                             obj.span)
            elif t.is_texture and is_texture and not dead:
                self.error("E0454", f"'{sym.name}' holds no texture (a static texture is "
                             "bound only by assigning it a uniform texture): its sample "
                             "cannot be used", obj.span)


def _is_static(sym: VarSym) -> bool:
    return sym.kind == "static" or (sym.decl is not None and "static" in getattr(
        sym.decl, "storage", ()))


def _index_parts(target: object) -> Iterator[ast.Expr]:
    while isinstance(target, (ast.Member, ast.Index)):
        if isinstance(target, ast.Index):
            yield target.index
        target = target.object


def _read_locals(cm: CheckedModule, nodes: ast.Nodes) -> set[int]:
    """The variables a body (``nodes``: its walk) reads somewhere (an assignment's target
    alone is no read). An identifier is a target only of the assignment it is the target
    of, so the targets are found first, from the assignments alone, then the identifiers
    read (``ast.Nodes.of``: neither visits the body's other nodes)."""
    refs = cm.refs
    targets = {id(n.target) for n in nodes.of(_ASSIGN)
               if n.op == "=" and isinstance(n.target, ast.Ident)}
    out: set[int] = set()
    for n in nodes.of(_IDENT):
        if id(n) not in targets:
            sym = refs.get(id(n))
            if sym is not None:
                out.add(id(sym))
    return out


def _show(c: Const) -> str:
    """A folded constant as HLSL would write it: ``0`` or ``(1, 0)``."""
    vals = [str(int(v)) if isinstance(v, float) and v.is_integer() else str(v)
            for v in c.values]
    return vals[0] if len(vals) == 1 else f"({', '.join(vals)})"
