"""What one entry function reaches in the checked module: the one call-graph walk.

Input:  an entry ``FuncSym`` of a ``CheckedModule`` (its ``callees`` and ``globals_used``, the
        checker's records of the calls and global reads each body makes).
Output: ``reachable(entry)`` -> ``Reach``: the functions (``entry`` first, then callees in
        depth-first pre-order, each once) and the globals they read (in the order met).
Invariants: the order is stable (the checker's call order); ``callees`` is acyclic (the
        checker reports recursion), so the walk ends. The profile rules
        (``fxc.sema.entry_restrictions``), the effect's pass bindings (``fxc.effect.binding``)
        and the numerical analyses read this walk; lowering's own walk (``fxc.ir.builder``)
        also makes function copies per SM4 object binding and keeps callees first.
"""
from __future__ import annotations

from typing import NamedTuple

from fxc.sema.symbols import FuncSym, VarSym


class Reach(NamedTuple):
    functions: list[FuncSym]
    globals: list[VarSym]


def reachable(entry: FuncSym) -> Reach:
    """``entry`` and every function it calls, directly or not, and the globals they read."""
    funcs: list[FuncSym] = []
    glob: list[VarSym] = []
    seen: set[int] = set()
    stack = [entry]
    while stack:
        f = stack.pop()
        if id(f) in seen:
            continue
        seen.add(id(f))
        funcs.append(f)
        for v in f.globals_used:
            if v not in glob:
                glob.append(v)
        stack.extend(reversed(f.callees))
    return Reach(funcs, glob)
