"""The runtime inside a host program against hand-written moderngl, same run, same context.

Two workloads, each at 1920x1080 and 3840x2160, drawn into a host texture every frame:
- **bloom**: ``samples/bloom.fx`` through ``tech.render_to(dest, input=scene_texture)``, and a
  hand-written moderngl bloom with the same passes, taps, formats and clears: the scene copied
  into ScnMap (A8R8G8B8, cleared with its depth buffer first, as the technique's script does;
  DEPTH24 on both sides: the effect's D24S8 gets no stencil plane, no pass uses stencil),
  bright pass into a quarter-size RGBA8 target, 7-tap horizontal and vertical blurs between two
  quarter-size targets (two programs, the texel step computed per pixel from the viewport size,
  as the effect's BloomBlurPS), composite into the destination; bilinear clamped samplers.
- **phong**: ``samples/phong.fx`` on the Utah teapot (``render_to(fbo, mesh="teapot")``) and a
  hand-written per-pixel Phong with the same vertex and pixel formulas, the same mesh buffers,
  depth test, clear and back-face culling.

Per frame: GPU time (a GL_TIME_ELAPSED query around the frame), wall time (the frame's calls
plus ``glFinish``) and the time of the calls alone (Python plus the driver's command building:
what a GPU-bound frame hides and a fast GPU exposes), medians over the frames after two warm-up frames; the runtime's counters
(draws, clears, GL state changes, glGet calls, restores of the host's state, SAS script
commands interpreted, masked depth-stencil clears) next to the hand-written code's own count of the same calls, and the GPU's
own count of the work of one frame of each (fragment and vertex shader invocations, pipeline
statistics queries). Prints a Markdown table (benches/README.md has one).

    .venv/bin/python benches/bench_host.py [--frames N] [--sizes 1920x1080,3840x2160]
        [--origin upper-left|lower-left]

``--origin`` (``render_to``'s, default upper-left: D3D's order, what every tree measures, so
``--tree`` rows compare): with lower-left (the runtime's default, a destination shown the GL
way) the runtime draws its passes into the destination with glClipControl(GL_UPPER_LEFT), and
the hand-written code does the same around its pass into the destination (two calls, counted).
"""
from __future__ import annotations

import argparse
import os
import pathlib
import statistics
import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import moderngl
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
# --tree DIR: measure another checkout's runtime (its fxc and samples) with this bench, e.g. a
# `git worktree add --detach DIR COMMIT` of the commit before a change: before and after in
# one table, same code measuring both. Read before fxc is imported.
if "--tree" in sys.argv:
    ROOT = pathlib.Path(sys.argv[sys.argv.index("--tree") + 1]).resolve()
sys.path.insert(0, str(ROOT))

from fxc.runtime import Runtime  # noqa: E402
from fxc.runtime.gl import pipeline_statistics  # noqa: E402
from fxc.runtime.geometry import get_mesh  # noqa: E402
from fxc.runtime.semantics import look_at_lh, perspective_fov_lh  # noqa: E402
from fxc.runtime import gl as _gl  # noqa: E402

# GL_UPPER_LEFT / GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE (ARB_clip_control).
_gl._SIGS.setdefault("glClipControl", (None, _gl.ctypes.c_uint, _gl.ctypes.c_uint))
ORIGIN = "upper-left"       # --origin


def clip_origin(upper: bool) -> None:
    """The hand-written code's clip control around its pass into a bottom-up destination."""
    _gl.GL.glClipControl(0x8CA2 if upper else 0x8CA1, 0x935E)


def origin_kw() -> dict:
    """``origin=`` where the measured tree's render_to has it (older trees: upper-left only)."""
    import inspect
    try:
        from fxc.runtime.technique_run import TechniqueRun
    except ImportError:                  # trees before session 6 kept it in render.py
        from fxc.runtime.render import TechniqueRun  # type: ignore[no-redef]
    if "origin" in inspect.signature(TechniqueRun.render_to).parameters:
        return {"origin": ORIGIN}
    if ORIGIN != "upper-left":
        raise SystemExit(f"--origin {ORIGIN}: the tree's render_to has no origin")
    return {}

