"""Metal argument indices: each Metal index space numbered from 0 (spirv_cross.metal_indices),
written into the SPIR-V spirv-cross reads (spirv.rebind), and a pass Metal cannot bind refused
(spirv_cross.too_many) rather than given an index Metal does not have."""
from __future__ import annotations

import os

from fxc.back.tools import spirv, spirv_cross
from fxc.diagnostics import Diagnostics
from fxc.program import ResourceInfo
from tests import needs


def _res(kind, binding, stages=("vertex", "fragment"), set_=0):
    return ResourceInfo(f"r{binding}", kind, set_, binding, stages=list(stages))


def test_each_metal_index_space_counts_from_zero_in_binding_order():
    rs = [_res("uniform_block", 0), _res("texture", 1), _res("sampler", 2), _res("texture", 3),
          _res("sampler", 4), _res("combined", 5), _res("sampler", 6)]
    assert spirv_cross.metal_indices(rs) == {(0, 0): 0, (0, 1): 0, (0, 2): 0, (0, 3): 1,
                                             (0, 4): 1, (0, 5): 2, (0, 6): 3}


def test_each_stage_function_has_its_own_slots():
    """Metal's tables are per function: what both stages use comes first, then each stage's
    own from there, so a vertex-only and a fragment-only texture share an index."""
    rs = [_res("uniform_block", 0), _res("texture", 1, ["vertex"]),
          _res("sampler", 2, ["vertex"]), _res("texture", 3, ["fragment"]),
          _res("sampler", 4, ["fragment"]), _res("texture", 5), _res("sampler", 6)]
    assert spirv_cross.metal_indices(rs) == {(0, 0): 0, (0, 5): 0, (0, 6): 0, (0, 1): 1,
                                             (0, 2): 1, (0, 3): 1, (0, 4): 1}


def test_a_pass_metal_cannot_bind_is_named_by_stage():
    frag = [_res("texture", 1 + 2 * u, ["fragment"]) for u in range(16)] + \
           [_res("sampler", 2 + 2 * u, ["fragment"]) for u in range(16)]
    vert = [_res("texture", 40, ["vertex"]), _res("sampler", 41, ["vertex"])]
    # ps_3_0's 16 samplers and a vertex shader's own: each function holds its own
    assert spirv_cross.too_many(frag + vert) is None
    shared = [_res("texture", 40), _res("sampler", 41)]      # both stages read this one
    assert spirv_cross.too_many(frag + shared) == \
        "the fragment function needs 17 sampler slots (Metal has 16)"
    # a combined image-sampler after separate textures: the index it gets is what counts
    combined = [_res("texture", 1)] + [_res("combined", 2 + u) for u in range(16)]
    assert spirv_cross.too_many(combined) == \
        "the vertex function needs 17 sampler slots (Metal has 16); " \
        "the fragment function needs 17 sampler slots (Metal has 16)"


def test_rebind_changes_only_the_bindings(tmp_path):
    """A real module (multitexture.fx's fragment stage): rebound, it still validates, and
    fxc's reflection (which tests/build/test_manifest.py checks against spirv-cross) reads
    the new bindings and nothing else changed."""
    needs.tools(*needs.TARGET_TOOLS["spirv"])
    from fxc.cli import main
    fx = os.path.join(os.path.dirname(__file__), "..", "..", "samples", "multitexture.fx")
    assert main(["compile", fx, "--all", "-T", "spirv", "-o", str(tmp_path), "-q"]) == 0
    [frag] = [p for p in tmp_path.iterdir() if p.name.endswith(".frag.spv")]
    spv = frag.read_bytes()
    before = spirv.reflect(spv)
    mapping = spirv_cross.metal_indices(before)
    rebound = spirv.rebind(spv, mapping)
    assert {r.name: (r.kind, r.binding) for r in spirv.reflect(rebound)} == \
        {r.name: (r.kind, mapping[(r.set, r.binding)]) for r in before}
    assert sorted(mapping.values()) != sorted(r.binding for r in before)   # it did renumber
    assert len(spirv.rebind(spv, mapping)) == len(spv)
    assert spirv.rebind(spv, {}) == spv
    assert spirv.validate(spirv.rebind(spv, mapping), Diagnostics())


def test_a_pass_with_more_samplers_than_a_metal_function_holds_is_e0708(tmp_path, capsys):
    """17 samplers read by one pixel shader (d3dcompiler refuses them unless its optimisation
    removes some: fxc warns, W0507, and SPIR-V is made): Metal's fragment function has 16
    sampler slots, so msl is E0708 naming the pass and the stage, and nothing is written."""
    needs.tools(*needs.TARGET_TOOLS["msl"])
    from fxc.cli import main
    fx = tmp_path / "s17.fx"
    fx.write_text("".join(f"texture T{u}; sampler2D S{u} = sampler_state {{ Texture = <T{u}>; }};\n"
                          for u in range(17))
                  + "float4 PS(float2 uv : TEXCOORD0) : COLOR { return "
                  + " + ".join(f"tex2D(S{u}, uv)" for u in range(17)) + "; }\n"
                  "technique T { pass P { PixelShader = compile ps_3_0 PS(); } }\n")
    assert main(["compile", str(fx), "--all", "-T", "msl", "-o", str(tmp_path / "m"), "-q",
                 "--no-cache"]) == 1
    err = capsys.readouterr().err
    assert "error[E0708]: T/P: Metal cannot bind this pass's resources: the fragment function " \
           "needs 17 sampler slots (Metal has 16)" in err
    assert not (tmp_path / "m" / "manifest.json").exists()
    assert main(["compile", str(fx), "--all", "-T", "spirv", "-o", str(tmp_path / "s"),
                 "-q", "--no-cache"]) == 0
    assert "warning[W0507]: 17 samplers sampled by the fragment shader; ps_3_0 has 16" in \
        capsys.readouterr().err
