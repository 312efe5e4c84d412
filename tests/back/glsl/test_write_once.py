"""A stage shared by several passes is written once per compilation and target where what it
is written with is the same (fxc.back.glsl.program ``_write_stage_once``): work counted, and
every pass's GLSL is what writing that pass alone gives, also where the program around the
shared stage differs (GLSL 450's uniform block is the union of both stages' uniforms)."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.back.glsl import program as P
from fxc.diagnostics import Diagnostics

# One vertex shader for three passes; P0 and P1 read the same uniforms (the vertex stage's
# block is the same), P2 reads one more (its program's block differs).
SRC = """float4x4 WVP; float4 Tint; float4 Extra;
sampler2D Diffuse;
struct V { float4 p : POSITION; float2 uv : TEXCOORD0; };
V VS(float4 p : POSITION, float2 uv : TEXCOORD0) { V o; o.p = mul(p, WVP); o.uv = uv; return o; }
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(Diffuse, uv) * Tint; }
float4 PSx(float2 uv : TEXCOORD0) : COLOR { return tex2D(Diffuse, uv) * Tint + Extra; }
technique T {
    pass P0 { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); }
    pass P1 { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); }
    pass P2 { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PSx(); }
}
"""


def _programs(names: str, target: str):
    comp = api.front_end(SRC, path="t.fx")
    api.build(comp)
    return {n: P.lower_pass(comp, "T", n, target, Diagnostics(source_map=comp.diagnostics.source_map))
            for n in names}


@pytest.fixture
def writes(monkeypatch):
    """Every ``write_stage`` call, as (entry, target version)."""
    calls: list[tuple[str, int]] = []
    real = P.G.write_stage

    def counting(ir, names, cm, options, *rest):
        calls.append((ir.entry.name, options.version))
        return real(ir, names, cm, options, *rest)
    monkeypatch.setattr(P.G, "write_stage", counting)
    return calls


def test_a_shared_vertex_shader_is_written_once_per_program_it_can_be_in(writes):
    _programs(["P0", "P1", "P2"], "glsl330")
    assert writes.count(("VS", 330)) == 1            # loose uniforms: the same text thrice
    assert writes.count(("PS", 330)) == 1 and writes.count(("PSx", 330)) == 1
    writes.clear()
    _programs(["P0", "P1", "P2"], "glsl450")
    assert writes.count(("VS", 450)) == 2            # P2's uniform block has Extra too


@pytest.mark.parametrize("target", ["glsl330", "glsl450", "essl300"])
def test_each_pass_writes_what_it_writes_alone(target):
    together = _programs(["P2", "P0", "P1"], target)
    for name, prog in together.items():
        alone = _programs([name], target)[name]
        assert prog.vertex.code == alone.vertex.code
        assert prog.fragment.code == alone.fragment.code
        assert prog.vertex.line_map == alone.vertex.line_map
    assert "Extra" in together["P2"].vertex.code or target != "glsl450"
    assert "Extra" not in together["P0"].vertex.code
