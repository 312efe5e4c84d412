"""SAS semantic binding and the D3DX matrix conventions (the one place for both).

Input:  effect ``Parameter`` (semantic + annotations) and a ``Frame`` (world/view/projection,
        time, viewport size, lights, camera).
Output: numpy values shaped to the parameter's HLSL type, and ``uniform_bytes`` that uploads
        them per program.py.

Invariants:
- Matrices are numpy float64 4x4 in HLSL/D3DX row-vector form: ``v' = v @ M``, translation in
  row 3. Products read left to right: WorldViewProjection = World @ View @ Projection.
- D3DX is left-handed: ``look_at_lh`` / ``perspective_fov_lh`` are D3DXMatrixLookAtLH and
  D3DXMatrixPerspectiveFovLH (clip z in [0, w]).
- Upload (program.py): the HLSL-convention matrix's C-order float32 bytes; GLSL column i then
  holds HLSL row i. ``row_major``/``column_major`` do not change the upload.
- Semantic names are case-insensitive: ``WORLDVIEWPROJECTION``, ``WorldInverseTranspose``,
  ``ViewI``, ``WorldIT``, ``ViewInverse``, ``ProjectionT``, ...
- Light semantics (Position, Direction, Diffuse, Specular, Ambient, Color) bind only with an
  ``Object`` annotation naming a light (``PointLight0``: by name, else by its trailing index);
  without one (or with MikuMikuEffect's ``Object = "Geometry"``) they are material values and
  keep the file's value. ``Space = "View"``
  transforms positions/directions by View. ``LightPosition``/``LightDirection``/``LightColor``
  bind to the first light.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.effect.model import Parameter

# ---- D3DX matrix functions (row vectors) ------------------------------------------------------

def _normalize(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def look_at_lh(eye: Any, at: Any, up: Any) -> np.ndarray:
    """D3DXMatrixLookAtLH."""
    eye, at, up = (np.asarray(x, np.float64)[:3] for x in (eye, at, up))
    z = _normalize(at - eye)
    x = _normalize(np.cross(up, z))
    y = np.cross(z, x)
    m = np.identity(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = x, y, z
    m[3, :3] = [-x @ eye, -y @ eye, -z @ eye]
    return m


def perspective_fov_lh(fov_y: float, aspect: float, zn: float, zf: float) -> np.ndarray:
    """D3DXMatrixPerspectiveFovLH (fov_y in radians); maps view z in [zn, zf] to [0, 1]."""
    ys = 1.0 / math.tan(fov_y / 2.0)
    xs = ys / aspect
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = xs, ys
    m[2, 2] = zf / (zf - zn)
    m[2, 3] = 1.0
    m[3, 2] = -zn * zf / (zf - zn)
    return m


def translation(t: Any) -> np.ndarray:
    m = np.identity(4)
    m[3, :3] = np.asarray(t, np.float64)[:3]
    return m


def scaling(s: Any) -> np.ndarray:
    s = np.broadcast_to(np.asarray(s, np.float64), (3,))
    return np.diag([s[0], s[1], s[2], 1.0])


def rotation_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, s, 0], [0, -s, c, 0], [0, 0, 0, 1]], np.float64)


def rotation_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, -s, 0], [0, 1, 0, 0], [s, 0, c, 0], [0, 0, 0, 1]], np.float64)


def rotation_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0, 0], [-s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], np.float64)


def world_matrix(translate: Any = (0, 0, 0), rotate_deg: Any = (0, 0, 0),
                 scale: Any = (1, 1, 1)) -> np.ndarray:
    """SCENE.md: world = scale * rotate(x, then y, then z) * translate (row-vector order)."""
    rx, ry, rz = (math.radians(float(a)) for a in rotate_deg)
    return scaling(scale) @ rotation_x(rx) @ rotation_y(ry) @ rotation_z(rz) @ translation(translate)


# ---- the frame: everything semantics read ------------------------------------------------------

@dataclass(slots=True)
class Light:
    name: str = "PointLight0"
    position: tuple[float, float, float] = (2.0, 2.0, -3.0)
    direction: tuple[float, float, float] = (0.0, -1.0, 0.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: tuple[float, float, float] = (0.1, 0.1, 0.1)
    specular: tuple[float, float, float] | None = None


@dataclass(slots=True)
class Frame:
    world: np.ndarray = field(default_factory=lambda: np.identity(4))
    view: np.ndarray = field(default_factory=lambda: np.identity(4))
    projection: np.ndarray = field(default_factory=lambda: np.identity(4))
    eye: tuple[float, float, float] = (0.0, 0.0, -3.0)
    time: float = 0.0
    elapsed: float = 0.0
    viewport: tuple[int, int] = (256, 256)
    lights: list[Light] = field(default_factory=list)


_MATRIX = re.compile(r"^(worldviewprojection|worldviewproj|worldview|viewprojection|viewproj|"
                     r"world|view|projection|proj|wvp)(inverse|inv|i)?(transpose|t)?$")
_BASES = {"worldviewproj": "worldviewprojection", "wvp": "worldviewprojection",
          "viewproj": "viewprojection", "proj": "projection"}


def matrix_for(semantic: str, f: Frame) -> np.ndarray | None:
    s = semantic.lower()
    if s.endswith("inversetranspose"):
        s = s[: -len("inversetranspose")] + "it"
    m = _MATRIX.match(s)
    if m is None:
        return None
    base = _BASES.get(m.group(1), m.group(1))
    parts = {"world": [f.world], "view": [f.view], "projection": [f.projection],
             "worldview": [f.world, f.view], "viewprojection": [f.view, f.projection],
             "worldviewprojection": [f.world, f.view, f.projection]}[base]
    out: np.ndarray = np.identity(4)  # inv() widens the dtype to floating[Any]
    for p in parts:
        out = out @ p
    if m.group(2):
        out = np.linalg.inv(out)
    if m.group(3):
        out = out.T
    return out


def _light_for(p: Parameter, f: Frame) -> Light | None:
    obj = p.annotation("Object")
    if not isinstance(obj, str) or not f.lights:
        return f.lights[0] if f.lights and obj is None else None
    for light in f.lights:
        if light.name.lower() == obj.lower():
            return light
    digits = re.findall(r"\d+", obj)
    i = int(digits[-1]) if digits else 0
    return f.lights[i] if i < len(f.lights) else f.lights[0]


LIGHT_SEMANTICS = ("position", "direction", "diffuse", "specular", "ambient", "color",
                   "lightcolor", "lightposition", "lightdirection")


TIME_SEMANTICS = ("time", "time0_x")
ELAPSED_SEMANTICS = ("elapsedtime", "frametime", "timeelapsed")


def semantic_value(p: Parameter, f: Frame) -> np.ndarray | None:
    """The value a SAS semantic binds, shaped to ``p.type``; None if the semantic is not one
    the runtime knows (the parameter keeps its initial / user value)."""
    if not p.semantic:
        return None
    s = p.semantic.lower()
    m = matrix_for(s, f)
    if m is not None:
        return shape(m, p.type)
    if s in TIME_SEMANTICS:
        return shape(np.array([f.time]), p.type)
    if s in ELAPSED_SEMANTICS:
        return shape(np.array([f.elapsed]), p.type)
    if s in ("viewportpixelsize", "viewportsize", "rendertargetdimensions", "screensize"):
        return shape(np.array(f.viewport, np.float64), p.type)
    if s in ("cameraposition", "eyeposition", "viewposition", "eyepos"):
        return shape(np.array([*f.eye, 1.0]), p.type)
    obj = p.annotation("Object")
    if s in LIGHT_SEMANTICS and isinstance(obj, str) and obj.lower() == "geometry":
        # MikuMikuEffect: Object = "Geometry" is the model's own material (MaterialDiffuse :
        # DIFFUSE < string Object = "Geometry"; >), not a light: the file's / host's value.
        return None
    if s in LIGHT_SEMANTICS and obj is None and not s.startswith("light"):
        # Without an Object annotation these are material tweakables in FX Composer
        # (NVIDIA's ``SurfaceColor : DIFFUSE``): the file's / host's value applies.
        return None
    if s in LIGHT_SEMANTICS:
        if isinstance(obj, str) and "camera" in obj.lower() and s == "position":
            return shape(np.array([*f.eye, 1.0]), p.type)
        light = _light_for(p, f)
        if light is None:
            return None
        space = str(p.annotation("Space", "World")).lower()
        if s in ("position", "lightposition"):
            v = np.array([*light.position, 1.0])
            if space == "view":
                v = v @ f.view
            return shape(v, p.type)
        if s in ("direction", "lightdirection"):
            v = np.array([*_normalize(np.asarray(light.direction, np.float64)), 0.0])
            if space == "view":
                v = v @ f.view
            return shape(v, p.type)
        if s == "ambient":
            return shape(np.array([*light.ambient, 1.0]), p.type)
        if s == "specular":
            return shape(np.array([*(light.specular or light.color), 1.0]), p.type)
        return shape(np.array([*light.color, 1.0]), p.type)
    return None



def frame_key(f: Frame) -> tuple:
    """What a frame's non-time semantic values depend on, as bytes and tuples: two frames with
    equal keys bind the same matrices, eye, viewport and lights (however the host built them)."""
    return (f.world.tobytes(), f.view.tobytes(), f.projection.tobytes(), tuple(f.eye),
            tuple(f.viewport),
            tuple((x.name, x.position, x.direction, x.color, x.ambient, x.specular)
                  for x in f.lights))


class SemanticCache:
    """Semantic values of one effect's parameters, kept while the frame's inputs are unchanged.

    A steady frame (same camera, objects and lights) gets back the very objects of the frame
    before, so the uniform upload recognises them without converting (uniforms.same_conversion) and the
    matrices are not recomputed: per frame this costs one ``frame_key`` and a dict lookup per
    parameter instead of products, inverses and reshapes."""

    def __init__(self) -> None:
        self._values: dict[str, tuple[Any, np.ndarray | None]] = {}
        self.computed = 0             # values computed (not found): a count for tests

    def value(self, p: Parameter, f: Frame, key: tuple) -> np.ndarray | None:
        if not p.semantic:
            return None
        s = p.semantic.lower()
        k = (f.time, f.elapsed) if s in TIME_SEMANTICS or s in ELAPSED_SEMANTICS else key
        hit = self._values.get(p.name)
        if hit is not None and hit[0] == k:
            return hit[1]
        v = semantic_value(p, f)
        self.computed += 1
        self._values[p.name] = (k, v)
        return v


def clear_value(what: str, v: Any) -> tuple[str, Any]:
    """A ``ClearSetColor`` / ``ClearSetDepth`` / ``ClearSetStencil`` parameter value as the
    clear value it sets: ('color', 4 floats) | ('depth', float) | ('stencil', int); a missing
    value clears to D3D's defaults (0, 1.0, 0)."""
    if what == "color":
        return "color", tuple(float(x) for x in shape(v if v is not None else 0.0, "float4"))
    if what == "depth":
        return "depth", float(shape(v if v is not None else 1.0, "float")[0])
    return "stencil", int(shape(v if v is not None else 0, "float")[0])


