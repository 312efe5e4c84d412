"""The CPU work of a replayed frame (issue 13: as fast as hand-written moderngl), counted.

A replayed frame (fxc/runtime/plan.py) should cost the host little more than the GL calls it
makes. Counted here, never timed:
- **Python function calls** per replayed frame (``sys.setprofile`` "call" events: Python
  frames, comprehensions included; C functions and the GL entry points are not Python frames).
  The plan's state requests are compiled once (``GLState.compile``: the reader of the host's
  value and the GL call with its arguments bound) and replayed in one loop
  (``GLState.replay``), ``render_to(clear=...)`` is part of the plan, ``rt.active()`` is a
  plain object. Before that work (session 6, 1547215) phong's frame made 160 Python calls and
  bloom's 339 (origin lower-left, restore_state=True); 118 and 282 with restore_state=False.
- **The same GL work** as before: every GL call the runtime makes through ctypes (name and
  arguments, in order) is the same on a replayed frame as on an interpreted one
  (``Runtime(plans=False)``), so the compiled replay changes how the calls are made, not which.

The bounds leave about 15% room over what this tree makes (printed by ``-s``), so a small
refactor does not fail them and a return to per-request dispatch does.
"""
from __future__ import annotations

import gc
import sys
from pathlib import Path
from typing import Any, Callable

import moderngl
import numpy as np
import pytest

from fxc.runtime import Runtime
from fxc.runtime import gl as G
from fxc.runtime import glstate  # noqa: F401  (adds its entry points to gl._SIGS)

ROOT = Path(__file__).parents[2]
SIZE = (32, 18)
# Python calls per replayed frame, at most: (workload, restore_state) -> bound.
BOUNDS = {("phong", True): 92, ("phong", False): 55,
          ("bloom", True): 261, ("bloom", False): 206}


def _frames(ctx: moderngl.Context, rt: Runtime) -> dict[str, tuple[Callable[[], Any], Any]]:
    """One frame of each workload, as benches/bench_host.py draws it, and its LoadedEffect."""
    phong = rt.load(ROOT / "samples" / "phong.fx")
    lighting = phong.technique("Lighting")
    color = ctx.texture(SIZE, 4)
    fbo = ctx.framebuffer([color], ctx.depth_texture(SIZE))
    bloom = rt.load(ROOT / "samples" / "bloom.fx")
    tech = bloom.technique("Bloom")
    rng = np.random.default_rng(3)
    scene = ctx.texture(SIZE, 4, (rng.random((SIZE[1], SIZE[0], 4)) * 255).astype(np.uint8)
                        .tobytes())
    dest = ctx.texture(SIZE, 4)
    return {"phong": (lambda: lighting.render_to(fbo, mesh="teapot",
                                                 clear=(0.2, 0.2, 0.25, 1.0)), phong),
            "bloom": (lambda: tech.render_to(dest, input=scene), bloom)}


def python_calls(fn: Callable[[], Any]) -> int:
    calls = 0

    def profile(_frame: Any, event: str, _arg: Any) -> None:
        nonlocal calls
        if event == "call":
            calls += 1
    # A collection during the frame would run the finalizers of earlier tests' garbage
    # (moderngl objects' __del__) inside the count: collect first, and none during it.
    gc.collect()
    gc.disable()
    sys.setprofile(profile)
    try:
        fn()
    finally:
        sys.setprofile(None)
        gc.enable()
    return calls - 1          # the frame function itself


@pytest.mark.parametrize("restore", [True, False])
@pytest.mark.parametrize("workload", ["phong", "bloom"])
def test_a_replayed_frame_makes_few_python_calls(host, workload, restore):
    rt = Runtime(ctx=host, restore_state=restore)
    frame = _frames(host, rt)[workload][0]
    for _ in range(3):
        frame()                                   # allocate, record, replay once
    before = rt.counters.snapshot()
    calls = [python_calls(frame) for _ in range(3)]
    done = rt.counters.since(before)
    assert done.script_commands == 0 and done.plans_recorded == 0      # replayed frames
    print(f"{workload} restore={restore}: {calls} Python calls per replayed frame")
    assert len(set(calls)) == 1                   # the same work every frame
    assert calls[0] <= BOUNDS[(workload, restore)]


class _GLLog:
    """Every call through ``gl.GL`` (the runtime's ctypes entry points) while ``on``, as
    (name, args). Installed before the runtime makes anything, so that what it binds once
    (a compiled request's GL call) is the logged entry point too."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple]] = []
        self.on = False
        self._saved: dict[str, Any] = {}
        for name in G._SIGS:
            fn = getattr(G.GL, name)
            self._saved[name] = fn

            def logged(*args: Any, _fn: Any = fn, _name: str = name) -> Any:
                if self.on:
                    # What a glGet writes into is not an argument's value.
                    kept = args if _name.startswith("glGet") else tuple(_plain(a) for a in args)
                    self.calls.append((_name, tuple(a for a in kept if not _is_array(a))
                                       if _name.startswith("glGet") else kept))
                return _fn(*args)
            setattr(G.GL, name, logged)

    def frame(self, fn: Callable[[], Any]) -> list[tuple[str, tuple]]:
        self.calls, self.on = [], True
        try:
            fn()
        finally:
            self.on = False
        return self.calls

    def remove(self) -> None:
        for name, fn in self._saved.items():
            setattr(G.GL, name, fn)


def _is_array(a: Any) -> bool:
    return hasattr(a, "_length_") and hasattr(a, "_type_")


def _plain(a: Any) -> Any:
    """A ctypes array by its contents (the values a clear passes), anything else as is."""
    return tuple(a) if _is_array(a) else a


@pytest.mark.parametrize("workload", ["phong", "bloom"])
def test_a_replayed_frame_makes_the_gl_calls_of_an_interpreted_one(host, workload):
    """The compiled replay issues the very GL calls, in the same order with the same
    arguments, as interpreting the script does (glGets of the host's state, sets where it
    differs, clears, restores), frame after frame: the same runtime and objects, its plans
    switched off for the interpreted frames."""
    log = _GLLog()
    try:
        rt = Runtime(ctx=host)
        frame, fx = _frames(host, rt)[workload]
        frame()             # the first frame: allocates, and its plan is recorded
        replayed = [log.frame(frame) for _ in range(2)]
        rt.use_plans = False
        interpreted = [log.frame(frame) for _ in range(2)]
        assert rt.counters.plans_recorded == 1
    finally:
        log.remove()
    # The plan recorded while the first frame allocated holds none of its allocations' work
    # (a new target's clear to zeros and the state requests it makes, plan.py), so it
    # replays exactly a steady frame's calls: no more clears, no other state order.
    assert replayed[0] == replayed[1] == interpreted[0] == interpreted[1]
    names = [name for name, _ in replayed[0]]
    assert "glGetIntegerv" in names                       # the host's state is read
    clears = sum(n.startswith("glClearBuffer") for n in names)
    assert clears == fx.plans[next(iter(fx.plans))].clears + \
        (2 if workload == "phong" else 0)                 # the script's, render_to(clear=)'s
    assert len(names) >= 20
