"""What one entry reaches: the one call-graph walk, with its variations as parameters.

Input:  roots (an entry ``FuncSym``, compile-argument expressions, initialisers) and how to go
        from a node to the nodes it reaches: the checker's resolved calls (``FuncSym.callees``,
        ``CheckedModule.calls``) when it ran, or every overload of a called name in the syntax
        tree when it did not (an Effect built from a parse alone).
Output:
- ``Walk``: the depth-first walk itself, over any node type: each node once (by ``key``),
  successors in the order given, the nodes listed either each before what it reaches
  (``callees_first=False``: the entry first) or each after everything it reaches
  (``callees_first=True``: what GLSL needs, a function defined before its callers). More roots
  may be added after a walk (what a first walk finds can name new roots).
- ``reachable(entry)`` -> ``Reach``: the functions (entry first, then callees in depth-first
  pre-order) and the globals they read (in the order met). The profile rules
  (``fxc.sema.entry_restrictions``) and the numerical analyses read it.
- ``call_sites(cm, node)``: the resolved calls in a function or expression, in syntax order.
- ``ObjectCopies``: the walk over (function, object binding) pairs along the resolved calls,
  callees first: one ``Copy`` of a function per binding of its SM4 texture / sampler-state
  parameters to globals (and of the object locals and statics that hold one,
  ``fxc.sema.objects``), each knowing the copy every call site binds; E0501 for an object
  argument that names no global, E0515 for a reached function without a body. Lowering
  (``fxc.ir.builder``) takes its functions and copies from here.
- ``stage_globals(cm, functions, roots)``: the globals a stage's code declares: those its
  functions and root expressions read, and those read by the initialisers of the statics
  that do not fold (assigned at the start of main()), in declaration order.
- ``used_globals(...)``: the names a pass's programs read, which is what the Effect's
  ``used_by`` lists (``fxc.effect.binding``): the entries, the functions they call, parameter
  defaults, compile arguments and the initialisers of every value global read (resolved
  calls and scopes when the checker ran; every overload of a called name and flattened
  function scopes when it did not); ``used(...)``: those names and the functions that walk
  reached (what ``fxc compile -t`` reports warnings in: fxc/effect/scope.py).
Invariants: every order is stable (the checker's call order, the syntax order), so what is
        written from it is the same byte for byte on every run; ``callees`` is acyclic (the
        checker reports recursion, E0410) and ``Walk`` meets each key once, so every walk ends.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Generic, NamedTuple, TypeVar

from fxc.diagnostics import Diagnostics
from fxc.front import ast
from fxc.sema import objects as O
from fxc.sema.symbols import CheckedModule, FuncSym, VarSym
from fxc.sema.types import ArrayType, ObjectType

N = TypeVar("N")


class Walk(Generic[N]):
    """Depth-first walk from roots along ``successors``, each node (by ``key``) once.

    ``successors(node)`` is called once per node, when the walk first meets it, and iterated
    lazily: a generator may record edges or report problems as the walk goes, in walk order.
    ``order`` lists the nodes met: pre-order, or post-order with ``callees_first``."""

    def __init__(self, successors: Callable[[N], Iterable[N]],
                 key: Callable[[N], Hashable] = id, callees_first: bool = False):
        self.successors = successors
        self.key = key
        self.callees_first = callees_first
        self.order: list[N] = []
        self._seen: set[Hashable] = set()

    def add(self, root: N) -> None:
        """Walk from ``root``, skipping what an earlier root already reached."""
        if not self._enter(root):
            return
        stack: list[tuple[N, Iterator[N]]] = [(root, iter(self.successors(root)))]
        while stack:
            node, rest = stack[-1]
            for nxt in rest:
                if self._enter(nxt):
                    stack.append((nxt, iter(self.successors(nxt))))
                    break
            else:
                stack.pop()
                if self.callees_first:
                    self.order.append(node)

    def _enter(self, node: N) -> bool:
        k = self.key(node)
        if k in self._seen:
            return False
        self._seen.add(k)
        if not self.callees_first:
            self.order.append(node)
        return True


# The functional form, whose field types are objects: the class form's annotations are strings
# here (``from __future__ import annotations``), each a typing.ForwardRef (tests/cli/test_startup.py
# says why not).
Reach = NamedTuple("Reach", [("functions", list[FuncSym]), ("globals", list[VarSym])])


def reachable(entry: FuncSym) -> Reach:
    """``entry`` and every function it calls, directly or not, and the globals they read."""
    walk: Walk[FuncSym] = Walk(lambda f: f.callees)
    walk.add(entry)
    glob: list[VarSym] = []
    for f in walk.order:
        for v in f.globals_used:
            if v not in glob:
                glob.append(v)
    return Reach(walk.order, glob)


def call_sites(cm: CheckedModule, node: object) -> Iterator[tuple[ast.Call, FuncSym]]:
    """The calls of user functions in ``node`` (a function's whole declaration: parameter
    defaults and body; or an expression), resolved by the checker, in syntax order."""
    # (a function's calls are kept with its walk: ``ast.nodes``)
    for n in ast.nodes(node).of(_CALL):
        f = cm.calls.get(id(n))
        if isinstance(f, FuncSym):
            yield n, f


_CALL = (ast.Call,)


@dataclass(eq=False, slots=True)
class Copy:
    """One copy of a function for one binding of its object parameters: GLSL cannot pass a
    texture or a sampler state, so a function called with two textures is two functions,
    each calling its own callees' copies."""
    func: FuncSym
    binding: dict[int, VarSym]                   # id(param or object variable) -> the global
    calls: dict[int, "Copy"] = field(default_factory=dict)   # id(ast.Call) -> callee copy


