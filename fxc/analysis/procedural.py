"""Procedural textures: a texture filled by running an HLSL function over its texels.

Input:  an ``Effect`` (from ``fxc.load``) and one of its textures whose annotations name a fill
        function, as D3DX texture shaders did (D3DXFillTextureTX / D3DXFillVolumeTextureTX /
        D3DXFillCubeTextureTX, driven by the effect annotations FX Composer and the DirectX SDK
        read):
            texture Noise < string function = "fill_noise"; int width = 64, height = 64,
                            depth = 64; string target = "tx_1_0"; >;
            float4 fill_noise(float3 p : POSITION, float3 texel : PSIZE) : COLOR { ... }
Output: ``Fill``: the kind ('2D', '3D', 'CUBE') and the texels, float32 RGBA, top row first
        (2D: HxWx4; 3D: DxHxWx4; CUBE: six HxWx4 faces in D3D order +X -X +Y -Y +Z -Z).

Invariants (D3DX's texture-shader contract):
- POSITION is the texel centre in [0, 1]: ``((x + 0.5) / W, (y + 0.5) / H[, (z + 0.5) / D])``
  with y = 0 the top row; for a cube face it is the direction through the texel centre on the
  unit cube (not normalised), with D3D's face orientation. PSIZE is the texel size (1/W, ...).
- The function runs in fxc's interpreter (fxc/analysis/interp.py) at float32, once per texel,
  all texels as lanes; parameters read their initial values (D3DX filled at load time).
- The size comes from ``width``/``height``/``depth`` (any case), else ``Dimensions`` / the
  texture's ``dimensions``, else 64 per side. The kind: ``ResourceType``/``type``/
  ``TextureType`` ("3D"/"VOLUME", "CUBE"), else 3D when a depth is given, else the declared
  texture type (texture3D, textureCUBE), else 2D.
- An unusable fill (no such function, or one the interpreter cannot run) raises
  ``ProceduralError`` with the reason; nothing is ever half-filled.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fxc.effect.model import Effect, Texture

DEFAULT_SIZE = 64
MAX_TEXELS = 1 << 21          # 128^3 / 1448^2: a fill must not take minutes


class ProceduralError(Exception):
    pass


@dataclass(slots=True)
class Fill:
    kind: str                              # '2D', '3D', 'CUBE'
    faces: list[np.ndarray]                # one array (2D, 3D) or six faces (CUBE)


def fill_function(tex: Texture) -> str | None:
    """The fill function a texture's annotations name, or None."""
    v = tex.annotation("function")
    return v if isinstance(v, str) and v.strip() else None


def _int(tex: Texture, *names: str) -> int | None:
    for n in names:
        v = tex.annotation(n)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0:
            return int(v)
    return None


def texture_kind(tex: Texture) -> str:
    for n in ("ResourceType", "type", "TextureType"):
        v = tex.annotation(n)
        if isinstance(v, str):
            k = v.strip().upper()
            if k in ("3D", "VOLUME"):
                return "3D"
            if k in ("CUBE", "CUBEMAP"):
                return "CUBE"
            if k == "2D":
                return "2D"
    if _int(tex, "depth") is not None:
        return "3D"
    low = tex.type.lower()
    return "3D" if low.endswith("3d") else "CUBE" if low.endswith("cube") else "2D"


def fill_size(tex: Texture, kind: str) -> tuple[int, int, int]:
    dims = tex.dimensions or (None, None)
    w = _int(tex, "width") or dims[0] or DEFAULT_SIZE
    h = _int(tex, "height") or dims[1] or (w if kind == "CUBE" else DEFAULT_SIZE)
    d = (_int(tex, "depth") or DEFAULT_SIZE) if kind == "3D" else 1
    return int(w), int(h), int(d)


