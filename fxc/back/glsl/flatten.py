"""Componentwise views of HLSL values in GLSL: flattening any numeric aggregate (scalars,
vectors, matrices, arrays, structs) to its scalar components and rebuilding another type
from them.

Input:  a ``WriterBase`` (fxc/back/glsl/types.py: type and field names, helper
        registration), GLSL code of a value and its HLSL type.
Output: the value's scalar components in HLSL order (``leaves``); a GLSL expression of a
        type built from components (``build``); the name of a helper function that performs a
        componentwise cast (``cast_helper``).

Invariants:
- HLSL order: vector components in order, matrix elements row by row, array elements one
  after another (arrays of arrays row by row, as the writer stores them flat), struct fields
  in declaration order, each recursively.
- A componentwise cast ``(T)x`` takes the first ``flat_size(T)`` components of ``x`` in that
  order, each converted to the destination component's base (HLSL's explicit-cast rule for
  structs and arrays); it is written as a helper ``fxc_cast<n>`` so ``x`` is evaluated once.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Iterator, Sequence

from fxc.back.glsl import matrix as M
from fxc.back.glsl import namer as N
from fxc.sema import types as T
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructField, StructType, Type

if TYPE_CHECKING:
    from fxc.back.glsl.types import WriterBase
    from fxc.sema.symbols import Convert


class FlattenError(Exception):
    """A type with non-numeric parts (samplers, strings) cannot be taken apart."""


def _leaf_array(t: ArrayType) -> tuple[Type, int]:
    n = 1
    cur: Type = t
    while isinstance(cur, ArrayType):
        n *= max(cur.size, 1)
        cur = cur.elem
    return cur, n


def is_aggregate(t: Type) -> bool:
    return isinstance(t, (ArrayType, StructType))


# The component an object (a texture, a sampler: a struct field or list item of object type)
# stands for. GLSL structs have no object fields: the slot is taken and dropped, so the numeric
# components after it keep their places (D3D counts an object as one component).
OBJECT = Numeric("object")


def is_object(t: Type) -> bool:
    """An object or an array of objects: not stored in GLSL values."""
    while isinstance(t, ArrayType):
        t = t.elem
    return isinstance(t, ObjectType)


def glsl_fields(t: StructType) -> list[StructField]:
    """The fields of ``t`` a GLSL struct holds (objects are left out)."""
    return [f for f in t.fields if not is_object(f.type)]


def _skip_objects(t: Type, comps: Iterator[tuple[str, Numeric]]) -> None:
    for _ in range(T.component_count(t)):
        _, ct = next(comps)
        if ct is not OBJECT:
            raise FlattenError("a numeric component where the type holds an object")


def build_struct(w: "WriterBase", t: StructType, parts: list[str]) -> str:
    """``T(parts)``; a struct of objects only is GLSL's ``T(0)`` (one placeholder field)."""
    return f"{w.tname(t)}({', '.join(parts) or '0'})"


def leaves(w: "WriterBase", code: str, t: Type) -> list[tuple[str, Numeric]]:
    """Scalar components of ``code`` (an lvalue-like, side-effect free expression) with the
    type each is stored as in GLSL (a full matrix's elements are float)."""
    if isinstance(t, Numeric):
        pc = code if code.replace("_", "a").replace(".", "a").isalnum() else f"({code})"
        if t.size == 1:
            return [(code, Numeric(t.base))]
        stored = Numeric(t.base if not T.glsl_is_mat(t) else
                         ("double" if t.base == "double" else "float"))
        return [(c, stored) for c in M.components(pc, t)]
    if isinstance(t, ArrayType):
        leaf, n = _leaf_array(t)
        out: list[tuple[str, Numeric]] = []
        for i in range(n):
            out += leaves(w, f"{code}[{i}]", leaf)
        return out
    if isinstance(t, StructType):
        out = []
        for f in t.fields:
            out += leaves(w, f"{code}.{N.field_name(f.name)}", f.type)
        return out
    if isinstance(t, ObjectType):
        return [("", OBJECT)]
    raise FlattenError(f"'{t}' has no numeric components")


def build(w: "WriterBase", t: Type, comps: Iterator[tuple[str, Numeric]],
          dsts: Iterator[Type] | None = None) -> str:
    """A GLSL value of HLSL type ``t`` from the next components of ``comps``, each
    converted to the next of ``dsts`` (the checker's componentwise records), else to the
    base of the component of ``t`` it fills."""
    if isinstance(t, Numeric):
        vals = []
        for _ in range(t.size):
            code, ct = next(comps)
            vals.append(w.convert(code, ct, next(dsts) if dsts is not None else Numeric(t.base)))
        return vals[0] if t.size == 1 else f"{T.glsl_name(t)}({', '.join(vals)})"
    if isinstance(t, ArrayType):
        leaf, n = _leaf_array(t)
        return f"{w.tname(leaf)}[{n}]({', '.join(build(w, leaf, comps, dsts) for _ in range(n))})"
    if isinstance(t, StructType):
        parts = []
        for f in t.fields:
            if is_object(f.type):
                _skip_objects(f.type, comps)
                for _ in range(T.component_count(f.type) if dsts is not None else 0):
                    next(dsts)   # type: ignore[arg-type]
            else:
                parts.append(build(w, f.type, comps, dsts))
        return build_struct(w, t, parts)
    raise FlattenError(f"'{t}' cannot be built from components")


_ZERO = {"bool": "false", "int": "0", "uint": "0u"}


def _numeric_leaves(t: Type) -> list[Numeric]:
    if isinstance(t, Numeric):
        return [Numeric(t.base)] * t.size
    if isinstance(t, ArrayType):
        leaf, n = _leaf_array(t)
        return _numeric_leaves(leaf) * n
    if isinstance(t, StructType):
        return [x for f in t.fields for x in _numeric_leaves(f.type)]
    if isinstance(t, ObjectType):
        return [OBJECT]
    raise FlattenError(f"'{t}' has no numeric components")


def zero(w: "WriterBase", t: Type) -> str:
    """The all-zero value of ``t`` (what HLSL gives a static without an initialiser)."""
    comps = iter([(_ZERO.get(c.base, "0.0"), c) for c in _numeric_leaves(t)])
    return build(w, t, comps)


def cast_helper(w: "WriterBase", src: Type, dst: Type, recs: Sequence[Convert] | None = None
                ) -> str:
    """Name of a GLSL function ``dst f(src x)`` doing HLSL's componentwise cast: each
    component converted as the checker recorded (``recs``, ``cm.components``; without them,
    an implicit conversion between arrays of the same components: to the base of the
    component it fills)."""
    key = f"fxc_cast:{src}:{dst}"
    if recs is not None and [r.dst for r in recs] != _numeric_leaves(dst):
        key += ":" + ",".join(str(r.dst) for r in recs)   # records of their own: a helper too
    if key not in w.helpers:
        name = f"fxc_cast{sum(1 for k in w.helpers if k.startswith('fxc_cast:'))}"
        comps = iter(leaves(w, "x", src))
        if recs is not None and T.flat_size(src) == 1:     # one component fills every slot
            comps = iter(leaves(w, "x", src) * len(recs))
        body = build(w, dst, comps, iter([r.dst for r in recs]) if recs is not None else None)
        w.helper(key, f"{w.tname(dst)} {name}({w.decl(src, 'x')}) {{ return {body}; }}")
    return w.helpers[key].split("(", 1)[0].rsplit(" ", 1)[1]
