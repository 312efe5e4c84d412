"""Real fp16 evaluation of shaders for the whole-technique reference (``precision="float16"``).

Input:  an ``Effect`` (``fxc.load``) and the reference's sampler callback.
Output: an ``fxc.analysis.interp.Interpreter`` whose every float value is a numpy float16,
        rounded to nearest even after each operation, conversion and intrinsic.

Which values are fp16, and why all of them: this is the reference side of ``fxc tradeoff
--vary precision=half``, whose GPU side compiles every pass as GLSL ES 3.00 with
``precision mediump float;`` in both stages (``VariantRun``): the default precision reaches
every float the emitted code declares (variables, uniforms, varyings), not only the ones the
HLSL source typed ``half``. The D3D counterpart is compiling with ``/Gpp``
(D3DCOMPILE_PARTIAL_PRECISION: "force all computations to be done with partial precision",
the ``_pp`` modifier on every instruction of SM2/SM3), i.e. every ``float`` taken as
``min16float``, which D3D allows to run at 16 bits (a minimum: hardware may keep more; this
reference takes exactly fp16, the least the variant is allowed, so its error is the worst the
variant may show). Rounding only half-typed values is D3D's rule for a shader compiled
without ``/Gpp`` (``half``/``min16float`` at least 16 bits, ``float`` 32): that is what
``fxc stability --half-tol`` (``fxc.analysis.halfprec``) checks line by line; a variant that
changes nothing but the precision would then be float32 except where the source already said
``half``.

Invariants (what is not fp16, as on such hardware):
- integers and booleans (``precision highp int;``) stay exact;
- texture filtering runs on the fp16 coordinates in float64 (the writer declares highp
  samplers), and the filtered value is rounded to fp16 when the shader receives it;
- interpolation of varyings (the rasteriser) is float64; the pixel shader's inputs are rounded
  to fp16 as they enter it (mediump varyings), and so are uniforms (mediump by default);
- render-target stores follow the reference's ``emulate_formats`` as for any precision.
fp16 overflows past 65504 to +-Inf, as IEEE binary16 does.
"""
from __future__ import annotations

from typing import Any, cast

import numpy as np

from fxc.analysis.interp import Interpreter


def interpreter(effect: Any, **kw: Any) -> Interpreter:
    """An interpreter over ``effect`` (``Interpreter.for_effect``: uniforms from the effect's
    initial values, ``kw`` as that takes them) evaluating every float in fp16 (module doc)."""
    kw.pop("precision", None)
    it = Interpreter.for_effect(effect, precision="float32", half=True, **kw)
    # ``half=True`` makes half-typed values fp16; the working dtype of every other float type
    # is ``f`` (the interpreter converts each value to it after each operation), so fp16 there
    # too makes the whole shader fp16. tests/analysis/test_fp16.py checks the rounding against
    # a hand computation in numpy float16.
    # (Any: the interpreter's own annotation lists only the float64/float32 it picks itself.)
    it.f = cast(Any, np.float16)
    it.h = np.float16
    return it
