"""Screen-space derivatives of values held by 2x2 pixel quads (``ddx``/``ddy`` in the reference).

Input:  an array (N, ...) of one value per lane, N a multiple of 4, the lanes grouped in quads
        as the rasteriser emits them (``fxc.analysis.raster.rasterise(..., quads=True)``):
        lanes 4q, 4q+1, 4q+2, 4q+3 are the quad's top-left, top-right, bottom-left and
        bottom-right pixels (x grows to the right, y downwards, D3D's screen orientation).
Output: the same shape: the derivative at every lane.
Invariants: N stays a multiple of 4 and lanes keep their quad order; every lane of a quad gets
        the same coarse derivative (the forms below, the same the GLSL writer emits).

Rules (D3D11.3 functional spec, "deriv_rtx_coarse / deriv_rtx_fine"; SM4's ``deriv_rtx``
computes "a single x,y derivative pair for each 2x2 stamp"; D3D9's ``dsx``/``dsy`` leave the
formula to the hardware but require it to be "consistent with the way the hardware does the
same operations as part of the LOD calculation" for texture sampling, which GPUs do once per
quad, so every profile here is coarse). The emitted GLSL computes the same forms
(``fxc.sema.intrinsic_glsl.derivative``):
- Coarse (``ddx``, ``ddy``, ``ddx_coarse``, ``ddy_coarse``): one value for the whole quad.
  D3D11 defines the plain ``deriv_rtx`` as the coarse one, and leaves which pixels' difference
  is taken to the implementation; this module takes the top row for x (TR - TL) and the left
  column for y (BL - TL), as Mesa's llvmpipe does for texture LOD and most GPUs do.
- Fine (``ddx_fine``, ``ddy_fine``): per row (x) and per column (y) of the quad.
- ``fwidth(v) = abs(ddx(v)) + abs(ddy(v))`` with the coarse derivatives.
The implicit LOD of ``tex2D``/``Sample`` uses the coarse derivatives of the coordinate
(``fxc.analysis.texsample.level_of_detail``), as GPUs compute it once per quad.
"""
from __future__ import annotations

import numpy as np

TL, TR, BL, BR = 0, 1, 2, 3


def _quads(v: np.ndarray) -> np.ndarray:
    a = np.asarray(v)
    if a.shape[0] % 4:
        raise ValueError(f"quad derivatives need lanes in groups of 4, got {a.shape[0]}")
    return a.reshape((a.shape[0] // 4, 4) + a.shape[1:])


def _difference(v: np.ndarray, first: tuple[int, int], second: tuple[int, int],
                fine: bool) -> np.ndarray:
    """``first`` and ``second`` are the quad's two (from, to) lane pairs along the axis (the
    top and bottom rows for x, the left and right columns for y). Coarse: every lane gets the
    first pair's difference; fine: each pair's lanes get their own."""
    q = _quads(v)
    out = np.empty_like(q)
    (a0, a1), (b0, b1) = first, second
    if fine:
        out[:, a0] = out[:, a1] = q[:, a1] - q[:, a0]
        out[:, b0] = out[:, b1] = q[:, b1] - q[:, b0]
    else:
        out[...] = (q[:, a1] - q[:, a0])[:, None]
    return out.reshape(np.asarray(v).shape)


def ddx(v: np.ndarray, fine: bool = False) -> np.ndarray:
    return _difference(v, (TL, TR), (BL, BR), fine)


def ddy(v: np.ndarray, fine: bool = False) -> np.ndarray:
    return _difference(v, (TL, BL), (TR, BR), fine)


DERIVATIVES = {"ddx": (ddx, False), "ddx_coarse": (ddx, False), "ddx_fine": (ddx, True),
               "ddy": (ddy, False), "ddy_coarse": (ddy, False), "ddy_fine": (ddy, True)}


def derivative(name: str, v: np.ndarray) -> np.ndarray:
    """The intrinsic ``name`` (``ddx``, ``ddy_fine``, ``fwidth``, ...) of ``v``."""
    if name == "fwidth":
        return np.abs(ddx(v)) + np.abs(ddy(v))
    fn, fine = DERIVATIVES[name]
    return fn(v, fine)
