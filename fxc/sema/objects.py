"""Which global resource each sampler or texture variable holds.

Input:  the checked module, the functions a stage reaches, and for one function copy its
        parameter binding (``fxc.sema.reach.Copy.binding``: id(param) -> the global passed).
Output: aliases, ``id(VarSym) -> VarSym``: an object-typed local, static local or static global
        that holds a global sampler, texture or sampler state, mapped to that global. The
        copies walk (``fxc.sema.reach.ObjectCopies``) adds them to each copy's binding, so the
        texture/sampler pairing, the parameter binding of callees and the GLSL writer all
        see the global; ``element``/``element_sym``/``resource_name`` resolve object
        expressions for lowering.

Why: GLSL has no sampler or texture values (no locals of those types, no assignments), while
HLSL lets code copy objects (``Texture2D t = tex;``, ``static Texture2D s; s = tex;``,
``Texture2D u = c ? tex : tex;``). D3D's compiler needs every object use to resolve to one
resource at compile time; fxc follows the copies instead of emitting them.

Invariants: a variable given the same global wherever it is written (declaration or ``=``)
stands for that global; one given different globals, or a value that does not resolve (a
non-constant choice between two textures), gets no alias, and its uses are refused where a
global is needed (E0501), as before.
"""
from __future__ import annotations

from typing import Iterable

from fxc.front import ast
from fxc.sema.symbols import CheckedModule, FuncSym, VarSym
from fxc.sema.types import ArrayType, ObjectType

_CONFLICT = object()


def _is_object(sym: VarSym) -> bool:
    return isinstance(sym.type, ObjectType)


def _is_static_object(sym: VarSym) -> bool:
    return _is_object(sym) and "static" in getattr(sym.decl, "storage", ())


def resolve(cm: CheckedModule, e: object, binding: dict[int, VarSym]) -> VarSym | None:
    """The global resource object expression ``e`` stands for, or None (a constant element of
    a global object array: its ``element_sym``)."""
    el = element(cm, e)
    if el is not None:
        return element_sym(cm, *el)
    if isinstance(e, ast.Ident):
        sym = cm.refs.get(id(e))
        if sym is None:
            return None
        sym = binding.get(id(sym), sym)
        if sym.kind == "global" and not _is_static_object(sym):
            return sym
        return None
    if isinstance(e, ast.Conditional):
        a = resolve(cm, e.then, binding)
        return a if a is not None and a is resolve(cm, e.else_, binding) else None
    return None


def object_writes(cm: CheckedModule, f: FuncSym) -> tuple[tuple[VarSym, object], ...]:
    """(object variable, value) for each declaration with an initialiser and each ``=`` in
    ``f``'s declaration, in source order. The same for every stage, and asked for each copy of
    ``f`` a stage makes: found once per module (``CheckedModule.object_writes``)."""
    found = cm.object_writes.get(id(f))
    if found is None:
        found = cm.object_writes[id(f)] = tuple(_writes(cm, f.decl))
    return found


_WRITES = (ast.Variable, ast.Assign)


def _writes(cm: CheckedModule, root: object) -> Iterable[tuple[VarSym, object]]:
    # (the node classes are final, generated from ast.cfg: ``type(n) is`` is ``isinstance``;
    # a function's variables and assignments are kept with its walk: ``ast.Nodes``)
    for n in ast.nodes(root).of(_WRITES):
        tn = type(n)
        if tn is ast.Variable and n.init is not None:
            sym = cm.var_syms.get(id(n))
            if sym is not None and _is_object(sym):
                yield sym, n.init
        elif tn is ast.Assign and n.op == "=" and type(n.target) is ast.Ident:
            sym = cm.refs.get(id(n.target))
            if sym is not None and _is_object(sym):
                yield sym, n.value


def _record(out: dict[int, object], sym: VarSym, g: VarSym | None) -> None:
    prev = out.get(id(sym))
    if g is None or (prev is not None and prev is not g):
        out[id(sym)] = _CONFLICT
    else:
        out[id(sym)] = g


