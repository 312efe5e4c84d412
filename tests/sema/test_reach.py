"""fxc.sema.reach: the one reachability walk and its variations (pre-order for the profile rules
and analyses, callees first with one copy per SM4 object binding for lowering, the globals a
pass reads for ``used_by``, resolved by the checker or by name without it). Each case asserts
the exact reached set and order on a small effect written for it."""
from __future__ import annotations

import pytest

import fxc
from fxc import api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.effect.build import build_effect
from fxc.ir import lower
from fxc.ir.passes import model
from fxc.sema import reach


def checked(src: str):
    return api.front_end(src, path="t.fx").checked


def stage(src: str, entry: str = "main", profile: str = "ps_3_0"):
    """One stage lowered the way ``fxc compile -E`` does, and its diagnostics."""
    comp = api.front_end(src, path="t.fx")
    d = Diagnostics()
    ir = lower._lower_stage(comp, model(comp), comp.checked.entry(entry), profile, [], d, None)
    return ir, d


def copies(ir) -> list[tuple[str, list[str]]]:
    """Each function copy lowering makes, in order: its name and the globals its object
    parameters are bound to."""
    return [(sp.func.name, [sp.binding[id(p)].name for p in sp.func.params
                            if id(p) in sp.binding]) for sp in ir.specs]


def used_by(src: str) -> dict[str, list[str]]:
    """Parameter/texture/sampler -> passes using it, with the checker (what ``fxc.load``
    gives) and, checked to agree unless told, without it (the syntax-only walk)."""
    eff = fxc.load(src, path="t.fx")
    return {x.name: x.used_by for x in [*eff.parameters, *eff.textures, *eff.samplers]}


def used_by_unchecked(src: str) -> dict[str, list[str]]:
    comp = api.front_end(src, path="t.fx", check=False)
    eff = build_effect(comp.module, comp.diagnostics)
    return {x.name: x.used_by for x in [*eff.parameters, *eff.textures, *eff.samplers]}


# --- the walk itself ------------------------------------------------------------------------

GRAPH = {"main": ["a", "b"], "a": ["leaf"], "b": ["leaf", "c"], "c": [], "leaf": []}


def test_walk_orders_each_node_once():
    pre = reach.Walk(GRAPH.__getitem__, key=str)
    pre.add("main")
    assert pre.order == ["main", "a", "leaf", "b", "c"]
    post = reach.Walk(GRAPH.__getitem__, key=str, callees_first=True)
    post.add("main")
    assert post.order == ["leaf", "a", "c", "b", "main"]


def test_a_later_root_adds_only_what_is_new():
    w = reach.Walk(GRAPH.__getitem__, key=str, callees_first=True)
    w.add("b")
    w.add("main")
    assert w.order == ["leaf", "c", "b", "a", "main"]


def test_walk_ends_on_a_cycle():
    cyc = {"x": ["y"], "y": ["x", "z"], "z": []}
    w = reach.Walk(cyc.__getitem__, key=str, callees_first=True)
    w.add("x")
    assert w.order == ["z", "y", "x"]


# --- functions: pre-order (profile rules) and callees first (lowering) ---------------------

DIAMOND = """
float g1; float g2; float g3; float unused;
float leaf() { return g3; }
float b() { return leaf() + g2; }
float a() { return leaf(); }
float dead() { return unused; }
float4 main() : COLOR { return a() + b() + g1; }
"""


def test_reachable_is_entry_first_in_call_order():
    r = reach.reachable(checked(DIAMOND).entry("main"))
    assert [f.name for f in r.functions] == ["main", "a", "leaf", "b"]
    assert [g.name for g in r.globals] == ["g1", "g3", "g2"]


def test_lowering_keeps_callees_first():
    ir, d = stage(DIAMOND)
    assert not d.errors
    assert [f.name for f in ir.functions] == ["leaf", "a", "b", "main"]
    assert [g.name for g in ir.uniforms] == ["g1", "g2", "g3"]     # declaration order


def test_recursion_is_rejected_before_any_walk():
    src = "float g(float x);\nfloat f(float x) { return g(x); }\nfloat g(float x) { return f(x); }\n" \
          "float4 main() : COLOR { return f(1); }\n"
    with pytest.raises(FxcError) as e:
        api.front_end(src, path="t.fx")
    assert [x.code for x in e.value.diagnostics.errors] == ["E0410"]


