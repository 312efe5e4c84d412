"""Error against the iteration count of a shader's loops: float32 against float64, per iteration.

Input:  an effect (path), optionally a technique and pass (default: all), uniform overrides
        (``NumSteps=64``: a loop with a uniform trip count runs that many times) and a lane count.
Output: ``IterationReport``: one ``LoopSeries`` per loop statement an entry runs (ray marches,
        accumulations, ``for`` with a uniform trip count), with its loop-carried float
        variables (assigned in the body, declared before the loop) and, for each variable and
        each iteration k (1-based), ``Point(k, lanes, max_bits, max_abs)``: over the lanes
        that ran iteration k in both precisions, the most float32 significand bits lost
        (``fxc.analysis.precision.bits_lost``) and the largest absolute error of the variable's
        value after iteration k against the float64 run on the same float32-exact inputs.
Invariants: both runs start from the same float32-exact inputs; a lane is compared only at the
        iterations both precisions ran; a lane's first run of a loop is the one recorded.

Lanes: ``lanes`` ordinary inputs as ``fxc stability`` makes them (varyings uniform in [-1, 1],
COLORn in [0, 1], uniforms at their initial values, random textures), rounded to float32 so
both runs start from the same numbers. A lane whose loop exits at another iteration in float32
than in float64 (a ray march whose test flips) is compared only at the iterations both ran.
Each lane's first run of a loop is recorded (a helper called twice is recorded once).

This is the per-iteration view of ``fxc stability``'s loss attribution: a series that grows
with k is error that accumulates (a running sum, a ray's depth), a flat one is a stable
recurrence (a compensated sum, a contraction).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis.inputs import each_entry, load, ordinary_run, uniform_values
from fxc.analysis.interp import Interpreter, InterpError
from fxc.analysis.precision import bits_lost
from fxc.analysis.report import Site, located_json
from fxc.front import ast
from fxc.ir.stage import StageIR
from fxc.sema.check import CheckedModule, VarSym
from fxc.sema.types import Numeric


@dataclass(slots=True)
class Point:
    k: int                 # iteration (1 = after the first pass through the body)
    lanes: int             # lanes compared (ran iteration k in both precisions, finite)
    max_bits: float        # most bits of float32's 24 lost
    max_abs: float         # largest |float32 - float64|


@dataclass(slots=True)
class LoopSeries(Site):
    text: str                                  # the loop header, as written
    iterations: int                            # most iterations any lane ran (float64)
    series: dict[str, list[Point]] = field(default_factory=dict)   # variable -> by k
    # variable -> the worst lane at the last iteration: its inputs, float32 and float64 values
    worst: dict[str, dict[str, Any]] = field(default_factory=dict)

    def growth(self, var: str) -> float:
        """max_bits at the last iteration minus at the first (bits the loop accumulates)."""
        s = self.series[var]
        return s[-1].max_bits - s[0].max_bits if s else 0.0


@dataclass(slots=True)
class IterationReport:
    path: str
    loops: list[LoopSeries] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return located_json(self, "loops")


def carried(cm: CheckedModule, loop: ast.For | ast.While | ast.DoWhile) -> list[VarSym]:
    """Float variables the loop body (and step) assigns that are declared outside it."""
    declared: set[int] = set()
    assigned: list[VarSym] = []

    def visit(node: Any) -> None:
        if isinstance(node, ast.DeclStmt):
            for v in node.vars:
                sym = cm.var_syms.get(id(v))
                if sym is not None:
                    declared.add(id(sym))
        target = None
        if isinstance(node, ast.Assign):
            target = node.target
        elif isinstance(node, (ast.Unary, ast.Postfix)) and node.op in ("++", "--"):
            target = node.operand
        while isinstance(target, (ast.Member, ast.Index)):
            target = target.object
        if isinstance(target, ast.Ident):
            sym = cm.refs.get(id(target))
            if isinstance(sym, VarSym) and sym not in assigned:
                assigned.append(sym)
        if hasattr(node, "__dataclass_fields__"):
            for name in node.__dataclass_fields__:
                v = getattr(node, name)
                for x in (v if isinstance(v, (tuple, list)) else (v,)):
                    if hasattr(x, "__dataclass_fields__"):
                        visit(x)
    visit(loop.body)
    if isinstance(loop, ast.For) and loop.step is not None:
        visit(loop.step)
    return [s for s in assigned if id(s) not in declared and isinstance(s.type, Numeric)
            and s.type.is_float]


class _Recorder:
    """The interpreter's ``loop_hook``: each carried variable's value after iteration k, per
    lane at the lane's first run of the loop."""

    def __init__(self, interp: Interpreter) -> None:
        self.interp = interp
        self.loops: dict[int, ast.Stmt] = {}
        self.vars: dict[int, list[VarSym]] = {}
        # (loop key, k) -> variable name -> (have (N,), value (N, c))
        self.values: dict[tuple[int, int], dict[str, tuple[np.ndarray, np.ndarray]]] = {}
        self.done: dict[int, np.ndarray] = {}     # loop key -> lanes whose first run ended

    def __call__(self, loop: Any, k: int, ran: np.ndarray, finished: bool) -> None:
        it = self.interp
        key = loop.span.start
        if key not in self.vars:
            self.loops[key] = loop
            self.vars[key] = carried(it.cm, loop)
        done = self.done.setdefault(key, np.zeros(it.n, bool))
        if finished:
            done |= ran
            return
        lanes = ran & ~done
        if not lanes.any():
            return
        slot = self.values.setdefault((key, k), {})
        for sym in self.vars[key]:
            env = it._lookup_env(sym)
            if sym not in env:
                continue
            v = np.asarray(env[sym], dtype=np.float64).reshape(it.n, -1)
            have, val = slot.get(sym.name, (np.zeros(it.n, bool), np.zeros(v.shape)))
            if val.shape != v.shape:
                continue
            val = np.where(lanes[:, None], v, val)
            slot[sym.name] = (have | lanes, val)