QUAD_VS = """#version 330
const vec2 P[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
uniform vec2 px;     // one pixel of the target in clip units / 2: (1/W, 1/H); 0 for the copy
uniform vec2 half_texel;   // QuadTexelOffset / (ViewportPixelSize * scale), as the effect's VS
out vec2 uv;
void main() {
    // As the effect's vs_2_0 quads: the quad moved by D3D9's half pixel (fxc_PixelAdjust),
    // and the UV moved back by half a texel (QuadTexelOffset), so that GL pixel centres
    // (i + 0.5) / W sample texel centres. The runtime's copy into ScnMap has no shift (px 0).
    // GL row 0 = the D3D top row, as the runtime stores.
    vec2 p = P[gl_VertexID];
    uv = p * 0.5 + 0.5 + half_texel;
    gl_Position = vec4(p + px, 0.0, 1.0);
}"""
# The copies are same-size texel fetches, as the runtime's blit does them (and as a GL
# programmer would write an exact copy): uv lands on texel centres here, so uv * size is the
# texel's index plus one half.
COPY_FS = """#version 330
uniform sampler2D src; in vec2 uv; out vec4 o;
void main() { o = texelFetch(src, ivec2(uv * vec2(textureSize(src, 0))), 0); }"""
# --origin lower-left: the host's scene is bottom-up, ScnMap top-down (the runtime turns it
# over where ScriptExternal copies it, from the pixel position, as this does).
COPY_FLIP_FS = """#version 330
uniform sampler2D src; uniform vec2 size; out vec4 o;
void main() { o = texelFetch(src, ivec2(int(gl_FragCoord.x), int(size.y) - 1 - int(gl_FragCoord.y)), 0); }"""
BRIGHT_FS = """#version 330
uniform sampler2D scn; uniform float threshold; in vec2 uv; out vec4 o;
void main() {
    vec3 c = texture(scn, uv).rgb;
    float y = dot(c, vec3(0.299, 0.587, 0.114));
    o = vec4(c * clamp((y - threshold) / (1.0 - threshold), 0.0, 1.0), 1.0);
}"""
# As bloom.fx's BloomBlurPS: the step from the viewport size per pixel, the direction a
# constant of each of the two programs (the effect compiles BlurH and BlurV separately).
BLUR_FS = """#version 330
uniform sampler2D src; uniform vec2 vps; in vec2 uv; out vec4 o;
const float w[7] = float[7](0.05, 0.1, 0.2, 0.3, 0.2, 0.1, 0.05);
void main() {
    vec2 step_ = vec2(DIR) / (vps * 0.25);
    vec4 s = vec4(0.0);
    for (int i = 0; i < 7; i++) s += w[i] * texture(src, uv + float(i - 3) * step_);
    o = s;
}"""
COMPOSITE_FS = """#version 330
uniform sampler2D scn; uniform sampler2D bloom; uniform float scene_k; uniform float bloom_k;
in vec2 uv; out vec4 o;
void main() {
    vec4 s = texture(scn, uv);
    o = vec4(scene_k * s.rgb + bloom_k * texture(bloom, uv).rgb, s.a);
}"""
PHONG_VS = """#version 330
in vec4 position; in vec3 normal;
uniform mat4 WVP; uniform mat4 W; uniform mat4 V; uniform mat4 WV; uniform vec3 eye; uniform vec3 light;
uniform vec2 adj;            // D3D9 half-pixel offset (1/W, -1/H), as fxc_PixelAdjust
out vec3 n; out vec3 l; out vec3 e;
void main() {
    vec4 wp = W * position;               // matrices uploaded as HLSL row-vector C-order bytes
    n = mat3(WV) * normal;
    e = mat3(V) * (eye - wp.xyz);
    l = mat3(V) * (light - wp.xyz);
    vec4 p = WVP * position;
    p.xy += adj * p.w;
    gl_Position = vec4(p.x, -p.y, 2.0 * p.z - p.w, p.w);   // D3D clip -> GL, y flipped
}"""
PHONG_FS = """#version 330
in vec3 n; in vec3 l; in vec3 e; out vec4 o;
uniform vec3 ambient; uniform vec3 lcolor; uniform vec3 mcolor; uniform float kd; uniform float ks;
uniform float shin;
void main() {
    vec3 N = normalize(n), L = normalize(l), E = normalize(e);
    vec3 R = reflect(-L, N);
    float d = clamp(dot(N, L), 0.0, 1.0);
    float s = pow(clamp(dot(E, R), 0.0, 1.0), shin);
    o = vec4(s * ks * lcolor + mcolor * (ambient + d * kd * lcolor), 1.0);
}"""


