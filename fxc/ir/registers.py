"""Register allocation: the D3D constant registers of a stage's uniforms, and their reflection.

Input:  the uniforms a stage reads (``VarSym``s, declaration order then unbound uniform entry
        parameters) and its profile; for SM1-3 the highest constant index read of each array.
Output: ``allocate_registers`` -> id(sym) -> (register set, first, count, component offset);
        ``_regs_sm3`` / ``_pack_sm4`` / ``_field_major``, the layout rules the reflection
        (fxc/back/glsl/program.py) lists struct members by;
        ``_used_elements`` -> the trimmed array lengths of a ``StageIR``.
Invariants: SM1-3 (d3dcompiler's order): explicit ``register(cN)``/``(bN)`` first, the rest
        by decreasing register count (declaration order among equals: a ``float4x2`` declared
        after a ``float2`` still takes c0-c1) in the first free registers; a bool that is only
        ever a branch condition (``if (flag)``) takes a b# register, any other bool a c#
        register like everything else (ints and bools are floats there); SM4+: cbuffer packing (16-byte
        registers, no vector straddles one, arrays/matrices start a register per
        element/column), explicit ``register``/``packoffset`` first.
"""

from __future__ import annotations

from typing import Any

from fxc.codecache import regex
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import VarSym
from fxc.sema.consteval import Const
from fxc.sema.types import ArrayType, Numeric, StructType, Type
from fxc.ir.stage import StageIR, _sm



def _regs_sm3(t: Type, row_major: bool) -> int:
    if isinstance(t, Numeric):
        if t.is_matrix:
            return t.rows if row_major else t.cols
        return 1
    if isinstance(t, ArrayType):
        return max(1, t.size) * _regs_sm3(t.elem, row_major)
    if isinstance(t, StructType):
        return sum(_regs_sm3(f.type, _field_major(f, row_major)) for f in t.fields)
    return 0


def _field_major(f: Any, row_major: bool) -> bool:
    return row_major if f.row_major is None else bool(f.row_major)


def _pack_sm4(t: Type, row_major: bool, offset: int) -> tuple[int, int]:
    """(start offset, end offset) in components of ``t`` placed at ``offset`` (cbuffer rules)."""
    def align(o: int) -> int:
        return (o + 3) // 4 * 4
    if isinstance(t, Numeric) and not t.is_matrix:
        n = t.size
        start = offset if (offset % 4) + n <= 4 else align(offset)
        return start, start + n
    if isinstance(t, Numeric):
        vecs, n = (t.rows, t.cols) if row_major else (t.cols, t.rows)
        start = align(offset)
        return start, start + (vecs - 1) * 4 + n
    if isinstance(t, ArrayType):
        start = align(offset)
        s, e = _pack_sm4(t.elem, row_major, start)
        stride = align(e - s)
        return start, start + stride * (max(1, t.size) - 1) + (e - s)
    if isinstance(t, StructType):
        start = align(offset)
        o = start
        for f in t.fields:
            _, o = _pack_sm4(f.type, _field_major(f, row_major), o)
        return start, o
    return offset, offset


# ``register(c3)``, ``packoffset(c1.y)`` and the SM1-3 ``register(b2)`` as the parser keeps them
_C_REGISTER = regex(r"^\s*c(\d+)\s*$")
_PACKOFFSET = regex(r"^\s*c(\d+)(?:\.([xyzw]))?\s*$")
_REGISTER = regex(r"^\s*([cbi])(\d+)\s*$")


