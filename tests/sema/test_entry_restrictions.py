"""fxc.sema.entry_restrictions: what D3D refuses in the code one entry compiles to, at one profile
(division by a constant zero after constant propagation, negative uint constants at SM 2/3,
static samplers and textures). Each case is compiled with the profiles
on both sides of the rule's boundary, through lowering as ``fxc compile -E main -T ...`` does,
and the nearest legal form must still compile. Written from the HLSL rules."""
from __future__ import annotations

import pathlib

import pytest

from fxc import api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.back.glsl import program as lower
from fxc.sema.entry_restrictions import shader_model


def compile_errors(src: str, profile: str, entry: str = "main") -> list:
    comp = api.front_end(src, path="t.fx")
    diags = Diagnostics(source_map=comp.diagnostics.source_map)
    try:
        lower.lower_entry(comp, entry, profile, "glsl330", diags)
    except FxcError:
        pass
    return diags.errors


def where(errs: list) -> list[tuple[str, int, int]]:
    return [(e.code, e.origin.line, e.origin.col) for e in errs]


ALL = ("ps_2_0", "ps_3_0", "ps_4_0", "ps_5_0")


def test_shader_model_of_a_profile():
    assert [shader_model(p) for p in ("ps_2_0", "vs_3_0", "ps_4_1", "ps_4_0_level_9_3",
                                      "ps_2_a", "fx_2_0")] == [2.0, 3.0, 4.1, 4.0, 2.0, 2.0]


@pytest.mark.parametrize("op,word", [("/", "division"), ("%", "remainder")])
def test_integer_division_by_a_propagated_zero(op, word):
    src = f"float4 main() : COLOR {{\n  int x = 1;\n  int y = 0;\n  return x {op} y;\n}}\n"
    for p in ALL:
        errs = compile_errors(src, p)
        assert where(errs) == [("E0451", 4, 14)], p
        assert errs[0].message == f"integer {word} by zero: the divisor is the constant 0"


def test_integer_division_by_zero_in_a_vector_and_compound_assignment():
    src = "int4 u;\nfloat4 main() : COLOR {\n  int4 d = int4(1, 0, 2, 3);\n  int4 r = u;\n" \
          "  r /= d;\n  return r;\n}\n"
    errs = compile_errors(src, "ps_4_0")
    assert where(errs) == [("E0451", 5, 8)]
    assert errs[0].message.endswith("the divisor is the constant (1, 0, 2, 3)")


def test_a_static_without_initial_value_is_zero_unless_written():
    src = "static uint i;\nfloat4 main() : COLOR { return 1 / i; }\n"
    assert where(compile_errors(src, "ps_4_0")) == [("E0451", 2, 36)]
    written = "static uint i;\nvoid set() { i = 2; }\nfloat4 main() : COLOR { set(); return 1 / i; }\n"
    assert compile_errors(written, "ps_4_0") == []


@pytest.mark.parametrize("src", [
    # the divisor changes in a loop, a branch, through an out argument or is a uniform
    "float4 main() : COLOR { int y = 0; for (int k = 0; k < 2; k++) y += 1; return 4 / y; }",
    "float4 c;\nfloat4 main() : COLOR { int y = 0; if (c.x > 0) y = 2; else y = 1; return 4 / y; }",
    "void two(out int v) { v = 2; }\nfloat4 main() : COLOR { int y = 0; two(y); return 4 / y; }",
    "int u;\nfloat4 main() : COLOR { return 4 / u; }",
    # a branch that is never taken is not compiled
    "float4 main() : COLOR { int y = 0; if (0) return 4 / y; return 1; }",
    # a function no entry calls is not compiled
    "float4 unused() { int y = 0; return 4 / y; }\nfloat4 main() : COLOR { return 1; }",
])
def test_divisions_that_are_not_by_a_constant_zero(src):
    for p in ALL:
        assert compile_errors(src + "\n", p) == [], p