def static_aliases(cm: CheckedModule, functions: Iterable[FuncSym]) -> dict[int, VarSym]:
    """Static object globals (and static object locals) given a global by the functions."""
    out: dict[int, object] = {}
    for g in cm.global_order:          # static Texture2D t = tex; at global scope
        init = getattr(g.decl, "init", None)
        if _is_static_object(g) and init is not None:
            _record(out, g, resolve(cm, init, {}))
    for f in functions:
        for sym, value in object_writes(cm, f):
            if _is_static_object(sym) or (sym.kind == "local" and "static" in sym.qualifiers):
                _record(out, sym, resolve(cm, value, {}))
    return {k: v for k, v in out.items() if isinstance(v, VarSym)}


def local_aliases(cm: CheckedModule, f: FuncSym, binding: dict[int, VarSym]) -> dict[int, VarSym]:
    """Object locals of ``f`` given a global, with ``binding`` for its parameters (and the
    static aliases); a local copied from another local follows it (source order)."""
    out: dict[int, object] = {}
    known = dict(binding)
    for sym, value in object_writes(cm, f):
        if sym.kind != "local" or "static" in sym.qualifiers:
            continue
        _record(out, sym, resolve(cm, value, known))
        g = out[id(sym)]
        if isinstance(g, VarSym):
            known[id(sym)] = g
        else:
            known.pop(id(sym), None)
    return {k: v for k, v in out.items() if isinstance(v, VarSym)}


def resource_name(cm: CheckedModule, e: object, binding: dict[int, VarSym]) -> str | None:
    """The name of the global resource (sampler, sampler state or texture) expression ``e``
    stands for: a global's name, ``a[i]`` (``a[i][j]`` ...) for a constant element of a global
    array of them; None when it names none (D3D resolves every object use at compile time)."""
    el = element(cm, e)
    if el is not None:
        return element_name(*el)
    g = resolve(cm, e, binding)
    if g is not None:
        return g.name
    # A static object no code gives a resource is still a name: D3D accepts it where the
    # result is unused (dead code, an unused sample), and GLSL samples an unbound unit there.
    sym = cm.refs.get(id(e)) if isinstance(e, ast.Ident) else None
    sym = binding.get(id(sym), sym) if sym is not None else None
    return sym.name if sym is not None and sym.kind != "param" else None


def element_sym(cm: CheckedModule, arr: VarSym, idx: tuple[int, ...]) -> VarSym:
    """The symbol standing for element ``idx`` of global object array ``arr``: a global of the
    element type named ``arr[i]``, one per element (``cm.object_elements``), so a local copy
    (``sampler s = arr[1];``) or a parameter bound to it resolves like a plain global."""
    key = (id(arr), idx)
    sym = cm.object_elements.get(key)
    if sym is None:
        t = arr.type
        for _ in idx:
            assert isinstance(t, ArrayType)
            t = t.elem
        sym = VarSym(element_name(arr, idx), t, "global", arr.decl)
        cm.object_elements[key] = sym
    return sym


def element_name(sym: VarSym, idx: tuple[int, ...]) -> str:
    """The HLSL spelling of an element of an object array: ``a[1]``, ``t[0][1]``."""
    return sym.name + "".join(f"[{i}]" for i in idx)


def element(cm: CheckedModule, e: object) -> tuple[VarSym, tuple[int, ...]] | None:
    """``(array, (i, ...))`` for ``arr[i]`` (``arr[i][j]`` ...) down to one object of a global
    array of samplers or textures, with indices the checker folded to in-range constants;
    None otherwise (D3D needs constant indices into them)."""
    idx: list[int] = []
    while isinstance(e, ast.Index):
        c = cm.consts.get(id(e.index))
        if c is None or len(c.values) != 1:
            return None
        idx.append(int(c.values[0]))
        e = e.object
    if not idx or not isinstance(e, ast.Ident):
        return None
    sym = cm.refs.get(id(e))
    if sym is None or sym.kind != "global":
        return None
    t = sym.type
    for i in reversed(idx):
        if not isinstance(t, ArrayType) or not 0 <= i < t.size:
            return None
        t = t.elem
    return (sym, tuple(reversed(idx))) if isinstance(t, ObjectType) else None
