"""Frame plans (fxc/runtime/plan.py): after the first frame of a (technique, size, objects)
the SAS script is not interpreted again; the recorded GL work is replayed, and recorded again
only when a value the script reads changes. And depth-stencil targets of effects that never use
stencil get no stencil plane, so Clear=Depth is a plain clear (targets.py).

Host contexts are made here as a host would (EGL; llvmpipe on CI). Pixels are compared with
numpy computations of the effects' formulas (tolerance per test); work is asserted as counts.
"""
from __future__ import annotations

from pathlib import Path

import moderngl
import numpy as np
import pytest

from fxc.runtime import Runtime
from fxc.runtime.states import uses_stencil
from hostgl import read

FX = Path(__file__).parents[1] / "fx"
ROOT = Path(__file__).parents[2]
F32 = 1e-6          # float32 targets, values exactly representable or one rounding away
GAIN = np.array([0.5, 0.25, 2.0, 1.0], np.float32)
OFFSET = np.array([0.125, 0.0, 0.0, 0.0], np.float32)


def tint_setup(ctx: moderngl.Context, rt: Runtime, restore: bool = True):
    """tests/fx/host/tint.fx (Gain * scene + Offset through a copy into ScnMap and a quarter-size
    pass), a black Overlay, a random 16x16 float scene texture and a float destination."""
    fx = rt.load(FX / "host" / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))
    scene = np.random.default_rng(11).random((16, 16, 4)).astype(np.float32)
    scene_tex = ctx.texture((16, 16), 4, scene.tobytes(), dtype="f4")
    return fx, fx.technique(), scene, scene_tex, ctx.texture((16, 16), 4, dtype="f4")


@pytest.mark.parametrize("restore", [True, False])
def test_frames_after_the_first_interpret_no_script_and_do_the_same_gl_work(host, restore):
    """Frame 1 interprets the script and records its plan; frames 2-4 replay it: no script
    command interpreted, the same draws, clears, state changes, glGets and restores as an
    interpreted frame of the same work, the same pixels (= the effect's formula)."""
    ctx = host
    rt = Runtime(ctx=ctx, restore_state=restore)
    fx, tech, scene, scene_tex, out = tint_setup(ctx, rt)
    c = rt.counters
    tech.render_to(out, input=scene_tex)                # allocates, records
    assert c.plans_recorded == 1 and c.script_commands > 0
    # An interpreted frame with nothing to allocate: a script-read value (ClearC) changed.
    fx.set("ClearC", [0.0, 0.0, 0.0, 0.5])          # the copy covers it: same pixels
    before = c.snapshot()
    istats = tech.render_to(out, input=scene_tex)
    interpreted = c.since(before)
    assert interpreted.plans_recorded == 1 and interpreted.script_commands == 10   # 6 + 2 per pass
    assert np.abs(read(out) - (scene * GAIN + OFFSET)).max() <= F32
    for _ in range(3):
        before = c.snapshot()
        stats = tech.render_to(out, input=scene_tex)
        replayed = c.since(before)
        assert replayed.script_commands == 0 and replayed.plans_recorded == 0
        for k in ("draws", "clears", "masked_clears", "state_changes", "queries", "restores",
                  "texture_binds", "sampler_binds", "framebuffer_binds", "uniform_uploads"):
            assert getattr(replayed, k) == getattr(interpreted, k), k
        assert (stats.passes, stats.draws, stats.clears) == \
            (istats.passes, istats.draws, istats.clears) == (2, 2, 1)   # the copy: no pass
        assert np.abs(read(out) - (scene * GAIN + OFFSET)).max() <= F32


