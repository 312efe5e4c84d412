"""Accuracy against run time of a pass's pixel shader: the compiled GLSL on the GPU next to the
float64 interpreter, on exactly the same inputs.

Input:  an effect path, a technique and pass, a target size, a repetition count, a seed.
Output: ``AccuracyReport`` (``fxc.analysis.report``): GPU and wall time of the compiled pixel
        shader and its error against the float64 interpreter.

"Probe" mode, chosen because it is exact: the pass is lowered with the probe
(``lower_pass(probe=True)``: the GLSL writer declares each varying as a plain variable that
main() first reads with ``texelFetch`` from an RGBA32F texture at the pixel's own coordinate,
instead of interpolating it; the program's reflection, ``StageSource.probes``, names that
texture by the varying's semantic, and its vertex stage is one viewport-covering triangle).
This module spells no GLSL name of its own: every name it binds comes from the reflection
(tests/test_architecture.py). Every pixel of a WxH RGBA32F target then
runs the shader on exactly the float32 input values we chose (uniform in [-1, 1]; textures
random, sampled nearest with wrap on both sides), and the interpreter runs the entry on the
same values in float64 (the reference) and float32 (to separate rounding from formula error),
its lanes in the GPU's 2x2 quads (``_quad_order``) where W and H are even, so that ``ddx``/
``ddy``/``fwidth`` and discarded helper lanes follow the same rules as on the GPU.
The full-screen triangle is drawn ``reps`` times; GPU time is the median of
``ctx.query(time=True)`` (GL_TIME_ELAPSED), wall time the median of draw + ``ctx.finish()``;
both include the probe's texel fetches and the RGBA32F writes (a full-screen pass's cost, not
the ALU time alone).
Errors are over every non-discarded pixel and every component of each COLORn output: max
absolute, max relative (where |reference| > 1e-30) and max ULP, the distance in float32 steps
between the GPU value and the float32-rounded reference.
Invariant: the GL context that was current before (a host's, a test helper's) is current again
afterwards.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis import ulp as _ulp
from fxc.analysis.inputs import load, ordinary, ordinary_uniform, uniform_values
from fxc.analysis.interp import ImageSampler, Interpreter, InterpError
from fxc.analysis.report import AccuracyReport
from fxc.analysis.stages import input_name, pass_stages
from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.ir.stage import IOVar
from fxc.sema import types as T
from fxc.sema.check import CheckedModule
from fxc.sema.types import Numeric

CODES.update({
    "E0561": "accuracy check not available (no OpenGL context or the pass does not compile)",
})


def _probe_program(comp: Any, technique: str, pass_name: str) -> Any:
    """The pass compiled for the accuracy probe: the fragment stage reads each varying from a
    texture at its own pixel (``GlslOptions.probe_inputs``; ``StageSource.probes`` lists them)
    and the vertex stage is one viewport-covering triangle."""
    from fxc.back.glsl.program import lower_pass
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    return lower_pass(comp, technique, pass_name, "glsl330", d, probe=True)


def ulp_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Raw ULP distance on the conformance runner's monotonic float32 line (NaN not special-
    cased: callers compare only lanes finite on both sides)."""
    return np.abs(_ulp.ordered(a) - _ulp.ordered(b))


def _set_uniform(prog: Any, name: str, flat: np.ndarray, type_name: str) -> None:
    if name not in prog:
        return
    u = prog[name]
    fmt = getattr(u, "fmt", "") or ""
    if type_name.startswith("bool"):
        vals = [bool(x) for x in flat]
        u.value = vals[0] if len(vals) == 1 else tuple(vals)
        return
    dt = np.int32 if ("i" in fmt or type_name.startswith(("int", "uint"))) else np.float32
    data = np.ascontiguousarray(flat.astype(dt))
    need = u.array_length * u.dimension * 4 if hasattr(u, "dimension") else data.nbytes
    raw = data.tobytes()
    if len(raw) < need:
        raw += bytes(need - len(raw))
    u.write(raw[:need])


