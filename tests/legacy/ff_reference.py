"""A numpy model of the Direct3D 9 fixed-function pipeline, written from the D3D9 documentation
("Mathematics of Lighting", D3DTEXTUREOP, D3DTA, "Fog Formulas"), independently of
fxc/ir/fixed_function.py, and a grid mesh whose vertices sit exactly on D3D9 pixel centres.

Grid: pixel (i, j) of a W x H target (j from the top) samples D3D9 screen point (i, j), i.e.
normalised device coordinates x = 2i/W - 1, y = 1 - 2j/H (D3D9 pixel centres are at integer
screen coordinates). A vertex there is drawn exactly at the pixel, so the pixel's colour is that
vertex's (Gouraud interpolation at a vertex is the vertex value) and the model needs no
rasteriser: every per-vertex quantity is compared pixel for pixel.
"""
from __future__ import annotations

import numpy as np

from fxc.runtime.geometry import Mesh


def grid(w: int, h: int, ndc_z: np.ndarray, to_object: np.ndarray,
         extra: dict[str, np.ndarray] | None = None,
         clip_w: np.ndarray | None = None) -> tuple[Mesh, np.ndarray]:
    """A (w+2) x (h+2) vertex grid one pixel beyond the target on each side. ``ndc_z``:
    (h+2, w+2) depths z/w in [0, 1]; ``clip_w``: the clip w of each vertex (1 by default);
    ``to_object``: the inverse of World*View*Projection (row vectors), so positions come out
    at the wanted clip positions. Returns the mesh and the clip positions (h+2, w+2, 4).
    Arrays in ``extra`` are (h+2, w+2, k) per vertex."""
    j, i = np.mgrid[-1:h + 1, -1:w + 1].astype(np.float64)
    cw = np.ones_like(i) if clip_w is None else clip_w
    clip = np.stack([2 * i / w - 1, 1 - 2 * j / h, ndc_z, np.ones_like(i)], -1) * cw[..., None]
    obj = clip.reshape(-1, 4) @ to_object
    obj /= obj[:, 3:4]
    nx, ny = w + 2, h + 2
    idx = []
    for r in range(ny - 1):
        for c in range(nx - 1):
            a, b, d, e = r * nx + c, r * nx + c + 1, (r + 1) * nx + c, (r + 1) * nx + c + 1
            idx += [(a, b, d), (b, e, d)]
    attrs = {"POSITION0": obj.astype(np.float32)}
    for k, v in (extra or {}).items():
        attrs[k] = np.ascontiguousarray(v.reshape(nx * ny, -1), np.float32)
    return Mesh("grid", attrs, np.array(idx, np.uint32)), clip


def inner(a: np.ndarray) -> np.ndarray:
    """The (h, w, ...) part of a per-vertex grid array that lands on the target's pixels."""
    return a[1:-1, 1:-1]


# ---- texture stages (D3DTEXTUREOP on one channel group) --------------------------------------

def op(name: str, a0: np.ndarray, a1: np.ndarray, a2: np.ndarray, *, diffuse_a: np.ndarray,
       texture_a: np.ndarray, factor_a: np.ndarray, current_a: np.ndarray) -> np.ndarray:
    blend = {"BLENDDIFFUSEALPHA": diffuse_a, "BLENDTEXTUREALPHA": texture_a,
             "BLENDFACTORALPHA": factor_a, "BLENDCURRENTALPHA": current_a}
    if name in blend:
        t = blend[name]
        return a1 * t + a2 * (1 - t)
    return {
        "SELECTARG1": lambda: a1, "SELECTARG2": lambda: a2,
        "MODULATE": lambda: a1 * a2, "MODULATE2X": lambda: 2 * a1 * a2,
        "MODULATE4X": lambda: 4 * a1 * a2, "ADD": lambda: a1 + a2,
        "ADDSIGNED": lambda: a1 + a2 - 0.5, "ADDSIGNED2X": lambda: 2 * (a1 + a2 - 0.5),
        "SUBTRACT": lambda: a1 - a2, "ADDSMOOTH": lambda: a1 + a2 * (1 - a1),
        "BLENDTEXTUREALPHAPM": lambda: a1 + a2 * (1 - texture_a),
        "MULTIPLYADD": lambda: a0 + a1 * a2, "LERP": lambda: a0 * a1 + (1 - a0) * a2,
    }[name]()


def arg(spec: str, values: dict[str, np.ndarray]) -> np.ndarray:
    """A D3DTA argument (``TEXTURE``, ``DIFFUSE|COMPLEMENT``, ``TFACTOR|ALPHAREPLICATE``)."""
    parts = spec.upper().split("|")
    x = values[parts[0]]
    if "ALPHAREPLICATE" in parts:
        x = np.repeat(x[..., 3:4], 4, -1)
    if "COMPLEMENT" in parts:
        x = 1 - x
    return x


