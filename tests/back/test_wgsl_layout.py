"""The wgsl target's uniform block: WGSL has no strides, so a std140 layout its types do not
have (``float[4]``: stride 16 where WGSL's is 4) is found before naga runs (E0705, naming the
member), and naga's WGSL is validated by naga's own WGSL front end, both stages of a pass in
one naga process.
"""
from __future__ import annotations

import pytest

from fxc.back import targets
from fxc.back.tools import naga, spirv
from fxc.diagnostics import Diagnostics


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_the_layout_check_sees_what_naga_drops():
    """The check of the SPIR-V before naga (``spirv.wgsl_layout``) on the glsl450 code
    (unpadded): a float[4]'s stride and a mat2's column stride, which naga's WGSL loses."""
    d = Diagnostics()
    vert = "#version 450\nlayout(location = 0) in vec4 p;\nvoid main() { gl_Position = p; }\n"
    frag = ("#version 450\nlayout(std140, binding = 0) uniform G { float w[4]; mat2 m; };\n"
            "layout(location = 0) out vec4 o;\nvoid main() { o = vec4(w[1], m[1], w[3]); }\n")
    from fxc.program import Program, StageSource
    p = Program("T", "P", "glsl450", vertex=StageSource("vertex", vert, "VS", "vs_3_0"),
                fragment=StageSource("fragment", frag, "PS", "ps_3_0"))
    spv = targets.finish(p, "spirv", d)
    assert spv is not None, d.render()
    assert spirv.wgsl_layout(spv.fragment.binary) == "w: array stride 16, WGSL's 4"
    frag2 = frag.replace("float w[4]; ", "")
    p2 = Program("T", "P", "glsl450", vertex=p.vertex,
                 fragment=StageSource("fragment", frag2.replace("w[1]", "0.0").replace(
                     "w[3]", "1.0"), "PS", "ps_3_0"))
    spv2 = targets.finish(p2, "spirv", d)
    assert spv2 is not None, d.render()
    assert spirv.wgsl_layout(spv2.fragment.binary) == "m: matrix column stride 16, WGSL's 8"
    assert spirv.wgsl_layout(spv.vertex.binary) is None      # no block


@pytest.mark.tools("naga")
def test_a_pass_validates_in_one_naga_process_naming_the_stage():
    """``naga.validate_modules``: both stages in one process (what a check costs is mostly
    the process), naga's message without its terminal colours."""
    from fxc.back.tools import process
    good = "@fragment fn main() -> @location(0) vec4<f32> { return vec4<f32>(1.0); }\n"
    bad = ("struct G { w: array<f32, 4>, }\n@group(0) @binding(0) var<uniform> u: G;\n"
           "@fragment fn main() -> @location(0) vec4<f32> { return vec4<f32>(u.w[1]); }\n")
    process.clear_memo()
    before = process.LAUNCHES.get("naga", 0)
    d = Diagnostics()
    assert naga.validate_modules({"vertex": good, "fragment": good}, d)
    assert not naga.validate_modules({"vertex": good, "fragment": bad}, d, what="T/P")
    assert process.LAUNCHES["naga"] - before == 2
    assert [e.code for e in d.errors] == ["E0705"]
    message = d.errors[0].message
    assert message.startswith("naga (WGSL of T/P): ") and "fragment.wgsl" in message
    assert "vertex.wgsl" not in message.split("failed for the following inputs")[-1]
    assert "stride 4 is not a multiple of the required alignment 16" in message
    assert "\x1b" not in message