def accuracy(source: str | os.PathLike, technique: str, pass_name: str | None = None, *,
             size: tuple[int, int] = (128, 128), reps: int = 20, gpu: bool | None = None,
             defines: dict[str, str] | None = None, include_dirs: tuple[str, ...] = (),
             seed: int = 1) -> AccuracyReport:
    """Time the pass's compiled pixel shader and compare it with the float64 interpreter.

    Steps: pick the pass's pixel entry; choose float32 inputs per pixel (varyings, uniforms,
    textures); run the compiled GLSL on those exact inputs and time it (``_run_probe``); run
    the interpreter in float64 (the reference) and float32 (rounding alone); compare.
    """
    effect = load(os.fspath(source), defines, include_dirs)
    comp = effect._compilation
    pass_name = _pass_name(effect, comp, technique, pass_name)
    # The pass lowered once more for the interpreter: the same StageIR the probe's GLSL is
    # written from (fxc.ir.lower), so both run what lowering decided.
    stages = [ir for st, ir in pass_stages(comp, technique, pass_name) if st == "pixel"]
    if not stages:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0561", f"pass '{technique}/{pass_name}' has no pixel shader")
        raise FxcError(d)
    ir = stages[0]
    f = ir.entry
    program = _probe_program(comp, technique, pass_name)
    assert program.fragment is not None and program.vertex is not None
    w, h = size
    rng = np.random.default_rng(seed)
    cm: CheckedModule = comp.checked

    slots = [v for v in ir.inputs if isinstance(v.type, Numeric)]
    names = {v.semantic: input_name(ir, v) for v in slots}
    px, py, inputs = _probe_inputs(slots, w, h, rng)
    values = uniform_values(effect)
    flat_uniforms = _probe_uniforms(effect, program, values)
    textures = {s.texture or s.sampler: rng.uniform(0, 1, (16, 16, 4)).astype(np.float32)
                .astype(np.float64) for s in program.samplers}

    from fxc.runtime.context import shared_context  # type: ignore[import-not-found]
    glc = shared_context(gpu, current=False)
    run = _run_probe(glc, program, slots, inputs, flat_uniforms, textures, (w, h), reps)

    # The reference (float64) and the float32 interpreter on the same inputs, their lanes in
    # the GPU's 2x2 quads where the frame has whole quads, so that ddx/ddy (and the level of
    # implicit sampling) are the same differences of neighbouring pixels' inputs.
    order = _quad_order(w, h)

    def interp_run(precision: str) -> Any:
        it = Interpreter(cm, precision=precision, uniforms=values,
                         sampler=ImageSampler(images=textures, filter="nearest"), track=False)
        with np.errstate(all="ignore"):
            if order is None:
                return it.run(ir, inputs, w * h)
            res = it.run(ir, {k: np.asarray(v)[order] for k, v in inputs.items()}, w * h,
                         quads=True)
        back = np.empty_like(order)
        back[order] = np.arange(order.size)            # quad lane of each pixel
        res.outputs = {k: np.asarray(v)[back] for k, v in res.outputs.items()}
        res.discarded = res.discarded[back]
        return res
    try:
        ref = interp_run("float64")
        r32 = interp_run("float32")
    except InterpError as e:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0560", f"the reference interpreter cannot evaluate '{f.name}' "
                f"({technique}/{pass_name}): {e}", f.decl.name_span or f.decl.span)
        raise FxcError(d) from None
    cmp = _compare(run.colors, run.outputs, ref, r32, names, inputs, px, py)

    notes = []
    derivatives = sorted({i for g in ir.functions for i in g.intrinsics_used}
                         & _DERIVATIVES)
    if derivatives and order is None:
        # Lanes are independent pixels, not 2x2 quads: the interpreter's derivatives are 0.
        notes.append(f"uses {', '.join(derivatives)}: the reference takes derivatives as 0, so "
                     "outputs that depend on them are not comparable")
    if not run.gpu_ms:
        notes.append("GL_TIME_ELAPSED returned 0: GPU time not available on this context")
    if int(ref.discarded.sum()):
        notes.append(f"{int(ref.discarded.sum())} pixels discarded (not compared)")
    return AccuracyReport(comp.path, technique, pass_name, f.name, glc.describe(), glc.software,
                          (w, h), reps, float(np.median(run.gpu_ms)) if run.gpu_ms else None,
                          float(np.median(run.wall_ms)), int((~ref.discarded).sum()),
                          cmp.abs_max, cmp.rel_max, cmp.ulp_max, cmp.ulp_sum / max(cmp.count, 1),
                          cmp.f32_ulp, cmp.mismatch, cmp.worst, notes)


