"""fxc.effect.binding: each pass's binding (shader per stage, entry, bound compile arguments,
reached globals), resolved once when the Effect is built, and what lowering and the analyses
read of it; fxc.sema.reach, the one call-graph walk."""
import pytest

import fxc
from fxc.api import effect_diagnostics
from fxc.diagnostics import Diagnostics, FxcError
from fxc.effect.binding import find_binding
from fxc.front import ast
from fxc.sema.preshader import DERIVED
from fxc.sema.reach import reachable

SRC = """
float4 Tint = {1, 0.5, 0.25, 1};
float Gain = 2;
float Unused;
int Pick = 1;
texture Tex;
sampler2D Smp = sampler_state { Texture = <Tex>; };
float helper2(float x) { return x * Gain; }
float helper(float x) { return helper2(x) + 1; }
float4 VS(float4 p : POSITION, uniform float k, uniform float4 t) : POSITION { return p * k + t; }
float4 PS(float2 uv : TEXCOORD0, uniform float s) : COLOR { return tex2D(Smp, uv) * helper(s); }
float4 PS2() : COLOR { return Tint; }
VertexShader vsVar = compile vs_3_0 VS(3.0, Tint);
PixelShader psArr[2] = { compile ps_3_0 PS2(), compile ps_3_0 PS(0.5) };
technique Main {
    pass A { VertexShader = compile vs_3_0 VS(2.0 * 2, Tint); PixelShader = compile ps_3_0 PS(Gain * 2); }
    pass B { VertexShader = (vsVar); PixelShader = (psArr[Pick]); }
    pass { VertexShader = NULL; PixelShader = compile ps_3_0 PS2(); }
}
"""


@pytest.fixture(scope="module")
def fx():
    return fxc.load(SRC, path="t.fx")


def test_stage_bindings_hold_the_entry_profile_and_bound_arguments(fx):
    a = find_binding(fx, "Main", "A")
    assert a is not None and list(a.stages) == ["vertex", "pixel"]
    vs, ps = a.stages["vertex"], a.stages["pixel"]
    assert (vs.compile.profile, vs.entry.name, vs.entry.decl.body is not None) == (
        "vs_3_0", "VS", True)
    # a folded constant, a global by name (bound as that global: value None), a preshader
    assert [(type(x.expr).__name__, x.value) for x in vs.args] == [("Binary", 4.0),
                                                                    ("Ident", None)]
    assert [x.value for x in ps.args] == [DERIVED] and ps.arg_errors == []
    assert fx.technique("Main").pass_("A").shaders["pixel"].derived == [0]


def test_shader_variables_and_arrays_resolve_to_their_compile_expression(fx):
    b = find_binding(fx, "Main", "B")
    vs, ps = b.stages["vertex"], b.stages["pixel"]
    assert vs.entry.name == "VS" and [x.value for x in vs.args] == [3.0, None]
    # psArr[Pick]: the parameter's initial value (1) picks the element once (W0302)
    assert ps.entry.name == "PS" and [x.value for x in ps.args] == [0.5]
    assert "W0302" in [d.code for d in effect_diagnostics(fx).items]


def test_the_binding_is_private_to_the_compiler(fx):
    p = fx.technique("Main").pass_("A")
    assert p._binding is find_binding(fx, "Main", "A")
    assert set(fx.to_json()["techniques"][0]["passes"][0]) == {
        "name", "annotations", "script", "states", "shaders", "location"}


def test_null_stage_and_unnamed_pass_names(fx):
    p = find_binding(fx, "Main", "p2")
    assert p is not None and p.node.name is None and p.index == 2
    assert p.stages["vertex"].shader is None and p.stages["vertex"].entry is None
    assert find_binding(fx, "Main", "P2") is p and find_binding(fx, "Main", "2") is p
    assert find_binding(fx, "Main", "Nope") is None and find_binding(fx, "Other", "A") is None


def test_reached_globals_are_the_used_by_lists(fx):
    a = find_binding(fx, "Main", "A")
    # helper -> helper2 reads Gain; the sampler brings its texture; Unused and Pick are not read
    assert a.reached == {"Tint", "Gain", "Smp", "Tex"}
    assert sorted(p.name for p in fx.parameters if "Main/A" in p.used_by) == ["Gain", "Tint"]
    assert fx.parameter("Unused").used_by == []
    assert fx.texture("Tex").used_by == ["Main/A", "Main/B"]
    assert fx.sampler("Smp").texture == "Tex"


