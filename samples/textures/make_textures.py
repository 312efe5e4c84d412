"""Generate the sample textures deterministically (numpy + OpenImageIO).

Input:  nothing (every image is a closed-form function of the pixel index; no randomness
        except a fixed-seed numpy Generator for the terrain noise).
Output: PNG files next to this script (8-bit, top row first as D3D stores images):
  checker.png        256x256 RGB   8x8-texel black/white checker (general use)
  stripes_hf.png      32x32 RGB    1-texel black/white checker: the high-frequency image of
                                   figure 10 (Point vs Linear filtering when magnified)
  terrain.png        256x256 RGBA  grass/soil, alpha 1                         (tex1, sec 5.1)
  road.png           256x256 RGBA  asphalt; alpha = 1 on a winding road         (tex2)
  blocked.png        256x256 RGBA  rocky red; alpha = 1 in the inaccessible area (tex3)
  test_image.png     256x256 RGB   photo-like: sky gradient, ground, shapes, bright spots
  bricks_diffuse.png 256x256 RGB   brick colour map                              (sec 6.1)
  bricks_height.png  256x256 RGB   height map (1 = top of a brick), grey
  bricks_normal.png  256x256 RGB   tangent-space normals from the height map, n*0.5+0.5;
                                   +x = +u (right), +y = +v (down the image, D3D texcoords)
Invariants: running it twice gives byte-identical files; outputs are written atomically.
Run: python samples/textures/make_textures.py [OUT_DIR]
"""
from __future__ import annotations

import os
import tempfile

import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))
N = 256