# --- overloads: resolved when the checker ran, every overload by name when not ---------------

OVERLOADS = """
float fa; float ia;
float f(float x) { return x * fa; }
float f(int x) { return x * ia; }
float4 PS() : COLOR { return f(1.5); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
"""


def test_overloads_resolved_by_the_checker():
    assert used_by(OVERLOADS) == {"fa": ["T/P"], "ia": []}
    cm = checked(OVERLOADS)
    assert reach.used_globals(cm, [cm.entry("PS")], []) == {"fa"}
    ir, _ = stage(OVERLOADS, "PS")
    assert [(f.name, [str(p.type) for p in f.params]) for f in ir.functions] == \
        [("f", ["float"]), ("PS", [])]


def test_overloads_by_name_without_the_checker():
    # Without the checker nothing says which overload a call picks: all are followed.
    assert used_by_unchecked(OVERLOADS) == {"fa": ["T/P"], "ia": ["T/P"]}


# --- parameter defaults, static initialisers, compile arguments ----------------------------

DEFAULTS = """
float gs; float other;
float scale(float v, float s = gs) { return v * s; }
float4 PS() : COLOR { return scale(2); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
"""


def test_a_parameter_default_is_read_by_the_caller():
    assert used_by(DEFAULTS) == used_by_unchecked(DEFAULTS) == {"gs": ["T/P"], "other": []}
    ir, _ = stage(DEFAULTS, "PS")
    assert [f.name for f in ir.functions] == ["scale", "PS"]
    assert [g.name for g in ir.uniforms] == ["gs"]


STATICS = """
float u; float w; float unused;
float helper() { return u * 2; }
static float k = helper();
float4 PS() : COLOR { return k; }
static float p2 = w * 3;
float4 PS2() : COLOR { return p2; }
technique T { pass P { PixelShader = compile ps_3_0 PS(); }
              pass Q { PixelShader = compile ps_3_0 PS2(); } }
"""


def test_a_static_initialiser_runs_in_the_shader():
    # k does not fold: it is assigned at the start of main(), so helper and u are reached.
    ir, d = stage(STATICS, "PS")
    assert not d.errors
    assert [f.name for f in ir.functions] == ["PS", "helper"]
    assert [g.name for g in ir.statics] == ["k"]
    assert [g.name for g in ir.uniforms] == ["u"]


def test_used_by_follows_static_initialisers():
    want = {"u": ["T/P"], "w": ["T/Q"], "unused": []}
    assert used_by(STATICS) == used_by_unchecked(STATICS) == want
    ir, _ = stage(STATICS, "PS2")
    assert [f.name for f in ir.functions] == ["PS2"]
    assert ([g.name for g in ir.statics], [g.name for g in ir.uniforms]) == (["p2"], ["w"])


PRESHADER = """
float gain; float bias;
float twice(float x) { return 2 * x + bias; }
float4 PS(uniform float k) : COLOR { return k; }
technique T { pass P { PixelShader = compile ps_3_0 PS(twice(gain)); } }
"""


def test_a_function_reached_only_through_a_compile_argument():
    assert used_by(PRESHADER) == used_by_unchecked(PRESHADER) == {"gain": ["T/P"],
                                                                  "bias": ["T/P"]}
    eff = fxc.load(PRESHADER, path="t.fx")
    cm = eff._compilation.checked
    assert [f.name for f in reach.reachable(cm.entry("PS")).functions] == ["PS"]
    pb = eff.techniques[0].passes[0]._binding
    assert [f.name for _, f in reach.call_sites(cm, pb.arg_exprs[0])] == ["twice"]
    # lowering reaches it too (after the entry: it is a root of its own)
    assert eff.compile("T", "P", "glsl330").functions == ["PS", "twice"]


# --- SM4 object parameters: one copy per binding, callees first ----------------------------

OBJECTS = """
Texture2D texA; Texture2D texB; SamplerState samp;
float4 look(Texture2D t, SamplerState s, float2 uv) { return t.Sample(s, uv); }
float4 twice(Texture2D t, float2 uv) { return look(t, samp, uv) * 2; }
float4 main(float2 uv : TEXCOORD0) : SV_Target
{ return twice(texA, uv) + look(texB, samp, uv) + twice(texA, uv); }
"""