def test_non_constant_argument_is_recorded_and_reported_when_lowered():
    src = """float4 PS(uniform float k) : COLOR { return k; }
    float g;
    technique T { pass P { PixelShader = compile ps_2_0 PS(g++); } }"""
    fx = fxc.load(src, path="t.fx")
    ps = find_binding(fx, "T", "P").stages["pixel"]
    assert [x.value for x in ps.args] == [0.0]
    assert len(ps.arg_errors) == 1 and "not a constant" in ps.arg_errors[0][1]
    with pytest.raises(FxcError) as e:
        fx.compile("T", "P")
    assert [d.code for d in e.value.diagnostics.errors] == ["E0505"]


def test_unsupported_stages_and_asm_are_recorded_for_lowering():
    src = """float4 VS(float4 p : POSITION) : SV_Position { return p; }
    float4 GS(float4 p : SV_Position) : SV_Position { return p; }
    technique10 T { pass P { SetVertexShader(CompileShader(vs_4_0, VS()));
        SetGeometryShader(CompileShader(gs_4_0, GS())); } }
    technique U { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = asm { ps_2_0 mov oC0, c0 }; } }"""
    fx = fxc.load(src, path="t.fx")
    t = find_binding(fx, "T", "P")
    assert [s.name for s in t.unsupported] == ["SetGeometryShader"] and list(t.stages) == ["vertex"]
    u = find_binding(fx, "U", "P")
    assert isinstance(u.stages["pixel"].shader, ast.AsmBlock) and u.stages["pixel"].compile is None
    assert fx.technique("U").pass_("P").has_asm and not fx.technique("T").pass_("P").has_asm
    for tech in ("T", "U"):
        with pytest.raises(FxcError) as e:
            fx.compile(tech, "P")
        assert [d.code for d in e.value.diagnostics.errors] == ["E0501"]


def test_lowering_and_the_analyses_compile_what_the_binding_says(fx):
    from fxc.analysis.stages import pass_stages
    b = find_binding(fx, "Main", "B")
    prog = fx.compile("Main", "B")
    assert (prog.vertex.entry, prog.vertex.profile) == ("VS", "vs_3_0")
    assert (prog.fragment.entry, prog.fragment.profile) == ("PS", "ps_3_0")
    # the sampler's texture in the program is the model's resolution of Texture = <Tex>
    assert [(s.sampler, s.texture) for s in prog.samplers] == [("Smp", "Tex")]
    stages = pass_stages(fx._compilation, "Main", "B")     # what the interpreter runs
    assert [(st, ir.entry, ir.profile) for st, ir in stages] == [
        ("vertex", b.stages["vertex"].entry, "vs_3_0"), ("pixel", b.stages["pixel"].entry, "ps_3_0")]
    vs, ps = stages[0][1].args, stages[1][1].args
    assert [a.kind for a in vs] == ["in", "const", "const"] and vs[1].value.values == (3.0,)
    assert vs[2].source is fx._compilation.checked.globals["Tint"]
    assert [a.value.values for a in ps if a.kind == "const"] == [(0.5,)]


def test_a_front_end_alone_gets_its_binding_from_a_model_built_on_the_side():
    from fxc import api
    from fxc.back.glsl.program import lower_pass
    comp = api.front_end(SRC, path="t.fx")
    assert comp.effect is None
    prog = lower_pass(comp, "Main", "A", "glsl330", Diagnostics())
    assert prog.fragment.entry == "PS" and [s.texture for s in prog.samplers] == ["Tex"]


def test_reachable_walks_callees_depth_first_once_with_the_globals_they_read(fx):
    cm = fx._compilation.checked
    ps = find_binding(fx, "Main", "A").stages["pixel"].entry
    r = reachable(ps)
    assert [f.name for f in r.functions] == ["PS", "helper", "helper2"]
    assert [g.name for g in r.globals] == ["Smp", "Gain"]
    assert reachable(cm.function("PS2")[0]).globals[0].name == "Tint"