@dataclass
class Count:
    """The hand-written code's own count of the calls the runtime counts."""
    draws: int = 0
    clears: int = 0
    state_changes: int = 0


@dataclass
class Result:
    gpu_ms: list[float] = field(default_factory=list)
    wall_ms: list[float] = field(default_factory=list)
    issue_ms: list[float] = field(default_factory=list)   # the calls alone, before glFinish
    per_frame: dict[str, int] = field(default_factory=dict)


def measure(ctx: moderngl.Context, frames: int, *fns: Callable[[], None]) -> list[Result]:
    """Frames of each function, interleaved (a b a b ...), so that load on a shared machine
    falls on both alike."""
    q = ctx.query(time=True)
    out = [Result() for _ in fns]
    for i in range(frames + 2):
        for f, r in zip(fns, out):
            ctx.finish()
            t0 = time.perf_counter()
            with q:
                f()
            issued = (time.perf_counter() - t0) * 1000.0
            ctx.finish()
            wall = (time.perf_counter() - t0) * 1000.0
            if i >= 2:
                r.gpu_ms.append(q.elapsed / 1e6)
                r.wall_ms.append(wall)
                r.issue_ms.append(issued)
    return out


class HandBloom:
    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], scene: moderngl.Texture,
                 dest: moderngl.Texture) -> None:
        w, h = size
        q = (max(1, int(w * 0.25)), max(1, int(h * 0.25)))
        self.ctx, self.size, self.q, self.scene = ctx, size, q, scene
        self.count = Count()
        self.scn = ctx.texture(size, 4)
        # DEPTH24, as the runtime allocates the effect's D24S8 DepthBuffer: no pass of
        # bloom.fx enables stencil, so it gets no stencil plane (fxc/runtime/targets.py).
        self.depth = ctx.depth_texture(size)
        self.b1, self.b2 = ctx.texture(q, 4), ctx.texture(q, 4)
        self.f_scn = ctx.framebuffer([self.scn], self.depth)
        self.f_b1, self.f_b2 = ctx.framebuffer([self.b1]), ctx.framebuffer([self.b2])
        self.f_dest = ctx.framebuffer([dest])
        prog = lambda fs: ctx.program(vertex_shader=QUAD_VS, fragment_shader=fs)  # noqa: E731
        self.copy, self.bright, self.comp = prog(COPY_FS), prog(BRIGHT_FS), prog(COMPOSITE_FS)
        if ORIGIN == "lower-left":
            self.copy = prog(COPY_FLIP_FS)
            self.copy["size"].value = (float(w), float(h))
        self.blur_h = prog(BLUR_FS.replace("DIR", "1.0, 0.0"))
        self.blur_v = prog(BLUR_FS.replace("DIR", "0.0, 1.0"))
        self.vaos = {p: ctx.vertex_array(p, []) for p in (self.copy, self.bright, self.blur_h,
                                                           self.blur_v, self.comp)}
        self.smp = ctx.sampler(filter=(moderngl.LINEAR, moderngl.LINEAR), repeat_x=False,
                               repeat_y=False)
        self.bright["threshold"].value = 0.7
        self.comp["scene_k"].value, self.comp["bloom_k"].value = 0.8, 1.0
        self.comp["scn"].value, self.comp["bloom"].value = 0, 1
        for b in (self.blur_h, self.blur_v):
            b["vps"].value = (float(w), float(h))
        if ORIGIN != "lower-left":
            self.copy["px"].value = self.copy["half_texel"].value = (0.0, 0.0)
        for p in (self.bright, self.blur_h, self.blur_v):
            p["px"].value = (1.0 / q[0], 1.0 / q[1])
            p["half_texel"].value = (0.5 / (w * 0.25), 0.5 / (h * 0.25))   # ScaledQuadVS
        self.comp["px"].value = (1.0 / w, 1.0 / h)
        self.comp["half_texel"].value = (0.5 / w, 0.5 / h)                 # ScreenQuadVS

    def _pass(self, fbo: moderngl.Framebuffer, prog: moderngl.Program,
              texs: list[moderngl.Texture]) -> None:
        c = self.count
        fbo.use()                                   # bind + viewport
        c.state_changes += 2
        for unit, t in enumerate(texs):
            t.use(unit)
            self.smp.use(unit)
            c.state_changes += 2
        self.vaos[prog].render(moderngl.TRIANGLE_STRIP, vertices=4)
        c.draws += 1

    def frame(self) -> None:
        c = self.count
        self.ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        c.state_changes += 3
        self.f_scn.use()
        c.state_changes += 2
        self.f_scn.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)   # Clear=Color; Clear=Depth
        c.clears += 2
        self._pass(self.f_scn, self.copy, [self.scene])    # ScriptExternal: the host's scene
        self._pass(self.f_b1, self.bright, [self.scn])
        self._pass(self.f_b2, self.blur_h, [self.b1])
        self._pass(self.f_b1, self.blur_v, [self.b2])
        if ORIGIN == "lower-left":
            clip_origin(True)
            c.state_changes += 1
        self._pass(self.f_dest, self.comp, [self.scn, self.b1])
        if ORIGIN == "lower-left":
            clip_origin(False)
            c.state_changes += 1


