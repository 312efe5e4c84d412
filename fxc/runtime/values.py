"""A parameter's value as the host gives it, checked and normalised before it is bound.

Input:  what ``LoadedEffect.set`` (or a scene's params, ``--set``) receives for a parameter
        or for one element or member of it (``lights[0].position``, ``weights[3]``, the names
        the manifest lists): a number, a list (nested or flat), a dict (a struct), a numpy
        array, a bool, or a string of numbers ("1 0 0", "1,0,0").
Output: ``coerce``: the value the runtime stores (scalars and vectors as given, numpy arrays
        as read-only float64 copies, parsed strings as numbers or bools, arrays and structs
        as one flat list of numbers in member order, the form of their initialisers), or
        E0614 naming the parameter, what its type takes and what it got. ``set_part``: the
        parameter's whole value with one element or member replaced.
        ``member_slice``: where a uniform of a struct or array parameter lies in that flat
        list.

Invariants (what each HLSL type takes; one rule, applied at every depth):
- a scalar or vector: 1 value for all components, its own count, 3 for a float4 (w = 1) or 4
  for a float3 (D3DX's SetVector);
- an RxC matrix: R*C numbers (row by row, as written in HLSL), R rows of C, a 4x4 (its
  top-left RxC block, as a matrix semantic or D3DX's SetMatrix gives it; 16 numbers flat are
  a 4x4 row by row) or 1 number for all;
- an array of N: N*K numbers (K: the numbers of one element), or N elements, each taken as
  its element type takes it; or its first M < N elements so (M*K numbers, M elements), the
  rest kept (D3DX's Set*Array with a Count below the length); never more than N, nor a part
  of an element, and a scalar does not fill an array;
- a struct: a dict of all its members, each taken as its type takes it, or its numbers in
  member order, flat.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Union

import numpy as np

from fxc.diagnostics import FxcError
from fxc.effect.model import Member, Parameter
from fxc.runtime.errors import error


def coerce(value: Any, p: Parameter, current: Any = None) -> Any:
    """``current``: the parameter's value now (host's or initial; None for zeros), whose
    elements past the first K stay where an array is given only K (D3DX's Set*Array Count)."""
    node = type_of(p)
    if isinstance(value, str) and p.type != "string":
        parsed = _parse(value, p.name, p.type)
        if isinstance(parsed, bool):
            return parsed
        try:
            return coerce(parsed, p, current)
        except FxcError:
            raise _refuse(p.name, node, value) from None    # what the user wrote
    if isinstance(node, _Leaf) and node.rows == 1:
        if isinstance(value, np.ndarray):
            _flat(value, node, p.name)
            v = value.astype(np.float64)       # a copy, read-only: changed only through set()
            v.flags.writeable = False
            return v
        if node.known:
            _flat(value, node, p.name)
        return value
    if isinstance(node, _Leaf):                # a matrix: as given, shaped at upload
        flat = _flat(value, node, p.name)
        if np.ndim(value) < 2 and _count(value) != node.rows * node.cols:
            return flat                        # 1 for all (HLSL's promotion), a flat 4x4
        if isinstance(value, np.ndarray):
            v = value.astype(np.float64)
            v.flags.writeable = False
            return v
        return value
    return _flat(value, node, p.name, _current(current, node))


def set_part(p: Parameter, path: str, value: Any, current: Any) -> list[float] | None:
    """The flat value of ``p`` (an array or struct) with the element or member ``path``
    (``[0].position``, ``[3]``, ``.dir``) replaced by ``value``, checked against that part's
    type; ``current``: the parameter's value now (host's or initial), None for zeros. None:
    ``path`` names no part of ``p``."""
    node = type_of(p)
    hit = _walk(node, path)
    if hit is None:
        return None
    offset, part = hit
    whole = _current(current, node)
    keep = whole[offset:offset + _size(part)]
    if isinstance(value, str):
        try:
            flat = _flat(_parse(value, p.name + path, _describe(part)), part, p.name + path,
                         keep)
        except FxcError:
            raise _refuse(p.name + path, part, value) from None
    else:
        flat = _flat(value, part, p.name + path, keep)
    whole[offset:offset + len(flat)] = flat
    return whole


def member_slice(p: Parameter, uniform: str) -> tuple[int, int] | None:
    """(offset, count) of a uniform (``lights[1].color``, ``L.dir``) in ``p``'s flat value;
    None where the type does not say (a struct the effect model has no members for)."""
    hit = _walk(type_of(p), uniform[len(p.name):])
    if hit is None:
        return None
    return hit[0], _size(hit[1])


# ---- the type tree -------------------------------------------------------------------------

_SCALAR = re.compile(r"^(?:float|half|double|int|uint|bool|dword|min16float|min10float|"
                     r"min16int|min16uint)([1-4])?(?:x([1-4]))?$")


@dataclass(frozen=True, slots=True)
class _Leaf:
    type: str
    rows: int                  # 1 for a scalar or vector
    cols: int
    known: bool = True         # False: a type this module cannot size (checked as before: not)


@dataclass(frozen=True, slots=True)
class _Array:
    element: "_Node"
    n: int


@dataclass(frozen=True, slots=True)
class _Struct:
    type: str
    members: tuple[tuple[str, "_Node"], ...]


_Node = Union[_Leaf, _Array, _Struct]


def type_of(p: Parameter) -> _Node:
    members = getattr(p, "_members", None)
    node = _node(p.type, members)
    return _Array(node, p.array_size) if p.array_size else node


def _node(t: str, members: tuple[Member, ...] | None) -> _Node:
    if members is not None:
        return _Struct(t, tuple((m.name, _Array(_node(m.type, m.members), m.array_size)
                                 if m.array_size else _node(m.type, m.members))
                                for m in members))
    low = t.strip().lower()
    if low == "matrix":
        return _Leaf(t, 4, 4)
    if low == "vector":
        return _Leaf(t, 1, 4)
    m = _SCALAR.match(low)
    if m is None:
        return _Leaf(t, 1, 1, known=False)
    if m.group(2):
        return _Leaf(t, int(m.group(1)), int(m.group(2)))
    return _Leaf(t, 1, int(m.group(1) or 1))


def _size(node: _Node) -> int:
    if isinstance(node, _Leaf):
        return node.rows * node.cols
    if isinstance(node, _Array):
        return node.n * _size(node.element)
    return sum(_size(m) for _, m in node.members)


def _describe(node: _Node) -> str:
    if isinstance(node, _Leaf):
        return node.type
    if isinstance(node, _Array):
        return f"{_describe(node.element)}[{node.n}]"
    return node.type


def _expects(node: _Node) -> str:
    n = _size(node)
    if isinstance(node, _Leaf):
        if node.rows > 1:
            return (f"{n} numbers or {node.rows} rows of {node.cols}"
                    + (" (or a 4x4)" if (node.rows, node.cols) != (4, 4) else "")
                    + " (or 1 for all)")
        c = node.cols
        return "1 number" if c == 1 else f"{c} numbers (or 1 for all)"
    if isinstance(node, _Array):
        e = node.element
        if isinstance(e, _Leaf) and e.rows * e.cols == 1:
            return f"{n} numbers (or the first K, in a list)"
        return (f"{n} numbers or {node.n} values of {_describe(e)} (or the first K: "
                f"K*{_size(e)} numbers or K values)")
    names = ", ".join(f"{k} ({_describe(m)})" for k, m in node.members)
    return f"a dict of {names}, or {n} numbers in member order"


def _walk(node: _Node, path: str) -> tuple[int, _Node] | None:
    """(offset, type) of the part ``path`` names (``[2].color``), None if it names none."""
    offset = 0
    for index, member in re.findall(r"\[\s*(\d+)\s*\]|\.(\w+)", path):
        if index:
            if not isinstance(node, _Array) or int(index) >= node.n:
                return None
            offset += int(index) * _size(node.element)
            node = node.element
        else:
            if not isinstance(node, _Struct):
                return None
            for name, m in node.members:
                if name == member:
                    node = m
                    break
                offset += _size(m)
            else:
                return None
    if re.sub(r"\[\s*\d+\s*\]|\.\w+", "", path):
        return None
    return offset, node


# ---- checking -----------------------------------------------------------------------------

def _refuse(name: str, node: _Node, value: Any) -> Exception:
    got = repr(value)
    if len(got) > 60:
        got = got[:57] + "..."
    count = _count(value)
    if count is not None and not np.isscalar(value):
        got = f"{count} number{'s' if count != 1 else ''} ({got})"
    return error("E0614", f"parameter '{name}' ({_describe(node)}): expected {_expects(node)}, "
                          f"got {got}")


def _count(value: Any) -> int | None:
    try:
        a = np.asarray(value, np.float64)
    except (TypeError, ValueError):
        return None
    return int(a.size) if a.dtype != object else None


def _numbers(value: Any) -> np.ndarray | None:
    """The value as an array of numbers (any nesting that numpy can make rectangular)."""
    if value is None or isinstance(value, (dict, str)):
        return None
    try:
        a = np.asarray(value, np.float64)
    except (TypeError, ValueError):
        return None
    return a


def _flat(value: Any, node: _Node, name: str, keep: list[float] | None = None) -> list[float]:
    """The value's numbers for ``node``, in member order; E0614 where it does not fit.
    ``keep``: the node's numbers now (None: zeros), for the elements past the first K of an
    array given K."""
    if isinstance(node, _Leaf):
        a = _numbers(value)
        if a is None:
            raise _refuse(name, node, value)
        if not node.known:
            return [float(x) for x in a.reshape(-1)]
        r, c = node.rows, node.cols
        if r > 1:
            if a.size == 1:
                return [float(a.reshape(-1)[0])] * (r * c)
            if a.ndim == 2 and a.shape in ((r, c), (4, 4)):
                return [float(x) for x in a[:r, :c].reshape(-1)]
            if a.ndim == 1 and a.size == 16:   # a 4x4 row by row (16 != R*C but for a 4x4)
                return [float(x) for x in a.reshape(4, 4)[:r, :c].reshape(-1)]
            if a.size == r * c and a.ndim <= 2 and (a.ndim < 2 or a.shape == (r, c)):
                return [float(x) for x in a.reshape(-1)]
            raise _refuse(name, node, value)
        flat = a.reshape(-1)
        ok = {1, c} | ({3} if c == 4 else set()) | ({4} if c == 3 else set())
        if flat.size not in ok:
            raise _refuse(name, node, value)
        if flat.size == 1:
            return [float(flat[0])] * c
        out = [float(x) for x in flat[:c]] + [0.0] * max(0, c - flat.size)
        if c == 4 and flat.size == 3:
            out[3] = 1.0
        return out
    if isinstance(node, _Struct) and isinstance(value, dict):
        names = [k for k, _ in node.members]
        extra = [k for k in value if k not in names]
        missing = [k for k in names if k not in value]
        if extra or missing:
            why = (f"no member {', '.join(map(repr, extra))}" if extra else
                   f"no value for {', '.join(map(repr, missing))} (set one member as "
                   f"'{name}.{missing[0]}')")
            raise error("E0614", f"parameter '{name}' ({_describe(node)}): expected "
                                 f"{_expects(node)}; {why}")
        members: list[float] = []
        at = 0
        for k, m in node.members:
            n = _size(m)
            members += _flat(value[k], m, f"{name}.{k}", keep[at:at + n] if keep else None)
            at += n
        return members
    a = _numbers(value)
    nums = a if a is not None and a.dtype != object else None
    total = _size(node)
    if not isinstance(node, _Array):
        if nums is not None and nums.size == total:
            return [float(x) for x in nums.reshape(-1)]
        raise _refuse(name, node, value)
    # An array takes its first K elements (D3DX's SetFloatArray/SetMatrixArray Count below
    # the length: skinning uploads the bones in use), the rest kept: K elements each as its
    # element takes it (tried first: three 4x4s for a float4x3[4] are 3 elements, not 48
    # numbers), or K*per numbers flat.
    per = _size(node.element)
    rest = (list(keep) if keep is not None and len(keep) == total else [0.0] * total)
    flat_fits = nums is not None and (nums.size == total or (
        nums.ndim >= 1 and 0 < nums.size < total and nums.size % per == 0))
    if isinstance(value, (list, tuple, np.ndarray)) and 0 < len(value) <= node.n \
            and not (nums is not None and nums.ndim <= 1):
        try:
            elements: list[float] = []
            for i, e in enumerate(value):
                elements += _flat(e, node.element, f"{name}[{i}]",
                                  rest[i * per:(i + 1) * per])
            return elements + rest[len(elements):]
        except FxcError:
            if not flat_fits:
                raise
    if flat_fits and nums is not None:
        return [float(x) for x in nums.reshape(-1)] + rest[nums.size:]
    raise _refuse(name, node, value)


def _current(value: Any, node: _Node) -> list[float]:
    n = _size(node)
    try:
        flat = [float(x) for x in np.asarray(value, np.float64).reshape(-1)] \
            if value is not None else []
    except (TypeError, ValueError):
        flat = []
    return flat if len(flat) == n else [0.0] * n


def _parse(value: str, name: str, type_: str) -> Any:
    parts = [x for x in value.replace(",", " ").split() if x]
    low = [x.lower() for x in parts]
    if low in (["true"], ["false"]):
        return low == ["true"]
    try:
        nums = [float(x) for x in parts]
    except ValueError:
        raise error("E0614", f"parameter '{name}' ({type_}): cannot parse {value!r}") from None
    return nums[0] if len(nums) == 1 else nums
