"""fxc/back/targets.py: every target of a pass, on hand-written GLSL and on the samples.

The hand-written programs (tests/fx/tools/) have the shape the GLSL writer emits, so
``targets.finish`` is tested without the front end; the sample tests run the whole pipeline.
A test needs only the tools of its target (tests/needs.py: a skip, or a failure under CI=1).
"""
from __future__ import annotations

import functools
import json
import pathlib
import re

import needs
import pytest

import fxc.api as api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.back import targets
from fxc.program import Program, StageSource
from fxc.back.tools import naga, spirv

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = pathlib.Path(__file__).parents[1] / "fx" / "tools"
# Each test names the tools it runs (@pytest.mark.tools, tests/conftest.py): a missing naga
# skips (or, under CI=1, fails) the WGSL tests only, a missing spirv-cross the MSL ones, never
# the GLSL or SPIR-V ones.


def program(vert: str, frag: str, target: str = "glsl450") -> Program:
    return Program("Main", "P0", target,
                   vertex=StageSource("vertex", (HERE / vert).read_text(), "VS", "vs_3_0"),
                   fragment=StageSource("fragment", (HERE / frag).read_text(), "PS", "ps_3_0"))


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_target():
    d = Diagnostics()
    p = targets.finish(program("vk.vert", "vk.frag"), "spirv", d)
    assert p is not None, d.render()
    assert p.target == "spirv" and not d.items
    for s in (p.vertex, p.fragment):
        assert s is not None and s.binary is not None and s.binary[:4] == b"\x03\x02\x23\x07"
        assert "OpEntryPoint" in s.code
    assert spirv.interface(p.fragment.binary).inputs == {0: "vec2"}
    files = targets.stage_files(p, "Main.P0")
    assert sorted(files) == ["Main.P0.frag.spv", "Main.P0.frag.spvasm", "Main.P0.vert.spv",
                             "Main.P0.vert.spvasm"]
    # The manifest stays JSON even with binaries inside.
    assert json.loads(json.dumps(p.to_json()))["fragment"]["binary"].startswith("AwIjBw")


@pytest.mark.parametrize("target,marks", [("wgsl", ("@vertex", "@fragment")),
                                          ("msl", ("vertex ", "fragment "))])
def test_wgsl_and_msl_targets(target, marks):
    needs.tools(*needs.TARGET_TOOLS[target])
    d = Diagnostics()
    p = targets.finish(program("vk.vert", "vk.frag"), target, d)
    assert p is not None, d.render()
    assert marks[0] in p.vertex.code and marks[1] in p.fragment.code
    assert p.vertex.binary is None and not d.items
    ext = "wgsl" if target == "wgsl" else "metal"
    assert sorted(targets.stage_files(p, "T.P")) == [f"T.P.frag.{ext}", f"T.P.vert.{ext}"]
    # the Metal function a pipeline asks for (the HLSL entry stays the entry)
    want = ("main0", "main0") if target == "msl" else ("main", "main")   # the modules' own
    assert (p.vertex.function, p.fragment.function) == want
    assert (p.vertex.entry, p.fragment.entry) == ("VS", "PS")


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("target,vert,frag", [("glsl330", "gl330.vert", "gl330.frag"),
                                              ("glsl450", "vk.vert", "vk.frag")])
def test_glsl_targets_validated(target, vert, frag):
    d = Diagnostics()
    p = targets.finish(program(vert, frag), target, d)
    assert p is not None and p.target == target and not d.items, d.render()


@pytest.mark.tools("glslangValidator")
def test_glsl330_code_rejected_by_vulkan_target():
    # Loose uniforms and no locations are not Vulkan GLSL: the glsl450 check must catch that.
    d = Diagnostics()
    assert targets.finish(program("gl330.vert", "gl330.frag"), "glsl450", d) is None
    assert d.items and all(x.code == "E0703" for x in d.items)


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_link_mismatch_stops_the_target():
    # Different names, same location, different types: glslang's by-name link check passes,
    # the by-location SPIR-V check must not.
    d = Diagnostics()
    assert targets.finish(program("vk.vert", "vk_mismatch.frag"), "wgsl", d) is None
    assert [x.code for x in d.items] == ["E0706"]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_same_name_type_mismatch_caught_by_glslang_link():
    vs = program("vk.vert", "vk.frag")
    code = vs.fragment.code.replace("in vec2 v_TEXCOORD0", "in vec3 v_TEXCOORD0").replace(
        "v_TEXCOORD0)", "v_TEXCOORD0.xy)")
    p = Program("Main", "P0", "glsl450", vertex=vs.vertex,
                fragment=StageSource("fragment", code, "PS", "ps_3_0"))
    d = Diagnostics()
    assert targets.finish(p, "spirv", d) is None
    assert [x.code for x in d.items] == ["E0703"] and "Types must match" in d.items[0].message


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_naga_refusal_stops_the_target():
    d = Diagnostics()
    assert targets.finish(program("vk.vert", "combined.frag"), "wgsl", d) is None
    assert [x.code for x in d.items] == ["E0705"]


