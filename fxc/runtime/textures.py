"""Image files <-> numpy <-> GL textures (OpenImageIO for every file format).

Input:  image files (PNG, JPEG, TGA, BMP, DDS incl. mip chains / cube maps / volumes where OIIO
        exposes them, EXR/HDR as float); numpy arrays from the host.
Output: ``Image`` (float32 levels, top row first) and ``GpuTexture`` (a moderngl texture);
        ``write_image`` writes PNG (8-bit) or EXR/HDR/TIFF (float) atomically.

Invariants:
- Arrays are HxWxC, **top row first** (D3D order, program.py): they are uploaded as-is, so GL
  texel row 0 (t = 0) is the image's top row and D3D's v = 0 samples the top.
- Channels are expanded to RGBA the way D3D9 samples them: gray -> (l, l, l, 1), gray+alpha ->
  (l, l, l, a), RGB -> (r, g, b, 1).
- ``srgb=True`` (the SRGBTexture sampler state) decodes sRGB -> linear on load (IEC 61966-2-1);
  the result is stored as half floats so the decode loses no precision.
- A missing file is an E0604 error unless ``fallback=True``: then an 8x8 magenta/black checker
  is used and a W0601 warning is recorded (never silently black).
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field

import moderngl
import numpy as np
import OpenImageIO as oiio

from fxc import reads
from fxc.runtime.errors import Warnings, error
from fxc.runtime.formats import FormatInfo, lookup
from fxc.effect.model import Location


@dataclass(slots=True)
class Image:
    """Decoded pixels: ``faces[face][level]`` is HxWx4 float32 (volumes: DxHxWx4)."""
    path: str
    kind: str                                  # '2D', 'CUBE', '3D'
    faces: list[list[np.ndarray]]
    source_dtype: str = "uint8"                # 'uint8', 'uint16', 'half', 'float'

    @property
    def size(self) -> tuple[int, int]:
        a = self.faces[0][0]
        return (a.shape[-2], a.shape[-3])


# What ``GpuTexture.tex`` holds: every kind shares use / build_mipmaps / read / release / glo.
MglTexture = moderngl.Texture | moderngl.TextureCube | moderngl.Texture3D


@dataclass(slots=True)
class GpuTexture:
    name: str
    kind: str                                  # '2D', 'CUBE', '3D'
    size: tuple[int, int]
    fmt: FormatInfo
    tex: MglTexture
    levels: int = 1
    nbytes: int = 0
    depth_glo: int = 0                         # raw GL name of a depth(-stencil) texture
    mips_dirty: bool = False
    extra: dict = field(default_factory=dict)
    released: bool = False                     # framebuffers that attach it must be rebuilt

    def release(self) -> None:
        self.released = True
        rel = getattr(self.tex, "release", None)
        if rel is not None:
            rel()


# ---- decoding ---------------------------------------------------------------------------------

def srgb_to_linear(x: np.ndarray) -> np.ndarray:
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1 / 2.4) - 0.055).astype(np.float32)


def to_rgba(a: np.ndarray) -> np.ndarray:
    """Expand HxWxC (C = 1..4, or HxW) to HxWx4 float32 with D3D9's fill rules."""
    a = np.asarray(a, dtype=np.float32)
    if a.ndim == 2:
        a = a[..., None]
    c = a.shape[-1]
    one = np.ones(a.shape[:-1] + (1,), np.float32)
    if c == 1:
        return np.concatenate([a, a, a, one], axis=-1)
    if c == 2:
        return np.concatenate([a[..., :1]] * 3 + [a[..., 1:2]], axis=-1)
    if c == 3:
        return np.concatenate([a, one], axis=-1)
    return np.ascontiguousarray(a[..., :4])


def checker(size: int = 8) -> np.ndarray:
    y, x = np.mgrid[0:size, 0:size]
    on = ((x + y) % 2 == 0)[..., None]
    mag = np.array([1, 0, 1, 1], np.float32)
    black = np.array([0, 0, 0, 1], np.float32)
    return np.where(on, mag, black).astype(np.float32)


def _split_cross(a: np.ndarray) -> list[np.ndarray] | None:
    """Split a cube map stored as one image (6x1, 1x6 or OIIO's 3x2 layout) into 6 faces
    (+X, -X, +Y, -Y, +Z, -Z)."""
    h, w = a.shape[:2]
    if w == 6 * h:
        return [a[:, i * h:(i + 1) * h] for i in range(6)]
    if h == 6 * w:
        return [a[i * w:(i + 1) * w] for i in range(6)]
    if 2 * w == 3 * h:  # 3x2 tiles: +X -X +Y / -Y +Z -Z
        s = h // 2
        return [a[r * s:(r + 1) * s, c * s:(c + 1) * s] for r in range(2) for c in range(3)]
    return None