def test_one_copy_per_object_binding():
    ir, d = stage(OBJECTS, profile="ps_4_0")
    assert not d.errors
    assert [f.name for f in ir.functions] == ["look", "twice", "main"]
    assert copies(ir) == [("look", ["texA", "samp"]), ("twice", ["texA"]),
                          ("look", ["texB", "samp"]), ("main", [])]
    # each copy calls the copy its call site binds
    main = ir.specs[-1]
    assert [ir.specs.index(c) for c in main.calls.values()] == [1, 2, 1]
    assert [ir.specs.index(c) for c in ir.specs[1].calls.values()] == [0]


def test_the_copies_are_the_sema_walks_and_lowering_takes_them_as_they_are():
    # fxc.sema.reach.ObjectCopies computes the copies from the checked module alone;
    # lowering consumes them (one Spec per Copy, same order, same call edges).
    cm = checked(OBJECTS)
    d = Diagnostics()
    walk = reach.ObjectCopies(cm, d)
    walk.add(cm.entry("main"))
    order = walk.order
    assert not d.errors
    assert [f.name for f in walk.functions()] == ["look", "twice", "main"]
    assert [(c.func.name, [c.binding[id(p)].name for p in c.func.params if id(p) in c.binding])
            for c in order] == [("look", ["texA", "samp"]), ("twice", ["texA"]),
                                ("look", ["texB", "samp"]), ("main", [])]
    assert [order.index(c) for c in order[-1].calls.values()] == [1, 2, 1]
    ir, _ = stage(OBJECTS, profile="ps_4_0")
    assert copies(ir) == [(c.func.name, [c.binding[id(p)].name for p in c.func.params
                                         if id(p) in c.binding]) for c in order]
    assert [[ir.specs.index(x) for x in sp.calls.values()] for sp in ir.specs] == \
        [[order.index(x) for x in c.calls.values()] for c in order]


def test_a_local_copy_of_an_object_binds_as_its_global():
    src = OBJECTS.replace("return twice(texA, uv)", "Texture2D l = texA; return twice(l, uv)")
    ir, d = stage(src, profile="ps_4_0")
    # a local copy of a global stands for it (fxc.sema.objects)
    assert not d.errors
    assert copies(ir)[0] == ("look", ["texA", "samp"])


SHARED = """
float a; float b; float c; float k = 2; static float s = a * k;
float g(float x) { return x * b + s; }
float4 VS(float4 p : POSITION) : POSITION { return p * g(1); }
float4 PS1() : COLOR { return a; }
float4 PS2(uniform float m) : COLOR { return c * m; }
technique T {
    pass P1 { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS1(); }
    pass P2 { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS2(k); }
}
"""


def test_used_globals_kept_per_root_is_the_walk_from_all_roots():
    """``used_by`` keeps what each entry and compile argument reaches (``memo``) for all the
    passes: each pass's set is the one walk from all its roots gives, and a root shared by
    two passes is walked once."""
    comp = api.front_end(SHARED, path="t.fx")
    cm = comp.checked
    vs, ps1, ps2 = cm.entry("VS"), cm.entry("PS1"), cm.entry("PS2")
    arg = next(n for n in fxc.front.ast.walk(comp.module) if isinstance(n, fxc.front.ast.CompileExpr)
               and n.entry == "PS2").args[0]
    memo: dict[int, set[str]] = {}
    for entries, exprs in (([vs, ps1], []), ([vs, ps2], [arg]), ([ps2], [])):
        assert reach.used_globals(cm, entries, exprs, memo) == \
            reach.used_globals(cm, entries, exprs), [f.name for f in entries]
    assert reach.used_globals(cm, [vs, ps1], []) == {"a", "b", "k", "s"}
    assert reach.used_globals(cm, [vs, ps2], [arg]) == {"a", "b", "c", "k", "s"}
    assert set(memo) == {id(vs), id(ps1), id(ps2), id(arg)}
    assert used_by(SHARED) == {"a": ["T/P1", "T/P2"], "b": ["T/P1", "T/P2"], "c": ["T/P2"],
                               "k": ["T/P1", "T/P2"]}
