"""Built-in meshes and OBJ loading, in D3D conventions.

Input:  a mesh name (sphere | torus | plane | cube | teapot | quad) or an .obj path.
Output: ``Mesh``: per-semantic float32 vertex arrays (POSITION0 float4 w=1, NORMAL0, TANGENT0,
        BINORMAL0, TEXCOORD0, COLOR0) and uint32 triangle indices; ``gpu_arrays``: a mesh's
        arrays as they are uploaded (a host's Mesh may hold any numeric dtype).

Invariants:
- Left-handed D3DX space; front faces are **clockwise as seen by the viewer** (D3D9 default,
  culled with CullMode=CCW). ``orient`` enforces it from the normals: in a left-handed frame a
  triangle (a, b, c) is clockwise seen from the side its normal points to exactly when
  ``cross(b - a, c - a) . n > 0``.
- TEXCOORD0 is D3D's: (0, 0) is the top-left of the texture (v grows downwards).
- TANGENT0 = dP/du, BINORMAL0 = dP/dv (D3DXComputeTangent's convention), orthonormalised
  against the normal.
- ``quad`` is the full-screen quad for ``Draw=Buffer``: POSITION in clip space, TEXCOORD0 (0,0)
  at the top-left corner of the target.
- ``plane`` is 2x2 in the XY plane facing -Z (the default camera); ``cube`` is 2x2x2;
  ``sphere`` has radius 1; ``torus`` radii 0.7/0.3 around Y; ``teapot`` is the Utah
  teapot tessellated from Newell's public-domain Bezier patches (teapot.py; spout +x, about
  1.9 x 0.95 x 1.2).
- OBJ files (right-handed, CCW) are mirrored in z (v -> 1 - v) into D3D's frame.
- A Mesh's attribute keys are semantics with their index (``POSITION`` is ``POSITION0``);
  what is uploaded is float32 (N, 1..4) per attribute and uint32 indices each below N, or
  E0615 says which array is not.
"""
from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from fxc import reads
from fxc.runtime.errors import error


_VERSIONS = itertools.count(1)


def semantic_key(semantic: str) -> str:
    """The name a vertex semantic is looked up by: upper case, with its index (D3D's
    POSITION is POSITION0; semantics ignore case). A mesh's attributes and a program's
    inputs both go through it, so they match by one rule."""
    key = semantic.upper()
    return key if key[-1:].isdigit() else key + "0"


