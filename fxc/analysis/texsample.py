"""Texture sampling in float64 with the rules the GPU path uses (the reference of ``reference.py``).

Input:  a ``TexImage`` (mip levels of an RGBA float64 image, top row first, plus the format's
        read swizzle), the effective D3D9 sampler states (``fxc.runtime.states.sampler_states``:
        canonical names, D3D9 defaults filled in), coordinates (N, 2) and an optional LOD (N,).
Output: (N, 4) float64 texels.
Invariants: the level of detail is computed here only (``level_of_detail``); the rules below are
        the ones the runtime's GL sampler objects are configured with (fxc/runtime/states.py).

Rules (OpenGL 3.3 core, section 3.8 "Texturing", as the runtime's sampler objects configure
it, fxc/runtime/states.py):
- Level of detail (``level_of_detail``, the one place of this rule; every sampling intrinsic
  and method reaches it through the interpreter's ``Lod``): an explicit level (``tex2Dlod``,
  ``SampleLevel``) is taken as it is; otherwise the coordinate's screen-space gradients
  (explicit: ``tex2Dgrad``, ``tex2D(s, uv, dx, dy)``, ``SampleGrad``; implicit: the quad's
  coarse derivatives, ``fxc.analysis.quad``) are scaled to texels (u by the width, v by the
  height of level 0) and lod = log2(max(|d/dx|, |d/dy|)), the larger gradient length (D3D10
  functional spec 7.18.11 "LOD calculation", isotropic case; GL 3.3 eq. 3.18 with the exact
  lengths); no gradients (the interpreter without quads): 0. A shader bias (``tex2Dbias``'s w,
  ``SampleBias``) and the sampler's ``MipMapLodBias`` are added, and the result is clamped
  below by ``MaxMipLevel`` (the runtime sets it as GL's TEXTURE_MIN_LOD) and above by the last
  level. Anisotropy is ignored: ANISOTROPIC filters as LINEAR with the isotropic level (a GPU
  with anisotropic filtering takes more taps along the major axis and a finer level: the
  reference is the isotropic filter the effect asks for when anisotropy is 1).
  lod > c minifies (``MinFilter``), otherwise ``MagFilter``, c = 0.5 where the magnification
  filter is LINEAR and the minification POINT with mips, else 0 (GL 3.3 section 3.8.12).
  ``MipFilter`` NONE samples the base level, POINT the nearest level (GL's ceil(lod + 1/2) - 1),
  LINEAR blends the two nearest. With one level, mip filtering is off (as the runtime sets it).
  The level is computed per lane (D3D's rule); GPUs that compute it once per quad (llvmpipe:
  from the top-left pixel) agree wherever the gradients are the same across the quad, as
  implicit ones always are.
- POINT: texel floor(u W); LINEAR: the four texels around u W - 1/2, weights the fractions.
  ANISOTROPIC and the other D3D9 filters filter as LINEAR (the runtime's mapping).
- Addressing per axis: WRAP (repeat), MIRROR, CLAMP (to edge), BORDER (``BorderColor``),
  MIRRORONCE; texel indices are addressed before they are read.
- The format's swizzle applies after filtering: X8R8G8B8 reads alpha 1, R32F (r, 1, 1, 1), L8
  (r, r, r, 1), like D3D9 and the runtime's texture swizzles.
- Mip chains of render targets are rebuilt as the GPU does it (glGenerateMipmap on Mesa: each
  level samples the one above bilinearly at its texel centres, a 2x2 box for even sizes).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis.interp_sampler import Lod, LodArg
from fxc.runtime.states import as_enum, as_int, color4


@dataclass(slots=True)
class TexImage:
    levels: list[np.ndarray]                 # (H, W, 4) float64 each, top row first
    swizzle: str = "RGBA"
    name: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def size(self) -> tuple[int, int]:
        h, w = self.levels[0].shape[:2]
        return (w, h)


def next_level(img: np.ndarray) -> np.ndarray:
    """One mip level down: bilinear at the new texel centres, clamped (a 2x2 box when even)."""
    h, w = img.shape[:2]
    nw, nh = max(1, w // 2), max(1, h // 2)
    u = (np.arange(nw) + 0.5) / nw
    v = (np.arange(nh) + 0.5) / nh
    uu, vv = np.meshgrid(u, v)
    out = _linear(img, uu.ravel(), vv.ravel(), "CLAMP", "CLAMP", None)
    return out.reshape(nh, nw, img.shape[2])


def mip_chain(base: np.ndarray, levels: int) -> list[np.ndarray]:
    out = [base]
    while len(out) < levels:
        out.append(next_level(out[-1]))
    return out


def _address(i: np.ndarray, n: int, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """(index into [0, n), outside-for-BORDER mask)."""
    i = np.clip(i, -2**40, 2**40).astype(np.int64)
    outside = np.zeros(i.shape, bool)
    if mode == "CLAMP":
        return np.clip(i, 0, n - 1), outside
    if mode == "BORDER":
        outside = (i < 0) | (i >= n)
        return np.clip(i, 0, n - 1), outside
    if mode == "MIRROR":
        p = np.mod(i, 2 * n)
        return np.where(p < n, p, 2 * n - 1 - p), outside
    if mode in ("MIRRORONCE", "MIRROR_ONCE"):
        j = np.where(i < 0, -1 - i, i)
        return np.clip(j, 0, n - 1), outside
    return np.mod(i, n), outside


def _read(img: np.ndarray, x: np.ndarray, y: np.ndarray, au: str, av: str,
          border: np.ndarray | None) -> np.ndarray:
    h, w = img.shape[:2]
    xi, ox = _address(x, w, au)
    yi, oy = _address(y, h, av)
    out = img[yi, xi]
    if border is not None:
        out = np.where((ox | oy)[:, None], border[None, :], out)
    return out


def _nearest(img: np.ndarray, u: np.ndarray, v: np.ndarray, au: str, av: str,
             border: np.ndarray | None) -> np.ndarray:
    h, w = img.shape[:2]
    return _read(img, np.floor(u * w), np.floor(v * h), au, av, border)


def _linear(img: np.ndarray, u: np.ndarray, v: np.ndarray, au: str, av: str,
            border: np.ndarray | None) -> np.ndarray:
    h, w = img.shape[:2]
    fx, fy = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(fx), np.floor(fy)
    ax, ay = (fx - x0)[:, None], (fy - y0)[:, None]
    # Each axis is addressed once; the four texels are gathered from the flattened image.
    xa, oxa = _address(x0, w, au)
    xb, oxb = _address(x0 + 1, w, au)
    ya, oya = _address(y0, h, av)
    yb, oyb = _address(y0 + 1, h, av)
    flat = img.reshape(-1, img.shape[2])
    ra, rb = ya * w, yb * w

    def g(row: np.ndarray, col: np.ndarray, out: np.ndarray) -> np.ndarray:
        t = np.take(flat, row + col, axis=0)
        return np.where(out[:, None], border[None, :], t) if border is not None else t
    top = g(ra, xa, oya | oxa) * (1 - ax) + g(ra, xb, oya | oxb) * ax
    bot = g(rb, xa, oyb | oxa) * (1 - ax) + g(rb, xb, oyb | oxb) * ax
    return top * (1 - ay) + bot * ay


def _filter_word(v: Any) -> str:
    s = as_enum(v)
    if s in ("ANISOTROPIC", "PYRAMIDALQUAD", "GAUSSIANQUAD", "CONVOLUTIONMONO"):
        return "LINEAR"
    return s if s in ("POINT", "LINEAR", "NONE") else "POINT"


_SWZ = {"R": 0, "G": 1, "B": 2, "A": 3}


def swizzle(texels: np.ndarray, sw: str) -> np.ndarray:
    if sw == "RGBA":
        return texels
    cols = []
    for ch in sw:
        if ch in _SWZ:
            cols.append(texels[:, _SWZ[ch]])
        else:
            cols.append(np.full(texels.shape[0], float(ch)))
    return np.stack(cols, axis=1)


def level_of_detail(size: tuple[int, int], levels: int, states: dict[str, Any], n: int,
                    lod: LodArg) -> np.ndarray:
    """The level of detail (N,) of a sampling call (module docstring): ``size`` (W, H) of
    level 0, ``levels`` in the chain, the effective sampler ``states``; ``lod`` as the
    interpreter passes it (``Lod``, an array of explicit levels, or None)."""
    if lod is None:
        base = np.zeros(n)
    elif not isinstance(lod, Lod):
        base = np.asarray(lod, np.float64).reshape(n)
    else:
        if lod.level is not None:
            base = np.asarray(lod.level, np.float64).reshape(n)
        elif lod.ddx is not None and lod.ddy is not None:
            dx = np.asarray(lod.ddx, np.float64).reshape(n, -1)
            dy = np.asarray(lod.ddy, np.float64).reshape(n, -1)
            k = min(dx.shape[1], dy.shape[1], 2)
            scale = np.array(size, np.float64)[:k]
            with np.errstate(all="ignore"):
                rho = np.maximum(np.sqrt(((dx[:, :k] * scale) ** 2).sum(1)),
                                 np.sqrt(((dy[:, :k] * scale) ** 2).sum(1)))
                base = np.log2(rho)             # 0 gradients: -inf, clamped below
        else:
            base = np.zeros(n)
        if lod.bias is not None:
            base = base + np.asarray(lod.bias, np.float64).reshape(n)
    base = np.nan_to_num(base, nan=0.0, posinf=1e9, neginf=-1e9)
    base = base + float(states.get("MipMapLodBias") or 0.0)
    return np.clip(base, float(as_int(states["MaxMipLevel"])),
                   max(levels - 1, 0) if levels > 1 else 1e9)


def sample(tex: TexImage, states: dict[str, Any], coord: np.ndarray,
           lod: LodArg = None) -> np.ndarray:
    """Texels (N, 4) of ``tex`` at ``coord`` (N, >=2) with effective sampler ``states`` at the
    level of detail ``level_of_detail`` gives ``lod``."""
    n = coord.shape[0]
    with np.errstate(all="ignore"):
        u = np.nan_to_num(np.asarray(coord[:, 0], np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        v = np.nan_to_num(np.asarray(coord[:, 1], np.float64), nan=0.0, posinf=0.0,
                          neginf=0.0) if coord.shape[1] > 1 else np.full(n, 0.5)
    au, av = as_enum(states["AddressU"]), as_enum(states["AddressV"])
    border = np.array(color4(states["BorderColor"]), np.float64) if "BORDER" in (au, av) else None
    nlev = len(tex.levels)
    l = level_of_detail(tex.size, nlev, states, n, lod)
    minf, magf = _filter_word(states["MinFilter"]), _filter_word(states["MagFilter"])
    mip = _filter_word(states["MipFilter"]) if nlev > 1 else "NONE"
    minf = "POINT" if minf == "NONE" else minf
    c = 0.5 if (magf == "LINEAR" and minf == "POINT" and mip != "NONE") else 0.0

    def at(level: int, filt: str, idx: np.ndarray) -> np.ndarray:
        img = tex.levels[level]
        f = _linear if filt == "LINEAR" else _nearest
        return f(img, u[idx], v[idx], au, av, border)

    mag = l <= c
    if mag.all():                  # the usual case (no LOD given): one read, no scatter
        return swizzle(_linear(tex.levels[0], u, v, au, av, border) if magf == "LINEAR"
                       else _nearest(tex.levels[0], u, v, au, av, border), tex.swizzle)
    out = np.zeros((n, tex.levels[0].shape[2]))
    if mag.any():
        out[mag] = at(0, magf, np.nonzero(mag)[0])
    mn = ~mag
    if mn.any():
        idx = np.nonzero(mn)[0]
        lm = l[idx]
        if mip == "NONE":
            out[idx] = at(0, minf, idx)
        elif mip == "POINT":
            lev = np.clip(np.ceil(lm + 0.5) - 1, 0, nlev - 1).astype(int)
            for k in np.unique(lev):
                sel = lev == k
                out[idx[sel]] = at(int(k), minf, idx[sel])
        else:
            lo = np.clip(np.floor(lm), 0, nlev - 1).astype(int)
            hi = np.clip(lo + 1, 0, nlev - 1)
            fr = (lm - np.floor(lm))[:, None]
            res = np.zeros((idx.size, out.shape[1]))
            for k in np.unique(np.concatenate([lo, hi])):
                sel_lo, sel_hi = lo == k, hi == k
                if sel_lo.any():
                    res[sel_lo] += at(int(k), minf, idx[sel_lo]) * (1 - fr[sel_lo])
                if sel_hi.any():
                    res[sel_hi] += at(int(k), minf, idx[sel_hi]) * fr[sel_hi]
            out[idx] = res
    return swizzle(out, tex.swizzle)


def fetch(tex: TexImage, loc: np.ndarray) -> np.ndarray:
    """``Texture2D.Load(int3(x, y, mip))``: texel (x, y) of level mip, 0 outside."""
    n = loc.shape[0]
    out = np.zeros((n, 4))
    mipk = loc[:, 2].astype(np.int64) if loc.shape[1] > 2 else np.zeros(n, np.int64)
    for k in np.unique(mipk):
        sel = mipk == k
        if not 0 <= k < len(tex.levels):
            continue
        img = tex.levels[int(k)]
        x, y = loc[sel, 0].astype(np.int64), loc[sel, 1].astype(np.int64)
        inside = (x >= 0) & (y >= 0) & (x < img.shape[1]) & (y < img.shape[0])
        part = np.zeros((int(sel.sum()), 4))
        part[inside] = img[y[inside], x[inside], :4]
        out[sel] = part
    return swizzle(out, tex.swizzle)
