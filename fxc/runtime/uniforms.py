"""A pass's GL program and its uniforms: what is cached per program and how the bytes of
``fxc_PixelAdjust`` are made for a target.

Input:  a compiled ``Program`` (fxc/program.py) and its linked ``moderngl.Program``; a draw's
        target size and row order; uniform values as the runtime evaluates them
        (execution.Execution).
Output: ``GLProgram`` (the per-program caches: uniform sizes, the bytes last written, the
        conversions, the sampler plan), ``pixel_adjust`` bytes, ``reads_time``.

Invariants:
- A uniform is written only when its bytes differ from what the program holds
  (``GLProgram.write``); moderngl binds the program to write, so the host's program is noted
  for the restore (glstate.py) before each write.
- ``pixel_adjust``: xy = (1/W, -1/H) for half-pixel (SM2/SM3) programs, (0, 0) otherwise;
  z = 1 only for ``BOTTOM_UP`` (no clip control), w = H for both bottom-up orders, 0 for the
  runtime's own top-down targets (program.py documents the convention).
- A conversion is reused only for the same immutable value or a list equal to its stored copy
  (``same_conversion``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import moderngl
import numpy as np

from fxc.runtime.glstate import GLState
from fxc.runtime.semantics import ELAPSED_SEMANTICS, TIME_SEMANTICS
from fxc.program import Program

if TYPE_CHECKING:
    from fxc.runtime.loaded_effect import LoadedEffect


@dataclass(slots=True)
class GLProgram:
    program: Program
    gl: moderngl.Program
    sizes: dict[str, int] = field(default_factory=dict)    # uniform name -> bytes (cached)
    last: dict[str, bytes] = field(default_factory=dict)    # uniform name -> bytes written
    # (uniform info, GL uniform, size) of each live uniform, built on the first draw.
    plan: list[tuple[Any, moderngl.Uniform, int, str, int]] | None = None
    # uniform name -> (the value last converted, its bytes): skips the conversion when the
    # value is the same immutable object (or an equal list) as last time.
    converted: dict[str, tuple[Any, bytes]] = field(default_factory=dict)
    samplers: dict[tuple, tuple] = field(default_factory=dict)   # sampler binding plan
    # The upload (plan.py op) that last wrote every uniform, and what its values depended on:
    # the same op with the same inputs skips the whole upload.
    owner: object = None
    owner_key: tuple | None = None
    uses_time: bool | None = None       # some uniform has a Time/ElapsedTime semantic

    def write(self, name: str, u: moderngl.Uniform, data: bytes, st: GLState) -> None:
        """Write a uniform's bytes unless the program already holds exactly these (moderngl
        binds the program to write: the host's program is noted for the restore)."""
        if self.last.get(name) != data:
            st.note("program")
            u.write(data)
            self.last[name] = data
            st.counters.uniform_uploads += 1

    def uniform_size(self, name: str, u: moderngl.Uniform) -> int:
        if name not in self.sizes:
            self.sizes[name] = len(u.read())
        return self.sizes[name]


def plain_uniform(member: object, name: str) -> moderngl.Uniform:
    """Narrow a ``moderngl.Program`` member the GLSL declares as a plain (non-block) uniform:
    moderngl types every lookup as Uniform | UniformBlock | Attribute | Varying."""
    assert isinstance(member, moderngl.Uniform), f"'{name}' is not a plain uniform"
    return member


UNIT_BYTES = [np.int32(i).tobytes() for i in range(32)]

def same_conversion(cached: Any, value: Any) -> bool:
    """``value`` converts to the bytes ``cached`` did: the same immutable object (numbers,
    tuples, the runtime's own arrays, which nothing mutates), or a list equal to the stored
    copy (a host may mutate its list)."""
    if isinstance(value, list):
        return isinstance(cached, tuple) and len(cached) == len(value) and \
            all(a is b or a == b for a, b in zip(cached, value))
    if isinstance(value, dict):
        return False
    return cached is value


# How a draw maps D3D's image rows onto its target's GL rows (program.py, fxc_PixelAdjust.zw):
TOP_DOWN = 0        # the target's GL row 0 is the image's top (the runtime's own targets)
BOTTOM_UP_CLIP = 1  # row 0 is the bottom, drawn with glClipControl(GL_UPPER_LEFT) (GL 4.5)
BOTTOM_UP = 2       # row 0 is the bottom, without clip control: the vertex stage keeps y


def pixel_adjust_values(program: Program, size: tuple[int, int],
                        orient: int = TOP_DOWN) -> tuple[float, float, float, float]:
    """``fxc_PixelAdjust`` for a target of ``size`` (program.py): xy = (1/W, -1/H) for
    half-pixel (SM2/SM3) programs, (0, 0) otherwise; z = 1 where the vertex stage must not
    flip y (``BOTTOM_UP``), w = H where the target's GL row 0 is the image's bottom (a window,
    a host framebuffer presented as GL presents: ``BOTTOM_UP*``), else 0."""
    w, h = size
    v = (1.0 / w, -1.0 / h) if program.half_pixel else (0.0, 0.0)
    return v + (1.0 if orient == BOTTOM_UP else 0.0, float(h) if orient != TOP_DOWN else 0.0)


def pixel_adjust(program: Program, size: tuple[int, int], nbytes: int = 8,
                 orient: int = TOP_DOWN) -> bytes:
    """The bytes of ``fxc_PixelAdjust`` (``pixel_adjust_values``) as float32, padded or cut
    to ``nbytes`` (vec2 or vec4)."""
    v = pixel_adjust_values(program, size, orient)
    return np.array(v, np.float32).tobytes()[:nbytes].ljust(nbytes, b"\0")


def reads_time(fx: LoadedEffect, prog: GLProgram) -> bool:
    for u in prog.program.uniforms:
        try:
            p = fx.effect.parameter(struct_root(u.parameter) or u.parameter.split("[", 1)[0])
        except KeyError:
            continue
        if p.semantic and p.semantic.lower() in (*TIME_SEMANTICS, *ELAPSED_SEMANTICS):
            return True
    return False


def struct_root(parameter: str) -> str:
    """'waves' for 'waves[1].a' or 'L.dir'; '' for a plain parameter ('Wvp', 'arr')."""
    if "." not in parameter:
        return ""
    return parameter.split(".", 1)[0].split("[", 1)[0]
