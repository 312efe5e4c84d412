"""Varying semantics: their canonical spelling and the flattening of an entry's inputs and
outputs into one slot per semantic (the one place lowering, fxc.ir.interface, reads them from).

Input:  a semantic as written (``TEXCOORD``, ``sv_target1``, ``Normal0``), or a type with its
        semantic (a parameter, a return value, a struct field).
Output: ``canonical_semantic`` -> ``'TEXCOORD0'``, ``'COLOR1'``, ``'NORMAL0'``;
        ``flatten`` -> ``IOSlot`` records in declaration order: the canonical semantic, the
        slot's type, its path in the value and a readable name.

Invariants (D3D's rules for shader signatures):
- Semantics are case-insensitive and a missing index is 0; ``SV_Target``/``SV_Position``/
  ``SV_Depth`` are the D3D9 ``COLOR``/``POSITION``/``DEPTH`` (one name per register).
- A struct is flattened by its fields' own semantics (the struct's semantic is not used); a
  matrix takes one semantic per row and an array one per element, with consecutive indices
  (``float4x4 m : TEXCOORD1`` is TEXCOORD1..TEXCOORD4); an Nx1 matrix is one register (one
  slot of its own type) and a 1xN one register per column (N scalar slots).
- A leaf without a semantic is a slot with ``semantic=None`` (lowering reports it as
  E0504). Each slot keeps the interpolation modifiers in force: the parameter's, replaced by
  a struct field's own.
- Paths: ``(param index | 'ret', field name | row or element index, ...)``.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from fxc.sema import types as T
from fxc.sema.types import ArrayType, Numeric, StructType, Type
from fxc.source import slot_setters

_D3D10_NAMES = {"SV_TARGET": "COLOR", "SV_POSITION": "POSITION", "SV_DEPTH": "DEPTH"}


def canonical_semantic(sem: str) -> str:
    s = sem.upper()
    m = re.match(r"^(.*?)(\d*)$", s)
    assert m
    base, idx = m.group(1), m.group(2) or "0"
    return f"{_D3D10_NAMES.get(base, base)}{idx}"


def split_semantic(sem: str) -> tuple[str, int]:
    """``'TEXCOORD3'`` -> ``('TEXCOORD', 3)`` (of a canonical semantic)."""
    m = re.match(r"^(.*?)(\d+)$", sem)
    assert m
    return m.group(1), int(m.group(2))


@dataclass(frozen=True, slots=True)
class IOSlot:
    """One varying input or output of an entry."""
    semantic: str | None      # canonical ('TEXCOORD0'), None when the leaf has none
    type: Type
    path: tuple[Any, ...]     # (param index | 'ret', field names / row indices ...)
    name: str                 # readable: 'IN.normal', 'return', 'm[2]'
    interpolation: tuple[str, ...] = ()
    span: Any = None          # where the semantic is written (None: not known)

    def __init__(self, semantic: str | None, type: Type, path: tuple[Any, ...], name: str,
                 interpolation: tuple[str, ...] = (), span: Any = None) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per varying of each entry
        _i_semantic(self, semantic)
        _i_type(self, type)
        _i_path(self, path)
        _i_name(self, name)
        _i_interpolation(self, interpolation)
        _i_span(self, span)


_i_semantic, _i_type, _i_path, _i_name, _i_interpolation, _i_span = slot_setters(IOSlot)


def flatten(t: Type, sem: str | None, path: tuple[Any, ...], name: str,
            interpolation: tuple[str, ...] = (), span: Any = None) -> list[IOSlot]:
    """The slots of a value of type ``t`` declared with semantic ``sem``, written at ``span``
    (a struct field's own semantic at the field's)."""
    if isinstance(t, StructType):
        out: list[IOSlot] = []
        for f in t.fields:
            out += flatten(f.type, f.semantic, path + (f.name,), f"{name}.{f.name}",
                           tuple(f.interpolation), f.semantic_span)
        return out
    if sem is None:
        return [IOSlot(None, t, path, name, interpolation)]
    csem = canonical_semantic(sem)
    if isinstance(t, Numeric) and t.is_matrix and t.cols == 1:
        # An Nx1 (column_major: one register of N components) is one vector varying.
        return [IOSlot(csem, t, path, name, interpolation, span)]
    if isinstance(t, Numeric) and t.is_matrix and t.rows == 1:
        base, idx = split_semantic(csem)       # 1xN: a register per column
        return [IOSlot(f"{base}{idx + c}", Numeric(t.base), path + (c,), f"{name}[{c}]",
                       interpolation, span) for c in range(t.cols)]
    if isinstance(t, Numeric) and t.is_matrix or isinstance(t, ArrayType):
        base, idx = split_semantic(csem)
        n = t.rows if isinstance(t, Numeric) else t.size
        et = T.vec(t.base, t.cols) if isinstance(t, Numeric) else t.elem
        out = []
        for r in range(n):
            out += flatten(et, f"{base}{idx + r}", path + (r,), f"{name}[{r}]", interpolation,
                           span)
        return out
    return [IOSlot(csem, t, path, name, interpolation, span)]