def iterations(source: str | os.PathLike, technique: str | None = None,
               pass_name: str | None = None, *, uniforms: dict[str, list[float]] | None = None,
               lanes: int = 256, seed: int = 1, defines: dict[str, str] | None = None,
               include_dirs: tuple[str, ...] = ()) -> IterationReport:
    """The per-iteration float32 error of every loop the selected passes run (module doc)."""
    effect = load(os.fspath(source), defines, include_dirs)
    rep = IterationReport(effect._compilation.path)
    values = uniform_values(effect)
    values.update(uniforms or {})
    for tech, pass_, stage, ir in each_entry(effect, technique, pass_name, once=True,
                                             problems=rep.skipped):
        try:
            rep.loops += _entry(effect, tech, pass_, stage, ir, values, lanes, seed)
        except (InterpError, ValueError, TypeError, IndexError, KeyError) as e:
            rep.skipped.append(f"{tech}/{pass_} {stage} {ir.entry.name}: "
                               f"{type(e).__name__}: {e}")
    rep.loops.sort(key=lambda x: (x.file, x.line, x.col))
    return rep


def _entry(effect: Any, tech: str, pass_name: str, stage: str, ir: StageIR,
           values: dict[str, Any], n: int, seed: int) -> list[LoopSeries]:
    f = ir.entry
    cm: CheckedModule = ir.cm
    run = ordinary_run(effect, ir, values, n, seed)
    recs: list[_Recorder] = []
    for prec in ("float32", "float64"):
        it = run.interpreter(prec)
        rec = _Recorder(it)
        it.loop_hook = rec
        run.run(it)
        recs.append(rec)
    r32, r64 = recs
    sm = cm.module.source_map
    out: list[LoopSeries] = []
    for key, loop in r64.loops.items():
        o = sm.origin(loop.span.start)
        head = sm.text[loop.span.start:loop.span.end].split("{")[0].split("\n")[0]
        ks = sorted(k for (lk, k) in r64.values if lk == key)
        ls = LoopSeries(tech, pass_name, stage, f.name, o.file, o.line, o.col,
                        " ".join(head.split()), max(ks, default=0))
        for sym in r64.vars[key]:
            pts: list[Point] = []
            for k in ks:
                a = r32.values.get((key, k), {}).get(sym.name)
                b = r64.values.get((key, k), {}).get(sym.name)
                if a is None or b is None:
                    continue
                both = a[0] & b[0]
                v32, v64 = a[1][both], b[1][both]
                fin = np.isfinite(v32).all(axis=1) & np.isfinite(v64).all(axis=1)
                v32, v64 = v32[fin], v64[fin]
                if not len(v32):
                    continue
                bl = bits_lost(v32, v64)
                pts.append(Point(k, len(v32), round(float(bl.max()), 2),
                                 float(np.abs(v32 - v64).max())))
                lane = int(np.flatnonzero(both)[np.flatnonzero(fin)[int(np.argmax(bl))]])
                ls.worst[sym.name] = {
                    "k": k, "inputs": {s: [float(x) for x in v[lane]]
                                       for s, v in run.inputs.items()},
                    "float32": [float(x) for x in a[1][lane]],
                    "float64": [float(x) for x in b[1][lane]]}
            ls.series[sym.name] = pts
        out.append(ls)
    return out