def test_unknown_target():
    d = Diagnostics()
    with pytest.raises(FxcError):
        api.emit_target(object(), "Main", "P0", "hlsl9", d)
    assert d.items[0].code == "E0707" and "glsl330" in d.items[0].message


# --- the samples, end to end -----------------------------------------------------------------

def _sample_passes() -> list[tuple[str, str, str]]:
    import fxc.api as api
    out = []
    for fx in sorted((ROOT / "samples").glob("*.fx")):
        try:
            effect = api.load(fx)
        except Exception:        # a sample that does not load fails test_samples_load instead
            out.append((fx.name, "", ""))
            continue
        for t in effect.techniques:
            for p in t.passes:
                out.append((fx.name, t.name, p.name))
    return out


@functools.lru_cache(maxsize=None)
def _loaded(sample: str):
    """One Compilation per sample (each target's programs are cached in it by target)."""
    import fxc.api as api
    return api.load(ROOT / "samples" / sample)._compilation


# (sample, target) pairs that cannot pass, each with its precise reason.
XFAIL: dict[tuple[str, str], str] = {}

SAMPLE_PASSES = _sample_passes()


@pytest.mark.parametrize("target", targets.TARGETS)
@pytest.mark.parametrize("sample,technique,pass_name", SAMPLE_PASSES or [("", "", "")])
def test_every_sample_pass_compiles_for_every_target(sample, technique, pass_name, target):
    needs.tools(*needs.TARGET_TOOLS[target])
    if (sample, target) in XFAIL:
        pytest.xfail(XFAIL[(sample, target)])
    assert technique, f"{sample} does not load"
    comp = _loaded(sample)
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    try:
        p = api.emit_target(comp, technique, pass_name, target, d)
    except FxcError as e:
        pytest.fail(e.diagnostics.render())
    assert p.target == target
    assert p.vertex is not None and p.fragment is not None
    if target == "wgsl":     # naga's own WGSL front end must take what its writer wrote
        for st in (p.vertex, p.fragment):
            assert naga.validate_wgsl(st.code, d, what=f"{sample} {st.stage}"), d.render()
    if target == "msl":      # every resource has a Metal index; the function is the one declared
        for st in (p.vertex, p.fragment):
            assert "[[user(fake" not in st.code
            assert re.search(rf"^{st.stage} \S+ {st.function}\(", st.code, re.M), st.stage
    if target == "spirv":
        assert spirv.interface(p.vertex.binary).stage == "vertex"
        assert spirv.interface(p.fragment.binary).stage == "fragment"


@pytest.mark.parametrize("target", ["glsl330", "spirv"])
def test_compiled_program_error_maps_to_fx_line(target):
    needs.tools(*needs.TARGET_TOOLS[target])
    """A fault injected into one emitted line is reported at the .fx line it came from."""
    import dataclasses

    import fxc.api as api
    comp = _loaded("phong.fx")
    fx_lines = (ROOT / "samples" / "phong.fx").read_text().splitlines()
    want = next(i for i, ln in enumerate(fx_lines, 1) if "float diffuseInt" in ln)
    glsl = api.compile_pass(comp, "Lighting", "p0", targets.GLSL_SOURCE[target])
    fs = glsl.fragment
    emitted = next(n for n, (_, line) in fs.line_map.items() if line == want)
    lines = fs.code.splitlines()
    assert "diffuseInt" in lines[emitted - 1]
    lines[emitted - 1] = lines[emitted - 1].replace("diffuseInt =", "diffuseInt = fxc_nope +")
    broken = dataclasses.replace(glsl, fragment=dataclasses.replace(fs, code="\n".join(lines)))
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    assert targets.finish(broken, target, d, file=comp.path) is None
    first = d.errors[0]
    assert first.message == "glslang: 'fxc_nope' : undeclared identifier"
    assert first.origin is not None and first.origin.line == want
    assert first.origin.file == fs.line_map[emitted][0]
    assert fx_lines[want - 1] in d.render_one(first)     # the caret shows the .fx line
