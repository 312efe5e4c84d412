"""The interpreter's values: what a value of each HLSL type is over N lanes, and how values are
built, converted and merged under a lane mask.

Input:  HLSL types (``fxc.sema.types``) and numpy arrays of N lanes.
Output: values of the model below; ``Lanes`` is the base of ``fxc.analysis.interp.Interpreter``
        and holds the lane count, the working dtypes and the current lane mask.

Value model (every value holds all N lanes):
- scalars and vectors are arrays (N, components) (a scalar is (N, 1)); matrices (N, rows, cols),
  HLSL row by row (``M[i]`` is row i, ``mul(v, M)`` a row vector times M, translation in row 3);
- float types use the working dtype (float64 reference, or float32 to emulate GPU rounding);
  half types fp16 when the interpreter runs with ``half=True``;
  int/uint lanes are held as int64 but every operator and conversion computes them in 32 bits
  by ``fxc.sema.rules`` (the constant folder's rules: wrap-around, shifts by the low 5 bits,
  truncating division, saturating float -> int), bool is numpy bool;
- structs are ``StructValue`` (a dict of field values), arrays Python lists of element values,
  samplers/textures ``ObjectRef`` naming the global they are.
Invariant: values are never mutated in place: a store builds the new value and merges it with a
lane mask (``select``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fxc.analysis.interp_intrinsics import InterpError
from fxc.sema import rules as R
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructType, Type


class StructValue(dict):
    """A struct value: field name -> value (copied, never mutated after construction)."""


@dataclass(frozen=True, slots=True)
class ObjectRef:
    """A sampler, texture or sampler-state value: the global it names."""
    name: str
    type: ObjectType


@dataclass(slots=True)
class Frame:
    """A function activation: its variables, return value and the lanes that returned."""
    func: FuncSym
    env: dict[VarSym, Any]
    ret: Any
    returned: np.ndarray


class Lanes:
    """Value construction, conversion and lane-mask merging over ``n`` lanes."""
    cm: CheckedModule
    n: int
    f: Any                    # the float dtype (np.float64 or np.float32)
    h: Any                    # the dtype of half types (np.float16 with half=True, else f)
    mask: np.ndarray          # (N,) lanes executing the current statement

    # --- constants and value construction ----------------------------------------------
    def dtype(self, base: str) -> Any:
        if base == "half":
            return self.h
        if base in ("int", "uint"):
            return np.int64
        if base == "bool":
            return np.bool_
        return self.f

    def zero(self, t: Type) -> Any:
        if isinstance(t, Numeric):
            shape = (self.n, t.rows, t.cols) if t.is_matrix else (self.n, t.size)
            return np.zeros(shape, self.dtype(t.base))
        if isinstance(t, StructType):
            return StructValue({f.name: self.zero(f.type) for f in t.fields})
        if isinstance(t, ArrayType):
            return [self.zero(t.elem) for _ in range(max(t.size, 0))]
        if isinstance(t, ObjectType):
            return ObjectRef("", t)
        return None

    def constant(self, v: Any, t: Type) -> Any:
        """A value of type ``t`` from a Python/numpy value: a flat list (row by row, as
        ``Parameter.initial``), a ``check.Const``, or a per-lane array: a 2-D numpy array of
        shape exactly (N, flat_size) gives every lane its own value (stability sweeps use it);
        any other shape is one value for all lanes (a single number splats)."""
        if isinstance(t, ObjectType):
            return ObjectRef(str(v), t)
        if hasattr(v, "values") and hasattr(v, "type"):      # check.Const
            v = list(v.values)
        size = T.flat_size(t)
        a = np.asarray(v, dtype=np.float64) if not isinstance(v, np.ndarray) else v
        if a.ndim == 2 and a.shape[0] == self.n and a.shape[1] == size:
            flat = a.astype(np.float64)
        else:
            a = a.astype(np.float64).ravel()
            if a.size == 1 and size > 1:
                a = np.repeat(a, size)
            if a.size < size:
                a = np.concatenate([a, np.zeros(size - a.size)])
            flat = np.broadcast_to(a[:size], (self.n, size))
        return self.unflatten(np.array(flat), t)

    def flatten(self, v: Any, t: Type) -> np.ndarray:
        """(N, flat_size) float array of a value (row by row, fields in order)."""
        if isinstance(t, Numeric):
            return np.asarray(v).reshape(self.n, -1).astype(self.f)
        if isinstance(t, StructType):
            parts = [self.flatten(v[f.name], f.type) for f in t.fields]
            return np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
        if isinstance(t, ArrayType):
            parts = [self.flatten(x, t.elem) for x in v]
            return np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
        raise InterpError(f"cannot flatten a value of type '{t}'")

    def unflatten(self, a: np.ndarray, t: Type) -> Any:
        if isinstance(t, Numeric):
            x = self._cast_base(a[:, :t.size], t.base)
            return x.reshape(self.n, t.rows, t.cols) if t.is_matrix else x
        if isinstance(t, StructType):
            out = StructValue()
            o = 0
            for f in t.fields:
                k = T.flat_size(f.type)
                out[f.name] = self.unflatten(a[:, o:o + k], f.type)
                o += k
            return out
        if isinstance(t, ArrayType):
            k = T.flat_size(t.elem)
            return [self.unflatten(a[:, i * k:(i + 1) * k], t.elem) for i in range(t.size)]
        if isinstance(t, ObjectType):
            return ObjectRef("", t)
        raise InterpError(f"cannot build a value of type '{t}'")

    def _put(self, value: Any, path: tuple[Any, ...], leaf: Any) -> Any:
        """``value`` with the part at ``path`` (field names, row / element indices) replaced."""
        if not path:
            return leaf
        k, rest = path[0], path[1:]
        if isinstance(value, StructValue):
            out = StructValue(value)
            out[k] = self._put(value[k], rest, leaf)
            return out
        if isinstance(value, list):
            out_l = list(value)
            out_l[k] = self._put(value[k], rest, leaf)
            return out_l
        arr = np.array(value)
        if arr.ndim == 3 and arr.shape[1] == 1:     # a 1xN matrix: column k (semantics.py)
            arr[:, 0, k] = np.asarray(leaf).reshape(self.n)
        else:                                        # a matrix: row k
            arr[:, k] = np.asarray(leaf).reshape(self.n, -1)
        return arr

    # --- conversions --------------------------------------------------------------------
    def _cast_base(self, a: np.ndarray, base: str) -> np.ndarray:
        """A conversion by ``fxc.sema.rules.convert`` (ints held as int64 lanes, floats at the
        interpreter's precision)."""
        r = R.convert(a, base, self.h if base == "half" else self.f)
        return r.astype(np.int64) if base in R.INT_BASES else r

    def convert(self, v: Any, src: Type, dst: Type) -> Any:
        """HLSL implicit/explicit conversion of ``v`` from ``src`` to ``dst`` (splat a scalar,
        truncate vectors/matrices, float -> int truncates, -> bool is != 0)."""
        if not isinstance(dst, Numeric) or not isinstance(src, Numeric):
            if isinstance(dst, (StructType, ArrayType)) and isinstance(src, Numeric):
                flat = self.flatten(v, src)
                if flat.shape[1] == 1:       # (MyStruct)0: every component
                    flat = np.repeat(flat, T.flat_size(dst), axis=1)
                return self.unflatten(flat, dst)
            if isinstance(dst, (StructType, ArrayType, Numeric)) and src != dst and \
                    isinstance(src, (StructType, ArrayType)):
                return self.unflatten(self.flatten(v, src), dst)
            return v
        a = np.asarray(v)
        n = self.n
        if dst.is_matrix:
            if src.is_matrix:
                a = a[:, :dst.rows, :dst.cols]
            elif src.size == 1:
                a = np.broadcast_to(a.reshape(n, 1, 1), (n, dst.rows, dst.cols))
            else:
                a = a.reshape(n, -1)[:, :dst.size].reshape(n, dst.rows, dst.cols)
        else:
            if src.is_matrix:
                if src.size == 1 or dst.size == 1:
                    a = a.reshape(n, -1)[:, :1]
                    if dst.size > 1:
                        a = np.repeat(a, dst.size, axis=1)
                else:
                    a = a.reshape(n, -1)[:, :dst.size]
            elif src.size == 1 and dst.size > 1:
                a = np.repeat(a.reshape(n, 1), dst.size, axis=1)
            else:
                a = a.reshape(n, -1)[:, :dst.size]
        return self._cast_base(np.array(a), dst.base)

    # --- masks ----------------------------------------------------------------------------
    def select(self, mask: np.ndarray | None, new: Any, old: Any) -> Any:
        if mask is None:
            return new
        if isinstance(old, StructValue):
            return StructValue({k: self.select(mask, new[k], old[k]) for k in old})
        if isinstance(old, list):
            return [self.select(mask, a, b) for a, b in zip(new, old)]
        if isinstance(old, ObjectRef) or old is None:
            return new
        old = np.asarray(old)
        m = mask.reshape((self.n,) + (1,) * (old.ndim - 1))
        return np.where(m, np.asarray(new, dtype=old.dtype), old)

    def _where(self, mask: np.ndarray | None, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a if mask is None else np.where(mask, a, b)

