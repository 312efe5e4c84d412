"""Texture sampling for the interpreter: the ``Sampler`` callback and its default.

Input:  ``sampler(sampler_name, texture_name, kind, coord (N, k), lod)``; ``lod`` is ``None``
        (level 0: the interpreter has no quads), a ``Lod`` (what the sampling form gives: an
        explicit level, a bias, the coordinate's screen-space gradients), or an array (N,)
        of explicit levels (older callers).
Output: (N, 4) texel values.
Invariants: the level of detail is decided only by ``fxc.analysis.texsample.level_of_detail``; a
        sampler answers (N, 4) for N lanes, whatever the texture (an unknown one is (0.5, 0.5,
        0.5, 1)).
What the level of detail is made of a ``Lod`` is decided in one place,
``fxc.analysis.texsample.level_of_detail`` (D3D's rule).
``ImageSampler`` is the default: nearest or bilinear on numpy images (top row first, as
fxc/program.py stores them) with wrap/clamp/mirror addressing from the sampler's states; an
unknown texture samples as (0.5, 0.5, 0.5, 1). Not modelled: mip levels (textures are sampled
at level 0). The whole-technique reference samples with GL's rules instead
(``fxc.analysis.texsample``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


@dataclass(frozen=True, slots=True)
class Lod:
    """What a sampling call says about its level of detail (per lane).

    ``level``: explicit (``tex2Dlod``'s w, ``SampleLevel``); ``bias``: added to the computed
    level (``tex2Dbias``'s w, ``SampleBias``); ``ddx``/``ddy`` (N, k): the coordinate's
    gradients along screen x and y, explicit (``tex2Dgrad``, ``tex2D(s, uv, dx, dy)``,
    ``SampleGrad``) or the interpreter's quad derivatives of the coordinate (implicit
    ``tex2D``, ``Sample``); all None: level 0."""
    level: np.ndarray | None = None
    bias: np.ndarray | None = None
    ddx: np.ndarray | None = None
    ddy: np.ndarray | None = None


LodArg = Lod | np.ndarray | None


class Sampler(Protocol):
    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: LodArg) -> np.ndarray: ...


@dataclass(slots=True)
class ImageSampler:
    """Nearest/bilinear sampling of numpy images (H, W, C), top row first (D3D order).

    ``images`` is keyed by texture or sampler name; ``states`` by sampler name holds lower-case
    state names to upper-case values (``minfilter: LINEAR``, ``addressu: CLAMP``); D3D9's
    defaults are POINT filtering and WRAP addressing. ``filter`` overrides every sampler."""
    images: dict[str, np.ndarray] = field(default_factory=dict)
    states: dict[str, dict[str, str]] = field(default_factory=dict)
    filter: str | None = None           # 'nearest' | 'linear' | None (per sampler states)
    missing: tuple[float, ...] = (0.5, 0.5, 0.5, 1.0)

    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: LodArg) -> np.ndarray:
        img = self.images.get(texture or "") if texture else None
        if img is None:
            img = self.images.get(sampler)
        n = coord.shape[0]
        if img is None or kind in ("3D", "CUBE"):
            return np.broadcast_to(np.array(self.missing, coord.dtype), (n, 4)).copy()
        img = np.asarray(img, dtype=np.float64)
        if img.ndim == 2:
            img = img[:, :, None]
        if img.shape[2] < 4:   # missing channels read as 0, alpha as 1 (D3D formats)
            pad = np.zeros(img.shape[:2] + (4 - img.shape[2],))
            if img.shape[2] <= 3:
                pad[..., -1] = 1.0
            if img.shape[2] == 1:   # one-channel images read as (r, r, r, 1)? D3D L8 does.
                img = np.concatenate([img, img, img, np.ones(img.shape[:2] + (1,))], axis=2)
            else:
                img = np.concatenate([img, pad], axis=2)
        st = self.states.get(sampler, {})
        filt = self.filter or ("linear" if "LINEAR" in (st.get("minfilter", "") + st.get(
            "magfilter", "") + st.get("filter", "")) or "ANISOTROPIC" in st.get("minfilter", "")
            else "nearest")
        u = coord[:, 0].astype(np.float64)
        v = coord[:, 1].astype(np.float64) if coord.shape[1] > 1 else np.full(n, 0.5)
        h, w = img.shape[:2]
        au, av = st.get("addressu", "WRAP"), st.get("addressv", "WRAP")
        with np.errstate(all="ignore"):
            u = np.nan_to_num(u, nan=0.0, posinf=0.0, neginf=0.0)
            v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
            if filt == "nearest":
                x = _address(np.floor(u * w), w, au)
                y = _address(np.floor(v * h), h, av)
                out = img[y, x]
            else:
                fx, fy = u * w - 0.5, v * h - 0.5
                x0, y0 = np.floor(fx), np.floor(fy)
                ax, ay = (fx - x0)[:, None], (fy - y0)[:, None]
                xa, xb = _address(x0, w, au), _address(x0 + 1, w, au)
                ya, yb = _address(y0, h, av), _address(y0 + 1, h, av)
                out = ((img[ya, xa] * (1 - ax) + img[ya, xb] * ax) * (1 - ay)
                       + (img[yb, xa] * (1 - ax) + img[yb, xb] * ax) * ay)
        return out.astype(coord.dtype)

    def _image(self, texture: str) -> np.ndarray | None:
        img = self.images.get(texture)
        return None if img is None else np.asarray(img, dtype=np.float64).reshape(
            img.shape[0], img.shape[1], -1)

    def size(self, texture: str) -> tuple[int, int]:
        img = self._image(texture)
        return (1, 1) if img is None else (img.shape[1], img.shape[0])

    def fetch(self, texture: str, loc: np.ndarray) -> np.ndarray:
        """``Texture2D.Load(int3(x, y, mip))``: texel (x, y) of level 0 (0 outside)."""
        img = self._image(texture)
        n = loc.shape[0]
        if img is None:
            return np.broadcast_to(np.array(self.missing), (n, 4)).copy()
        x, y = loc[:, 0].astype(np.int64), loc[:, 1].astype(np.int64)
        inside = (x >= 0) & (y >= 0) & (x < img.shape[1]) & (y < img.shape[0])
        out = np.zeros((n, 4))
        c = min(img.shape[2], 4)
        out[inside, :c] = img[y[inside], x[inside], :c]
        return out


def _address(i: np.ndarray, n: int, mode: str) -> np.ndarray:
    i = np.clip(i, -2**40, 2**40).astype(np.int64)
    if mode == "CLAMP" or mode == "BORDER":
        return np.clip(i, 0, n - 1)
    if mode == "MIRROR":
        p = np.mod(i, 2 * n)
        return np.where(p < n, p, 2 * n - 1 - p)
    return np.mod(i, n)