class ObjectCopies:
    """The walk over (function, object binding) pairs from roots, callees first (``Walk``):
    ``order`` lists every ``Copy`` after the copies it calls, ``functions()`` the functions
    they copy (each once, in that order). Object locals and statics given a global stand for
    it (``fxc.sema.objects``), so they bind like parameters. Problems go to ``diags`` in
    walk order: E0515 (a reached function without a body), E0501 (an object argument that
    names no global)."""

    def __init__(self, cm: CheckedModule, diags: Diagnostics):
        self.cm = cm
        self.d = diags
        self._copies: dict[Hashable, Copy] = {}
        self._edges: dict[Hashable, list[tuple[int, Hashable]]] = {}
        # Object copies (`Texture2D t = tex;`, a static texture assigned a uniform one) stand
        # for the global they hold: bound like parameters. The same for every stage of the
        # module (every defined function's writes), so found once.
        if cm.static_aliases is None:
            cm.static_aliases = O.static_aliases(cm, [f for fs in cm.functions.values()
                                                      for f in fs if f.decl.body is not None])
        self._statics = cm.static_aliases
        self._walk: Walk[tuple[FuncSym, dict[int, VarSym]]] = Walk(self._calls, self._key,
                                                                   callees_first=True)

    def add(self, root: FuncSym) -> None:
        """Walk from ``root`` (unbound: an entry, or a function main() calls)."""
        self._walk.add((root, {}))

    def functions(self) -> list[FuncSym]:
        return list(dict.fromkeys(f for f, _ in self._walk.order))

    @property
    def order(self) -> list[Copy]:
        """Every copy met, callees first, each with the copies its call sites bind."""
        for k, c in self._copies.items():
            c.calls = {call: self._copies[callee] for call, callee in self._edges[k]}
        return [self._copies[self._key(node)] for node in self._walk.order]

    @staticmethod
    def _key(node: tuple[FuncSym, dict[int, VarSym]]) -> Hashable:
        f, binding = node
        return (id(f), tuple(sorted((k, id(v)) for k, v in binding.items())))

    def _calls(self, node: tuple[FuncSym, dict[int, VarSym]]
               ) -> Iterator[tuple[FuncSym, dict[int, VarSym]]]:
        f, binding = node
        k = self._key(node)
        binding = {**self._statics, **binding}
        binding.update(O.local_aliases(self.cm, f, binding))
        self._copies[k] = Copy(f, binding)
        out = self._edges[k] = []
        if f.decl.body is None:
            # A prototype only: calling it from unreached code is fine, from here not.
            self.d.error("E0515", f"function '{f.name}' is called but never defined",
                         f.decl.span)
        for n, g in call_sites(self.cm, f.decl):
            callee = (g, self._bind(n, g, binding))
            out.append((id(n), self._key(callee)))
            yield callee

    def _bind(self, call: ast.Call, g: FuncSym, binding: dict[int, VarSym]) -> dict[int, VarSym]:
        """SM4 texture / sampler-state parameters of ``g`` bound to the globals this call
        passes."""
        out: dict[int, VarSym] = {}
        for a, p in zip(call.args, g.params):
            t = p.type
            if not (isinstance(t, ObjectType) and (t.is_texture or t.is_sampler_state)):
                continue
            el = O.element(self.cm, a)
            if el is not None:           # f(t[1]): the element is a texture of its own
                out[id(p)] = O.element_sym(self.cm, *el)
                continue
            sym = self.cm.refs.get(id(a)) if isinstance(a, ast.Ident) else None
            if sym is not None and id(sym) in binding:
                sym = binding[id(sym)]
            if sym is None or sym.kind not in ("global", "static"):
                self.d.error("E0501", f"argument for '{p.name}' must name a global {t}", a.span)
                continue
            out[id(p)] = sym
        return out


def _global_refs(cm: CheckedModule, node: object) -> Iterator[VarSym]:
    for n in ast.walk(node):
        s = cm.refs.get(id(n)) if isinstance(n, ast.Ident) else None
        if s is not None and s.kind in ("global", "static"):
            yield s


def _runs_in_main(g: VarSym) -> ast.Expr | None:
    """The initialiser of a static that does not fold: it is assigned at the start of main()."""
    init = getattr(g.decl, "init", None)
    return init if g.kind == "static" and g.value is None and init is not None else None


