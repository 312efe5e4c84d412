"""A batch's depfile (several effects, one ``fxc compile`` and one --depfile) with real Ninja
and GNU Make: deleting one shader file of the batch makes the next build run the batch again,
which writes that file back with its bytes and touches no other shader file; then the build
has nothing to do. Before, the batch's rules listed no output, and both said "no work to do".
Ninja reads a depfile of several rules when their targets are the edge's outputs (here, each
effect's manifest) and takes their dependencies together."""
from __future__ import annotations

import os
import subprocess
import sys

import needs
import pytest

from fxc.build.depfile import depfile_rules

FX = """float4 Tint;
float4 VS(float4 p : POSITION) : POSITION {{ return p; }}
float4 PS() : COLOR {{ return Tint * {k}; }}
technique T {{ pass P {{ VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); }} }}
"""
NINJA = """rule fxc
  command = {fxc} compile a.fx b.fx -T spirv -o out --depfile out.d -q
  depfile = out.d
{deps}
build out/a/manifest.json out/b/manifest.json: fxc a.fx b.fx
"""
MAKE = """all: out/a/manifest.json out/b/manifest.json
out/a/manifest.json out/b/manifest.json &: a.fx b.fx
\t$(FXC) compile a.fx b.fx -T spirv -o out --depfile out.d -q
-include out.d
"""




FXC = os.path.join(os.path.dirname(sys.executable), "fxc")


def _ninja(proj) -> int:
    """How many times the build ran fxc."""
    r = subprocess.run([needs.on_path("ninja"), "-v"], cwd=proj, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout.count(f"{FXC} compile")


def _make(proj) -> int:
    r = subprocess.run([needs.on_path("make"), f"FXC={FXC}"], cwd=proj, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout.count(f"{FXC} compile")


def _shaders(proj) -> dict[str, tuple[bytes, int]]:
    """Every shader file of the batch: its bytes and mtime."""
    return {str(p.relative_to(proj)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted((proj / "out").rglob("*.spv"))}


def _project(tmp_path, build_file: str, text: str):
    (tmp_path / "a.fx").write_text(FX.format(k="0.5"))
    (tmp_path / "b.fx").write_text(FX.format(k="0.25"))
    (tmp_path / build_file).write_text(text)
    return tmp_path


@pytest.mark.parametrize("deps", ["  deps = gcc", ""], ids=["deps-log", "depfile-each-run"])
def test_ninja_rebuilds_a_deleted_output_of_a_batch(tmp_path, deps):
    proj = _project(tmp_path, "build.ninja", NINJA.format(fxc=FXC, deps=deps))
    _deleted_output_is_made_again(proj, _ninja)


def test_make_rebuilds_a_deleted_output_of_a_batch(tmp_path):
    proj = _project(tmp_path, "Makefile", MAKE)
    _deleted_output_is_made_again(proj, _make)


def _deleted_output_is_made_again(proj, build) -> None:
    assert build(proj) == 1
    assert build(proj) == 0
    before = _shaders(proj)
    assert sorted(before) == ["out/a/T.P.frag.spv", "out/a/T.P.vert.spv",
                              "out/b/T.P.frag.spv", "out/b/T.P.vert.spv"]
    lost = proj / "out" / "b" / "T.P.frag.spv"
    lost.unlink()
    assert build(proj) == 1
    after = _shaders(proj)
    assert after.keys() == before.keys()
    assert after["out/b/T.P.frag.spv"][0] == before["out/b/T.P.frag.spv"][0]
    # only the deleted file was written: the others keep their mtimes (same bytes)
    assert {k: v for k, v in after.items() if k != "out/b/T.P.frag.spv"} == \
        {k: v for k, v in before.items() if k != "out/b/T.P.frag.spv"}
    assert build(proj) == 0
    # an edit of one effect still rebuilds (its manifest's rule lists it)
    (proj / "a.fx").write_text(FX.format(k="0.75"))
    os.utime(proj / "a.fx", ns=(before["out/a/T.P.frag.spv"][1] + 10**9,) * 2)
    assert build(proj) == 1
    assert _shaders(proj)["out/a/T.P.frag.spv"][0] != before["out/a/T.P.frag.spv"][0]


def test_the_empty_rules_of_a_batch_come_once_after_every_rule():
    text = depfile_rules([(["o/a/manifest.json"], ["a.fx", "i.fxh", "o/a/x.spv"]),
                          (["o/b/manifest.json"], ["b.fx", "i.fxh"])])
    assert text == ("o/a/manifest.json: \\\n  a.fx \\\n  i.fxh \\\n  o/a/x.spv\n\n"
                    "o/b/manifest.json: \\\n  b.fx \\\n  i.fxh\n\n"
                    "a.fx:\n\ni.fxh:\n\no/a/x.spv:\n\nb.fx:\n")