def read_image(path: str, srgb: bool = False, kind_hint: str = "") -> Image:
    """Read an image file; ``kind_hint='CUBE'`` (the effect declares a cube texture) makes a
    plain 6x1 / 1x6 / 3x2 image a cube map even when the file carries no cube metadata (PNG,
    TGA), as FX Composer users supplied environment maps."""
    # Keep alpha unassociated: textures hold exactly the stored values (OIIO would
    # premultiply PNG/TGA colour by alpha on read otherwise).
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        raise error("E0604", f"cannot read image '{path}': {oiio.geterror()}")
    try:
        spec = inp.spec()
        fmt = str(spec.format)
        source = "uint8" if fmt in ("uint8", "int8") else "uint16" if fmt in ("uint16", "int16") \
            else "half" if fmt == "half" else "float"
        cube = "cube" in str(spec.get_string_attribute("textureformat", "")).lower() \
            or kind_hint.upper() == "CUBE"
        nsub = 0
        while inp.seek_subimage(nsub, 0):
            nsub += 1
        faces: list[list[np.ndarray]] = []
        for sub in range(max(1, nsub)):
            levels = []
            mip = 0
            while inp.seek_subimage(sub, mip):
                px = inp.read_image(sub, mip, 0, inp.spec().nchannels, oiio.FLOAT)
                if px is None:
                    break
                levels.append(to_rgba(px))
                mip += 1
            if levels:
                faces.append(levels)
    finally:
        inp.close()
    reads.note(path)
    if not faces:
        raise error("E0604", f"cannot read image '{path}': no pixels")
    kind = "3D" if faces[0][0].ndim == 4 else "2D"
    if cube and len(faces) == 6:
        kind = "CUBE"
    elif cube and len(faces) == 1:
        split = _split_cross(faces[0][0])
        if split is not None:
            faces = [[f] for f in split]
            kind = "CUBE"
    faces = faces if kind == "CUBE" else faces[:1]
    if srgb and source in ("uint8", "uint16"):
        faces = [[np.concatenate([srgb_to_linear(l[..., :3]), l[..., 3:]], axis=-1) for l in f]
                 for f in faces]
        source = "half"
    return Image(path, kind, faces, source)


# ---- upload -----------------------------------------------------------------------------------

_DTYPE_FOR_SOURCE = {"uint8": ("f1", np.uint8, 255.0), "uint16": ("nu2", np.uint16, 65535.0),
                     "half": ("f2", np.float16, None), "float": ("f4", np.float32, None)}


def _encode(a: np.ndarray, source: str) -> bytes:
    _, np_t, scale = _DTYPE_FOR_SOURCE[source]
    if scale is not None:
        return np.ascontiguousarray(np.clip(np.rint(a * scale), 0, scale).astype(np_t)).tobytes()
    return np.ascontiguousarray(a.astype(np_t)).tobytes()


def upload(ctx: moderngl.Context, name: str, img: Image) -> GpuTexture:
    dtype = _DTYPE_FOR_SOURCE[img.source_dtype][0]
    fmt_name = {"f1": "A8R8G8B8", "nu2": "A16B16G16R16", "f2": "A16B16G16R16F",
                "f4": "A32B32G32R32F"}[dtype]
    fmt = lookup(fmt_name)
    levels = len(img.faces[0])
    base = img.faces[0][0]
    tex: MglTexture
    if img.kind == "CUBE":
        w = base.shape[1]
        tex = ctx.texture_cube((w, w), 4, b"".join(_encode(f[0], img.source_dtype) for f in img.faces),
                               dtype=dtype)
        nbytes = 6 * w * w * fmt.bytes_per_texel
    elif img.kind == "3D":
        d, h, w = base.shape[:3]
        tex = ctx.texture3d((w, h, d), 4, _encode(base, img.source_dtype), dtype=dtype)
        nbytes = w * h * d * fmt.bytes_per_texel
    else:
        h, w = base.shape[:2]
        tex2d = ctx.texture((w, h), 4, _encode(base, img.source_dtype), dtype=dtype)
        nbytes = w * h * fmt.bytes_per_texel
        if levels > 1:
            tex2d.build_mipmaps(0, levels - 1)
            for i, lvl in enumerate(img.faces[0][1:], start=1):
                tex2d.write(_encode(lvl, img.source_dtype), level=i)
            nbytes = int(nbytes * 4 / 3)
        tex = tex2d
    h, w = base.shape[-3], base.shape[-2]
    return GpuTexture(name, img.kind, (w, h), fmt, tex, levels, nbytes)


def upload_array(ctx: moderngl.Context, name: str, rgba: np.ndarray) -> GpuTexture:
    """Upload a host array (HxWxC, top row first) as a float texture."""
    a = to_rgba(rgba)
    return upload(ctx, name, Image("<array>", "2D", [[a]], "float"))


