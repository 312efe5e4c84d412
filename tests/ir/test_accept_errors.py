"""Located errors (never internal errors) for shaders fxc cannot lower, in constructs the
accept work touched: a called prototype without a body (E0515)."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.back.glsl.program import lower_entry

PROTO_CALLED = """float4 helper();
float4 main() : COLOR { return helper(); }
"""
PROTO_UNUSED = """float4 helper();
float4 unused() { return helper(); }
float4 main() : COLOR { return 1; }
"""


def _lower(src: str) -> Diagnostics:
    comp = api.front_end(src, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    try:
        lower_entry(comp, "main", "ps_3_0", "glsl330", d)
    except FxcError:
        pass
    return d


def test_called_prototype_is_E0515() -> None:
    d = _lower(PROTO_CALLED)
    errs = [x for x in d.items if x.code == "E0515"]
    assert errs and "helper" in errs[0].message
    assert errs[0].origin.line == 1


@pytest.mark.parametrize("src", [PROTO_UNUSED])
def test_unreached_prototype_is_fine(src: str) -> None:
    d = _lower(src)
    assert not d.has_errors, d.items
