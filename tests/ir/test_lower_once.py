"""A shader shared by several passes of an effect is lowered once per compilation
(fxc.ir.lower ``_lower_stage_once``): work counted, and what each pass gets (its diagnostics,
its interpolation modes) is what lowering it on its own gives."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.diagnostics import Diagnostics
from fxc.back.glsl.program import lower_pass
import fxc.ir.lower as L

# One vertex shader (with a loop long enough to warn, W0506) for two passes whose pixel
# shaders read TEXCOORD0 flat in one and not at all in the other (where the vertex output
# keeps its own mode). Passes C-J bind compile arguments: a stage is lowered once per
# distinct folded value (-0.0 is not 0.0) and global passed by name; a preshader argument
# (an expression of uniforms, lowered as an expression of the pass) each time.
SRC = """struct V { float4 p : POSITION; float4 a : TEXCOORD0; };
float K;
V VS(float4 p : POSITION) { V o; o.p = p; o.a = p;
    for (int i = 0; i < 1000000000; i++) o.a += p;
    return o; }
V VSk(float4 p : POSITION, uniform float k) { V o; o.p = p * k; o.a = p; return o; }
struct Flat { nointerpolation float4 a : TEXCOORD0; };
float4 PSflat(Flat i) : COLOR { return i.a; }
float4 PSsmooth() : COLOR { return K; }
technique T {
    pass A { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PSflat(); }
    pass B { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PSsmooth(); }
    pass C { VertexShader = compile vs_3_0 VSk(2.0); PixelShader = compile ps_3_0 PSsmooth(); }
    pass D { VertexShader = compile vs_3_0 VSk(2.0); PixelShader = compile ps_3_0 PSflat(); }
    pass E { VertexShader = compile vs_3_0 VSk(-0.0); PixelShader = compile ps_3_0 PSsmooth(); }
    pass F { VertexShader = compile vs_3_0 VSk(0.0); PixelShader = compile ps_3_0 PSsmooth(); }
    pass G { VertexShader = compile vs_3_0 VSk(K); PixelShader = compile ps_3_0 PSsmooth(); }
    pass H { VertexShader = compile vs_3_0 VSk(K); PixelShader = compile ps_3_0 PSsmooth(); }
    pass I { VertexShader = compile vs_3_0 VSk(K * 2); PixelShader = compile ps_3_0 PSsmooth(); }
    pass J { VertexShader = compile vs_3_0 VSk(K * 2); PixelShader = compile ps_3_0 PSsmooth(); }
}
"""


@pytest.fixture
def lowered(monkeypatch):
    """Every ``_lower_stage`` call of the compile, as (entry name, profile)."""
    calls: list[tuple[str, str]] = []
    real = L._lower_stage

    def counting(comp, effect, entry, profile, *rest):
        calls.append((entry.name, profile))
        return real(comp, effect, entry, profile, *rest)

    monkeypatch.setattr(L, "_lower_stage", counting)
    return calls


def _passes(order: str):
    comp = api.front_end(SRC, path="t.fx")
    api.build(comp)
    out = {}
    for name in order:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        out[name] = (lower_pass(comp, "T", name, "glsl330", d), d)
    return out


def test_a_shared_vertex_shader_is_lowered_once(lowered):
    _passes("ABCD")
    assert lowered.count(("VS", "vs_3_0")) == 1
    # the same bound value in C and D: once; each pixel shader once
    assert lowered.count(("VSk", "vs_3_0")) == 1
    assert lowered.count(("PSflat", "ps_3_0")) == 1 and lowered.count(("PSsmooth", "ps_3_0")) == 1


def test_bound_arguments_share_a_stage_only_where_their_values_and_globals_are_the_same(
        lowered):
    got = _passes("CDEFGHIJ")
    # C = D (2.0), E (-0.0) and F (0.0) apart, G = H (the global K), I and J (K * 2) each
    assert lowered.count(("VSk", "vs_3_0")) == 1 + 2 + 1 + 2
    assert got["E"][0].vertex.code != got["F"][0].vertex.code
    for name in "CDEFGHIJ":
        alone = _passes(name)[name][0]
        assert got[name][0].vertex.code == alone.vertex.code, name


@pytest.mark.parametrize("order", ["AB", "BA"])
def test_each_pass_reports_and_writes_what_it_would_alone(order):
    got = _passes(order)
    for name in "AB":
        prog, d = got[name]
        alone, d_alone = _passes(name)[name]
        assert prog.vertex.code == alone.vertex.code and prog.fragment.code == alone.fragment.code
        assert [(x.code, x.origin.line, x.origin.col) for x in d.items] == \
            [(x.code, x.origin.line, x.origin.col) for x in d_alone.items]
        assert [x.code for x in d.items] == ["W0506"]
    # the pixel shader's interpolation reaches its own pass's vertex stage only
    assert "flat out vec4 v_TEXCOORD0;" in got["A"][0].vertex.code
    assert "flat" not in got["B"][0].vertex.code
