"""``fxc render -MD``: the depfile names every file the render read (the scene, its effects and
their includes, each texture, the mesh, the input image), so a build re-renders an image when
any of them changes and only then; checked on the depfile's text and with real GNU Make."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from tests import needs

FX = """#include "tint.fxh"
float4x4 WorldViewProj : WORLDVIEWPROJECTION;
texture Tex < string ResourceName = "pattern.png"; >;
sampler2D S = sampler_state { Texture = <Tex>; };
float4 VS(float4 p : POSITION, inout float2 uv : TEXCOORD0) : POSITION
{ return mul(p, WorldViewProj); }
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv) * Tint; }
technique T { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""
SCENE = """[output]
size = [32, 32]
[[objects]]
mesh = "tri.obj"
effect = "fx/e.fx"
"""
OBJ = "v -1 -1 0\nv 3 -1 0\nv -1 3 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
RULES = """out/e.png: scene.toml
\t$(FXC) render scene.toml -o out/e.png -MD
-include out/e.d
"""


def _project(tmp_path):
    (tmp_path / "fx").mkdir()
    (tmp_path / "fx" / "e.fx").write_text(FX)
    (tmp_path / "fx" / "tint.fxh").write_text("float4 Tint = float4(1, 1, 1, 1);\n")
    (tmp_path / "tri.obj").write_text(OBJ)
    (tmp_path / "unrelated.png").write_bytes(b"")
    (tmp_path / "scene.toml").write_text(SCENE)
    from fxc.runtime.textures import write_image
    img = np.zeros((4, 4, 4), np.float32)
    img[..., 0], img[..., 3] = 1.0, 1.0
    write_image(str(tmp_path / "fx" / "pattern.png"), img)
    return tmp_path


def _fxc(*args, cwd):
    r = subprocess.run([sys.executable, "-m", "fxc", *args], cwd=cwd, capture_output=True,
                       text=True, timeout=300)
    return r.returncode, r.stdout, r.stderr


def _rules(text):
    """{target tuple: [deps]} of a depfile's text (its empty -MP rules are left out)."""
    out = {}
    for rule in text.replace("\\\n", " ").split("\n\n"):
        head, _, tail = rule.partition(":")
        if tail.split():
            out[tuple(head.split())] = tail.split()
    return out


def test_the_depfile_names_every_file_the_render_read_in_order(tmp_path):
    needs.gl_context()
    proj = _project(tmp_path)
    rc, _, err = _fxc("render", "scene.toml", "-o", "out/e.png", "-MD", cwd=proj)
    assert rc == 0, err
    text = (proj / "out" / "e.d").read_text()
    deps = _rules(text)[("out/e.png",)]
    # the scene first, then what rendering it opened; the effect's texture by its
    # ResourceName, beside the effect
    assert [os.path.relpath(os.path.join(proj, d), proj) for d in deps] == \
        ["scene.toml", "fx/e.fx", "fx/tint.fxh", "tri.obj", "fx/pattern.png"]
    for d in deps:                       # -MP: an empty rule each, so a deleted one is no error
        assert re.search(rf"^{re.escape(d)}:$", text, re.M)


def test_an_include_found_through_minus_i_is_named_once_as_compile_names_it(tmp_path):
    """`fxc render e.fx -I inc -MD` named the include twice, `inc/tint.fxh` (the effect's
    first load, from the -I folder as typed) and its absolute path (the scene's, which made
    the -I folders absolute): Make saw one file as two. It is named once, as the command line
    spells it, as `fxc compile -MD` names it; a scene's effects find it the same way."""
    needs.gl_context()
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "tint.fxh").write_text("float4 Tint = float4(1, 1, 1, 1);\n")
    (tmp_path / "e.fx").write_text(FX.replace('string ResourceName = "pattern.png"; ', ""))
    (tmp_path / "tri.obj").write_text(OBJ)
    (tmp_path / "scene.toml").write_text(SCENE.replace("fx/e.fx", "e.fx"))
    rc, _, err = _fxc("compile", "e.fx", "-I", "inc", "-T", "glsl330", "-o", "c", "-MD",
                      cwd=tmp_path)
    assert rc == 0, err
    [compiled] = _rules((tmp_path / "c" / "manifest.d").read_text()).values()
    assert compiled[:2] == ["e.fx", "inc/tint.fxh"]
    for src, extra in (("e.fx", ["--mesh", "tri.obj"]), ("scene.toml", [])):
        rc, _, err = _fxc("render", src, "-I", "inc", *extra, "-o", "r.png", "-MD",
                          cwd=tmp_path)
        assert rc == 0, err
        deps = _rules((tmp_path / "r.d").read_text())[("r.png",)]
        assert [d for d in deps if d.endswith(".fxh")] == ["inc/tint.fxh"], (src, deps)


