"""A struct parameter's members, for the host API's check of its values.

Input:  a struct type's name, the module's structs (name -> ``ast.Struct``), the builder's
        type resolution (through typedefs) and constant lookup.
Output: ``struct_members``: the type's ``Member``s in declaration order, a base struct's
        first, nested structs with theirs; None for a type that is not a struct.
Invariants: an array size that is not a constant counts 0 here (the checker reports it, once:
        no diagnostic from here).
"""
from __future__ import annotations

from typing import Any, Callable

from fxc.effect.model import Member
from fxc.front import ast
from fxc.sema import consteval
from fxc.sema.consteval import NotConstant


def struct_members(tname: str, structs: dict[str, ast.Struct],
                   resolve_type: Callable[[ast.TypeRef], tuple[str, tuple[str, ...]]],
                   lookup_value: Callable[[str], Any],
                   seen: tuple[str, ...] = ()) -> tuple[Member, ...] | None:
    s = structs.get(tname)
    if s is None or tname in seen:
        return None
    seen += (tname,)
    out = list(struct_members(s.base, structs, resolve_type, lookup_value, seen) or ()) \
        if s.base else []
    for f in s.fields:
        ft, _ = resolve_type(f.type)
        n = 1
        for d in f.array_dims:
            try:
                n *= int(consteval.evaluate(d, lookup_value)) if d is not None else 0
            except (NotConstant, TypeError, ValueError, OverflowError):
                n = 0
        out.append(Member(f.name, ft, n if f.array_dims else 0,
                          struct_members(ft, structs, resolve_type, lookup_value, seen)))
    return tuple(out)
