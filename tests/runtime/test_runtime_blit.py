"""``Runtime.blit``, the runtime's colour copy (ScriptExternal's copy of ``input=``, the
top-down copies of bottom-up host textures, the row flips of ``scene=``).

Same size: a texel copy, exact (tolerance 0), rows reversed with ``flip``, and no uniform
that depends on the size (the copy at a coordinate computed per pixel from a ``dst_size``
uniform cost bloom 2-3 ms a frame on llvmpipe against the hand-written copy,
benches/README.md 2026-12-17: the old shader uploaded ``dst_size`` at each new size, which the
count below catches). Another size: bilinear over the viewport, against numpy's bilinear
filter at the destination's pixel centres.
"""
from __future__ import annotations

import numpy as np

from fxc.runtime import Runtime
from fxc.runtime.formats import FORMATS
from fxc.runtime.textures import GpuTexture
from hostgl import read

F32 = FORMATS["A32B32G32R32F"]


def _blit(rt: Runtime, src: GpuTexture, size: tuple[int, int], flip: bool) -> np.ndarray:
    """One copy inside a frame's state session (as render_to's), the destination read back."""
    rt.state.begin()
    dst = rt.frame_targets.surface(("<test blit>", size), size, F32)
    rt.state.bind_framebuffer(rt.frame_targets.framebuffer((dst,), None))
    rt.state.viewport(0, 0, *size)
    rt.blit(src, size, flip)
    rt.state.end()
    return read(dst.tex)


def test_same_size_blit_is_an_exact_texel_copy_with_no_size_uniform(host):
    rt = Runtime(ctx=host)
    rng = np.random.default_rng(3)
    imgs = [rng.random((5, 8, 4)).astype(np.float32), rng.random((9, 6, 4)).astype(np.float32)]
    srcs = [rt.wrap_texture(host.texture((a.shape[1], a.shape[0]), 4, a.tobytes(), dtype="f4"))
            for a in imgs]
    for flip in (False, True):
        for img, src in zip(imgs, srcs):
            out = _blit(rt, src, src.size, flip)
            assert np.array_equal(out, img[::-1] if flip else img)
    # The second size, same flip: nothing to upload (the old shader's dst_size was one).
    _blit(rt, srcs[0], srcs[0].size, False)
    before = rt.counters.as_dict()["uniform_uploads"]
    _blit(rt, srcs[1], srcs[1].size, False)
    assert rt.counters.as_dict()["uniform_uploads"] == before


def _bilinear(img: np.ndarray, w: int, h: int) -> np.ndarray:
    """Clamped bilinear filtering at the pixel centres of a w x h destination."""
    sh, sw = img.shape[:2]
    x = np.clip((np.arange(w) + 0.5) / w * sw - 0.5, 0, sw - 1)
    y = np.clip((np.arange(h) + 0.5) / h * sh - 0.5, 0, sh - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, sw - 1), np.minimum(y0 + 1, sh - 1)
    fx, fy = (x - x0)[None, :, None], (y - y0)[:, None, None]
    top = img[y0][:, x0] * (1 - fx) + img[y0][:, x1] * fx
    bot = img[y1][:, x0] * (1 - fx) + img[y1][:, x1] * fx
    return top * (1 - fy) + bot * fy


def test_stretched_blit_is_bilinear_over_the_viewport(host):
    rt = Runtime(ctx=host)
    img = np.random.default_rng(4).random((3, 4, 4)).astype(np.float32)
    src = rt.wrap_texture(host.texture((4, 3), 4, img.tobytes(), dtype="f4"))
    want = _bilinear(img.astype(np.float64), 10, 7)
    # 1e-3: GL leaves the filter weights' precision to the implementation (llvmpipe rounds
    # them to 8 bits) and the interpolated coordinate is rounded.
    assert np.abs(_blit(rt, src, (10, 7), False) - want).max() <= 1e-3
    assert np.abs(_blit(rt, src, (10, 7), True) - want[::-1]).max() <= 1e-3