def load_texture(ctx: moderngl.Context, name: str, path: str | None, *, srgb: bool = False,
                 fallback: bool = False, warnings: Warnings | None = None,
                 loc: Location | None = None, wanted: str = "", kind: str = "") -> GpuTexture:
    if path is None or not os.path.exists(path):
        msg = f"texture '{name}': image file '{path or wanted}' not found"
        if not fallback:
            # both users' spellings, with the texture's name: a host of the Python API was
            # told of command-line options, and NAME left for the user to fill in
            raise error("E0604", msg + f" (fxc render: --texture {name}=FILE or "
                                       f"--missing-textures=checker; a host: "
                                       f"fx.set_texture('{name}', ...) before rendering, or "
                                       f"Runtime(texture_fallback=True))", loc)
        if warnings is not None:
            warnings.warn("W0601", msg + "; using a magenta/black checker", loc)
        return upload(ctx, name, Image("<checker>", "2D", [[checker()]], "uint8"))
    img = read_image(path, srgb=srgb, kind_hint=kind)
    if kind.upper() == "CUBE" and img.kind != "CUBE":
        raise error("E0604", f"texture '{name}' is a cube texture but '{path}' is not a cube map "
                             f"(give a cube DDS, or one image of 6x1, 1x6 or 3x2 square faces)", loc)
    return upload(ctx, name, img)


# ---- writing ----------------------------------------------------------------------------------

def check_output_path(path: str) -> str:
    """Validate an output image path before any work is done; returns the file's format
    extension (``.png`` when the name has none). Raises E0616 for an unknown format, a folder
    that cannot be created or written, or a path that names a folder."""
    ext = os.path.splitext(path)[1].lower() or ".png"
    probe = oiio.ImageOutput.create("probe" + ext)
    if probe is None:
        oiio.geterror()   # clear OIIO's message: it names the probe, not the user's file
        raise error("E0616", f"cannot write image '{path}': no image format for '{ext}' "
                             f"(use .png, .exr, .tif, .jpg, .bmp, .tga, .hdr)")
    if os.path.isdir(path):
        raise error("E0616", f"cannot write image '{path}': it is a folder")
    folder = os.path.dirname(os.path.abspath(path)) or "."
    try:
        os.makedirs(folder, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise error("E0616", f"cannot write image '{path}': a part of '{folder}' is a file, "
                             f"not a folder") from None
    except OSError as e:
        raise error("E0616", f"cannot write image '{path}': cannot create folder "
                             f"'{folder}': {e.strerror}") from None
    if not os.access(folder, os.W_OK):
        raise error("E0616", f"cannot write image '{path}': folder '{folder}' is not writable")
    return ext


def write_image(path: str, rgba: np.ndarray) -> None:
    """Write HxWx4 float32 (top row first). 8-bit formats are clamped and rounded; EXR/HDR/TIFF
    keep floats. Atomic: a temp file in the same folder, then ``os.replace``; on any failure
    no file (whole or partial) is left at ``path`` or beside it. Errors are E0616."""
    a = np.ascontiguousarray(np.asarray(rgba, dtype=np.float32))
    if a.ndim == 2:
        a = a[..., None]
    h, w, c = a.shape
    ext = check_output_path(path)
    is_float = ext in (".exr", ".hdr", ".tif", ".tiff", ".pfm")
    folder = os.path.dirname(os.path.abspath(path)) or "."
    try:
        fd, tmp = tempfile.mkstemp(prefix=".fxc-", suffix=ext, dir=folder)
    except OSError as e:
        raise error("E0616", f"cannot write image '{path}': {e.strerror}") from None
    os.close(fd)
    try:
        if ext == ".hdr" and c == 4:
            a, c = a[..., :3], 3
        spec = oiio.ImageSpec(w, h, c, oiio.FLOAT if is_float else oiio.UINT8)
        spec.attribute("oiio:UnassociatedAlpha", 1)   # our colour is not premultiplied
        out = oiio.ImageOutput.create(tmp)
        if out is None or not out.open(tmp, spec):
            raise error("E0616", f"cannot write image '{path}': {_oiio_error(tmp, path)}")
        data = a if is_float else np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)
        ok = out.write_image(np.ascontiguousarray(data))
        out.close()
        if not ok:
            raise error("E0616", f"cannot write image '{path}': {_oiio_error(tmp, path)}")
        try:
            # mkstemp makes the file 0600; an image is an ordinary output file (0666 & ~umask).
            os.chmod(tmp, 0o666 & ~_umask())
            os.replace(tmp, path)
        except OSError as e:
            raise error("E0616", f"cannot write image '{path}': {e.strerror}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _oiio_error(tmp: str, path: str) -> str:
    """OIIO's last error, naming the user's file rather than our temp file."""
    return (oiio.geterror() or "unknown error").replace(tmp, path)