def _mat(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m, np.float32).tobytes()


class HandPhong:
    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], fbo: moderngl.Framebuffer):
        self.ctx, self.fbo, self.count = ctx, fbo, Count()
        mesh = get_mesh("teapot")
        self.prog = ctx.program(vertex_shader=PHONG_VS, fragment_shader=PHONG_FS)
        vb = ctx.buffer(mesh.attributes["POSITION0"].tobytes())
        nb = ctx.buffer(mesh.attributes["NORMAL0"].tobytes())
        ib = ctx.buffer(mesh.indices.astype(np.uint32).tobytes())
        self.vao = ctx.vertex_array(self.prog, [(vb, "4f", "position"), (nb, "3f", "normal")], ib,
                                    index_element_size=4)
        eye = (0.0, 0.0, -3.0)
        view = look_at_lh(eye, (0, 0, 0), (0, 1, 0))
        proj = perspective_fov_lh(np.radians(45.0), size[0] / size[1], 0.1, 100.0)
        world = np.identity(4)
        for name, m in (("W", world), ("V", view), ("WV", world @ view),
                        ("WVP", world @ view @ proj)):
            self.prog[name].write(_mat(m))
        self.prog["eye"].value = eye
        self.prog["adj"].value = (1.0 / size[0], -1.0 / size[1])
        self.prog["light"].value = (2.0, 2.0, -3.0)
        self.prog["ambient"].value = (0.1, 0.1, 0.1)
        self.prog["lcolor"].value = (1.0, 1.0, 1.0)
        self.prog["mcolor"].value = (0.8, 0.2, 0.2)
        self.prog["kd"].value, self.prog["ks"].value, self.prog["shin"].value = 0.9, 0.6, 32.0

    def frame(self) -> None:
        c, ctx = self.count, self.ctx
        self.fbo.use()
        c.state_changes += 2
        self.fbo.clear(0.2, 0.2, 0.25, 1.0, depth=1.0)
        c.clears += 2
        ctx.enable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        c.state_changes += 4
        if ORIGIN == "lower-left":
            clip_origin(True)
            c.state_changes += 1
        self.vao.render()
        c.draws += 1
        if ORIGIN == "lower-left":
            clip_origin(False)
            c.state_changes += 1


