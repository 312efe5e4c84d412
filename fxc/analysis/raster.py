"""A float64 triangle rasteriser in numpy, with D3D's rules (the reference of ``reference.py``).

Input:  clip-space positions (N, 4) as the vertex stage wrote them (D3D clip space: x, y in
        [-w, w], z in [0, w]), triangles (M, 3) vertex indices in primitive order, the target
        size (W, H), whether the program uses the D3D9 half-pixel rules, the cull mode.
Output: ``Fragments``: one entry per (triangle, covered pixel), in primitive order, with the
        pixel (x, y) counted from the top-left, perspective-correct barycentric weights, the
        D3D depth z/w, 1/w, and ``uncertain`` where the coverage decision is within rounding of
        the edge (a GPU may decide either way).

Rules followed (D3D10 functional spec "Rasterization Rules"; fxc/program.py for fxc's D3D9
emulation):
- Viewport: screen x = (x/w + 1) W/2, y = (1 - y/w) H/2 (y down, row 0 on top).
- Sample points: pixel (i, j) is sampled at (i + 0.5, j + 0.5). For half-pixel (SM2/SM3)
  programs the emitted vertex stage moves the geometry by +0.5 pixel in x and y
  (``fxc_PixelAdjust``), so relative to the geometry the sample is at (i, j), D3D9's rule.
- Coverage is decided on positions snapped to 1/256 pixel (8 sub-pixel bits, as D3D10 and
  Mesa's rasterisers do) with the top-left rule: a sample exactly on an edge is inside when the
  edge is a top edge (horizontal, interior below) or a left edge. A sample within
  ``UNCERTAIN_PX`` of an outline edge (one that no other drawn triangle shares) with an end
  whose snapping is in doubt (within ``SNAP_DOUBT`` grid steps of a rounding midpoint: float32
  positions on the GPU may round the other way) is flagged ``uncertain``.
- Clipping: triangles whose vertices all have w > 0 are rasterised with a per-sample depth
  clip (0 <= z/w <= 1), which covers exactly what clipping against the near and far planes
  keeps; triangles with a vertex at w <= 0 are dropped and counted in ``dropped``.
- Culling (D3D front faces are clockwise on screen): ``CCW`` culls counter-clockwise triangles,
  ``CW`` clockwise ones, ``NONE`` nothing.
- Interpolation: screen-space barycentrics from the unsnapped positions, corrected for
  perspective (b_i / w_i renormalised); depth is interpolated linearly in screen space.
- Quads (``quads=True``, for derivatives): pixels are shaded in aligned 2x2 quads, as GPUs do;
  every quad with a covered pixel of a triangle is emitted whole, its pixels in the order
  top-left, top-right, bottom-left, bottom-right (``fxc.analysis.quad``), the uncovered ones
  (outside the triangle, outside the target, or depth-clipped) marked ``helper``: they are
  evaluated with the triangle's attributes extrapolated (the same barycentric formula outside
  [0, 1]) so that ``ddx``/``ddy`` have values, and they write nothing.
Invariant: every fragment that is not a helper lies inside the target; each covered sample of a
triangle appears once, and a sample on an edge shared by two triangles of a mesh belongs to
exactly one.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SUBPIXEL = 256.0          # coverage is decided at 1/256 pixel
UNCERTAIN_PX = 1.0 / 256.0   # a snapped vertex moves at most one grid step
SNAP_DOUBT = 0.1              # in grid steps: float32 vertex positions are this close


@dataclass(slots=True)
class Fragments:
    x: np.ndarray            # (F,) int pixel column
    y: np.ndarray            # (F,) int pixel row (0 = top)
    tri: np.ndarray          # (F,) triangle index (primitive order)
    bary: np.ndarray         # (F, 3) perspective-correct weights of the triangle's vertices
    depth: np.ndarray        # (F,) z/w interpolated in screen space
    inv_w: np.ndarray        # (F,) 1/w
    front: np.ndarray        # (F,) bool: the triangle is front-facing (clockwise on screen)
    uncertain: np.ndarray    # (F,) bool: the sample is within rounding of an edge
    dropped: int = 0         # triangles dropped for a vertex at w <= 0
    helper: np.ndarray | None = None   # (F,) bool: a quad's uncovered pixel (quads=True only)

    @property
    def count(self) -> int:
        return int(self.x.shape[0])

    def part(self, sl: slice) -> "Fragments":
        """The fragments ``sl`` (a whole number of quads where they are quads)."""
        return Fragments(self.x[sl], self.y[sl], self.tri[sl], self.bary[sl], self.depth[sl],
                         self.inv_w[sl], self.front[sl], self.uncertain[sl], 0,
                         None if self.helper is None else self.helper[sl])

    def covered(self) -> "Fragments":
        """The fragments without the helpers, in the same (primitive) order."""
        if self.helper is None:
            return self
        k = ~self.helper
        return Fragments(self.x[k], self.y[k], self.tri[k], self.bary[k], self.depth[k],
                         self.inv_w[k], self.front[k], self.uncertain[k], self.dropped, None)

    def interpolate(self, values: np.ndarray, tris: np.ndarray) -> np.ndarray:
        """Per-vertex values (N, k) -> per-fragment (F, k)."""
        v = np.asarray(values, np.float64)
        idx = tris[self.tri]                                  # (F, 3)
        return np.einsum("fi,fik->fk", self.bary, v[idx])


def _screen(clip: np.ndarray, size: tuple[int, int], half_pixel: bool) -> tuple[np.ndarray, ...]:
    w_, h_ = size
    with np.errstate(all="ignore"):
        inv_w = 1.0 / clip[:, 3]
        sx = (clip[:, 0] * inv_w + 1.0) * (w_ / 2.0)
        sy = (1.0 - clip[:, 1] * inv_w) * (h_ / 2.0)
        z = clip[:, 2] * inv_w
    if half_pixel:
        sx, sy = sx + 0.5, sy + 0.5
    return sx, sy, z, inv_w


def _shared_edges(XS: np.ndarray, YS: np.ndarray) -> np.ndarray:
    """(M, 3) bool: edge e (vertex e to e+1) of a triangle is also an edge of another one
    (matched on snapped screen positions, so split vertices at UV seams still match)."""
    m = XS.shape[0]
    if m == 0:
        return np.zeros((0, 3), bool)
    keys = []
    for e in range(3):
        a, b = e, (e + 1) % 3
        p = np.stack([XS[:, a], YS[:, a]], 1)
        q = np.stack([XS[:, b], YS[:, b]], 1)
        swap = (p[:, 0] > q[:, 0]) | ((p[:, 0] == q[:, 0]) & (p[:, 1] > q[:, 1]))
        lo, hi = np.where(swap[:, None], q, p), np.where(swap[:, None], p, q)
        keys.append(np.concatenate([lo, hi], 1))
    allk = np.concatenate(keys, 0)                       # (3M, 4), edge e of tri i at e*M + i
    _, inv, counts = np.unique(allk, axis=0, return_inverse=True, return_counts=True)
    return (counts[inv.reshape(-1)] > 1).reshape(3, m).T


def rasterise(clip: np.ndarray, tris: np.ndarray, size: tuple[int, int], *, half_pixel: bool,
              cull: str = "NONE", quads: bool = False) -> Fragments:
    clip = np.asarray(clip, np.float64)
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    w_, h_ = size
    sx, sy, z, inv_w = _screen(clip, size, half_pixel)
    good = np.all(clip[tris, 3] > 0, axis=1) & np.all(np.isfinite(clip[tris]), axis=(1, 2))
    dropped = int((~good).sum())
    ids = np.nonzero(good)[0]
    t = tris[ids]
    X, Y = sx[t], sy[t]                                   # (M, 3)
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    front = area > 0                                      # clockwise on a y-down screen
    keep = area != 0
    c = cull.upper()
    if c == "CCW":
        keep &= front
    elif c == "CW":
        keep &= ~front
    ids, t, X, Y, area, front = ids[keep], t[keep], X[keep], Y[keep], area[keep], front[keep]
    # Snapped copies decide coverage; their winding is made clockwise (positive area).
    XS, YS = np.round(X * SUBPIXEL) / SUBPIXEL, np.round(Y * SUBPIXEL) / SUBPIXEL
    flip = ((XS[:, 1] - XS[:, 0]) * (YS[:, 2] - YS[:, 0])
            - (XS[:, 2] - XS[:, 0]) * (YS[:, 1] - YS[:, 0])) < 0
    order = np.where(flip[:, None], [0, 2, 1], [0, 1, 2])
    XS, YS = np.take_along_axis(XS, order, 1), np.take_along_axis(YS, order, 1)
    # Bounding boxes of sample indices (sample of pixel i at i + 0.5).
    x0 = np.clip(np.ceil(XS.min(1) - 0.5), 0, w_).astype(np.int64)
    x1 = np.clip(np.floor(XS.max(1) - 0.5), -1, w_ - 1).astype(np.int64)
    y0 = np.clip(np.ceil(YS.min(1) - 0.5), 0, h_).astype(np.int64)
    y1 = np.clip(np.floor(YS.max(1) - 0.5), -1, h_ - 1).astype(np.int64)
    bw, bh = np.maximum(x1 - x0 + 1, 0), np.maximum(y1 - y0 + 1, 0)
    counts = bw * bh
    total = int(counts.sum())
    k = np.repeat(np.arange(len(ids)), counts)           # local triangle of each candidate
    local = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    px = x0[k] + local % np.maximum(bw[k], 1)
    py = y0[k] + local // np.maximum(bw[k], 1)
    fx, fy = px + 0.5, py + 0.5
    shared = _shared_edges(XS, YS)                         # (M', 3): edge e has a neighbour
    # A vertex whose position is near a midpoint of the 1/256 grid may snap either way on a
    # GPU (float32 positions): only edges with such an end can move.
    fr = lambda a: np.abs(a * SUBPIXEL - np.floor(a * SUBPIXEL) - 0.5) < SNAP_DOUBT  # noqa: E731
    Xo, Yo = np.take_along_axis(X, order, 1), np.take_along_axis(Y, order, 1)
    loose = fr(Xo) | fr(Yo)                                # (M', 3) per vertex
    inside = np.ones(total, bool)
    near = np.zeros(total, bool)
    for e in range(3):
        a, b = e, (e + 1) % 3
        ax, ay, bx, by = XS[k, a], YS[k, a], XS[k, b], YS[k, b]
        dx, dy = bx - ax, by - ay
        ef = dx * (fy - ay) - dy * (fx - ax)             # exact: 1/256 grid, float64
        top_left = (dy < 0) | ((dy == 0) & (dx > 0))
        inside &= (ef > 0) | ((ef == 0) & top_left)
        length = np.hypot(dx, dy)
        # Near an edge that another drawn triangle shares, either side gives the same values
        # (the attributes are continuous there): only the outline is uncertain.
        movable = (loose[k, a] | loose[k, b]) & ~shared[k, e]
        near |= (np.abs(ef) <= UNCERTAIN_PX * np.maximum(length, 1e-300)) & movable
    k, px, py = k[inside], px[inside], py[inside]
    near = near[inside]
    helper = None
    if quads:
        k, px, py, near, helper = _whole_quads(k, px, py, near)
    fx, fy = px + 0.5, py + 0.5
    # Barycentrics from the unsnapped positions (original vertex order).
    Xk, Yk = X[k], Y[k]
    ar = area[k]
    l0 = ((Xk[:, 1] - fx) * (Yk[:, 2] - fy) - (Xk[:, 2] - fx) * (Yk[:, 1] - fy)) / ar
    l1 = ((Xk[:, 2] - fx) * (Yk[:, 0] - fy) - (Xk[:, 0] - fx) * (Yk[:, 2] - fy)) / ar
    l2 = 1.0 - l0 - l1
    lin = np.stack([l0, l1, l2], axis=1)
    iw = inv_w[t[k]]                                      # (F, 3)
    pw = lin * iw
    fw = pw.sum(1)
    bary = pw / fw[:, None]
    depth = np.einsum("fi,fi->f", lin, z[t[k]])
    clipped = (depth >= 0.0) & (depth <= 1.0)
    if helper is not None:         # a clipped pixel of a quad stays, as a helper
        helper = helper | ~clipped
        return Fragments(px, py, ids[k], bary, depth, fw, front[k], near & ~helper, dropped,
                         helper)
    return Fragments(px[clipped], py[clipped], ids[k][clipped], bary[clipped], depth[clipped],
                     fw[clipped], front[k][clipped], near[clipped], dropped)


def _whole_quads(k: np.ndarray, px: np.ndarray, py: np.ndarray, near: np.ndarray
                 ) -> tuple[np.ndarray, ...]:
    """The covered samples (triangle k, pixel px, py; in primitive order) completed to whole
    aligned 2x2 quads, four lanes each (TL, TR, BL, BR), the added ones marked helper; quads
    in order of their triangle, then of their first covered pixel."""
    qx, qy = px >> 1, py >> 1
    lane = (px & 1) + 2 * (py & 1)
    # One key per (triangle, quad); the order of first appearance keeps primitive order.
    qw, qh = int(qx.max(initial=0)) + 1, int(qy.max(initial=0)) + 1
    key = (k.astype(np.int64) * qh + qy) * qw + qx
    _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    rank = np.empty(first.size, np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)
    slot = rank[inv] * 4 + lane                          # where each covered sample goes
    nq = first.size
    src = first[np.argsort(rank)]                         # a covered sample of each quad
    kq, qxq, qyq = k[src], qx[src], qy[src]
    k4 = np.repeat(kq, 4)
    px4 = (np.repeat(qxq, 4) << 1) + np.tile([0, 1, 0, 1], nq)
    py4 = (np.repeat(qyq, 4) << 1) + np.tile([0, 0, 1, 1], nq)
    helper = np.ones(nq * 4, bool)
    helper[slot] = False
    near4 = np.zeros(nq * 4, bool)
    near4[slot] = near
    return k4, px4, py4, near4, helper