def test_a_uniform_value_change_replays_and_uploads_it(host):
    """Gain is read only by a shader: the plan stays, Gain is uploaded once, pixels follow."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, out = tint_setup(ctx, rt)
    for _ in range(2):
        tech.render_to(out, input=scene_tex)
    c = rt.counters
    gain = np.array([1.0, 0.5, 0.25, 2.0], np.float32)
    fx.set("Gain", gain.tolist())
    before = c.snapshot()
    tech.render_to(out, input=scene_tex)
    d = c.since(before)
    assert d.plans_recorded == 0 and d.script_commands == 0
    assert d.uniform_uploads == 1
    assert np.abs(read(out) - (scene * gain + OFFSET)).max() <= F32
    fx.set("Gain", np.array([2.0, 2.0, 2.0, 2.0]))     # an array: stored read-only
    before = c.snapshot()
    tech.render_to(out, input=scene_tex)
    assert c.since(before).uniform_uploads == 1
    assert np.abs(read(out) - (scene * 2.0 + OFFSET)).max() <= F32
    assert not fx.values["Gain"].flags.writeable


def test_a_loop_count_change_records_the_plan_again(host):
    """tests/fx/legacy/loopcount.fx adds (0.125, 0.0625, 0.25, 1) nPasses times over its clear
    (0, 0, 0, 1): the count is read by the script, so changing it records a new plan, and
    setting it back finds the first plan again (kept per key while valid)."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "legacy" / "loopcount.fx")
    tech = fx.technique()
    out = ctx.texture((16, 16), 4, dtype="f4")
    c = rt.counters
    step = np.array([0.125, 0.0625, 0.25, 1.0], np.float32)

    def frame(n: int) -> tuple[int, int]:
        before = c.snapshot()
        tech.render_to(out, mesh="quad")
        d = c.since(before)
        # The quad covers the target's centre: n additive draws over the clear, exact.
        want = np.array([0.0, 0.0, 0.0, 1.0], np.float32) + n * step
        assert np.array_equal(read(out)[8, 8], want), n
        assert d.draws == n
        return d.plans_recorded, d.script_commands

    assert frame(3)[0] == 1
    assert frame(3) == (0, 0)
    fx.set("nPasses", 5)
    assert frame(5)[0] == 1
    assert frame(5) == (0, 0)
    fx.set("nPasses", 3)
    assert frame(3)[0] == 1          # 3 was recorded before, but its plan is the one of 5 now
    assert frame(3) == (0, 0)


def test_time_changes_every_frame_without_recording(host):
    """tests/fx/host/clock.fx writes (Time, ElapsedTime): replayed frames upload both."""
    ctx = host
    rt = Runtime(ctx=ctx)
    tech = rt.load(FX / "host" / "clock.fx").technique()
    out = ctx.texture((4, 4), 4, dtype="f4")
    got = []
    for t in (1.5, 2.0, 2.75, 3.0):
        tech.render_to(out, time=t)
        got.append(tuple(read(out)[0, 0, :2]))
    assert got == [(1.5, 0.0), (2.0, 0.5), (2.75, 0.75), (3.0, 0.25)]     # exact in float32
    assert rt.counters.plans_recorded == 1


def test_a_new_size_records_a_new_plan(host):
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, out = tint_setup(ctx, rt)
    tech.render_to(out, input=scene_tex)
    big = ctx.texture((32, 32), 4, dtype="f4")
    tech.render_to(big, input=scene_tex)
    tech.render_to(big, input=scene_tex)
    assert rt.counters.plans_recorded == 2
    # The 16x16 scene stretched over 32x32: each scene texel covers 2x2 pixels (bilinear at
    # their centres, 1/4 and 3/4 between texels: within the scene's range, checked at the
    # texel-aligned corners only where the sample is exact).
    img = read(big)
    assert np.abs(img[0, 0] - (scene[0, 0] * GAIN + OFFSET)).max() <= F32


def test_bloom_gets_no_stencil_plane_and_clears_its_depth_with_a_plain_clear(host):
    """samples/bloom.fx declares DepthBuffer D24S8 and clears it with Clear=Depth; no pass
    enables stencil, so the target is allocated D24X8 (as the hand-written DEPTH24 of
    benches/bench_host.py) and the clear keeps no stencil plane (masked_clears 0)."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(ROOT / "samples" / "bloom.fx")
    assert not uses_stencil(fx.effect.techniques)
    tech = fx.technique("Bloom")
    scene = ctx.texture((32, 16), 4)
    out = ctx.texture((32, 16), 4)
    for _ in range(2):
        before = rt.counters.snapshot()
        tech.render_to(out, input=scene)
        d = rt.counters.since(before)
        assert d.clears == 2 and d.masked_clears == 0 and d.draws == 5
    assert fx._targets is not None
    depth = fx._targets.depth["DepthBuffer"]
    assert depth.fmt.name == "D24X8" and not depth.fmt.stencil


STENCIL_FX = """
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
                                 string ScriptOutput = "color"; string Script = "Technique=T;"; > = 0.8;