def test_every_frame_is_a_target_and_the_input_image_a_dependency(tmp_path):
    needs.gl_context()
    fx = tmp_path / "post.fx"
    fx.write_text("""
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string Script = "Technique=Main;"; > = 0.8;
texture Scene : COLOR < string ResourceName = ""; >;
sampler2D S = sampler_state { Texture = <Scene>; };
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv).bgra; }
technique Main { pass P { PixelShader = compile ps_2_0 PS(); } }
""")
    from fxc.runtime.textures import write_image
    write_image(str(tmp_path / "in.png"), np.full((8, 8, 4), 0.5, np.float32))
    rc, _, err = _fxc("render", "post.fx", "--input", "in.png", "-o", "f.png", "--frames", "2",
                      "--depfile", "f.d", cwd=tmp_path)
    assert rc == 0, err
    rules = _rules((tmp_path / "f.d").read_text())
    assert list(rules) == [("f_0000.png", "f_0001.png")]
    assert rules[("f_0000.png", "f_0001.png")] == ["in.png", "post.fx"]


def test_a_depfile_never_overwrites_a_file_the_render_read(tmp_path):
    needs.gl_context()
    proj = _project(tmp_path)
    before = (proj / "fx" / "tint.fxh").read_text()
    rc, _, err = _fxc("render", "scene.toml", "-o", "out/e.png", "-MF", "fx/tint.fxh",
                      "-MD", cwd=proj)
    assert rc == 1
    assert "E0507" in err and "cannot write depfile 'fx/tint.fxh'" in err
    assert "Traceback" not in err
    assert (proj / "fx" / "tint.fxh").read_text() == before


def _make(proj) -> bool:
    """Run make; True when it rendered."""
    exe = needs.on_path("make")
    fxc = os.path.join(os.path.dirname(sys.executable), "fxc")
    r = subprocess.run([exe, f"FXC={fxc}"], cwd=proj, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return " render " in r.stdout


def _age_all_but(proj, edited):
    """Make ``edited`` newer than everything else without sleeping: age the rest."""
    old = time.time() - 100
    for p in proj.rglob("*"):
        if p.is_file() and p != edited:
            os.utime(p, (old, old))
    os.utime(edited)


@pytest.mark.parametrize("edited", ["fx/pattern.png", "fx/tint.fxh", "tri.obj", "fx/e.fx"])
def test_make_re_renders_when_what_the_render_read_changes(tmp_path, edited):
    needs.gl_context()
    proj = _project(tmp_path)
    (proj / "Makefile").write_text(RULES)
    assert _make(proj)
    assert not _make(proj)                      # up to date
    _age_all_but(proj, proj / "unrelated.png")
    assert not _make(proj)                      # a file the render did not read
    _age_all_but(proj, proj / edited)
    assert _make(proj)
    assert not _make(proj)


NINJA = """rule render
  command = {fxc} render $in -o $out -MD -MF $out.d
  depfile = $out.d
  deps = gcc
build e.png: render ../src/scene.toml
"""


def _ninja(build) -> str:
    r = subprocess.run([needs.on_path("ninja"), "-v"], cwd=build, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_ninja_from_a_build_folder_re_renders_when_what_the_render_read_changes(tmp_path):
    """Real Ninja in build/, the sources in src/ (deps = gcc: Ninja keeps the depfile's paths
    in .ninja_deps and deletes the file). Every path is spelled from the command line's
    ../src/scene.toml, relative to Ninja's folder: the mesh and the texture were absolute (the
    scene's and the effect's folders were made absolute to find them)."""
    needs.gl_context()
    (tmp_path / "src").mkdir()
    src = _project(tmp_path / "src")
    build = tmp_path / "build"
    build.mkdir()
    fxc = os.path.join(os.path.dirname(sys.executable), "fxc")
    (build / "build.ninja").write_text(NINJA.format(fxc=fxc))
    assert " render ../src/scene.toml -o e.png" in _ninja(build)
    assert (build / "e.png").is_file() and not (build / "e.png.d").exists()
    r = subprocess.run([needs.on_path("ninja"), "-t", "deps", "e.png"], cwd=build,
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.split()[r.stdout.split().index("(VALID)") + 1:] == [
        "../src/scene.toml", "../src/fx/e.fx", "../src/fx/tint.fxh", "../src/tri.obj",
        "../src/fx/pattern.png"], r.stdout
    assert "no work to do" in _ninja(build)
    _age_all_but(tmp_path, src / "unrelated.png")
    assert "no work to do" in _ninja(build)
    for edited in ("fx/pattern.png", "fx/tint.fxh", "tri.obj", "scene.toml"):
        # the rest aged (a touch "now" can share the image's clock tick), not slept for
        _age_all_but(tmp_path, src / edited)
        assert " render " in _ninja(build), edited
        assert "no work to do" in _ninja(build), edited