@dataclass(slots=True)
class Mesh:
    """A mesh's arrays. The runtime keeps one set of GPU buffers per content: the identity of
    the arrays (a new Mesh of the same arrays reuses them; new arrays are uploaded) and
    ``version``. A host that writes into the arrays in place calls ``changed()``."""
    name: str
    attributes: dict[str, np.ndarray]            # semantic ('POSITION0', ...) -> (N, k) float32
    indices: np.ndarray                          # (M, 3) uint32
    extra: dict = field(default_factory=dict)
    version: int = 0

    def __post_init__(self) -> None:
        # D3D's POSITION is POSITION0 (and semantics ignore case): a host's {"POSITION": ...}
        # was a bare KeyError 'POSITION0' at the draw. The arrays themselves are kept as
        # given (their identity is the content key; gpu_arrays converts them at upload).
        named: dict[str, np.ndarray] = {}
        for sem, arr in self.attributes.items():
            key = semantic_key(sem)
            if key in named:
                raise error("E0615", f"mesh '{self.name}': attributes '{sem}' and another "
                                     f"both name {key}")
            named[key] = arr
        self.attributes = named

    def changed(self) -> None:
        """The arrays were written in place: the next draw uploads them again."""
        self.version = next(_VERSIONS)      # unique across meshes: never an older content's

    def content_key(self) -> tuple:
        """What the GPU copy of this mesh depends on (cheap: ids, no hashing of data)."""
        return (self.version, id(self.indices), *self.attributes, *map(id, self.attributes.values()))

    @property
    def vertex_count(self) -> int:
        return len(self.attributes["POSITION0"])     # an array's rows, or a host's list's

    @property
    def triangle_count(self) -> int:
        return int(np.asarray(self.indices).size // 3)     # (M, 3) or flat


def gpu_arrays(mesh: Mesh) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """What ``mesh``'s GPU buffers are made of: each attribute as contiguous float32 (N, k),
    k = 1..4, and the indices as contiguous uint32 triangles; E0615 for arrays the draw
    cannot use. numpy's default dtypes (float64, int64) were uploaded as their bytes, so a
    host's ``np.array([[0, 1, 2]])`` drew garbage triangles without a word, and an index past
    the last vertex read outside the buffer."""
    where = f"mesh '{mesh.name}'"
    if "POSITION0" not in mesh.attributes:
        raise error("E0615", f"{where} has no POSITION0 attribute (attributes: "
                             f"{', '.join(mesh.attributes) or 'none'})")
    out: dict[str, np.ndarray] = {}
    n = -1
    for sem, arr in mesh.attributes.items():
        a = np.asarray(arr)
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        if a.ndim != 2 or not 1 <= a.shape[1] <= 4 or a.dtype.kind not in "fiub":
            raise error("E0615", f"{where}: {sem} must be an (N, 1..4) array of numbers, got "
                                 f"shape {a.shape} of {a.dtype}")
        if n < 0:
            n = a.shape[0]
        elif a.shape[0] != n:
            raise error("E0615", f"{where}: {sem} has {a.shape[0]} vertices where "
                                 f"{next(iter(mesh.attributes))} has {n}")
        out[sem] = np.ascontiguousarray(a, dtype=np.float32)
    idx = np.asarray(mesh.indices)
    if idx.dtype.kind not in "iu" or idx.size % 3:
        raise error("E0615", f"{where}: indices must be integer triangles ((M, 3) or 3*M "
                             f"long), got shape {idx.shape} of {idx.dtype}")
    if idx.size and (int(idx.min()) < 0 or int(idx.max()) >= n):
        raise error("E0615", f"{where}: index {int(idx.max()) if idx.max() >= n else int(idx.min())}"
                             f" is outside its {n} vertices")
    return out, np.ascontiguousarray(idx.reshape(-1), dtype=np.uint32)


# ---- helpers ----------------------------------------------------------------------------------

def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def orient(pos: np.ndarray, nrm: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Make every triangle clockwise seen from the side of its vertex normals (D3D front)."""
    a, b, c = pos[idx[:, 0]], pos[idx[:, 1]], pos[idx[:, 2]]
    fn = np.cross(b - a, c - a)
    n = nrm[idx[:, 0]] + nrm[idx[:, 1]] + nrm[idx[:, 2]]
    flip = np.einsum("ij,ij->i", fn, n) < 0
    out = idx.copy()
    out[flip, 1], out[flip, 2] = idx[flip, 2], idx[flip, 1]
    return out


def drop_degenerate(pos: np.ndarray, idx: np.ndarray) -> np.ndarray:
    a, b, c = pos[idx[:, 0]], pos[idx[:, 1]], pos[idx[:, 2]]
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    return idx[area > 1e-12]


def tangents(pos: np.ndarray, nrm: np.ndarray, uv: np.ndarray, idx: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Per-vertex T = dP/du and B = dP/dv from the triangles (Lengyel's method)."""
    t = np.zeros_like(pos)
    bn = np.zeros_like(pos)
    p0, p1, p2 = pos[idx[:, 0]], pos[idx[:, 1]], pos[idx[:, 2]]
    w0, w1, w2 = uv[idx[:, 0]], uv[idx[:, 1]], uv[idx[:, 2]]
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = w1 - w0, w2 - w0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.where(np.abs(det) > 1e-12, 1.0 / np.where(det == 0, 1, det), 0.0)[:, None]
    ft = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    fb = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    for k in range(3):
        np.add.at(t, idx[:, k], ft)
        np.add.at(bn, idx[:, k], fb)
    t = _unit(t - nrm * np.einsum("ij,ij->i", t, nrm)[:, None])
    bn = bn - nrm * np.einsum("ij,ij->i", bn, nrm)[:, None]
    bn = _unit(bn - t * np.einsum("ij,ij->i", bn, t)[:, None])
    return t, bn


def build(name: str, pos: np.ndarray, nrm: np.ndarray, uv: np.ndarray, idx: np.ndarray,
          fix_winding: bool = True) -> Mesh:
    pos = pos.astype(np.float64)
    nrm = _unit(nrm.astype(np.float64))
    idx = drop_degenerate(pos, idx.astype(np.int64))
    if fix_winding:
        idx = orient(pos, nrm, idx)
    t, b = tangents(pos, nrm, uv.astype(np.float64), idx)
    n = pos.shape[0]
    attrs = {
        "POSITION0": np.concatenate([pos, np.ones((n, 1))], axis=1).astype(np.float32),
        "NORMAL0": nrm.astype(np.float32),
        "TANGENT0": t.astype(np.float32),
        "BINORMAL0": b.astype(np.float32),
        "TEXCOORD0": uv.astype(np.float32),
        "COLOR0": np.ones((n, 4), np.float32),
    }
    return Mesh(name, attrs, idx.astype(np.uint32))


def _grid_indices(nu: int, nv: int) -> np.ndarray:
    """Two triangles per cell of a (nv+1) x (nu+1) vertex grid (row = v)."""
    i, j = np.meshgrid(np.arange(nv), np.arange(nu), indexing="ij")
    a = (i * (nu + 1) + j).reshape(-1)
    b, c, d = a + 1, a + nu + 1, a + nu + 2
    return np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])