def _cube_dirs(face: int, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Directions through face texels; u, v in [-1, 1] with v = -1 the top row (D3D cube
    face layout, the same as GL's: +X looks down -Z with -Y up, ...)."""
    one = np.ones_like(u)
    x, y, z = {0: (one, -v, -u), 1: (-one, -v, u), 2: (u, one, v),
               3: (u, -one, -v), 4: (u, -v, one), 5: (-u, -v, -one)}[face]
    return np.stack([x, y, z], -1)


def fill(effect: Effect, tex: Texture) -> Fill:
    """Run ``tex``'s fill function over its texels; see the module docstring."""
    from fxc.analysis.interp import Interpreter, InterpError
    from fxc.analysis.stages import fill_stage
    from fxc.diagnostics import FxcError
    name = fill_function(tex)
    if name is None:
        raise ProceduralError(f"texture '{tex.name}' names no fill function")
    kind = texture_kind(tex)
    w, h, d = fill_size(tex, kind)
    count = w * h * d * (6 if kind == "CUBE" else 1)
    if count > MAX_TEXELS:
        raise ProceduralError(f"texture '{tex.name}': {w}x{h}x{d} texels is more than a fill "
                              f"may compute ({MAX_TEXELS})")
    interp = Interpreter.for_effect(effect, precision="float32", track=False)
    if effect._compilation.checked.entry(name) is None:
        raise ProceduralError(f"texture '{tex.name}': fill function '{name}' is not a function "
                              "of this effect")
    try:
        stage = fill_stage(effect._compilation, name)
    except FxcError as e:
        err = e.diagnostics.errors[0] if e.diagnostics.errors else None
        raise ProceduralError(f"texture '{tex.name}': fill function '{name}' cannot run: "
                              f"{err.message if err is not None else 'it does not lower'}"
                              ) from None
    pos: list[np.ndarray]
    shapes: list[tuple[int, ...]]
    xs = (np.arange(w, dtype=np.float32) + 0.5) / w
    ys = (np.arange(h, dtype=np.float32) + 0.5) / h
    if kind == "3D":
        zs = (np.arange(d, dtype=np.float32) + 0.5) / d
        zz, y3, x3 = np.meshgrid(zs, ys, xs, indexing="ij")
        pos = [np.stack([x3, y3, zz], -1).reshape(-1, 3)]
        texel = np.array([1 / w, 1 / h, 1 / d], np.float32)
        shapes = [(d, h, w, 4)]
    elif kind == "CUBE":
        yy, xx = np.meshgrid(ys, xs, indexing="ij")
        pos = [_cube_dirs(i, xx * 2 - 1, yy * 2 - 1).reshape(-1, 3) for i in range(6)]
        texel = np.array([1 / w, 1 / h, 1 / w], np.float32)
        shapes = [(h, w, 4)] * 6
    else:
        yy, xx = np.meshgrid(ys, xs, indexing="ij")
        pos = [np.stack([xx, yy], -1).reshape(-1, 2)]
        texel = np.array([1 / w, 1 / h], np.float32)
        shapes = [(h, w, 4)]
    faces = []
    for p, shape in zip(pos, shapes):
        n = p.shape[0]
        inputs = {"POSITION0": p.astype(np.float32), "PSIZE0": np.tile(texel, (n, 1))}
        try:
            res = interp.run(stage, inputs, n)
        except InterpError as e:
            raise ProceduralError(f"texture '{tex.name}': fill function '{name}' cannot run: "
                                  f"{e}") from None
        out = _colour(res.views, res.ret, n)      # the entry's COLOR (D3DX splats a float)
        if out is None:
            raise ProceduralError(f"texture '{tex.name}': fill function '{name}' returns no "
                                  "COLOR value")
        faces.append(out.reshape(shape))
    return Fill(kind, faces)


def _colour(outputs: dict[str, np.ndarray], ret: Any, n: int) -> np.ndarray | None:
    """The fill's colour as (N, 4) float32: COLOR0, else the return value; missing
    components read as D3D's defaults (0, 0, 0, 1)."""
    v = outputs.get("COLOR0")
    if v is None and isinstance(ret, np.ndarray):
        v = ret
    if v is None:
        return None
    v = np.asarray(v, np.float32).reshape(n, -1)
    out = np.zeros((n, 4), np.float32)
    out[:, 3] = 1.0
    k = min(4, v.shape[1])
    out[:, :k] = v[:, :k]
    if v.shape[1] == 1:
        out[:, :3] = v[:, :1]         # a float fill writes every colour channel (D3DX: splat)
    return out
