"""Metal argument indices: each Metal index space numbered from 0 (spirv_cross.metal_indices),
written into the SPIR-V spirv-cross reads (spirv.rebind), and a pass Metal cannot bind refused
(spirv_cross.too_many) rather than given an index Metal does not have."""
from __future__ import annotations

import os

from fxc.back.tools import spirv, spirv_cross
from fxc.diagnostics import Diagnostics
from fxc.program import ResourceInfo
from tests import needs


def _res(kind, binding, set_=0):
    return ResourceInfo(f"r{binding}", kind, set_, binding)


def test_each_metal_index_space_counts_from_zero_in_binding_order():
    rs = [_res("uniform_block", 0), _res("texture", 1), _res("sampler", 2), _res("texture", 3),
          _res("sampler", 4), _res("combined", 5), _res("sampler", 6)]
    assert spirv_cross.metal_indices(rs) == {(0, 0): 0, (0, 1): 0, (0, 2): 0, (0, 3): 1,
                                             (0, 4): 1, (0, 5): 2, (0, 6): 3}


def test_a_pass_metal_cannot_bind_is_named():
    rs = [_res("texture", 1 + 2 * u) for u in range(17)] + \
         [_res("sampler", 2 + 2 * u) for u in range(17)]
    assert spirv_cross.too_many(rs) == "17 samplers (Metal has 16 slots)"
    assert spirv_cross.too_many(rs[:16] + rs[17:33]) is None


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