def _uv_grid(nu: int, nv: int) -> tuple[np.ndarray, np.ndarray]:
    v, u = np.meshgrid(np.linspace(0, 1, nv + 1), np.linspace(0, 1, nu + 1), indexing="ij")
    return u.reshape(-1), v.reshape(-1)


# ---- built-in meshes --------------------------------------------------------------------------

def sphere(radius: float = 1.0, slices: int = 48, stacks: int = 24) -> Mesh:
    u, v = _uv_grid(slices, stacks)
    th, ph = v * math.pi, u * 2 * math.pi           # v = 0 at the north pole (top of texture)
    n = np.stack([np.sin(th) * np.cos(ph), np.cos(th), np.sin(th) * np.sin(ph)], 1)
    return build("sphere", n * radius, n, np.stack([u, v], 1), _grid_indices(slices, stacks))


def torus(major: float = 0.7, minor: float = 0.3, nu: int = 48, nv: int = 24) -> Mesh:
    u, v = _uv_grid(nu, nv)
    a, b = u * 2 * math.pi, v * 2 * math.pi
    ring = np.stack([np.cos(a), np.zeros_like(a), np.sin(a)], 1)
    n = ring * np.cos(b)[:, None] + np.array([0, 1.0, 0]) * np.sin(b)[:, None]
    p = ring * major + n * minor
    return build("torus", p, n, np.stack([u, v], 1), _grid_indices(nu, nv))


def plane(size: float = 2.0, div: int = 8) -> Mesh:
    u, v = _uv_grid(div, div)
    p = np.stack([(u - 0.5) * size, (0.5 - v) * size, np.zeros_like(u)], 1)
    n = np.tile([0.0, 0.0, -1.0], (p.shape[0], 1))
    return build("plane", p, n, np.stack([u, v], 1), _grid_indices(div, div))


def cube(size: float = 2.0) -> Mesh:
    h = size / 2
    faces = [((1, 0, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, -1)), ((0, 1, 0), (1, 0, 0)),
             ((0, -1, 0), (1, 0, 0)), ((0, 0, 1), (-1, 0, 0)), ((0, 0, -1), (1, 0, 0))]
    ps, ns, uvs, ids = [], [], [], []
    for k, (n, right) in enumerate(faces):
        n_, r_ = np.array(n, float), np.array(right, float)
        up = np.cross(r_, n_) if n_[1] == 0 else np.array([0, 0, 1.0]) * n_[1]
        corners = [(0, 0), (1, 0), (0, 1), (1, 1)]
        for (cu, cv) in corners:
            ps.append(n_ * h + r_ * (cu - 0.5) * size + up * (0.5 - cv) * size)
            ns.append(n_)
            uvs.append((cu, cv))
        o = 4 * k
        ids += [(o, o + 1, o + 2), (o + 1, o + 3, o + 2)]
    return build("cube", np.array(ps), np.array(ns), np.array(uvs), np.array(ids))


