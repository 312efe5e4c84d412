"""Raw OpenGL entry points moderngl does not expose (stencil, separate blend, mirror/border
address modes, depth-stencil attachments, explicit clears), called through ctypes.

Input:  a current GL context (moderngl's standalone context makes itself current).
Output: thin typed wrappers over the GL 3.3 core functions listed in ``_SIGS``.

Invariants:
- Functions are resolved from the GL dispatch library (glvnd ``libOpenGL.so.0``, else
  ``libGL.so.1``), which forwards to whatever context is current; nothing here creates state.
- moderngl keeps no cache of the states set here, except the bound framebuffer: the runtime
  binds its own framebuffers with ``bind_framebuffer`` before every draw or clear.
"""
from __future__ import annotations

import ctypes
import ctypes.util
from typing import Any

import numpy as np

# GL enums used by the runtime (values from the Khronos gl.xml registry).
BLEND = 0x0BE2
DEPTH_TEST = 0x0B71
CULL_FACE = 0x0B44
STENCIL_TEST = 0x0B90
FRONT = 0x0404
BACK = 0x0405
FRONT_AND_BACK = 0x0408
CW = 0x0900
CCW = 0x0901
LINE = 0x1B01
FILL = 0x1B02
POINT = 0x1B00
FRAMEBUFFER = 0x8D40
READ_FRAMEBUFFER = 0x8CA8
DRAW_FRAMEBUFFER = 0x8CA9
RENDERBUFFER = 0x8D41
COLOR_ATTACHMENT0 = 0x8CE0
DEPTH_ATTACHMENT = 0x8D00
DEPTH_STENCIL_ATTACHMENT = 0x821A
FRAMEBUFFER_COMPLETE = 0x8CD5
DEPTH24_STENCIL8 = 0x88F0
DEPTH_COMPONENT16 = 0x81A5
DEPTH_COMPONENT24 = 0x81A6
DEPTH_COMPONENT32F = 0x8CAC
DEPTH32F_STENCIL8 = 0x8CAD
DEPTH_STENCIL = 0x84F9
DEPTH_COMPONENT = 0x1902
UNSIGNED_INT_24_8 = 0x84FA
FLOAT_32_UNSIGNED_INT_24_8_REV = 0x8DAD
UNSIGNED_SHORT = 0x1403
FLOAT = 0x1406
UNSIGNED_BYTE = 0x1401
RGBA = 0x1908
TEXTURE_2D = 0x0DE1
TEXTURE0 = 0x84C0
TEXTURE_MIN_FILTER = 0x2801
TEXTURE_MAG_FILTER = 0x2800
TEXTURE_WRAP_S = 0x2802
TEXTURE_WRAP_T = 0x2803
TEXTURE_WRAP_R = 0x8072
TEXTURE_BORDER_COLOR = 0x1004
TEXTURE_LOD_BIAS = 0x8501
TEXTURE_MIN_LOD = 0x813A
TEXTURE_MAX_LOD = 0x813B
TEXTURE_MAX_ANISOTROPY = 0x84FE
TEXTURE_COMPARE_MODE = 0x884C
NEAREST = 0x2600
LINEAR = 0x2601
REPEAT = 0x2901
CLAMP_TO_EDGE = 0x812F
CLAMP_TO_BORDER = 0x812D
MIRRORED_REPEAT = 0x8370
MIRROR_CLAMP_TO_EDGE = 0x8743
COLOR = 0x1800
DEPTH = 0x1801
STENCIL = 0x1802
PACK_ALIGNMENT = 0x0D05
# GL_TEXTURE_MIN_FILTER for a (min, mip) filter pair, mip "NONE" meaning no mip levels:
# NEAREST, LINEAR, then {NEAREST,LINEAR}_MIPMAP_{NEAREST,LINEAR}.
MIN_FILTER = {("POINT", "NONE"): 0x2600, ("LINEAR", "NONE"): 0x2601,
              ("POINT", "POINT"): 0x2700, ("LINEAR", "POINT"): 0x2701,
              ("POINT", "LINEAR"): 0x2702, ("LINEAR", "LINEAR"): 0x2703}