def test_float_division_of_constants_by_zero_is_refused_before_sm4():
    src = "float4 main() : COLOR {\n  float x = 1;\n  float y = 0;\n  return x / y;\n}\n"
    for p in ("ps_2_0", "ps_3_0", "vs_3_0"):
        errs = compile_errors(src, p)
        assert where(errs) == [("E0452", 4, 14)], p
        assert errs[0].message == ("floating-point division by zero in a constant expression "
                                   "(refused before SM 4): the divisor is the constant 0")
    for p in ("ps_4_0", "ps_5_0"):
        assert compile_errors(src, p) == [], p
    # a variable divided by zero is left to the hardware
    assert compile_errors("float4 c;\nfloat4 main() : COLOR { return c / 0.0; }\n", "ps_2_0") == []


def test_negative_constant_to_uint_before_sm4():
    src = "float4 main() : COLOR {\n  uint x = 3000000000;\n  return x;\n}\n"
    for p in ("ps_2_0", "ps_3_0"):
        errs = compile_errors(src, p)
        assert where(errs) == [("E0453", 2, 12)], p
        assert errs[0].message == ("a uint cannot hold the negative constant -1294967296 "
                                   "before SM 4 (integers are floats there)")
    assert compile_errors(src, "ps_4_0") == []
    assert compile_errors("float4 main() : COLOR { uint x = 3000000000u; uint y = 7; "
                          "return x + y; }\n", "ps_2_0") == []


def test_static_sampler_cannot_sample():
    src = "static sampler2D s;\nfloat4 main(float2 uv : TEXCOORD0) : COLOR {\n" \
          "  return tex2D(s, uv);\n}\n"
    errs = compile_errors(src, "ps_2_0")
    assert where(errs) == [("E0454", 3, 16)]
    assert errs[0].message.startswith("'s' holds no sampler (a static sampler is never bound)")
    sm4 = "Texture2D t;\nstatic SamplerState s;\nfloat4 main() : SV_Target {\n" \
          "  float4 unused = t.Sample(s, float2(0, 0));\n  return 0;\n}\n"
    assert where(compile_errors(sm4, "ps_4_0")) == [("E0454", 4, 28)]


def test_static_texture_must_be_given_a_uniform_one_before_its_sample_is_used():
    head = "Texture2D real;\nSamplerState s;\n"
    bad = head + "static Texture2D t;\nfloat4 main() : SV_Target { return t.Sample(s, 0.5); }\n"
    errs = compile_errors(bad, "ps_4_0")
    assert where(errs) == [("E0454", 4, 36)]
    assert errs[0].message.startswith("'t' holds no texture")
    for good in [
        "static Texture2D t = real;\nfloat4 main() : SV_Target { return t.Sample(s, 0.5); }\n",
        # an unused sample is dropped, and so is a branch never taken
        "static Texture2D t;\nfloat4 main() : SV_Target { float4 u = t.Sample(s, 0.5); "
        "return 0; }\n",
        "static Texture2D t;\nfloat4 main() : SV_Target { if (0) return t.Sample(s, 0.5); "
        "return 0; }\n",
    ]:
        assert compile_errors(head + good, "ps_4_0") == [], good
    # passing the static on does not bind it
    chain = head + "static Texture2D t;\nfloat4 main(Texture2D p) : SV_Target { p = t; " \
        "return p.Sample(s, 0.5); }\n"
    assert [e.code for e in compile_errors(chain, "ps_4_0")] == ["E0454"]