def write_png(name: str, img: np.ndarray, out_dir: str = HERE) -> None:
    """Write a float image in [0,1] (H, W, C) as an 8-bit PNG into out_dir, atomically."""
    data = np.clip(np.rint(np.asarray(img, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)
    h, w, c = data.shape
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=out_dir)
    os.close(fd)
    try:
        out = oiio.ImageOutput.create(tmp)
        if out is None:
            raise RuntimeError(oiio.geterror())
        spec = oiio.ImageSpec(w, h, c, oiio.UINT8)
        # D3D textures are not premultiplied: store RGB as given even where alpha < 1
        # (otherwise OIIO un-premultiplies on write and zeroes RGB where alpha == 0).
        spec.attribute("oiio:UnassociatedAlpha", 1)
        # No timestamps or software tags: keeps the output byte-identical between runs.
        if not out.open(tmp, spec) or not out.write_image(data):
            raise RuntimeError(out.geterror())
        out.close()
        os.chmod(tmp, 0o644)  # mkstemp creates 0600
        os.replace(tmp, os.path.join(out_dir, name))
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def grid(n: int = N) -> tuple[np.ndarray, np.ndarray]:
    """Texel-centre coordinates u (x, right) and v (y, down) in [0,1]."""
    c = (np.arange(n) + 0.5) / n
    return np.meshgrid(c, c)  # u varies along columns, v along rows


def rgb(*channels: np.ndarray) -> np.ndarray:
    return np.stack(channels, axis=-1)


def checker(n: int, cell: int) -> np.ndarray:
    i, j = np.meshgrid(np.arange(n), np.arange(n))
    c = (((i // cell) + (j // cell)) % 2).astype(np.float64)
    return rgb(c, c, c)


def value_noise(n: int, cells: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth tileable value noise in [0,1] (bilinear with smoothstep)."""
    lattice = rng.random((cells, cells))
    u, v = grid(n)
    x, y = u * cells, v * cells
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    fx, fy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)
    x1, y1 = (x0 + 1) % cells, (y0 + 1) % cells
    x0, y0 = x0 % cells, y0 % cells
    a = lattice[y0, x0] * (1 - fx) + lattice[y0, x1] * fx
    b = lattice[y1, x0] * (1 - fx) + lattice[y1, x1] * fx
    return a * (1 - fy) + b * fy


def terrain_set() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(20070101)
    u, v = grid()
    n1 = 0.6 * value_noise(N, 8, rng) + 0.4 * value_noise(N, 32, rng)
    grass = rgb(0.20 + 0.25 * n1, 0.45 + 0.30 * n1, 0.10 + 0.10 * n1)
    terrain = np.concatenate([grass, np.ones_like(u)[..., None]], axis=-1)

    n2 = value_noise(N, 64, rng)
    asphalt = rgb(0.28 + 0.12 * n2, 0.27 + 0.12 * n2, 0.26 + 0.12 * n2)
    centre = 0.5 + 0.22 * np.sin(2 * np.pi * v)          # a road winding down the map
    d = np.abs(u - centre)
    road_alpha = np.clip((0.07 - d) / 0.01, 0.0, 1.0)   # 1 on the road, soft 1-2 texel edge
    stripe = (np.abs(d) < 0.006) & (np.floor(v * 16) % 2 == 0)
    asphalt[stripe] = (0.95, 0.9, 0.3)
    road = np.concatenate([asphalt, road_alpha[..., None]], axis=-1)

    n3 = value_noise(N, 16, rng)
    rock = rgb(0.45 + 0.2 * n3, 0.22 + 0.1 * n3, 0.15 + 0.05 * n3)
    r = np.hypot(u - 0.18, v - 0.78)                    # an inaccessible blob, bottom-left
    blocked_alpha = np.clip((0.16 + 0.04 * (n3 - 0.5) - r) / 0.01, 0.0, 1.0)
    blocked = np.concatenate([rock, blocked_alpha[..., None]], axis=-1)
    return {"terrain.png": terrain, "road.png": road, "blocked.png": blocked}


def test_image() -> np.ndarray:
    u, v = grid()
    sky = rgb(0.25 + 0.35 * v, 0.45 + 0.35 * v, 0.85 + 0.1 * v)
    ground = rgb(0.30 + 0.2 * u, 0.35 - 0.1 * u, 0.15 + 0.05 * u)
    img = np.where((v > 0.62)[..., None], ground, sky)
    # a red disc, a green square, a blue triangle
    disc = np.hypot(u - 0.25, v - 0.72) < 0.12
    img[disc] = (0.85, 0.15, 0.12)
    square = (np.abs(u - 0.55) < 0.09) & (np.abs(v - 0.75) < 0.09)
    img[square] = (0.15, 0.75, 0.2)
    tri = (v > 0.55) & (v < 0.9) & (np.abs(u - 0.82) < (v - 0.55) * 0.4)
    img[tri] = (0.2, 0.25, 0.9)
    # bright spots for bloom: a sun with a soft halo and three small lamps
    sun_r = np.hypot(u - 0.72, v - 0.2)
    img = img + np.clip(1.0 - sun_r / 0.12, 0.0, 1.0)[..., None] ** 2 * 0.9
    img[sun_r < 0.05] = (1.0, 1.0, 0.95)
    for cx in (0.15, 0.3, 0.45):
        img[np.hypot(u - cx, v - 0.4) < 0.018] = (1.0, 0.95, 0.8)
    # thin dark lines (high frequency detail for the blur)
    img[(np.abs(v - 0.62) < 0.004)] = (0.05, 0.05, 0.05)
    return np.clip(img, 0.0, 1.0)


def brick_height() -> np.ndarray:
    """Bricks 1/4 wide x 1/8 high, rows offset by half a brick; mortar is lower (0)."""
    u, v = grid()
    rows = 8
    row = np.floor(v * rows)
    bu = (u * 4 + 0.5 * (row % 2)) % 1.0
    bv = (v * rows) % 1.0
    m = 0.06  # mortar half-width in brick units
    edge = np.minimum(np.minimum(bu, 1 - bu) * 2.0, np.minimum(bv, 1 - bv))  # distance to mortar
    h = np.clip((edge - m) / 0.08, 0.0, 1.0)        # bevel up from the mortar
    return h


def brick_set() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(6)
    u, v = grid()
    h = brick_height()
    noise = value_noise(N, 32, rng)
    rows = 8
    row = np.floor(v * rows)
    col = np.floor(u * 4 + 0.5 * (row % 2))
    tint = 0.85 + 0.15 * np.sin(col * 12.9898 + row * 78.233) ** 2   # per-brick shade
    brick = rgb(0.62 * tint, 0.26 * tint, 0.18 * tint) * (0.85 + 0.3 * noise)[..., None]
    mortar = np.array([0.72, 0.70, 0.66]) * (0.9 + 0.1 * noise)[..., None]
    diffuse = np.where((h > 0.02)[..., None], brick, mortar)
    # Normals from central differences (wrap addressing), height scale 'depth' in texels.
    depth = 6.0
    dhdu = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) * 0.5 * depth
    dhdv = (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) * 0.5 * depth
    n = rgb(-dhdu, -dhdv, np.ones_like(h))
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return {
        "bricks_diffuse.png": np.clip(diffuse, 0.0, 1.0),
        "bricks_height.png": rgb(h, h, h),
        "bricks_normal.png": n * 0.5 + 0.5,
    }


def all_images() -> dict[str, np.ndarray]:
    """Every sample texture by file name, as float arrays in [0,1] (H, W, C)."""
    images: dict[str, np.ndarray] = {
        "checker.png": checker(N, 32),
        "stripes_hf.png": checker(32, 1),
        "test_image.png": test_image(),
    }
    images.update(terrain_set())
    images.update(brick_set())
    return images


def main(out_dir: str = HERE) -> None:
    for name, img in all_images().items():
        write_png(name, img, out_dir)
        print(f"wrote {name} {img.shape[1]}x{img.shape[0]}x{img.shape[2]}")


if __name__ == "__main__":
    import sys
    main(sys.argv[1] if len(sys.argv) > 1 else HERE)