_SIGS: dict[str, tuple[Any, ...]] = {
    "glGetError": (ctypes.c_uint,),
    "glEnable": (None, ctypes.c_uint),
    "glDisable": (None, ctypes.c_uint),
    "glBlendFuncSeparate": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint),
    "glBlendEquationSeparate": (None, ctypes.c_uint, ctypes.c_uint),
    "glBlendColor": (None, ctypes.c_float, ctypes.c_float, ctypes.c_float, ctypes.c_float),
    "glDepthFunc": (None, ctypes.c_uint),
    "glDepthMask": (None, ctypes.c_ubyte),
    "glCullFace": (None, ctypes.c_uint),
    "glFrontFace": (None, ctypes.c_uint),
    "glPolygonMode": (None, ctypes.c_uint, ctypes.c_uint),
    "glStencilFuncSeparate": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int, ctypes.c_uint),
    "glStencilOpSeparate": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint),
    "glStencilMaskSeparate": (None, ctypes.c_uint, ctypes.c_uint),
    "glColorMaski": (None, ctypes.c_uint, ctypes.c_ubyte, ctypes.c_ubyte, ctypes.c_ubyte,
                     ctypes.c_ubyte),
    "glGenFramebuffers": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glDeleteFramebuffers": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glBindFramebuffer": (None, ctypes.c_uint, ctypes.c_uint),
    "glFramebufferTexture2D": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint,
                               ctypes.c_int),
    "glFramebufferRenderbuffer": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint,
                                  ctypes.c_uint),
    "glCheckFramebufferStatus": (ctypes.c_uint, ctypes.c_uint),
    "glDrawBuffers": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glReadBuffer": (None, ctypes.c_uint),
    "glGenRenderbuffers": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glDeleteRenderbuffers": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glBindRenderbuffer": (None, ctypes.c_uint, ctypes.c_uint),
    "glRenderbufferStorage": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int, ctypes.c_int),
    "glGenTextures": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glDeleteTextures": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glBindTexture": (None, ctypes.c_uint, ctypes.c_uint),
    "glActiveTexture": (None, ctypes.c_uint),
    "glTexImage2D": (None, ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                     ctypes.c_int, ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p),
    "glTexImage1D": (None, ctypes.c_uint, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                     ctypes.c_uint, ctypes.c_uint, ctypes.c_void_p),
    "glTexParameteri": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int),
    "glClearBufferfv": (None, ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_float)),
    "glClearBufferiv": (None, ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_int)),
    "glClearBufferfi": (None, ctypes.c_uint, ctypes.c_int, ctypes.c_float, ctypes.c_int),
    "glViewport": (None, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int),
    "glReadPixels": (None, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_uint,
                     ctypes.c_uint, ctypes.c_void_p),
    "glPixelStorei": (None, ctypes.c_uint, ctypes.c_int),
    "glSamplerParameteri": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_int),
    "glSamplerParameterf": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_float),
    "glSamplerParameterfv": (None, ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_float)),
    "glFinish": (None,),
    "glGenQueries": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glDeleteQueries": (None, ctypes.c_int, ctypes.POINTER(ctypes.c_uint)),
    "glBeginQuery": (None, ctypes.c_uint, ctypes.c_uint),
    "glEndQuery": (None, ctypes.c_uint),
    "glGetQueryObjectui64v": (None, ctypes.c_uint, ctypes.c_uint, ctypes.POINTER(ctypes.c_uint64)),
    "glGetFramebufferAttachmentParameteriv": (None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint,
                                              ctypes.POINTER(ctypes.c_int)),
}

# GL_ARB_pipeline_statistics_query targets: what the GPU did, as counts.
PIPELINE_STATISTICS = {"vertex_shader_invocations": 0x82F0, "primitives_submitted": 0x82EF,
                       "clipping_output_primitives": 0x82F7,
                       "fragment_shader_invocations": 0x82F4}
QUERY_RESULT = 0x8866


class _GL:
    def __init__(self) -> None:
        self._lib: ctypes.CDLL | None = None

    def _load(self) -> ctypes.CDLL:
        if self._lib is None:
            names = ["libOpenGL.so.0", "libGL.so.1", ctypes.util.find_library("GL") or ""]
            last: Exception | None = None
            for n in names:
                if not n:
                    continue
                try:
                    self._lib = ctypes.CDLL(n)
                    break
                except OSError as e:
                    last = e
            if self._lib is None:
                raise OSError(f"cannot load the OpenGL dispatch library (libOpenGL.so.0 / "
                              f"libGL.so.1): {last}")
        return self._lib

    def __getattr__(self, name: str) -> Any:
        sig = _SIGS[name]
        fn = getattr(self._load(), name)
        fn.restype = sig[0]
        fn.argtypes = list(sig[1:])
        setattr(self, name, fn)
        return fn


GL = _GL()


def gen(kind: str) -> int:
    v = ctypes.c_uint(0)
    getattr(GL, f"glGen{kind}")(1, ctypes.byref(v))
    return int(v.value)


def delete(kind: str, name: int) -> None:
    v = ctypes.c_uint(name)
    getattr(GL, f"glDelete{kind}")(1, ctypes.byref(v))


