"""Frame plans kept per key (fxc/runtime/plan.py MAX_PLANS, least recently used first) and
what the keys are made of: a host alternating two output sizes replays two plans and
allocates nothing after the first frame of each (targets.py keeps the other size's targets
aside); meshes are keyed by their content (the arrays' identity and ``Mesh.version``,
``Runtime.mesh_slot``), not by the Mesh object, so a new Mesh of the same arrays each frame
uploads nothing and a mesh whose data changed is uploaded again.

Pixels are compared with numpy computations of the effects' formulas (tolerance per test);
work is asserted as counts.
"""
from __future__ import annotations

import numpy as np

from fxc.runtime import Runtime
from fxc.runtime.geometry import Mesh
from fxc.runtime.plan import MAX_PLANS
from fxc.runtime.render import MESH_SLOTS
from hostgl import read
from test_runtime_plan import F32, GAIN, OFFSET, tint_setup


def test_alternating_two_sizes_records_two_plans_and_allocates_nothing_after(host):
    """tint.fx into a 16x16 and a 32x32 destination, alternately, 10 frames: 2 plans recorded,
    no script command, no texture or framebuffer allocated after frames 1 and 2, and each
    frame's pixels are the formula (16x16: the scene texel by texel; 32x32: the corner pixel,
    where the 2x stretched sample is exact)."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, small = tint_setup(ctx, rt)
    big = ctx.texture((32, 32), 4, dtype="f4")
    c = rt.counters
    want = scene * GAIN + OFFSET
    for k in range(10):
        before = c.snapshot()
        dest = small if k % 2 == 0 else big
        tech.render_to(dest, input=scene_tex)
        d = c.since(before)
        if k >= 2:
            assert (d.plans_recorded, d.script_commands) == (0, 0), k
            assert (d.textures_allocated, d.framebuffers_allocated) == (0, 0), k
        img = read(dest)
        if dest is small:
            assert np.abs(img - want).max() <= F32, k
        else:
            assert np.abs(img[0, 0] - want[0, 0]).max() <= F32, k
    assert c.plans_recorded == 2
    assert len(fx.plans) == 2 <= MAX_PLANS


def test_plans_beyond_the_bound_drop_the_least_recently_used(host):
    """MAX_PLANS + 1 destinations (of one size: one set of targets) in turn, the first drawn
    again before the last: that first plan, recently used, is replayed and kept; the second
    destination's plan is the one dropped, and drawing there records it again."""
    ctx = host
    rt = Runtime(ctx=ctx)
    fx, tech, scene, scene_tex, _ = tint_setup(ctx, rt)
    dests = [ctx.texture((16, 16), 4, dtype="f4") for i in range(MAX_PLANS + 1)]
    c = rt.counters
    for d in dests[:-1]:
        tech.render_to(d, input=scene_tex)
    tech.render_to(dests[0], input=scene_tex)
    assert c.plans_recorded == MAX_PLANS
    tech.render_to(dests[-1], input=scene_tex)
    assert len(fx.plans) == MAX_PLANS and c.plans_recorded == MAX_PLANS + 1
    tech.render_to(dests[0], input=scene_tex)
    assert c.plans_recorded == MAX_PLANS + 1
    tech.render_to(dests[1], input=scene_tex)
    assert c.plans_recorded == MAX_PLANS + 2
    assert np.abs(read(dests[1]) - (scene * GAIN + OFFSET)).max() <= F32


COLOR_FX = """
float4 Color = {0.25, 0.5, 0.75, 1.0};
float4 VS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return Color; }
technique T { pass P { CullMode = None; ZEnable = false;
    VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""
COLOR = np.array([0.25, 0.5, 0.75, 1.0], np.float32)


def _rect(x0: float, x1: float) -> np.ndarray:
    """A rectangle over clip x in [x0, x1], all of y: 4 float4 positions."""
    return np.array([[x0, -1, 0.5, 1], [x1, -1, 0.5, 1], [x0, 1, 0.5, 1], [x1, 1, 0.5, 1]],
                    np.float32)


IDX = np.array([[0, 1, 2], [1, 3, 2]], np.uint32)


def _covered(img: np.ndarray) -> tuple[bool, bool]:
    """(left half coloured, right half coloured) of a 16-wide image, 2 pixels away from the
    rectangle's edge at x = 8 (D3D9's half-pixel offset moves it by half a pixel)."""
    left, right = img[:, :6], img[:, 10:]
    for part in (left, right):
        assert np.array_equal(part, np.broadcast_to(COLOR, part.shape)) or not part.any()
    return bool(left.any()), bool(right.any())


def _color_on_host(ctx, tmp_path):
    """The one-colour effect in a host's context, and a 16x8 float texture to draw into."""
    path = tmp_path / "color.fx"
    path.write_text(COLOR_FX)
    rt = Runtime(ctx=ctx)
    return rt, rt.load(path).technique(), ctx.texture((16, 8), 4, dtype="f4")


def test_a_new_mesh_object_of_the_same_arrays_uploads_nothing_and_changed_data_is_uploaded(
        host, tmp_path):
    rt, tech, out = _color_on_host(host, tmp_path)
    c = rt.counters
    pos = _rect(-1.0, 0.0)

    def frame(mesh: Mesh) -> tuple:
        before = c.snapshot()
        tech.render_to(out, mesh=mesh, clear=(0, 0, 0, 0))
        d = c.since(before)
        return _covered(read(out)), d.buffers_allocated, d.vertex_arrays_allocated, \
            d.plans_recorded

    assert frame(Mesh("m", {"POSITION0": pos}, IDX)) == ((True, False), 2, 1, 1)
    for _ in range(3):          # a new Mesh object each frame, the same arrays
        assert frame(Mesh("m", {"POSITION0": pos}, IDX)) == ((True, False), 0, 0, 0)
    # New arrays: a new upload (position and index buffers), a new plan, the new geometry.
    moved = Mesh("m", {"POSITION0": _rect(0.0, 1.0)}, IDX)
    assert frame(moved) == ((False, True), 2, 1, 1)
    assert frame(moved) == ((False, True), 0, 0, 0)
    # Written in place and told: uploaded again, drawn where the data now says.
    moved.attributes["POSITION0"][:, 0] -= 1.0
    moved.changed()
    assert frame(moved) == ((True, False), 2, 1, 1)
    assert frame(moved) == ((True, False), 0, 0, 0)
    # The slot of the arrays before the write was released with the new one (stale copy).
    assert sum(1 for s in rt._mesh_slots.values()
               if any(a is moved.attributes["POSITION0"] for a in s.arrays)) == 1


def test_mesh_buffers_are_bounded(host, tmp_path):
    """A host making new arrays every frame: at most MESH_SLOTS meshes' buffers are kept."""
    rt, tech, out = _color_on_host(host, tmp_path)
    for i in range(MESH_SLOTS + 5):
        tech.render_to(out, mesh=Mesh("m", {"POSITION0": _rect(-1.0, 0.0)}, IDX.copy()),
                       clear=(0, 0, 0, 0))
        assert _covered(read(out)) == (True, False), i
    assert len(rt._mesh_slots) == MESH_SLOTS
    assert len(rt._vaos) <= MESH_SLOTS + 1          # + the quad's, if any