def per_frame(before: dict[str, int], after: dict[str, int], frames: int) -> dict[str, int]:
    return {k: (after[k] - before[k]) // frames for k in after}


def run_size(ctx: moderngl.Context, rt: Runtime, size: tuple[int, int], frames: int) -> list[str]:
    rows = []
    w, h = size
    rng = np.random.default_rng(1)
    scene = ctx.texture(size, 4, (rng.random((h, w, 4)) * 255).astype(np.uint8).tobytes())
    # --- bloom ---
    dest = ctx.texture(size, 4)
    hand = HandBloom(ctx, size, scene, dest)
    tech = rt.load(ROOT / "samples" / "bloom.fx").technique("Bloom")
    dest_rt = ctx.texture(size, 4)
    kw = origin_kw()
    tech.render_to(dest_rt, input=scene, **kw)     # allocate before timing
    c0 = rt.counters.as_dict()
    h0 = Count()
    hand.count = h0
    r_rt, r_hand = measure(ctx, frames, lambda: tech.render_to(dest_rt, input=scene, **kw),
                           hand.frame)
    c1 = rt.counters.as_dict()
    n = frames + 2
    diff = np.abs(np.frombuffer(dest.read(), np.uint8).astype(int)
                  - np.frombuffer(dest_rt.read(), np.uint8).astype(int)).max()
    hand.count = Count()                           # the counted frame is not a timed one
    work = gpu_work(ctx, lambda: tech.render_to(dest_rt, input=scene, **kw), hand.frame)
    rows.append(row("bloom", size, r_rt, r_hand, per_frame(c0, c1, n), h0, n, int(diff), work))
    # --- phong ---
    color = ctx.texture(size, 4)
    fbo = ctx.framebuffer([color], ctx.depth_texture(size))
    hp = HandPhong(ctx, size, fbo)
    color_rt = ctx.texture(size, 4)
    fbo_rt = ctx.framebuffer([color_rt], ctx.depth_texture(size))
    fx = rt.load(ROOT / "samples" / "phong.fx")
    ph = fx.technique("Lighting")
    ph.render_to(fbo_rt, mesh="teapot", clear=(0.2, 0.2, 0.25, 1.0), **kw)
    c0 = rt.counters.as_dict()
    h0 = Count()
    hp.count = h0
    r_rt, r_hand = measure(ctx, frames, lambda: ph.render_to(fbo_rt, mesh="teapot",
                                                             clear=(0.2, 0.2, 0.25, 1.0), **kw),
                           hp.frame)
    c1 = rt.counters.as_dict()
    diff = np.abs(np.frombuffer(color.read(), np.uint8).astype(int)
                  - np.frombuffer(color_rt.read(), np.uint8).astype(int)).max()
    hp.count = Count()
    work = gpu_work(ctx, lambda: ph.render_to(fbo_rt, mesh="teapot", clear=(0.2, 0.2, 0.25, 1.0),
                                              **kw),
                    hp.frame)
    rows.append(row("phong (teapot)", size, r_rt, r_hand, per_frame(c0, c1, n), h0, n, int(diff),
                    work))
    return rows


def gpu_work(ctx: moderngl.Context, *fns: Callable[[], None]) -> str:
    """One more frame of each, counted by pipeline statistics queries: "fragment shader
    invocations fxc/hand, vertex shader invocations fxc/hand", or "n/a" without the extension
    (core in GL 4.6)."""
    if "GL_ARB_pipeline_statistics_query" not in ctx.extensions and ctx.version_code < 460:
        return "n/a"
    try:
        a, b = (pipeline_statistics(f) for f in fns)
    except Exception:  # noqa: BLE001 - a driver without the queries' entry points
        return "n/a"
    return (f"{a['fragment_shader_invocations']} / {b['fragment_shader_invocations']}; "
            f"{a['vertex_shader_invocations']} / {b['vertex_shader_invocations']}")


def row(name: str, size: tuple[int, int], rt: Result, hand: Result, counts: dict[str, int],
        hc: Count, n: int, diff: int, work: str) -> str:
    g_rt, g_h = statistics.median(rt.gpu_ms), statistics.median(hand.gpu_ms)
    w_rt, w_h = statistics.median(rt.wall_ms), statistics.median(hand.wall_ms)
    i_rt, i_h = statistics.median(rt.issue_ms), statistics.median(hand.issue_ms)
    return (f"| {name} | {size[0]}x{size[1]} | {g_rt:.2f} | {g_h:.2f} | {g_rt / g_h:.3f} | "
            f"{w_rt:.2f} | {w_h:.2f} | {w_rt / w_h:.3f} | {i_rt:.2f} / {i_h:.2f} | "
            f"{counts['draws']} / {hc.draws // n} | "
            f"{counts['clears']} ({counts['masked_clears']} masked) / {hc.clears // n} | "
            f"{counts['script_commands']} | {counts['state_changes']} / "
            f"{hc.state_changes // n} | "
            f"{counts['gl_gets'] if 'gl_gets' in counts else str(counts['queries']) + ' reads'} | "
            f"{counts['restores']} | {counts['uniform_uploads']} | "
            f"{counts['textures_allocated']} | {work} | {diff} |")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    quick = os.environ.get("FXC_BENCH_QUICK") == "1"
    ap.add_argument("--frames", type=int, default=3 if quick else 10)
    ap.add_argument("--sizes", default="640x360" if quick else "1920x1080,3840x2160")
    ap.add_argument("--tree", default=None,
                    help="a checkout whose fxc runtime and samples to measure (default: this one)")
    ap.add_argument("--no-restore", action="store_true",
                    help="Runtime(ctx, restore_state=False): no glGet, no restore of host state")
    ap.add_argument("--origin", choices=("upper-left", "lower-left"), default="upper-left",
                    help="render_to's origin (lower-left: the hand-written code draws into the "
                         "destination with glClipControl(GL_UPPER_LEFT), as the runtime does)")
    args = ap.parse_args(argv)
    global ORIGIN
    ORIGIN = args.origin
    ctx = moderngl.create_standalone_context(backend="egl", require=330)
    with ctx:
        rt = Runtime(ctx=ctx, restore_state=not args.no_restore)
        print(f"## bench_host: the runtime in a host context vs hand-written moderngl\n\n"
              f"device: {rt.renderer}; {args.frames} frames per row (medians), after 2 warm-up "
              f"frames; restore_state={not args.no_restore}; origin={ORIGIN}; tree {ROOT}\n")
        print("| workload | size | GPU ms fxc | GPU ms hand | GPU ratio | wall ms fxc | "
              "wall ms hand | wall ratio | calls ms fxc/hand | draws fxc/hand | clears fxc/hand | "
              "script cmds/frame | state changes fxc/hand | glGet/frame | restores/frame | "
              "uniform uploads/frame | "
              "allocations/frame | fragments; vertices fxc/hand | max |diff| (8-bit) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for s in args.sizes.split(","):
            w, _, h = s.partition("x")
            for r in run_size(ctx, rt, (int(w), int(h)), args.frames):
                print(r, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