def clear_color(draw_buffer: int, rgba: tuple[float, float, float, float]) -> None:
    arr = (ctypes.c_float * 4)(*rgba)
    GL.glClearBufferfv(COLOR, draw_buffer, arr)


def clear_depth(depth: float) -> None:
    arr = (ctypes.c_float * 1)(depth)
    GL.glClearBufferfv(DEPTH, 0, arr)


def clear_stencil(value: int) -> None:
    arr = (ctypes.c_int * 1)(value)
    GL.glClearBufferiv(STENCIL, 0, arr)


def draw_buffers(n: int) -> None:
    arr = (ctypes.c_uint * max(1, n))(*[COLOR_ATTACHMENT0 + i for i in range(max(1, n))])
    GL.glDrawBuffers(max(1, n), arr)


def read_rgba_f32(attachment: int, width: int, height: int) -> np.ndarray:
    """Read colour attachment ``attachment`` of the bound read framebuffer as float32 RGBA,
    rows in GL order (row 0 = window y 0 = the D3D top row under program.py's y flip)."""
    out = np.empty((height, width, 4), dtype=np.float32)
    GL.glReadBuffer(COLOR_ATTACHMENT0 + attachment)
    GL.glPixelStorei(PACK_ALIGNMENT, 1)
    GL.glReadPixels(0, 0, width, height, RGBA, FLOAT, out.ctypes.data_as(ctypes.c_void_p))
    return out


def depth_stencil_bits(fbo: int) -> tuple[int, int, bool, int]:
    """(depth bits, stencil bits, depth is float, glGet calls made) of framebuffer ``fbo``,
    bound to GL_READ_FRAMEBUFFER by the caller (the default framebuffer's GL_DEPTH/GL_STENCIL,
    an object's depth and stencil attachments); (0, 0, False, 1) where there is no depth
    buffer (its stencil then names no format). Only what tells the formats apart is read:
    the component type only at 32 depth bits (every float depth format has 32), the stencil
    size only where a stencil attachment is there. 1 call without depth, 3 to 5 with."""
    depth_att, stencil_att = (DEPTH, STENCIL) if fbo == 0 else (DEPTH_ATTACHMENT, 0x8D20)
    out = ctypes.c_int(0)
    calls = 0

    def get(att: int, pname: int) -> int:
        nonlocal calls
        calls += 1
        out.value = 0
        GL.glGetFramebufferAttachmentParameteriv(READ_FRAMEBUFFER, att, pname, ctypes.byref(out))
        return int(out.value)
    # OBJECT_TYPE NONE: no attachment, and every other query is an error (GL 3.3 9.2.3).
    if get(depth_att, 0x8CD0) == 0:
        return 0, 0, False, calls
    bits = get(depth_att, 0x8216)                              # ..._DEPTH_SIZE
    is_float = bits == 32 and get(depth_att, 0x8211) == FLOAT  # ..._COMPONENT_TYPE
    sbits = get(stencil_att, 0x8217) if get(stencil_att, 0x8CD0) != 0 else 0   # _STENCIL_SIZE
    return bits, sbits, is_float, calls


def pipeline_statistics(fn: Any) -> dict[str, int]:
    """Run ``fn()`` inside one GL_ARB_pipeline_statistics_query per ``PIPELINE_STATISTICS``
    target (they may be active together) and return the counts; waits for the results (for
    benchmarks and tests that compare the GPU work of two ways of drawing the same thing)."""
    ids = (ctypes.c_uint * len(PIPELINE_STATISTICS))()
    GL.glGenQueries(len(ids), ids)
    try:
        for i, target in enumerate(PIPELINE_STATISTICS.values()):
            GL.glBeginQuery(target, ids[i])
        try:
            fn()
        finally:
            for target in PIPELINE_STATISTICS.values():
                GL.glEndQuery(target)
        out = {}
        for i, name in enumerate(PIPELINE_STATISTICS):
            v = ctypes.c_uint64(0)
            GL.glGetQueryObjectui64v(ids[i], QUERY_RESULT, ctypes.byref(v))
            out[name] = int(v.value)
        return out
    finally:
        GL.glDeleteQueries(len(ids), ids)


def sampler_border(sampler_glo: int, rgba: tuple[float, float, float, float]) -> None:
    arr = (ctypes.c_float * 4)(*rgba)
    GL.glSamplerParameterfv(sampler_glo, TEXTURE_BORDER_COLOR, arr)


def clear_errors() -> None:
    """Drop errors left by earlier users of the context (glGetError reports the oldest
    pending error), so that ``check_error`` after an operation names that operation."""
    for _ in range(16):
        if not GL.glGetError():
            break


def check_error(what: str) -> None:
    err = GL.glGetError()
    if err:
        raise RuntimeError(f"OpenGL error 0x{err:04x} after {what}")