def quad() -> Mesh:
    """Full-screen quad in clip space; D3D UVs (0,0) top-left; clockwise on screen."""
    p = np.array([[-1, 1, 0], [1, 1, 0], [-1, -1, 0], [1, -1, 0]], float)
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], float)
    n = np.tile([0.0, 0.0, -1.0], (4, 1))
    idx = np.array([[0, 1, 2], [1, 3, 2]])
    return build("quad", p, n, uv, idx, fix_winding=False)


def teapot(n: int = 12) -> Mesh:
    """The Utah teapot from Newell's Bezier patches (teapot.py), n x n quads per patch."""
    from fxc.runtime.teapot import teapot_arrays
    p, nrm, uv, idx = teapot_arrays(n)
    return build("teapot", p, nrm, uv, idx)


BUILTIN: dict[str, Callable[[], Mesh]] = {
    "sphere": sphere, "torus": torus, "plane": plane, "cube": cube, "teapot": teapot,
    "quad": quad}


# ---- OBJ ------------------------------------------------------------------------------------

def load_obj(path: str) -> Mesh:
    """A small Wavefront OBJ reader: v / vt / vn / f (polygons fan-triangulated)."""
    vs, vts, vns = [], [], []
    keys: dict[tuple[int, int, int], int] = {}
    out_p: list[list[float]] = []
    out_t: list[list[float]] = []
    out_n: list[list[float] | None] = []  # None: the face vertex has no vn reference
    tris: list[tuple[int, int, int]] = []
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
        reads.note(path)
    except OSError as e:
        raise error("E0615", f"cannot read mesh '{path}': {e.strerror}") from None
    for lineno, line in enumerate(lines, 1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        try:
            if parts[0] == "v":
                vs.append([float(x) for x in parts[1:4]])
            elif parts[0] == "vt":
                vts.append([float(x) for x in parts[1:3]] + [0.0] * (2 - len(parts[1:3])))
            elif parts[0] == "vn":
                vns.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                face = []
                for ref in parts[1:]:
                    fs = (ref.split("/") + ["", ""])[:3]
                    ix = [int(x) if x else 0 for x in fs]
                    ix = [i - 1 if i > 0 else (len(arr) + i if i < 0 else -1)
                          for i, arr in zip(ix, (vs, vts, vns))]
                    key = (ix[0], ix[1], ix[2])
                    if key not in keys:
                        keys[key] = len(out_p)
                        out_p.append(vs[ix[0]])
                        out_t.append(vts[ix[1]] if ix[1] >= 0 else [0.0, 0.0])
                        out_n.append(vns[ix[2]] if ix[2] >= 0 else None)
                    face.append(keys[key])
                tris += [(face[0], face[k], face[k + 1]) for k in range(1, len(face) - 1)]
        except (ValueError, IndexError):
            raise error("E0615", f"{path}:{lineno}: malformed OBJ line: {line.strip()!r}") from None
    if not tris:
        raise error("E0615", f"mesh '{path}' has no faces")
    p = np.array(out_p, float)
    idx = np.array(tris, np.int64)
    n = np.zeros_like(p)
    if all(x is not None for x in out_n):
        n = np.array(out_n, float)
    else:  # area-weighted face normals; OBJ front faces are CCW in a right-handed frame
        fn = np.cross(p[idx[:, 1]] - p[idx[:, 0]], p[idx[:, 2]] - p[idx[:, 0]])
        for k in range(3):
            np.add.at(n, idx[:, k], fn)
    mirror = np.array([1.0, 1.0, -1.0])
    uv = np.array(out_t, float)
    uv[:, 1] = 1.0 - uv[:, 1]
    return build(os.path.basename(path), p * mirror, n * mirror, uv, idx)


def get_mesh(name: str, base_dir: str = ".") -> Mesh:
    key = name.lower()
    if key in BUILTIN:
        return BUILTIN[key]()
    path = name if os.path.isabs(name) else os.path.join(base_dir, name)
    if key.endswith(".obj"):
        return load_obj(path)
    raise error("E0615", f"unknown mesh '{name}' (built-in: {', '.join(BUILTIN)}, or an .obj file)")