def _pass_name(effect: Any, comp: Any, technique: str, pass_name: str | None) -> str:
    """The named pass, or the technique's first; an unknown technique lists the known ones."""
    try:
        tech = effect.technique(technique)
    except KeyError:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0502", f"no technique '{technique}' (have: "
                f"{', '.join(t.name for t in effect.techniques)})")
        raise FxcError(d) from None
    return pass_name if pass_name is not None else tech.passes[0].name


_DERIVATIVES = {"ddx", "ddy", "fwidth", "ddx_coarse", "ddy_coarse", "ddx_fine", "ddy_fine"}


def _quad_order(w: int, h: int) -> np.ndarray | None:
    """The probe's pixels (lane y*w + x, y the GL row) in 2x2 quad lane order
    (``fxc.analysis.quad``: first row, then second; the emitted ddx/ddy take GL row 2j as the
    quad's first row, as the whole-technique reference does with the image's top row), or None
    where w or h is odd (no whole quads)."""
    if w % 2 or h % 2:
        return None
    qy, qx, k = np.meshgrid(np.arange(h // 2), np.arange(w // 2), np.arange(4), indexing="ij")
    return ((2 * qy + k // 2) * w + 2 * qx + k % 2).ravel()


def _probe_inputs(slots: list[IOVar], w: int, h: int, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Float32 input values per lane; pixel (x, y) is lane y*w + x (GL rows, bottom first)."""
    n = w * h
    xs, ys = np.meshgrid(np.arange(w), np.arange(h))
    px, py = xs.ravel().astype(np.float64), ys.ravel().astype(np.float64)
    inputs: dict[str, np.ndarray] = {}
    for s in slots:          # the built-ins as the IR names them (IOVar.builtin)
        if s.builtin == "vpos":
            inputs[s.semantic] = np.stack([px, py], axis=1)
        elif s.builtin == "frag_position":
            inputs[s.semantic] = np.stack([px + 0.5, py + 0.5, np.full(n, 0.5), np.ones(n)], 1)
        elif s.builtin == "vface":
            inputs[s.semantic] = np.ones((n, 1))
        else:
            inputs[s.semantic] = ordinary(s, rng, n).astype(np.float32).astype(np.float64)
    return px, py, inputs


def _probe_uniforms(effect: Any, program: Any, values: dict[str, Any]
                    ) -> dict[str, tuple[np.ndarray, str]]:
    """Flat values of the program's numeric uniforms (initial values, else ordinary ones);
    ``values`` is updated so the interpreter reads the same numbers."""
    cm: CheckedModule = effect._compilation.checked
    probe = Interpreter(cm)
    probe._begin(1)
    flat_uniforms: dict[str, tuple[np.ndarray, str]] = {}
    for u in program.uniforms:
        g = cm.globals.get(u.parameter)
        if g is None or not isinstance(g.type, (Numeric, T.ArrayType)):
            continue
        v = ordinary_uniform(probe, g, values)
        flat_uniforms[u.name] = (np.asarray(probe.flatten(v, g.type))[0].astype(np.float64),
                                 u.type)
        values[g.name] = flat_uniforms[u.name][0]
    return flat_uniforms


@dataclass(slots=True)
class _ProbeRun:
    colors: list[Any]                    # the program's COLORn outputs, by location
    outputs: dict[str, np.ndarray]       # semantic -> (n, 4) float32 read back
    gpu_ms: list[float]
    wall_ms: list[float]


def _run_probe(glc: Any, program: Any, slots: list[IOVar], inputs: dict[str, np.ndarray],
               flat_uniforms: dict[str, tuple[np.ndarray, str]],
               textures: dict[str, np.ndarray], size: tuple[int, int], reps: int) -> _ProbeRun:
    """Draw the probe version of the fragment shader ``reps`` times and read the outputs.

    moderngl draws into the *current* context: ours is made current for the GL work and the
    previously current one (a host's, a test helper's) is given back afterwards. A varying the
    pass's vertex stage does not write (``IOVar.missing``) is not an ``in`` of the fragment
    code and the interpreter reads it as (0, 0, 0, 1) too; ``inputs`` is set to that for the
    report.
    """
    import moderngl
    w, h = size
    n = w * h
    ctx = glc.ctx
    with glc.active():
        # Lowered with the probe (lower_pass(probe=True)): the varyings come from textures,
        # each named in the reflection with its semantic (StageSource.probes).
        fetched = {p.semantic: p for p in program.fragment.probes}
        prog = ctx.program(vertex_shader=program.vertex.code,
                           fragment_shader=program.fragment.code)
        for name, (flat, tname) in flat_uniforms.items():
            _set_uniform(prog, name, flat, tname)
        gl_objects: list[Any] = []

        def texture(data: bytes, tsize: tuple[int, int], dtype: str, unit: int) -> Any:
            t = ctx.texture(tsize, 4, data, dtype=dtype)
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            t.use(location=unit)
            gl_objects.append(t)
            return t

        unit = 0
        for s in program.samplers:
            img = textures[s.texture or s.sampler]
            t = texture(img.astype("f4").tobytes(), (img.shape[1], img.shape[0]), "f4", s.unit)
            t.repeat_x = t.repeat_y = True
            if s.name in prog:
                prog[s.name].value = s.unit
            unit = max(unit, s.unit + 1)
        for s in slots:
            if s.missing:      # what the shader reads (the IR's record), for the report
                k = T.flat_size(s.type)
                inputs[s.semantic] = np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0])[:k], (n, k))
        for sem, probe in fetched.items():
            data = np.zeros((n, 4), np.float64)
            data[:, 3] = 1.0
            if sem in inputs:
                a = inputs[sem]
                data[:, :a.shape[1]] = a
            dtype = "i4" if probe.integer else "f4"
            texture(data.astype(dtype).tobytes(), (w, h), dtype, unit)
            if probe.texture in prog:
                prog[probe.texture].value = unit
            unit += 1
        outs = sorted(program.outputs, key=lambda o: o.location)
        colors = [o for o in outs if o.semantic.startswith("COLOR")]
        attachments = [ctx.renderbuffer((w, h), 4, dtype="f4") for _ in colors] or \
            [ctx.renderbuffer((w, h), 4, dtype="f4")]
        depth = ctx.depth_renderbuffer((w, h))
        fbo = ctx.framebuffer(attachments, depth)
        gl_objects += attachments + [depth, fbo]
        vao = ctx.vertex_array(prog, [])
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        gpu_ms, wall_ms = _timed_draws(ctx, fbo, vao, reps)
        outputs = {o.semantic: np.frombuffer(fbo.read(components=4, dtype="f4", attachment=i),
                                             np.float32).reshape(n, 4)
                   for i, o in enumerate(colors)}
        for o in gl_objects + [vao, prog]:
            o.release()
    return _ProbeRun(colors, outputs, gpu_ms, wall_ms)


def _timed_draws(ctx: Any, fbo: Any, vao: Any, reps: int) -> tuple[list[float], list[float]]:
    """``reps`` timed draws after two warm-up draws (shader compile, first upload): GPU time
    from GL_TIME_ELAPSED queries (empty when the context reports 0) and wall time, in ms."""
    import moderngl
    sentinel = -12345.0
    gpu_ms: list[float] = []
    wall_ms: list[float] = []
    for i in range(reps + 2):
        fbo.clear(sentinel, sentinel, sentinel, sentinel)
        ctx.finish()
        q = ctx.query(time=True)
        t0 = time.perf_counter()
        with q:
            vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.finish()
        t1 = time.perf_counter()
        if i >= 2:
            wall_ms.append((t1 - t0) * 1e3)
            if q.elapsed:
                gpu_ms.append(q.elapsed / 1e6)
    return gpu_ms, wall_ms


@dataclass(slots=True)
class _Comparison:
    abs_max: float = 0.0
    rel_max: float = 0.0
    ulp_max: int = 0
    ulp_sum: float = 0.0
    count: int = 0
    f32_ulp: int = 0
    mismatch: int = 0                    # lanes finite on one side, not on the other
    worst: dict[str, Any] = field(default_factory=dict)


def _compare(colors: list[Any], gpu_out: dict[str, np.ndarray], ref: Any, r32: Any,
             names: dict[str, str], inputs: dict[str, np.ndarray], px: np.ndarray,
             py: np.ndarray) -> _Comparison:
    """GPU outputs against the float64 reference (and the float32 interpreter's own error)."""
    c = _Comparison()
    keep = ~ref.discarded
    for o in colors:
        k = T.flat_size(T.parse_builtin(o.type) or T.vec("float", 4))
        gv = gpu_out[o.semantic][:, :k].astype(np.float64)
        r = np.asarray(ref.outputs[o.semantic], np.float64)[:, :k]
        r3 = np.asarray(r32.outputs[o.semantic], np.float64)[:, :k]
        fin_r, fin_g = np.isfinite(r), np.isfinite(gv)
        c.mismatch += int((keep[:, None] & (fin_r != fin_g)).any(axis=1).sum())
        ok = keep[:, None] & fin_r & fin_g
        if not ok.any():
            continue
        err = np.abs(gv - r)
        ulp = ulp_distance(gv, r.astype(np.float32))
        ulp3 = ulp_distance(r3, r.astype(np.float32))
        with np.errstate(all="ignore"):
            rel = np.where(np.abs(r) > 1e-30, err / np.abs(r), 0.0)
        c.abs_max = max(c.abs_max, float(err[ok].max()))
        c.rel_max = max(c.rel_max, float(rel[ok].max()))
        c.f32_ulp = max(c.f32_ulp, int(ulp3[ok & np.isfinite(r3)].max(initial=0)))
        c.ulp_sum += float(ulp[ok].sum())
        c.count += int(ok.sum())
        u = np.where(ok, ulp, -1)
        lane, comp_i = np.unravel_index(int(np.argmax(u)), u.shape)
        worst_ulp = int(u[lane, comp_i])
        if worst_ulp >= c.ulp_max and (not c.worst or worst_ulp > c.ulp_max
                                       or err[lane, comp_i] > c.worst.get("abs", 0)):
            c.ulp_max = worst_ulp
            c.worst = {"output": o.semantic, "component": "xyzw"[comp_i],
                       "pixel": [int(px[lane]), int(py[lane])], "gpu": float(gv[lane, comp_i]),
                       "reference": float(r[lane, comp_i]), "abs": float(err[lane, comp_i]),
                       "ulp": worst_ulp,
                       "inputs": {name: [float(x) for x in inputs[sem][lane]]
                                  for sem, name in names.items()}}
    return c