def test_entry_restrictions_apply_per_pass_of_an_effect():
    src = ("float4 PS() : COLOR { float x = 1; float y = 0; return x / y; }\n"
           "technique A { pass P { PixelShader = compile ps_4_0 PS(); } }\n"
           "technique B { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    comp = api.front_end(src, path="t.fx")
    d4 = Diagnostics(source_map=comp.diagnostics.source_map)
    lower.lower_pass(comp, "A", "P", "glsl330", d4)
    assert d4.errors == []
    d2 = Diagnostics(source_map=comp.diagnostics.source_map)
    with pytest.raises(FxcError):
        lower.lower_pass(comp, "B", "P", "glsl330", d2)
    assert where(d2.errors) == [("E0452", 1, 60)]


def test_hex_literals_beyond_int_are_unsigned_for_uint():
    assert compile_errors("float4 main() : COLOR { uint u = 0xfffffffe; return u; }\n",
                          "ps_2_0") == []


def _folded_at(src: str, profile: str) -> dict[str, tuple]:
    """The integer values check_entry folds for the entry 'main', by the local they are
    assigned to (``int name = <expr>;``)."""
    from fxc.front import ast
    from fxc.sema.entry_restrictions import check_entry
    comp = api.front_end(src, path="t.fx", check=True)
    cm = comp.checked
    entry = cm.functions["main"][0]
    values = check_entry(cm, entry, profile, Diagnostics())
    out = {}
    for n in ast.walk(entry.decl):
        if isinstance(n, ast.Variable) and n.init is not None and id(n.init) in values:
            out[n.name] = values[id(n.init)].values
    return out


def test_sm3_integers_fold_as_floats_after_propagation():
    # SM1-3: exact + - * / %, float32 negation, no int range (consteval.LegacyFolder)
    src = """float4 main() : COLOR {
        int a = 16777221; int b = 3; int m = -2147483648;
        int q = a / b; int n = -a; int nq = n / b; int r = n % 10; int p = -m;
        int s = m * 2; int w = 3000000000u;
        return float4(q, nq, r, p + s + w); }"""
    got = _folded_at(src, "ps_3_0")
    assert got["q"] == (5592407.0,)
    assert got["n"] == (-16777220.0,)          # float32 negation
    assert got["nq"] == (-5592406.0,)          # trunc(-16777220 / 3)
    assert got["r"] == (0.0,)
    assert got["p"] == (2147483648.0,)         # beyond the int range: a float there
    assert got["s"] == (-4294967296.0,)
    assert got["w"] == (3000000000.0,)
    assert _folded_at(src, "ps_4_0") == {}     # SM4 keeps the GPU's 32-bit integers


def test_a_function_body_is_the_slice_of_its_declarations_walk():
    """_body_nodes slices the function's kept walk (the body's nodes run from the body to
    the first attribute); it must be what a walk of the body alone gives, attributes or
    not, whatever fields ast.cfg gives a Function."""
    from fxc.front import ast
    from fxc.sema.entry_restrictions import _body_nodes
    src = ("float g(float x) { return x * 2; }\n"
           "[maxvertexcount(3)] float h(float x) { [unroll] for (int i = 0; i < 2; i++) x += i;"
           " return x; }\n"
           "float4 main(float4 c : COLOR) : COLOR { return g(c.x) + h(c.y); }\n")
    comp = api.front_end(src, path="t.fx")
    funcs = [f for fs in comp.checked.functions.values() for f in fs]
    assert {f.decl.name for f in funcs} >= {"g", "h", "main"}
    assert any(f.decl.attributes for f in funcs)
    for f in funcs:
        assert _body_nodes(comp.checked, f).all == tuple(ast._walk(f.decl.body)), f.decl.name


_BODIES = [
    "float4 main(float4 c : COLOR) : COLOR { float a = c.x / 2; return c * a; }",
    "float4 main() : COLOR { int x = 1; int y = 0; return x / y; }",
    "float4 main() : COLOR { float4 v = 1; v %= 0; return v; }",
    "float4 main() : COLOR { uint u = -1; return u; }",
    "float4 main() : COLOR { uint u; u = -2; return u; }",
    "static int k = 3; float4 main() : COLOR { return k * 2; }",
    "sampler2D s; static sampler2D t; float4 main(float2 uv : TEXCOORD0) : COLOR "
    "{ return tex2D(t, uv); }",
    "sampler2D s; float4 main(float2 uv : TEXCOORD0) : COLOR { static sampler2D t; "
    "return tex2D(t, uv); }",
    "sampler2D s; float4 main(float2 uv : TEXCOORD0) : COLOR { sampler2D t = s; "
    "return tex2D(t, uv); }",
    "float4 main(float4 c : COLOR) : COLOR { for (int i = 0; i < 4; i++) c += i; return c; }",
]


def _inert_bodies_find_nothing(comp) -> int:
    """Runs the propagation on every body of ``comp`` at every shader model; where _inert
    says a body may skip it, the propagation must find no error and keep no folded value, and
    the check's answer is the propagation's. Returns how many bodies _inert skipped."""
    from fxc.sema import entry_restrictions as ER
    cm = comp.checked
    funcs = [f for fs in cm.functions.values() for f in fs if f.decl.body is not None]
    written = ER._written_statics(cm)
    skipped = 0
    for profile in ALL:
        sm = shader_model(profile)
        start = ER._starts(cm, sm, written)
        for f in funcs:
            nodes = ER._body_nodes(cm, f)
            p = ER._Propagate(cm, sm)
            p.begin(start, ER._read_locals(cm, nodes))
            p.run(f.decl.body)
            if ER._inert(cm, sm, start[1], nodes):
                skipped += 1
                assert (p.values, p.errors) == ({}, []), (profile, f.name)
            assert ER._check_function(cm, sm, written, f, f.decl.body) == (p.values,
                                                                         tuple(p.errors))
    return skipped


@pytest.mark.parametrize("src", _BODIES)
def test_a_body_skipped_as_inert_is_one_whose_propagation_finds_nothing(src):
    """_inert lets check_entry skip a body's propagation: wherever it says so, running the
    propagation anyway finds no error and keeps no folded value, at every shader model."""
    _inert_bodies_find_nothing(api.front_end(src, path="t.fx"))


_ROOT = pathlib.Path(__file__).parents[2]
_CORPUS = sorted([*_ROOT.glob("samples/*.fx"), *_ROOT.glob("tests/fx/*.fx"),
                  *_ROOT.glob("tests/fx/legacy/*.fx")])


def test_inert_bodies_of_the_corpus_find_nothing():
    """The same over every effect of samples/, tests/fx and tests/fx/legacy: what keeps a new
    check of _Propagate (or a new trigger of an existing one) from being skipped unseen for a
    body _inert calls inert, since _inert looks for each trigger in its own code."""
    skipped = checked = 0
    for path in _CORPUS:
        try:
            comp = api.front_end(path)
        except FxcError:        # an effect the corpus keeps for its errors
            continue
        checked += 1
        skipped += _inert_bodies_find_nothing(comp)
    assert checked >= 20 and skipped >= 100, (checked, skipped)


def test_a_float_only_body_is_inert_and_a_division_is_not():
    from fxc.sema import entry_restrictions as ER
    for src, inert in ((_BODIES[0].replace("/ 2", "* 2.0"), True), (_BODIES[0], False),
                       (_BODIES[9], False)):
        cm = api.front_end(src, path="t.fx").checked
        f = cm.entry("main")
        sm = 2.0
        start = ER._starts(cm, sm, ER._written_statics(cm))
        assert ER._inert(cm, sm, start[1], ER._body_nodes(cm, f)) is inert, src


def test_every_check_says_what_it_looks_at_or_cannot_report():
    """_inert skips a body with none of what the checks look at (_LOOKS_AT): every code the
    checks report is declared there, and a code that is not is refused where it is reported
    (that _inert then looks for it is the corpus test's to catch)."""
    from fxc.sema import entry_restrictions as ER
    assert set(ER._LOOKS_AT) == set(ER.CODES)
    cm = api.front_end(_BODIES[0], path="t.fx").checked
    p = ER._Propagate(cm, 2.0)
    with pytest.raises(AssertionError, match="E0499"):
        p.error("E0499", "a check nobody declared", cm.entry("main").decl.span)