def stage_globals(cm: CheckedModule, functions: Iterable[FuncSym], roots: Iterable[VarSym] = (),
                  exprs: Iterable[ast.Expr] = ()) -> list[VarSym]:
    """The globals a stage declares: those ``functions`` read, ``roots`` (globals bound by
    name) and those ``exprs`` (preshader arguments) read, and, transitively, those read by
    the initialiser of each such static that does not fold. In declaration order."""
    start = [g for f in functions for g in f.globals_used] + list(roots)
    start += [g for e in exprs for g in _global_refs(cm, e)]
    walk: Walk[VarSym] = Walk(lambda g: _global_refs(cm, i) if (i := _runs_in_main(g)) is not None
                              else ())
    for g in start:
        walk.add(g)
    used = {id(g) for g in walk.order}
    return [g for g in cm.global_order if id(g) in used]


def static_init_calls(cm: CheckedModule, globals_: Iterable[VarSym]) -> Iterator[FuncSym]:
    """The functions called by the initialisers, run at the start of main(), of the statics
    in ``globals_`` that do not fold (their callees are reached too)."""
    for g in globals_:
        init = _runs_in_main(g)
        if init is not None:
            for _, f in call_sites(cm, init):
                yield f


def _is_value(t: object) -> bool:
    """Not an object (texture, sampler, shader, state block), nor an array of them."""
    while isinstance(t, ArrayType):
        t = t.elem
    return not isinstance(t, ObjectType)


def used_globals(cm: CheckedModule, entries: Iterable[FuncSym],
                 exprs: Iterable[ast.Expr], memo: dict[int, set[str]] | None = None) -> set[str]:
    """The globals ``entries`` and ``exprs`` (compile arguments) read, resolved by the
    checker: through the functions they call, parameter defaults (checked in their function)
    and the initialiser of every value global read.

    ``memo`` (id(root) -> its names; the caller keeps the roots alive while it holds it):
    the names found from each root alone, kept, and their union returned. The walk from
    several roots reaches what each reaches, so this is the same set; the passes of an
    effect mostly share their vertex shader, which is then walked once, not once a pass."""
    if memo is None:
        return used(cm, entries, exprs)[0]
    out: set[str] = set()
    for root in [*entries, *exprs]:
        got = memo.get(id(root))
        if got is None:
            got = memo[id(root)] = used(cm, [root], [])[0] if isinstance(root, FuncSym) \
                else used(cm, [], [root])[0]
        out |= got
    return out


def used(cm: CheckedModule, entries: Iterable[FuncSym],
         exprs: Iterable[ast.Expr]) -> tuple[set[str], list[FuncSym]]:
    """``used_globals`` and the functions that walk reached (those of the initialisers too),
    in walk order."""
    found: set[str] = set()

    def reads(node: FuncSym | ast.Expr) -> Iterator[FuncSym | ast.Expr]:
        if isinstance(node, FuncSym):
            gs: Iterable[VarSym] = node.globals_used
            calls: Iterable[FuncSym] = node.callees
        else:
            gs = _global_refs(cm, node)
            calls = [f for _, f in call_sites(cm, node)]
        for g in gs:
            found.add(g.name)
            init = getattr(g.decl, "init", None)
            if init is not None and _is_value(g.type):
                yield init
        yield from calls

    walk: Walk[FuncSym | ast.Expr] = Walk(reads)
    for root in [*entries, *exprs]:
        walk.add(root)
    return found, [n for n in walk.order if isinstance(n, FuncSym)]


def used_names(globals_: Mapping[str, ast.Variable], functions: Mapping[str, list[ast.Function]],
               is_value: Callable[[ast.Variable], bool], entries: Iterable[str],
               exprs: Iterable[ast.Expr]) -> set[str]:
    """``used_globals`` for a module the checker did not run on, from the syntax alone: every
    overload of a called (or entry) name, and a function's parameters and locals shadow the
    globals in all of its body (scopes flattened: exact unless a block-local shadows a global
    used elsewhere in the function)."""
    found: set[str] = set()
    Node = tuple[object, frozenset[str]]

    def reads(item: Node) -> Iterator[Node]:
        node, local = item
        if isinstance(node, ast.Function):
            local = frozenset(_locals(node))
            for p in node.params:
                if p.default is not None:
                    yield p.default, local
            if node.body is None:
                return
            node = node.body
        for n in ast.walk(node):
            if isinstance(n, ast.Ident) and n.name not in local and n.name in globals_ \
                    and n.name not in found:
                found.add(n.name)
                var = globals_[n.name]
                if var.init is not None and is_value(var):
                    yield var.init, frozenset()
            elif isinstance(n, ast.Call):
                yield from ((f, frozenset()) for f in functions.get(n.name, []))

    walk: Walk[Node] = Walk(reads, key=lambda item: id(item[0]))
    for e in exprs:
        walk.add((e, frozenset()))
    for name in entries:
        for f in functions.get(name, []):
            walk.add((f, frozenset()))
    return found


def _locals(fn: ast.Function) -> set[str]:
    """Names a function declares (parameters and locals): they shadow globals."""
    names = {p.name for p in fn.params}
    if fn.body is not None:
        for n in ast.walk(fn.body):
            if isinstance(n, ast.Variable):
                names.add(n.name)
    return names
