"""The README's host-program examples, run as written (a new user copies them first).

The README's code blocks of the "Inside a host program" part are executed with the names they
leave to the host (its window context, scene drawing, clock, buffer swap) supplied here: the
window's default framebuffer (``ctx.screen``, absent from a headless context) is an FBO of
ours. A name the README uses that the samples do not have (a texture, a target, a parameter)
fails the test; the pixels of the compile-only example are checked against numpy.
"""
from __future__ import annotations

import re
from pathlib import Path

import moderngl
import numpy as np
import pytest

ROOT = Path(__file__).parents[2]


def host_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text()
    part = text[text.index("Inside a host program"):text.index("## In a build")]
    return re.findall(r"```python\n(.*?)```", part, re.S)


class Frames:
    """``while running:`` for a fixed count of frames."""

    def __init__(self, n: int) -> None:
        self.n = n

    def __bool__(self) -> bool:
        self.n -= 1
        return self.n >= 0


def test_the_render_loop_example_runs_as_written(host, monkeypatch):
    ctx = host
    loop = host_blocks()[0]
    assert "ctx.screen" in loop and "moderngl.create_context()" in loop
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(moderngl, "create_context", lambda *a, **k: ctx)
    w, h = 32, 24
    screen_tex = ctx.texture((w, h), 4, dtype="f4")
    drawn: list[int] = []

    def draw_my_scene() -> None:
        drawn.append(1)
        ctx.clear(0.25, 0.5, 1.0, 1.0)     # into whatever the host or the runtime bound

    ns = {"w": w, "h": h, "running": Frames(3), "clock": lambda: 0.1 * len(drawn),
          "draw_my_scene": draw_my_scene, "swap_buffers": lambda: None,
          "my_texture": ctx.texture((2, 2), 4), "screen": ctx.framebuffer([screen_tex])}
    exec(compile(loop.replace("ctx.screen", "screen"), "README.md", "exec"), ns)
    assert len(drawn) == 3
    img = np.frombuffer(screen_tex.read(), np.float32).reshape(h, w, 4)
    # bloom.fx: SceneIntensity * scene + BloomIntensity * bloom; a flat scene stays flat
    assert np.ptp(img[..., :3], axis=(0, 1)).max() <= 1e-2 and img[..., 2].min() > 0.5
    assert isinstance(ns["bloom"].target("BloomMap1"), moderngl.Texture)
    # the teapots drawn last (the default camera, then the host's Frame) are on the scene
    # texture: red-lit pixels (phong.fx's material) beside the clear colour
    scene = np.frombuffer(ns["scene_tex"].read(), np.uint8).reshape(h, w, 4).astype(int)
    lit = (scene[..., 0] > scene[..., 1] + 40) & (scene[..., 0] > scene[..., 2] + 40)
    assert 0 < lit.sum() < w * h, lit.sum()


def test_the_compile_only_example_renders_the_formula(host, monkeypatch, tmp_path):
    from fxc.cli import main
    ctx = host
    block = host_blocks()[1]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "samples").symlink_to(ROOT / "samples")
    cmd = re.search(r"# after: fxc (compile .*)\n", block).group(1).split()
    assert main([*cmd, "-q"]) == 0
    w, h = 16, 12
    scene = np.random.default_rng(3).random((h, w, 4)).astype(np.float32)
    out = ctx.texture((w, h), 4, dtype="f4")
    ns: dict = {"ctx": ctx, "moderngl": moderngl, "w": w, "h": h,
                "fbo": ctx.framebuffer([out]),
                "scene_tex": ctx.texture((w, h), 4, scene.tobytes(), dtype="f4")}

    class Quad:
        """The host's vertex array: a full-screen quad with D3D's UVs, by the reflection."""

        def render(self, mode: int) -> None:
            prog, glprog = ns["prog"], ns["glprog"]
            names = {a.semantic: a.name for a in prog.attributes}
            data = np.array([-1, 1, 0, 0, 0, 0, 1, 1, 0, 1, 0, 0,
                             -1, -1, 0, 0, 1, 0, 1, -1, 0, 1, 1, 0], np.float32)
            ctx.vertex_array(glprog, [(ctx.buffer(data.tobytes()), "3f 3f",
                                       names["POSITION0"], names["TEXCOORD0"])]).render(mode)
    ns["vao"] = Quad()
    exec(compile(block, "README.md", "exec"), ns)
    got = np.frombuffer(out.read(), np.float32).reshape(h, w, 4)
    want = scene.copy()        # brightness_contrast.fx, Brightness = 0.1 by default
    want[..., :3] = (scene[..., :3] - 0.5) * 1.5 + 0.5 + 0.1
    # the quad's UVs + the half-texel offset land on texel centres: one rounding per operation
    assert np.abs(got - want).max() <= 1e-5
