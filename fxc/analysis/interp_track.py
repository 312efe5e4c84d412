"""Where the interpreter's lanes first become NaN or Inf, and the per-expression record.

Input:  each float result the interpreter computes, with its operands and the lane mask.
Output: ``BadValue`` events (the source location where a lane FIRST became NaN or Inf from
        finite operands) and, when ``record`` is a dict, ``Recorded`` values per expression
        (the float32/float64 comparison of ``fxc.analysis.precision``).
Invariant: an event is raised only where every operand was finite on the lane: a NaN that is
passed along is reported once, where it was made.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from fxc.analysis.interp_values import Frame, Lanes, StructValue
from fxc.front import ast
from fxc.source import SourceMap


@dataclass(slots=True)
class BadValue:
    """A source location where lanes first became NaN or Inf from finite operands."""
    file: str
    line: int
    col: int
    text: str                 # the expression as written (expanded text, whitespace collapsed)
    kind: str                 # 'NaN' or 'Inf' (the first kind seen)
    function: str
    mask: np.ndarray = field(repr=False)    # (N,) lanes where this site produced a bad value
    first: np.ndarray = field(repr=False)   # (N,) lanes where it was the lane's first bad value

    @property
    def lanes(self) -> int:
        return int(self.mask.sum())

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(slots=True)
class Recorded:
    """The float value of one source expression, per lane at the lane's first evaluation
    (``Tracking.record``: the float32/float64 comparison of ``fxc.analysis.precision``)."""
    expr: Any
    have: np.ndarray = field(repr=False)    # (N,) lanes that evaluated it
    value: np.ndarray = field(repr=False)   # (N, components) float64


class Tracking(Lanes):
    """NaN/Inf provenance (``_track``) and value recording (``_record``) over ``Lanes``."""
    track: bool                              # False: no events (a sub-expression or a pass)
    sm: SourceMap
    events: dict[int, BadValue]              # source offset -> its event
    first_bad: np.ndarray                    # (N,) lanes that already had a bad value
    frames: list[Frame]
    # id(expr) -> its values, when set to a dict (off by default: it copies every value).
    record: dict[int, Recorded] | None

    def _finite_lanes(self, v: Any) -> np.ndarray:
        if isinstance(v, np.ndarray) and v.dtype.kind == "f":
            return np.asarray(np.isfinite(v.reshape(self.n, -1)).all(axis=1))
        if isinstance(v, StructValue):
            out = np.ones(self.n, bool)
            for x in v.values():
                out &= self._finite_lanes(x)
            return out
        if isinstance(v, list):
            out = np.ones(self.n, bool)
            for x in v:
                out &= self._finite_lanes(x)
            return out
        return np.ones(self.n, bool)

    def _track(self, e: Any, result: Any, operands: Sequence[Any]) -> None:
        if not self.track or not isinstance(result, np.ndarray) or result.dtype.kind != "f":
            return
        fin = self._finite_lanes(result)
        bad = ~fin & self.mask
        if not bad.any():
            return
        for o in operands:
            bad &= self._finite_lanes(o)
            if not bad.any():
                return
        key = e.span.start
        ev = self.events.get(key)
        if ev is None:
            r = result.reshape(self.n, -1)
            kind = "NaN" if np.isnan(r[bad]).any() else "Inf"
            o = self.sm.origin(e.span.start)
            text = " ".join(self.sm.text[e.span.start:e.span.end].split())
            fn = self.frames[-1].func.name if self.frames else ""
            ev = BadValue(o.file, o.line, o.col, text, kind, fn, np.zeros(self.n, bool),
                          np.zeros(self.n, bool))
            self.events[key] = ev
        ev.mask |= bad
        first = bad & ~self.first_bad
        ev.first |= first
        self.first_bad |= bad

    def _record(self, e: ast.Expr, v: Any) -> None:
        if not isinstance(v, np.ndarray) or v.dtype.kind != "f" or v.shape[:1] != (self.n,):
            return
        flat = v.reshape(self.n, -1)
        r = self.record.get(id(e)) if self.record is not None else None
        if r is None:
            r = Recorded(e, np.zeros(self.n, bool), np.zeros(flat.shape, np.float64))
            assert self.record is not None
            self.record[id(e)] = r
        if r.value.shape != flat.shape:
            return
        new = self.mask & ~r.have
        r.value[new] = flat[new]
        r.have |= new