def stage(color_op: str, color_args: tuple[str, str, str], alpha_op: str,
          alpha_args: tuple[str, str, str], values: dict[str, np.ndarray]) -> np.ndarray:
    """One texture stage's RGBA result, saturated."""
    ca = [arg(a, values) for a in color_args]
    aa = [arg(a, values) for a in alpha_args]
    kw = dict(diffuse_a=values["DIFFUSE"][..., 3:4], texture_a=values["TEXTURE"][..., 3:4],
              factor_a=values["TFACTOR"][..., 3:4], current_a=values["CURRENT"][..., 3:4])
    if color_op == "DOTPRODUCT3":
        d = np.sum((2 * (ca[1][..., :3] - 0.5)) * (2 * (ca[2][..., :3] - 0.5)), -1,
                   keepdims=True)
        return np.clip(np.repeat(d, 4, -1), 0, 1)
    rgb = op(color_op, *(a[..., :3] for a in ca), **kw)
    alpha = values["CURRENT"][..., 3:4] if alpha_op == "DISABLE" else op(
        alpha_op, *(a[..., 3:4] for a in aa), **kw)
    return np.clip(np.concatenate([rgb, alpha], -1), 0, 1)


# ---- per-vertex lighting (camera space) ------------------------------------------------------

def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def light(pos_v: np.ndarray, n_v: np.ndarray, lights: list[dict], material: dict,
          ambient: np.ndarray, specular_enable: bool, local_viewer: bool = True
          ) -> tuple[np.ndarray, np.ndarray]:
    """D3D9 vertex lighting in camera space: (diffuse RGBA, specular RGBA) per vertex, saturated.
    ``lights``: dicts with type ('directional' | 'point' | 'spot'), diffuse, specular, ambient
    (RGB), direction / position (camera space), range, att (a0, a1, a2), theta, phi, falloff.
    ``material``: diffuse, ambient, specular, emissive (RGBA, per vertex or constant), power."""
    material = {k: (v if k == "power" else np.asarray(v, float)) for k, v in material.items()}
    eye = _unit(-pos_v) if local_viewer else np.broadcast_to([0.0, 0.0, -1.0], pos_v.shape)
    amb = np.zeros(pos_v.shape[:-1] + (3,))
    dif = np.zeros_like(amb)
    spe = np.zeros_like(amb)
    for li in lights:
        if li["type"] == "directional":
            L = np.broadcast_to(-_unit(np.asarray(li["direction"], float)), pos_v.shape)
            att = np.ones(pos_v.shape[:-1] + (1,))
            spot = np.ones_like(att)
        else:
            to_l = np.asarray(li["position"], float) - pos_v
            d = np.linalg.norm(to_l, axis=-1, keepdims=True)
            L = to_l / d
            a0, a1, a2 = li.get("att", (1.0, 0.0, 0.0))
            att = np.where(d <= li.get("range", 1e30), 1 / (a0 + a1 * d + a2 * d * d), 0.0)
            spot = np.ones_like(att)
            if li["type"] == "spot":
                rho = np.sum(_unit(np.asarray(li["direction"], float)) * -L, -1, keepdims=True)
                ct, cp = np.cos(li["theta"] / 2), np.cos(li["phi"] / 2)
                mid = np.clip((rho - cp) / (ct - cp), 0, 1) ** li.get("falloff", 1.0)
                spot = np.where(rho > ct, 1.0, np.where(rho <= cp, 0.0, mid))
        k = att * spot
        amb += k * np.asarray(li.get("ambient", (0, 0, 0)), float)
        nl = np.sum(n_v * L, -1, keepdims=True)
        lit = nl > 0
        dif += np.where(lit, material["diffuse"][..., :3] * np.asarray(li["diffuse"], float)
                        * nl * k, 0.0)
        if specular_enable:
            nh = np.sum(n_v * _unit(L + eye), -1, keepdims=True)
            s = np.where(lit & (nh > 0), np.asarray(li.get("specular", (0, 0, 0)), float)
                         * np.abs(nh) ** material["power"] * k, 0.0)
            spe += s
    mat = {k: np.broadcast_to(np.asarray(v, float), pos_v.shape[:-1] + (4,))
           for k, v in material.items() if k != "power"}
    diffuse = np.concatenate([mat["emissive"][..., :3] + mat["ambient"][..., :3]
                              * (np.asarray(ambient, float)[:3] + amb) + dif,
                              mat["diffuse"][..., 3:4]], -1)
    specular = np.concatenate([mat["specular"][..., :3] * spe, mat["specular"][..., 3:4]], -1)
    if not specular_enable:
        specular = np.zeros_like(specular)
    return np.clip(diffuse, 0, 1), np.clip(specular, 0, 1)


def normal_matrix(world_view: np.ndarray) -> np.ndarray:
    """D3D9 transforms normals by the inverse transpose of WorldView (row vectors)."""
    return np.linalg.inv(world_view[:3, :3]).T


# ---- fog --------------------------------------------------------------------------------------

def fog_factor(mode: str, d: np.ndarray, start: float, end: float, density: float) -> np.ndarray:
    f = {"LINEAR": lambda: (end - d) / (end - start), "EXP": lambda: np.exp(-d * density),
         "EXP2": lambda: np.exp(-(d * density) ** 2)}[mode]()
    return np.clip(f, 0, 1)