# ---- HLSL types and upload ----------------------------------------------------------------------

_TYPE = re.compile(r"^(float|half|double|int|uint|bool|min16float|min10float|dword)(\d)?(?:x(\d))?$")


def type_shape(t: str) -> tuple[str, int, int]:
    """HLSL type -> (scalar kind 'f'/'i'/'u'/'b', rows, cols). Vectors are 1 x n."""
    t = t.strip().lower()
    if t == "matrix":
        return ("f", 4, 4)
    if t == "vector":
        return ("f", 1, 4)
    m = _TYPE.match(t)
    if m is None:
        return ("f", 1, 1)
    kind = {"int": "i", "uint": "u", "dword": "u", "bool": "b"}.get(m.group(1), "f")
    if m.group(3):
        return (kind, int(m.group(2)), int(m.group(3)))
    return (kind, 1, int(m.group(2) or 1))


def shape(value: Any, t: str) -> np.ndarray:
    """Fit a value to an HLSL type: matrices take their top-left RxC block (of a 4x4), vectors
    are truncated or padded (zeros, w = 1 for a 4-vector), scalars broadcast into vectors."""
    _, r, c = type_shape(t)
    a = np.asarray(value, np.float64)
    if r > 1:
        if a.ndim == 2:
            out: np.ndarray = np.zeros((r, c))  # 2-D here, 1-D below
            rr, cc = min(r, a.shape[0]), min(c, a.shape[1])
            out[:rr, :cc] = a[:rr, :cc]
            return out
        flat = a.reshape(-1)
        out = np.zeros(r * c)
        out[: min(flat.size, r * c)] = flat[: r * c]
        return out.reshape(r, c)
    flat = a.reshape(-1)
    if flat.size == 1 and c > 1:
        return np.full(c, flat[0])
    out = np.zeros(c)
    out[: min(c, flat.size)] = flat[:c]
    if c == 4 and flat.size == 3:
        out[3] = 1.0
    return out


def uniform_bytes(value: Any, t: str, array_size: int = 0) -> bytes:
    """Bytes for one GLSL uniform (program.py: C-order float32 of the HLSL matrix)."""
    kind, r, c = type_shape(t)
    n = max(1, array_size)
    dtype = {"f": np.float32, "i": np.int32, "u": np.uint32, "b": np.int32}[kind]
    per = r * c
    if array_size:
        a = np.asarray(value, np.float64).reshape(-1)
        out = np.zeros(n * per)
        out[: min(out.size, a.size)] = a[: out.size]
        return out.astype(dtype).tobytes()
    return np.ascontiguousarray(shape(value, t)).reshape(-1)[:per].astype(dtype).tobytes()
