"""Frame plans (fxc/runtime/plan.py) for scenes (fxc/runtime/scene.py: every object's and
post effect's technique run) and for ``render(passes=...)`` (a readback after each pass): after
the first frame no SAS script command is interpreted, and a replayed frame does what an
interpreted one does (``Runtime(plans=False)`` interprets every frame): the same draws, clears,
GL state changes, reads and restores of the host's state, binds, uniform uploads, readbacks,
the same GPU work (pipeline statistics) and the same pixels, which are the effects' formulas
computed with numpy (float32 targets: exact, or one rounding away; tolerance 1e-6).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fxc.runtime import Runtime
from fxc.runtime.gl import pipeline_statistics
from fxc.runtime.scene import parse_scene
from test_runtime_plan import F32, GAIN, OFFSET, tint_setup

OBJ_FX = """
float4x4 Wvp : WORLDVIEWPROJECTION;
float4 Color = {0.75, 0.5, 0.25, 1.0};
float4 VS(float4 p : POSITION) : POSITION { return mul(p, Wvp); }
float4 PS() : COLOR { return Color; }
technique T { pass P { CullMode = None;
    VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""
POST_FX = """
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
                                 string ScriptOutput = "color"; string Script = "Technique=T;"; > = 0.8;
texture ScnMap : RENDERCOLORTARGET < float2 ViewportRatio = {1, 1}; string Format = "A32B32G32R32F"; >;
sampler ScnS = sampler_state { texture = <ScnMap>; MinFilter = Point; MagFilter = Point;
                               AddressU = Clamp; AddressV = Clamp; };
float4 Gain = {0.5, 0.25, 2.0, 1.0};
float4 Offset = {0.125, 0.0, 0.0, 0.0};
struct V { float4 p : POSITION; float2 uv : TEXCOORD0; };
float2 VP : VIEWPORTPIXELSIZE;
V VS(float4 p : POSITION, float2 uv : TEXCOORD0) { V o; o.p = p; o.uv = uv + 0.5 / VP; return o; }
float4 TintPS(V i) : COLOR { return tex2D(ScnS, i.uv) * Gain + Offset; }
technique T < string Script = "RenderColorTarget0=ScnMap; Clear=Color; ScriptExternal=color;"
                              "Pass=Tint;"; > {
    pass Tint < string Script = "RenderColorTarget0=; Draw=Buffer;"; > {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 TintPS(); }
}
"""
CLEAR = np.array([0.25, 0.5, 0.125, 1.0], np.float32)
COLOR = np.array([0.75, 0.5, 0.25, 1.0], np.float32)
GAIN2 = np.array([2.0, 1.0, 0.5, 1.0], np.float32)
OFFSET2 = np.array([0.0, 0.25, 0.0, 0.0], np.float32)
WORK = ("draws", "clears", "masked_clears", "state_changes", "queries", "gl_gets", "restores",
        "texture_binds", "sampler_binds", "framebuffer_binds", "uniform_uploads", "readbacks",
        "textures_allocated", "framebuffers_allocated")


def _scene(tmp_path: Path):
    (tmp_path / "obj.fx").write_text(OBJ_FX)
    (tmp_path / "post.fx").write_text(POST_FX)
    return parse_scene({
        "output": {"size": [32, 24], "format": "A32B32G32R32F", "clear": CLEAR.tolist()},
        "objects": [{"mesh": "plane", "effect": "obj.fx", "scale": [0.25, 0.25, 0.25]}],
        "post": [{"effect": "post.fx"},
                 {"effect": "post.fx", "params": {"Gain": GAIN2.tolist(),
                                                  "Offset": OFFSET2.tolist()}}],
    }, str(tmp_path / "scene.toml"))


def test_a_replayed_scene_frame_does_what_an_interpreted_one_does(host, tmp_path):
    """A plane drawn by an object effect, then the same post effect twice with different
    parameters (one LoadedEffect: two plans, its destinations differ): 3 plans on frame 1,
    none after, no script command; per frame the counted work and the GPU's own counts equal
    those of an interpreted runtime's frame; the centre pixel (the plane) and the corner (the
    clear colour) are the chain's formula."""
    ctx = host
    scene = _scene(tmp_path)
    planned, interpreted = Runtime(ctx=ctx), Runtime(ctx=ctx, plans=False)

    def frame(rt: Runtime) -> tuple:
        before = rt.counters.snapshot()
        img = rt.render_scene(scene)
        return img, rt.counters.since(before)

    img, d = frame(planned)
    assert d.plans_recorded == 3 and d.script_commands > 0
    frame(interpreted)
    for k in range(3):
        img, d = frame(planned)
        ref, e = frame(interpreted)
        assert (d.script_commands, d.plans_recorded) == (0, 0), k
        assert e.script_commands > 0 and e.plans_recorded == 0
        for name in WORK:
            assert getattr(d, name) == getattr(e, name), (k, name)
        assert np.array_equal(img, ref), k
        for pixel, base in (((12, 16), COLOR), ((0, 0), CLEAR)):
            want = (base * GAIN + OFFSET) * GAIN2 + OFFSET2
            assert np.abs(img[pixel] - want).max() <= F32, (k, pixel)
    stats = [pipeline_statistics(lambda rt=rt: rt.render_scene(scene))
             for rt in (planned, interpreted)]
    assert stats[0] == stats[1] and stats[0]["fragment_shader_invocations"] >= 3 * 32 * 24
    assert planned.counters.plans_recorded == 3


def test_a_scene_parameter_change_replays_and_a_script_read_one_records(host, tmp_path):
    """A variant changing Color (read by a shader only): replayed, the new colour drawn. A
    changed output size: new plans."""
    ctx = host
    scene = _scene(tmp_path)
    rt = Runtime(ctx=ctx)
    rt.render_scene(scene)
    before = rt.counters.snapshot()
    img = rt.render_scene(scene, overrides={"Color": [0.5, 0.5, 0.5, 1.0]})
    d = rt.counters.since(before)
    assert (d.plans_recorded, d.script_commands) == (0, 0)
    want = (np.float32([0.5, 0.5, 0.5, 1.0]) * GAIN + OFFSET) * GAIN2 + OFFSET2
    assert np.abs(img[12, 16] - want).max() <= F32
    before = rt.counters.snapshot()
    img = rt.render_scene(scene, size=(16, 12))
    assert rt.counters.since(before).plans_recorded == 3
    assert np.abs(img[0, 0] - ((CLEAR * GAIN + OFFSET) * GAIN2 + OFFSET2)).max() <= F32


def test_render_with_per_pass_captures_is_replayed(host):
    """``render(passes=...)``: a readback of each pass's target, in a plan too: frames after the
    first interpret nothing, read back the same passes with the same pixels as an interpreted
    runtime, and the final image is tint.fx's formula."""
    ctx = host
    out = []
    for use_plans in (True, False):
        rt = Runtime(ctx=ctx, plans=use_plans)
        fx, tech, scene, _, _ = tint_setup(ctx, rt)
        frames = []
        for _ in range(3):
            passes: list = []
            before = rt.counters.snapshot()
            img = tech.render(size=(16, 16), input=scene, passes=passes, format="A32B32G32R32F")
            frames.append((img, passes, rt.counters.since(before)))
        out.append(frames)
    for (img, passes, d), (ref, ref_passes, e) in zip(out[0][1:], out[1][1:]):
        assert (d.script_commands, d.plans_recorded) == (0, 0)
        assert e.script_commands > 0
        assert [n for n, _ in passes] == [n for n, _ in ref_passes] == ["Small", "Tint"]
        assert all(np.array_equal(a, b) for (_, a), (_, b) in zip(passes, ref_passes))
        assert passes[0][1].shape == (4, 4, 4) and d.readbacks == e.readbacks == 3
        for name in WORK:
            assert getattr(d, name) == getattr(e, name), name
        assert np.array_equal(img, ref)
        assert np.abs(img - (scene * GAIN + OFFSET)).max() <= F32
        assert np.abs(passes[1][1] - img).max() == 0         # Tint draws the frame buffer
    assert out[0][0][2].plans_recorded == 1
