"""The checker: every E04xx code at least once with its location, recovery (many errors in
one run), conversions, swizzles, overload resolution, folding, and the side tables."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.sema import types as T
from fxc.sema.check import parse_matrix_swizzle, parse_swizzle


from diagnose import diags


def codes(src: str) -> list[tuple[str, int, int]]:
    return [(x.code, x.origin.line, x.origin.col) for x in diags(src).items]


def checked(src: str):
    return api.front_end(src, path="t.fx")


@pytest.mark.parametrize("code,src,line,col", [
    ("E0401", "float4 PS() : COLOR { return colr; }\nfloat4 color;", 1, 30),
    # The parser knows every struct name (pre-scan); the checker sees S used before it exists.
    ("E0402", "S x;\nstruct S { float a; };", 1, 1),
    ("E0403", "float a;\nfloat a;", 2, 1),
    ("E0404", "float f(float x) { return x; }\nfloat g() { return f(1, 2); }", 2, 20),
    ("E0405", "float h(int a) { return a; }\nfloat h(uint a) { return a; }\n"
              "float g() { return h(1.5); }", 3, 20),
    ("E0406", "float g() { const float c = 1; c = 2; return c; }", 1, 32),
    ("E0407", "cbuffer B { float4 u; }\nfloat4 g() { u = 1; return u; }", 2, 14),
    ("E0408", "float g(float a) { (a + 1) = 2; return a; }", 1, 21),
    ("E0409", "float g(float x) { if (x > 0) return 1; }", 1, 7),
    ("E0410", "int b(int x);\nint a(int x) { return b(x); }\nint b(int x) { return a(x); }", 3, 5),
    ("E0411", "float g(float3 v) { return v.xr; }", 1, 28),
    ("E0412", "float4 g() { return float4(1, 2, 3); }", 1, 21),
    ("E0413", "void v() {}\nfloat g() { return v() + 1; }", 2, 20),
    ("E0414", "void g() { break; }", 1, 12),
    ("E0415", "struct S { float a; };\nfloat g(S s) { return s.b; }", 2, 23),
    ("E0416", "struct S { float a; };\nfloat g(S s) { float4 x = s; return 0; }", 2, 27),
    ("E0417", "sampler2D s;\nfloat g() { return s + 1; }", 2, 20),
    ("E0418", "float n;\nfloat a[n];", 2, 9),
    ("E0419", "void g() { return 1; }", 1, 19),
    ("E0420", "float g(float x) { return x[0]; }", 1, 27),
    ("E0421", "Texture2D t;\nfloat4 g() { return t.Fetch(1); }", 2, 21),
])
def test_error_code_is_reported_at_its_location(code, src, line, col):
    got = codes(src)
    assert (code, line, col) in got, got


def test_full_message_with_suggestion_and_caret():
    d = diags("float4 color;\nfloat4 PS() : COLOR { return colr; }")
    assert d.render() == (
        "t.fx:2:30: error[E0401]: undeclared identifier 'colr'; did you mean 'color'?\n"
        " 2 | float4 PS() : COLOR { return colr; }\n"
        "   |                              ^^^^")


def test_overload_candidates_are_listed_as_notes():
    d = diags("float f(float x) { return x; }\nfloat f(float2 x) { return x.x; }\n"
              "float g() { return f(1, 2); }")
    (e,) = d.errors
    assert e.code == "E0404"
    assert [m for m, _ in e.notes] == ["candidate: float f(float x)", "candidate: float f(float2 x)"]
    assert [o.line for _, o in e.notes] == [1, 2]


def test_recursion_message_names_the_cycle():
    d = diags("int b(int x);\nint a(int x) { return b(x); }\nint b(int x) { return a(x); }")
    assert [e.message for e in d.errors] == [
        "recursive call: b -> a -> b (HLSL does not allow recursion)"]


def test_checker_keeps_going_after_errors():
    src = """float4 g(float3 v) {
      float a = nope1;
      float b = v.q;
      float c = nope2;
      return float4(1, 2, 3);
    }"""
    assert [c for c, _, _ in codes(src)] == ["E0401", "E0411", "E0401", "E0412"]


def test_truncation_warning():
    d = diags("float2 g(float4 v) { float2 t = v; return t; }")
    assert [(x.code, x.severity.value) for x in d.items] == [("W0401", "warning")]
    assert "implicit truncation of vector type" in d.items[0].message


def test_out_argument_must_be_lvalue():
    d = diags("void o(out float x) { x = 1; }\nvoid g() { o(1.0); }")
    assert [x.code for x in d.errors] == ["E0408"]


@pytest.mark.parametrize("target,errors", [
    ("(float2)p", []),                 # fewer components: the first ones
    ("(float3)(float)p.y", []),        # a scalar viewed as three: the same component thrice
    ("(int4)(float)p", []),
    ("(float3)s", []),
    ("(float3)p", ["E0416"]),          # no cast gives a float2 more components
    ("(float2)(p + 1)", ["E0408"]),    # a cast of an rvalue
    ("(float3)(s + 1)", ["E0408"]),
])
def test_cast_targets(target, errors):
    d = diags(f"float g() {{ float2 p = 0; float s = 0; {target} = float4(1, 2, 3, 4); "
              "return p.x + s; }")
    assert [x.code for x in d.errors] == errors, d.render()


def test_expression_types_side_table():
    comp = checked("float4x4 M;\nfloat3 g(float4 v) { return mul(v, M).xyz + 1.0.xxx; }")
    cm = comp.checked
    f = cm.function("g")[0]
    ret = f.decl.body.stmts[0].value
    assert cm.type_of(ret) == T.vec("float", 3)
    assert cm.type_of(ret.left.object) == T.vec("float", 4)        # mul(v, M)
    assert cm.type_of(ret.right) == T.vec("float", 3)              # 1.0.xxx


def test_overload_picks_cheapest_conversion():
    comp = checked("float f(float x) { return 1; }\nfloat f(int x) { return 2; }\n"
                   "float f(float3 x) { return 3; }\nfloat g() { return f(1) + f(1.0) + f(1.0.xxx); }")
    cm = comp.checked
    body = cm.function("g")[0].decl.body.stmts[0].value
    calls = [body.left.left, body.left.right, body.right]
    chosen = [str(cm.calls[id(c)].params[0].type) for c in calls]
    assert chosen == ["int", "float", "float3"]


def test_constant_folding_float32_and_int_division():
    comp = checked("static const float k = 0.1 + 0.2;\nstatic const int i = 7 / 2;\n"
                   "static const int j = -7 / 2;\nfloat a[i + 1];")
    g = comp.checked.globals
    import numpy as np
    assert g["k"].value.values[0] == float(np.float32(0.1) + np.float32(0.2))
    assert g["i"].value.values == (3,) and g["j"].value.values == (-3,)
    assert g["a"].type == T.ArrayType(T.FLOAT, 4)


@pytest.mark.parametrize("name,n,want", [("xyz", 4, (0, 1, 2)), ("rgba", 4, (0, 1, 2, 3)),
                                         ("xxx", 1, (0, 0, 0)), ("xr", 4, None),
                                         ("w", 3, None), ("xyzwx", 4, None)])
def test_swizzle_parsing(name, n, want):
    assert parse_swizzle(name, n) == want


def test_matrix_swizzle_parsing():
    assert parse_matrix_swizzle("_m00_m11", 4, 4) == ((0, 0), (1, 1))
    assert parse_matrix_swizzle("_11_44", 4, 4) == ((0, 0), (3, 3))
    assert parse_matrix_swizzle("_m33", 3, 3) is None


@pytest.mark.parametrize("src,dst,cost,trunc", [
    (T.FLOAT, T.FLOAT, 0, False), (T.HALF, T.FLOAT, 1, False), (T.INT, T.FLOAT, 2, False),
    (T.FLOAT, T.vec("float", 3), 4, False), (T.vec("float", 4), T.vec("float", 3), 8, True),
    (T.mat("float", 4, 4), T.mat("float", 3, 3), 8, True),
])
def test_conversion_costs(src, dst, cost, trunc):
    c = T.conversion(src, dst)
    assert c is not None and (c.cost, c.truncates) == (cost, trunc)


def test_no_conversion_widening_vectors():
    assert T.conversion(T.vec("float", 2), T.vec("float", 3)) is None


def test_arrays_convert_when_their_components_match():
    arr = T.ArrayType
    f32, f6 = arr(arr(T.FLOAT, 2), 3), arr(T.FLOAT, 6)
    assert T.conversion(f32, arr(arr(T.FLOAT, 3), 2)) is not None      # float[3][2] -> [2][3]
    assert T.conversion(arr(T.vec("float", 2), 3), f6) is not None      # float2[3] -> float[6]
    assert T.conversion(arr(T.INT, 6), f6) is None                     # another component type
    assert T.conversion(arr(T.FLOAT, 3), arr(T.FLOAT, 2)) is None      # another count
    assert T.conversion(T.vec("float", 4), arr(T.FLOAT, 4)) is None    # a vector is no array


def test_global_majority_and_pragma_pack_matrix():
    comp = checked("#pragma pack_matrix(row_major)\nfloat4x4 A;\ncolumn_major float4x4 B;")
    g = comp.checked.globals
    assert g["A"].row_major and not g["B"].row_major


def test_pack_matrix_pragma_applies_from_its_position():
    comp = checked("float4x4 A;\n#pragma pack_matrix(row_major)\nfloat4x4 B;\n"
                   "#pragma pack_matrix(column_major)\nfloat4x4 C;")
    g = comp.checked.globals
    assert (g["A"].row_major, g["B"].row_major, g["C"].row_major) == (False, True, False)


def test_user_function_named_like_an_intrinsic_overloads_it():
    comp = checked("float3 lerp(float3 a, float3 b, float3 t, float s) { return a; }\n"
                   "float g(float a) { return lerp(a, a, 0.5); }")
    cm = comp.checked
    call = cm.function("g")[0].decl.body.stmts[0].value
    from fxc.sema import intrinsics
    assert isinstance(cm.calls[id(call)], intrinsics.Intrinsic)


def test_typedef_and_block_scope():
    comp = checked("typedef float3 color3;\nfloat g() { color3 c = 1; return c.x; }")
    assert comp.checked.typedefs["color3"] == T.vec("float", 3)
    assert codes("float g() { { float inner = 1; } return inner; }") == [("E0401", 1, 41)]


def test_shadowing_in_inner_scope_is_allowed():
    comp = checked("float g(float x) { float y = x; { float y = 2; x += y; } return x + y; }")
    assert not comp.diagnostics.items


def test_out_of_range_int_literal_warns_and_wraps():
    d = diags("static const int a = 4294967297;\nfloat g() { return a; }")
    assert [(x.code, x.origin.line) for x in d.items] == [("W0402", 1)]


def test_long_generated_sum_checks_without_recursion_error():
    src = "float g() { return " + " + ".join(["0.5"] * 600) + "; }"
    assert not diags(src).items


def test_compile_arguments_are_checked_against_uniform_parameters():
    src = ("float4 Tint(uniform float k) : COLOR { return k; }\n"
           "technique T { pass P { PixelShader = compile ps_2_0 Tint(1.0, 2.0); } }")
    assert ("E0424", 2, 38) in codes(src)
    ok = ("float4 Tint(uniform float k) : COLOR { return k; }\n"
          "PixelShader ps = compile ps_2_0 Tint(2);\n"
          "technique T { pass P { PixelShader = (ps); } }")
    assert not [c for c in codes(ok) if c[0].startswith("E")]


def test_constant_index_out_of_bounds_and_matrix_to_vector():
    assert ("E0423", 1, 46) in codes("float g(float4 v) { float2x2 m = 0; return v[7]; }")
    assert ("E0416", 1, 42) in codes("float4 g(float4x4 M) { float4 w = 0; w = M; return w; }")


def test_absurdly_deep_expression_is_a_diagnostic_not_a_crash():
    from fxc.front import ast
    from fxc.sema.check import check
    from fxc.diagnostics import Diagnostics
    from fxc.source import SourceMap, Span
    sp = Span(0, 1)
    e = ast.FloatLit(sp, 1.0, "1.0")
    for _ in range(40000):
        e = ast.Binary(sp, "+", e, ast.FloatLit(sp, 1.0, "1.0"))
    f = ast.Function(sp, "g", ast.TypeRef(sp, "float"), (), ast.Block(sp, (ast.Return(sp, e),)))
    d = Diagnostics(source_map=SourceMap.identity("x"))
    check(ast.Module((f,), SourceMap.identity("x")), d)
    assert [x.code for x in d.errors] == ["E0422"]


@pytest.mark.parametrize("src, line, col, what", [
    ("void g;", 1, 6, "'g': void variables not allowed"),
    ("float4 PS() : COLOR {\n    void v;\n    return 0;\n}", 2, 10, "'v': void variables"),
    ("void a[2];", 1, 6, "'a': void variables"),
    ("typedef void V;\nV tv;", 2, 3, "'tv': void variables"),
    ("static const void s = 1;", 1, 19, "'s': void variables"),
    ("cbuffer B { void m; };", 1, 18, "'m': void variables"),
    ("struct S { float a; void m; };", 1, 21, "'m': void struct members not allowed"),
    ("float f(void x) { return 1; }", 1, 14, "'x': void parameters not allowed"),
])
def test_void_variables_are_an_error_reported_once(src, line, col, what):
    d = diags(src)
    assert [(x.code, x.origin.line, x.origin.col) for x in d.items] == [("E0425", line, col)], \
        d.render()
    assert what in d.items[0].message


@pytest.mark.parametrize("src, col, what", [
    ("float g(float2 v) { if (v) return 1; return 0; }", 25, "if"),
    ("float g(float2 v) { float r = 0; for (; v; v -= 1) r += 1; return r; }", 41, "for"),
    ("float g(float3 v) { while (v > 0) v -= 1; return v.x; }", 28, "while"),
    ("float g(int2 v) { do { v -= 1; } while (v); return v.x; }", 41, "do-while"),
    ("float g(float2x2 m) { if (m) return 1; return 0; }", 27, "if"),
])
def test_a_vector_or_matrix_condition_is_an_error(src, col, what):
    # D3D's compiler (X3019): "if statement conditional expressions must evaluate to a
    # scalar", for loops alike; only ?: takes a vector condition.
    d = diags(src)
    assert [(x.code, x.origin.line, x.origin.col) for x in d.items] == [("E0426", 1, col)], \
        d.render()
    assert d.items[0].message.startswith(f"{what} statement conditional expressions must "
                                         "evaluate to a scalar")


def test_scalar_conditions_of_every_kind_are_fine():
    assert not diags("float g(float1 a, float4 v, int i, bool b, float1x1 m) {\n"
                     "  if (a) return 1; if (v.x) return 2; if (any(v)) return 3;\n"
                     "  while (i) i--; for (; b; ) b = false; if (m) return 4;\n"
                     "  float4 s = v > 0 ? 1 : 0; return s.x; }").items


def test_void_parameter_list_and_void_functions_are_fine():
    assert not diags("float none(void);\nfloat none(void) { return 1; }\n"
                     "void f() {}\nfloat g() { f(); return none(); }").items


def test_a_void_variable_used_later_does_not_cascade():
    d = diags("float g() { void v; v = 1; return v + 1; }")
    assert [x.code for x in d.items] == ["E0425"], d.render()


def test_deep_recursion_raises_the_limit_only_inside_the_block():
    import sys
    from fxc.sema.check import RECURSION_LIMIT, deep_recursion
    old = sys.getrecursionlimit()
    try:
        sys.setrecursionlimit(1500)
        with deep_recursion():
            assert sys.getrecursionlimit() == RECURSION_LIMIT
        assert sys.getrecursionlimit() == 1500
        with pytest.raises(ValueError), deep_recursion(3000):
            assert sys.getrecursionlimit() == 3000
            raise ValueError
        assert sys.getrecursionlimit() == 1500      # restored on an exception too
        sys.setrecursionlimit(50000)
        with deep_recursion():                       # never lowers a higher limit
            assert sys.getrecursionlimit() == 50000
        assert sys.getrecursionlimit() == 50000
    finally:
        sys.setrecursionlimit(old)


def test_an_object_in_an_initializer_list_is_one_component():
    # D3D counts a compiled shader in a numeric list as one component: `float2 p = {5, <shader>}`
    # compiles, and p gets no default value.
    src = ("float4 fun() : COLOR { return 0; }\n"
           "float2 p = {5, CompileShader(ps_2_0, fun())};\n"
           "float4 main() : COLOR { return p.xyxy; }\n")
    d = diags(src)
    assert not d.has_errors, d.render("caret")
    assert checked(src).checked.globals["p"].value is None
    assert "E0412" in [x.code for x in diags(src.replace("{5, ", "{")).items]


def test_a_misspelt_constructor_is_suggested_as_the_type():
    """flaot4(1, 1, 1, 1) suggested 'asfloat' (only functions were candidates)."""
    (e,) = diags("float4 PS() : COLOR { return flaot4(1, 1, 1, 1); }").errors
    assert e.code == "E0401" and e.message == "undeclared function 'flaot4'; did you mean 'float4'?"
    (e,) = diags("struct Light { float3 p; };\n"
                 "float4 PS() : COLOR { Light l = Ligth(1, 2, 3); return 1; }").errors
    assert e.message.endswith("did you mean 'Light'?")
    (e,) = diags("float4 PS() : COLOR { return saturat(1); }").errors
    assert e.message.endswith("did you mean 'saturate'?")
