"""Frame plans: one interpreted run of a technique recorded as the GL work it did, replayed on
later frames instead of interpreting the SAS script again.

Input:  an ``Execution`` run (execution.py) with a ``Recorder`` attached to it and to the
        runtime's ``GLState``; on later frames, an ``Execution`` of the same key.
Output: a ``FramePlan``: the resolved sequence of state requests (framebuffer, viewport, texture
        units, sampler objects, enables, masks...), clears, uniform uploads, external content
        and draws, each with its GL objects looked up; ``replay(ex)`` issues exactly that.

Invariants:
- A plan is kept per key (``Execution.plan_key``: technique, output size, destination and input
  objects, the meshes' content slots (``Runtime.mesh_slot``: the arrays' identity and
  ``Mesh.version``, not the Mesh object), the targets' generation, the host texture bindings),
  at most ``MAX_PLANS`` (16) per effect, the least recently used dropped first (a host
  alternating two viewports keeps both plans; a target set put aside for another size keeps
  its generation, targets.py), and is valid while the
  values the script read (LoopByCount counts, ClearSet* values) are unchanged; otherwise the
  frame is interpreted and recorded again. Parameters only uniforms read never invalidate a
  plan: uniform uploads are evaluated at replay (``Execution.upload``), skipped as a whole
  when nothing they depend on changed.
- State requests go through ``GLState`` on replay as on the recorded frame: the recorder
  compiles each one as it is made (``GLState.compile``) and each run of them between other ops
  is one op (``GLState.replay``; set only where the current value differs, the host's values
  saved for the restore). The recorder drops only the requests that the frame's own earlier
  requests make no-ops whatever the host's state (the same key asked for the same value with
  nothing in between that could change it).
- Work the GL state tracker cannot see (moderngl binding a program for a uniform write or a draw,
  a host scene callback, mipmap builds) runs inside ops that do it again on replay
  (``Recorder.opaque``); what it changes is unknown to the recorder afterwards, so the next
  request for it is kept. Allocations (first frame only) are never replayed: the state
  requests of their work (a new target's clear to zeros) are made inside
  ``Recorder.unplanned``, left out of the plan and unknown to the recorder afterwards.
- Counters a replay adds are the recorded frame's: draws, clears, masked clears; its stats
  (passes, draws, clears) too. ``script_commands`` stays 0 on a replayed frame.
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterator

import numpy as np

from fxc.runtime.glstate import UNKNOWN

if TYPE_CHECKING:
    from fxc.runtime.execution import Execution
    from fxc.runtime.glstate import GLState, Request

Op = tuple[Callable[..., object], tuple[Any, ...]]    # fn(ex, *args); what it returns is unused
MAX_PLANS = 16              # plans kept per effect, least recently used dropped first


def same_value(a: Any, b: Any) -> bool:
    """Two parameter values are the same for a plan (numbers, tuples, lists, arrays)."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return isinstance(a, np.ndarray) and isinstance(b, np.ndarray) and a.shape == b.shape \
            and bool(np.array_equal(a, b))
    try:
        return type(a) is type(b) and bool(a == b)
    except Exception:  # noqa: BLE001 - incomparable values are different
        return False


class Values(dict):
    """A LoadedEffect's host-set parameter values: a dict whose ``version`` changes with every
    change made through it, so that an upload can tell "nothing changed" without comparing.
    A host may change a list it set in place, so ``state()`` adds a copy of each list of
    numbers; a dict, a nested list or a writable array cannot be summed up that way (None:
    uploads evaluate everything). numpy arrays set through ``set`` are stored read-only
    (values.coerce)."""

    def __init__(self) -> None:
        super().__init__()
        self.version = 0
        self._checked = -1
        self._immutable = True
        self._lists: list[tuple[str, list]] = []

    def __setitem__(self, key: str, value: Any) -> None:
        super().__setitem__(key, value)
        self.version += 1

    def __delitem__(self, key: str) -> None:
        super().__delitem__(key)
        self.version += 1

    def clear(self) -> None:
        super().clear()
        self.version += 1

    def pop(self, *args: Any) -> Any:
        self.version += 1
        return super().pop(*args)

    def popitem(self) -> tuple[Any, Any]:
        self.version += 1
        return super().popitem()

    def setdefault(self, key: str, default: Any = None) -> Any:
        self.version += 1
        return super().setdefault(key, default)

    def update(self, *args: Any, **kw: Any) -> None:
        super().update(*args, **kw)
        self.version += 1

    def __ior__(self, other: Any) -> "Values":  # type: ignore[override,misc]
        self.update(other)
        return self

    def state(self) -> tuple | None:
        """What the uniform values taken from here depend on: (version, copies of the lists),
        or None when some value could change unseen (see the class docstring)."""
        if self._checked != self.version:
            self._lists = []
            self._immutable = True
            for k, v in self.items():
                if isinstance(v, list) and all(isinstance(x, (int, float)) for x in v):
                    self._lists.append((k, v))
                elif isinstance(v, (list, dict)) or (isinstance(v, np.ndarray)
                                                     and v.flags.writeable):
                    self._immutable = False
            self._checked = self.version
        if not self._immutable:
            return None
        if not self._lists:
            return (self.version,)
        return (self.version, *(tuple(v) for _, v in self._lists))