def allocate_registers(syms: list[VarSym], profile: str,
                       used_elements: dict[int, int] | None = None,
                       value_bools: set[int] | None = None,
                       buffers: dict[str, list[VarSym]] | None = None
                       ) -> dict[int, tuple[str, int, int, int]]:
    """id(sym) -> (register set, first register, count, component offset).

    ``used_elements``: for SM1-3, uniform arrays read only at constant indices take registers
    up to the highest element read (d3dcompiler trims the unused tail). ``value_bools``: the
    bool uniforms read as values (not only as branch conditions): c# registers at SM1-3.
    ``buffers``: every member of each named cbuffer in declaration order; at SM4 a member the
    stage does not read still takes its place in its buffer (only $Globals drops those)."""
    used_elements = used_elements or {}
    value_bools = value_bools or set()
    out: dict[int, tuple[str, int, int, int]] = {}
    if _sm(profile) >= 4:
        # $Globals cbuffer: explicit register(cN) / packoffset first, the rest packed around.
        used: list[tuple[int, int]] = []
        rest = []
        for sym in syms:
            reg = getattr(sym.decl, "register", None)
            pack = getattr(sym.decl, "packoffset", None)
            m = _C_REGISTER.match(reg) if reg else None
            po = _PACKOFFSET.match(pack) if pack else None
            if po:                          # packoffset(c1.y): that register and component
                start = int(po.group(1)) * 4 + "xyzw".index(po.group(2) or "x")
                end = _pack_sm4(sym.type, sym.row_major, start)[1] if start % 4 == 0 \
                    else start + T.flat_size(sym.type)
                out[id(sym)] = ("c", start // 4, (end - start + 3) // 4 or 1, start)
                used.append((start, end))
            elif m:
                start, end = _pack_sm4(sym.type, sym.row_major, int(m.group(1)) * 4)
                out[id(sym)] = ("c", start // 4, (end - start + 3) // 4 or 1, start)
                used.append((start, end))
            else:
                rest.append(sym)
        laid: list[VarSym] = []
        seen: set[str] = set()
        for sym in rest:
            if sym.buffer is not None and buffers and sym.buffer in buffers:
                if sym.buffer not in seen:
                    seen.add(sym.buffer)
                    laid += [m for m in buffers[sym.buffer] if id(m) not in out]
            else:
                laid.append(sym)
        off = 0
        for sym in laid:
            while True:
                start, end = _pack_sm4(sym.type, sym.row_major, off)
                clash = [u for u in used if start < u[1] and u[0] < end]
                if not clash:
                    break
                off = max(u[1] for u in clash)
            out[id(sym)] = ("c", start // 4, (end - start + 3) // 4 or 1, start)
            used.append((start, end))
            off = end
        return out
    taken: dict[str, set[int]] = {"c": set(), "b": set()}
    pending: list[tuple[VarSym, str, int]] = []
    for s in syms:
        t = s.type
        base = t.elem if isinstance(t, ArrayType) else t
        is_bool = isinstance(base, Numeric) and base.base == "bool" and base.size == 1 and \
            id(s) not in value_bools
        rs = "b" if is_bool else "c"
        if isinstance(t, ArrayType) and id(s) in used_elements:
            t = ArrayType(t.elem, min(t.size, used_elements[id(s)]))
        n = (t.size if isinstance(t, ArrayType) else 1) if is_bool else _regs_sm3(t, s.row_major)
        reg = getattr(s.decl, "register", None)
        m = _REGISTER.match(reg) if reg else None
        if m and m.group(1) == rs:          # explicit ': register(c2)' is honoured first
            first = int(m.group(2))
            out[id(s)] = (rs, first, n, first * 4)
            taken[rs].update(range(first, first + n))
        else:
            pending.append((s, rs, n))
    pending.sort(key=lambda p: -p[2])          # stable: declaration order among equals
    for s, rs, n in pending:
        first = 0
        while any(r in taken[rs] for r in range(first, first + n)):
            first += 1
        out[id(s)] = (rs, first, n, first * 4)
        taken[rs].update(range(first, first + n))
    return out



def _value_bools(ir: StageIR) -> set[int]:
    """Bool uniforms the stage reads other than as the whole condition of an ``if`` or a
    loop: id(sym). (D3D9 gives a bool that only steers branches a b# register.)"""
    cm = ir.cm
    bools = {id(s) for s in ir.uniforms + ir.param_uniforms if isinstance(s.type, Numeric)
             and s.type.base == "bool" and s.type.size == 1}
    if not bools:
        return set()                    # (most stages: no code to walk)
    conds: set[int] = set()
    refs: list[ast.Ident] = []
    for f in ir.functions:
        for n in ast.walk(f.decl):
            if isinstance(n, (ast.If, ast.While, ast.DoWhile, ast.For)) and \
                    isinstance(getattr(n, "cond", None), ast.Ident):
                conds.add(id(n.cond))
            elif isinstance(n, ast.Ident):
                refs.append(n)
    out: set[int] = set()
    for r in refs:
        s = cm.refs.get(id(r))
        if s is not None and id(s) in bools and id(r) not in conds:
            out.add(id(s))
    return out


def _used_elements(ir: StageIR) -> dict[int, int]:
    """Uniform arrays the stage reads only as ``a[constant]``: id(sym) -> highest index + 1."""
    cm = ir.cm
    arrays = {id(s): s for s in ir.uniforms if isinstance(s.type, ArrayType)}
    if not arrays:
        return {}                       # (most stages: no code to walk)
    top: dict[int, int] = {}
    dynamic: set[int] = set()
    indexed: set[int] = set()
    for f in ir.functions:
        for n in ast.walk(f.decl):
            if isinstance(n, ast.Index) and isinstance(n.object, ast.Ident):
                s = cm.refs.get(id(n.object))
                if s is None or id(s) not in arrays:
                    continue
                indexed.add(id(n.object))
                c = cm.consts.get(id(n.index))
                if c is None and isinstance(n.index, ast.IntLit):
                    c = Const(T.INT, (n.index.value,))
                if c is None or len(c.values) != 1:
                    dynamic.add(id(s))
                else:
                    top[id(s)] = max(top.get(id(s), 0), int(c.values[0]) + 1)
    for f in ir.functions:                    # used whole (passed, copied): every element
        for n in ast.walk(f.decl):
            if isinstance(n, ast.Ident) and id(n) not in indexed:
                s = cm.refs.get(id(n))
                if s is not None and id(s) in arrays:
                    dynamic.add(id(s))
    return {k: v for k, v in top.items() if k not in dynamic}
