"""Execution-test helper: compile HLSL with fxc, draw one full-screen triangle on a headless
moderngl (EGL, llvmpipe here) context into an RGBA32F target, read the pixels back.

Input:  HLSL text (a pixel entry, or a technique/pass of an effect), uniform values by HLSL
        parameter name (matrices in HLSL's row-vector convention, uploaded as C-order bytes
        as fxc/program.py says), textures as numpy arrays (top row first).
Output: ``numpy`` array (H, W, 4) float32, row 0 = the top of the D3D image.

The GL context is the runtime's shared one (``fxc.runtime.context.shared_context``: one per
process, which the runtime tests use too). moderngl draws into whichever context is *current*,
and other code (the runtime, a second context) changes that, so every use here runs inside
``GLContext.active()``; ``context()`` makes it current for callers that use it directly.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from fxc import api
from fxc.diagnostics import Diagnostics
from fxc.back.glsl.program import lower_entry, lower_pass
from fxc.program import Program

def gl_context() -> Any:
    """The shared ``GLContext`` (not made current: use ``with gl_context().active():``)."""
    from fxc.runtime.context import shared_context
    return shared_context(current=False)


def context() -> Any:
    """The shared moderngl context, made current (for a direct ``ctx.program(...)``)."""
    glc = gl_context()
    glc.make_current()
    return glc.ctx


def compile_entry(source: str, entry: str = "main", profile: str = "ps_3_0") -> Program:
    comp = api.front_end(source, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    return lower_entry(comp, entry, profile, "glsl330", d)


def compile_pass(source: str, technique: str, pass_name: str) -> Program:
    comp = api.front_end(source, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    return lower_pass(comp, technique, pass_name, "glsl330", d)


def _set_uniform(prog: Any, name: str, value: Any) -> None:
    if name not in prog:
        return
    u = prog[name]
    arr = np.asarray(value)
    if arr.dtype == np.bool_ or isinstance(value, bool):
        u.value = bool(value) if arr.size == 1 else tuple(bool(x) for x in arr.ravel())
        return
    kind = getattr(u, "fmt", "") or ""
    if "I" in kind:                    # uint, uvecN
        data = arr.astype(np.int64).astype(np.uint32)
    elif "i" in kind:
        data = arr.astype(np.int32)
    else:
        data = arr.astype(np.float32)
    u.write(np.ascontiguousarray(data).tobytes())


def run(program: Program, size: tuple[int, int] = (4, 4), uniforms: dict[str, Any] | None = None,
        textures: dict[str, np.ndarray] | None = None, clear: tuple[float, ...] = (0, 0, 0, 0),
        filter: str = "nearest", positions: np.ndarray | None = None,
        mipmaps: bool = False) -> np.ndarray:
    """Draw ``program`` over the whole target; ``textures`` by effect sampler or texture name."""
    glc = gl_context()
    with glc.active():
        return _run(glc.ctx, program, size, uniforms, textures, clear, filter, positions,
                    mipmaps)


def _run(ctx: Any, program: Program, size: tuple[int, int], uniforms: dict[str, Any] | None,
         textures: dict[str, np.ndarray] | None, clear: tuple[float, ...], filter: str,
         positions: np.ndarray | None, mipmaps: bool) -> np.ndarray:
    import moderngl
    w, h = size
    assert program.vertex is not None and program.fragment is not None
    prog = ctx.program(vertex_shader=program.vertex.code, fragment_shader=program.fragment.code)
    adjust = (1.0 / w, -1.0 / h, 0.0, 0.0) if program.half_pixel else (0.0, 0.0, 0.0, 0.0)
    if "fxc_PixelAdjust" in prog:
        prog["fxc_PixelAdjust"].value = adjust
    by_param = {u.parameter: u for u in program.uniforms}
    for k, v in (uniforms or {}).items():
        u = by_param.get(k)
        _set_uniform(prog, u.name if u else k, v)
    texs = []
    # The context is shared with runtime tests, whose sampler objects may still be bound to
    # these units; a bound sampler object overrides the texture's own filter (GL 3.3 sec. 3.8.2).
    ctx.clear_samplers(0, 16)
    for s in program.samplers:
        img = None
        for key in (s.sampler, s.texture, s.name):
            if textures and key in textures:
                img = textures[key]
        if img is None:
            continue
        img = np.ascontiguousarray(img, dtype=np.float32)
        th, tw = img.shape[:2]
        t = ctx.texture((tw, th), 4, img.tobytes(), dtype="f4")
        if mipmaps:
            t.build_mipmaps()
            t.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        else:
            t.filter = (moderngl.LINEAR, moderngl.LINEAR) if filter == "linear" else \
                (moderngl.NEAREST, moderngl.NEAREST)
        t.repeat_x = t.repeat_y = False
        t.use(s.unit)
        if s.name in prog:
            prog[s.name].value = s.unit
        texs.append(t)
    if positions is None:
        positions = np.array([[-1, -1, 0.5, 1], [3, -1, 0.5, 1], [-1, 3, 0.5, 1]], "f4")
    vbo = ctx.buffer(np.ascontiguousarray(positions, dtype="f4").tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "4f", "a_POSITION0")])
    fbo = ctx.framebuffer(color_attachments=[ctx.texture((w, h), 4, dtype="f4")])
    fbo.use()
    ctx.viewport = (0, 0, w, h)
    ctx.disable(moderngl.CULL_FACE | moderngl.DEPTH_TEST | moderngl.BLEND)
    fbo.clear(*clear)
    vao.render(moderngl.TRIANGLES)
    data = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32).reshape(h, w, 4)
    for o in [vao, vbo, fbo, prog, *texs]:
        o.release()
    return data.copy()


def run_ps(source: str, entry: str = "main", profile: str = "ps_3_0", **kw: Any) -> np.ndarray:
    return run(compile_entry(source, entry, profile), **kw)


def assert_gpu_matches_interpreter(source: str, u: tuple[float, ...], profile: str = "ps_4_0",
                                   rtol: float = 1e-6) -> None:
    """``main`` of ``source`` (reading ``float4 u``) drawn on GL and run by the float64
    interpreter agree on one pixel: the writer and the interpreter read the same program."""
    from fxc.analysis.interp import Interpreter
    from fxc.analysis.stages import entry_stage
    gpu = run(compile_entry(source, "main", profile), size=(1, 1),
              uniforms={"u": np.array(u, np.float32)})[0, 0]
    comp = api.front_end(source, path="t.fx")
    it = Interpreter(comp.checked, uniforms={"u": np.array(u)}, track=False)
    ref = it.run(entry_stage(comp, "main", profile), {}, 1).outputs["COLOR0"][0]
    np.testing.assert_allclose(gpu, ref, rtol=rtol, atol=0)


def glslang_ok(code: str, stage: str) -> tuple[bool, str]:
    """Validate GLSL with glslangValidator (stage 'vert' or 'frag')."""
    import subprocess
    r = subprocess.run(["glslangValidator", "--stdin", "-S", stage], input=code, text=True,
                       capture_output=True)
    return r.returncode == 0, r.stdout + r.stderr