@dataclass(slots=True)
class FramePlan:
    ops: list[Op]
    reads: list[tuple[str, Any]]            # parameters the script read, and their values
    draws: int = 0
    clears: int = 0
    masked_clears: int = 0
    passes: int = 0
    replays: int = 0
    # The objects the plan's key names by id (destination, input, meshes): held, so that no
    # other object can take one of their ids while the plan exists.
    keep: tuple = ()

    def valid(self, ex: "Execution") -> bool:
        for name, value in self.reads:
            if not same_value(ex.read_param(name), value):
                return False
        return True

    def replay(self, ex: "Execution") -> None:
        for fn, args in self.ops:
            fn(ex, *args)
        c = ex.rt.counters
        c.draws += self.draws
        c.clears += self.clears
        c.masked_clears += self.masked_clears
        s = ex.stats
        s.passes += self.passes
        s.draws += self.draws
        s.clears += self.clears
        self.replays += 1


@dataclass(slots=True)
class Recorder:
    """Collects a FramePlan while a frame is interpreted (GLState.recorder, Execution.recorder)."""
    state: "GLState"                   # compiles the requests (GLState.compile)
    ops: list[Op] = field(default_factory=list)
    # The state requests made since the last other op, compiled: one op when another comes.
    run: list["Request"] = field(default_factory=list)
    reads: list[tuple[str, Any]] = field(default_factory=list)
    written: set[str] = field(default_factory=set)
    # key -> the value the frame last asked for (UNKNOWN / absent: could be anything)
    known: dict[Any, Any] = field(default_factory=dict)
    opaque_depth: int = 0
    unplanned_depth: int = 0
    draws: int = 0
    clears: int = 0
    masked_clears: int = 0
    passes: int = 0

    # --- from GLState ----------------------------------------------------------------------
    def request(self, key: Any, value: Any) -> None:
        """A state request (GLState.set); texture and sampler requests may switch the active
        unit on the way (GLState._set_raw / _query), so that is unknown afterwards."""
        if self.unplanned_depth:
            self.known[key] = UNKNOWN       # set now, never on replay
        else:
            if self.opaque_depth == 0 and self.known.get(key, UNKNOWN) != value:
                self.run.append(self.state.compile(key, value))
            self.known[key] = value
        if isinstance(key, tuple) and key[0] in ("tex", "smp"):
            self.known["active_texture"] = UNKNOWN

    def forget(self, key: Any) -> None:
        self.known[key] = UNKNOWN

    def forget_all(self) -> None:
        self.known.clear()

    # --- from Execution --------------------------------------------------------------------
    def op(self, fn: Callable[..., object], *args: Any) -> None:
        self._end_run()
        self.ops.append((fn, args))

    def _end_run(self) -> None:
        if self.run:
            self.ops.append((_requests, (tuple(self.run),)))
            self.run = []

    @contextlib.contextmanager
    def opaque(self) -> Iterator[None]:
        """Work replayed as one op: its state requests are tracked, not recorded."""
        self.opaque_depth += 1
        try:
            yield
        finally:
            self.opaque_depth -= 1

    @contextlib.contextmanager
    def unplanned(self) -> Iterator[None]:
        """Work of this frame only, never replayed (an allocation's): its state requests are
        neither recorded nor known afterwards, so the next request of each is recorded."""
        self.unplanned_depth += 1
        try:
            yield
        finally:
            self.unplanned_depth -= 1

    def read(self, name: str, value: Any) -> None:
        if name not in self.written:
            self.reads.append((name, value))

    def finish(self) -> FramePlan:
        self._end_run()
        return FramePlan(self.ops, self.reads, self.draws, self.clears, self.masked_clears,
                         self.passes)


def _requests(ex: "Execution", requests: tuple) -> None:
    """A run of compiled state requests (GLState.replay)."""
    ex.rt.state.replay(requests)


def call(ex: "Execution", fn: Callable[..., None], *args: Any) -> None:
    """An op that is a plain call (a GL clear)."""
    fn(*args)


__all__ = ["FramePlan", "Recorder", "Values", "same_value", "call", "MAX_PLANS"]