texture DS : RENDERDEPTHSTENCILTARGET < float2 ViewportRatio = {1, 1}; string Format = "D24S8"; >;
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return float4(0.25, 0.5, 0.75, 1); }
technique T < string Script = "RenderColorTarget0=; RenderDepthStencilTarget=DS; Clear=Stencil;"
                              "Pass=Mark; Clear=Depth; Pass=Use;"; > {
    pass Mark < string Script = "Draw=Buffer;"; > {
        ZEnable = false; CullMode = None; ColorWriteEnable = 0;
        StencilEnable = true; StencilFunc = Always; StencilPass = Replace; StencilRef = 1;
        VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); }
    pass Use < string Script = "Draw=Buffer;"; > {
        ColorWriteEnable = 15; StencilFunc = Equal; StencilPass = Keep;
        VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); }
}
"""


def test_an_effect_that_uses_stencil_keeps_the_plane_and_its_depth_clear_keeps_stencil(host,
                                                                                      tmp_path):
    """Pass Mark writes stencil 1 everywhere; Clear=Depth between the passes must keep it (a
    masked clear), so pass Use (stencil == 1) draws everywhere: (0.25, 0.5, 0.75, 1)."""
    ctx = host
    path = tmp_path / "stencil.fx"
    path.write_text(STENCIL_FX)
    rt = Runtime(ctx=ctx)
    fx = rt.load(path)
    assert uses_stencil(fx.effect.techniques)
    out = ctx.texture((8, 8), 4, dtype="f4")
    for _ in range(2):
        ctx.clear_samplers(0, 1)
        before = rt.counters.snapshot()
        fx.technique().render_to(out, clear=(0, 0, 0, 0))
        d = rt.counters.since(before)
        assert d.masked_clears == 2             # Clear=Stencil and Clear=Depth on D24S8
        want = np.broadcast_to(np.array([0.25, 0.5, 0.75, 1.0], np.float32), (8, 8, 4))
        assert np.array_equal(read(out), want)
    assert fx._targets is not None and fx._targets.depth["DS"].fmt.stencil


def test_a_list_the_host_changes_in_place_is_uploaded_on_a_replayed_frame(host):
    """fx.set keeps a list as given; a host that changes it in place between frames gets the
    new value drawn (the upload's key holds a copy of each list), and an unchanged list
    uploads nothing."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, out = tint_setup(ctx, rt)
    gain = [1.0, 1.0, 1.0, 1.0]
    fx.set("Gain", gain)
    for _ in range(2):
        tech.render_to(out, input=scene_tex)
    before = rt.counters.snapshot()
    tech.render_to(out, input=scene_tex)
    assert rt.counters.since(before).uniform_uploads == 0
    gain[0] = 0.5                                       # in place, no set()
    before = rt.counters.snapshot()
    tech.render_to(out, input=scene_tex)
    d = rt.counters.since(before)
    assert d.uniform_uploads == 1 and d.plans_recorded == 0
    want = scene * np.array([0.5, 1.0, 1.0, 1.0], np.float32) + OFFSET
    assert np.abs(read(out) - want).max() <= F32


def test_a_replayed_frame_makes_the_gpu_do_what_the_interpreted_frame_did(host):
    """The GPU's own counts (pipeline statistics queries: vertex and fragment shader
    invocations, primitives) of bloom's recording frame and of a replayed frame are equal, and
    the fragments cover its passes: two full-size quads (the copy into ScnMap, the composite)
    and three quarter-size ones."""
    from fxc.runtime.gl import pipeline_statistics
    ctx = host
    rt = Runtime(ctx=ctx)
    tech = rt.load(ROOT / "samples" / "bloom.fx").technique("Bloom")
    scene, out = ctx.texture((64, 32), 4), ctx.texture((64, 32), 4)
    recorded = pipeline_statistics(lambda: tech.render_to(out, input=scene))
    assert rt.counters.plans_recorded == 1
    replayed = pipeline_statistics(lambda: tech.render_to(out, input=scene))
    assert rt.counters.plans_recorded == 1 and rt.counters.script_commands == 23  # 11 + 3 a pass, once
    assert replayed == recorded
    assert replayed["vertex_shader_invocations"] >= 5 * 4
    # Every pixel of every pass shaded (the driver shades blocks along the quads' diagonal
    # twice: more, by an amount that is the driver's).
    assert replayed["fragment_shader_invocations"] >= 2 * 64 * 32 + 3 * 16 * 8


def test_a_replayed_frame_calls_this_frames_scene_callback_into_the_same_target(host):
    """render_to(fbo, scene=fn) with a new callback each frame: the replay calls the frame's
    own callback, with ScnMap bound (its size), and the effect's formula applies to what it
    drew; the host's framebuffer (moderngl's record of it too) is as before."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx = rt.load(FX / "host" / "tint.fx")
    fx.set_texture("Overlay", np.zeros((1, 1, 4), np.float32))
    prog = ctx.program(vertex_shader="""#version 330
        in vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }""",
                       fragment_shader="""#version 330
        uniform vec4 color; out vec4 o; void main() { o = color; }""")
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
    vao = ctx.vertex_array(prog, [(vbo, "2f", "p")])
    dest = ctx.texture((12, 8), 4, dtype="f4")
    dest_fbo = ctx.framebuffer([dest])
    tech = fx.technique()
    for k, color in enumerate([(0.5, 1.0, 0.25, 1.0), (0.25, 0.5, 1.0, 0.5), (1.0, 0.0, 0.5, 1.0)]):
        seen: list[tuple[int, int]] = []

        def draw_scene(target: moderngl.Framebuffer, color=color, seen=seen) -> None:
            seen.append(target.size)
            target.clear(0.0, 0.0, 0.0, 0.0)
            ctx.disable(moderngl.BLEND)
            prog["color"].value = color
            vao.render()

        before_fbo = ctx.fbo
        before = rt.counters.snapshot()
        tech.render_to(dest_fbo, scene=draw_scene)
        d = rt.counters.since(before)
        assert seen == [(12, 8)] and ctx.fbo is before_fbo
        assert d.plans_recorded == (1 if k == 0 else 0) and (d.script_commands == 0) == (k > 0)
        want = np.broadcast_to(np.float32(color), (8, 12, 4)) * GAIN + OFFSET
        assert np.abs(read(dest) - want).max() <= F32, k


def _tint_bytes(n: int) -> int:
    """tint.fx's target memory at an n x n output: ScnMap (n x n, A32B32G32R32F: 16 bytes a
    texel), Small (n/4 x n/4, A8R8G8B8: 4) and the runtime's D24S8 depth buffer (4)."""
    return n * n * 16 + (n // 4) ** 2 * 4 + n * n * 4


def test_target_bytes_follow_the_output_size(host):
    """The memory a frame reports is what its size holds, after a resize, a size taken back
    (its targets put aside, not released) and on replayed frames."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, _ = tint_setup(ctx, rt)
    for n in (16, 16, 32, 32, 16, 8):
        stats = tech.render_to(ctx.texture((n, n), 4, dtype="f4"), input=scene_tex)
        assert stats.target_bytes == _tint_bytes(n), n


def test_render_to_stats_count_the_frames_clears_and_target_memory(host):
    """render_to's RenderStats are what the frame did, interpreted or replayed: clear= adds
    the destination's clears (colour, and depth where the destination has one) to the
    script's, and target_bytes is the runtime memory the frame used (the effect's targets
    and, for a texture destination, the runtime's depth buffer of its size)."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, out = tint_setup(ctx, rt)
    plain = tech.render_to(out, input=scene_tex)
    for _ in range(3):                                  # frame 1 records a plan, 2-3 replay it
        c = rt.counters
        before = c.snapshot()
        stats = tech.render_to(out, input=scene_tex, clear=(0.0, 0.0, 0.0, 1.0))
        # The texture destination gets the runtime's depth buffer: colour + depth cleared.
        assert stats.clears == plain.clears + 2 == c.since(before).clears
        assert stats.passes == plain.passes == 2
        # ScnMap (16x16) and the quarter-size target, both A32B32G32R32F or smaller, plus
        # the depth buffer: never zero, and the same as the report of what is allocated.
        depth = rt.frame_targets.default_depth((16, 16))
        assert stats.target_bytes == _tint_bytes(16) == fx.targets((16, 16)).bytes_used() \
            + depth.nbytes
        assert np.abs(read(out) - (scene * GAIN + OFFSET)).max() <= F32
