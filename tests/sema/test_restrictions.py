"""What Microsoft's compiler refuses and the checker must refuse too (fxc.sema.restrictions,
fxc.sema.overload, the shape rules of fxc.sema.types): each class with its code, location and
message, written from the HLSL rules (not from any peer suite), and beside each refusal the
nearest legal form, which must still compile (legacy effects use it)."""
from __future__ import annotations

import pytest

from fxc import api
from fxc.sema import types as T


from diagnose import diags


def errors(src: str) -> list[tuple[str, int, int]]:
    return [(x.code, x.origin.line, x.origin.col) for x in diags(src).errors]


def ok(src: str) -> None:
    assert errors(src) == [], diags(src).render()


def only(src: str, code: str, line: int, col: int) -> str:
    """The one error ``src`` gives: its code and place; returns its message."""
    d = diags(src)
    got = [(x.code, x.origin.line, x.origin.col) for x in d.errors]
    assert got == [(code, line, col)], d.render()
    return d.errors[0].message


PS = "float4 main() : COLOR { return 0; }\n"


# --- matrix majority -----------------------------------------------------------------------

def test_majority_written_twice_is_refused_once_is_fine():
    msg = only("row_major row_major float4x4 m;\n" + PS, "E0440", 1, 21)
    assert msg == "'row_major' is written twice in the declaration of 'm'"
    ok("row_major float4x4 m;\ncolumn_major float3x4 n[2];\n" + PS)


@pytest.mark.parametrize("src,line,col,what", [
    ("column_major float4 f;\n", 1, 14, "'float4' ('f')"),
    ("struct S { row_major float3 v; };\n", 1, 22, "'float3' (member 'v')"),
    ("typedef column_major float2 f2;\n", 1, 22, "'float2' (typedef 'f2')"),
    ("typedef float4x4 pair[2];\nrow_major pair p;\n", 2, 11, "'float4x4[2]' ('p')"),
    ("struct S { float4x4 m; };\ncolumn_major S s;\n", 2, 14, "'S' ('s')"),
    ("float4 f(uniform row_major float4 v) : COLOR { return v; }\n", 1, 28,
     "'float4' (parameter 'v')"),
])
def test_majority_applies_only_to_matrices(src, line, col, what):
    msg = only(src + PS, "E0441", line, col)
    assert msg.endswith(f"applies only to matrix types, not to {what}")


def test_typedef_majority_cannot_be_reversed_but_may_be_repeated():
    msg = only("typedef row_major float4x4 R;\ncolumn_major R m;\n" + PS, "E0442", 2, 14)
    assert msg == "'column_major' conflicts with the 'row_major' of type 'R' ('m')"
    only("typedef row_major float4x4 R;\ntypedef column_major R C;\n" + PS, "E0442", 2, 22)
    ok("typedef row_major float2x2 R;\nrow_major R m;\nR n;\n" + PS)


def test_typedef_majority_reaches_the_variable():
    comp = api.front_end("typedef row_major float2x2 R;\nR m;\nfloat2x2 n;\n" + PS, path="t.fx")
    assert comp.checked.globals["m"].row_major and not comp.checked.globals["n"].row_major


# --- parameters ----------------------------------------------------------------------------

def test_default_values_only_on_trailing_parameters():
    msg = only("float f(float a, float b = 1, float c) { return a + b + c; }\n" + PS,
               "E0443", 1, 37)
    assert msg == "'f': parameter 'c' needs a default value, as it follows 'b' which has one"
    only("float f(float a = 1, out float b) { b = a; return a; }\n" + PS, "E0443", 1, 32)
    ok("float f(float a, float b = 1, uniform float c = 2) { return a + b + c; }\n" + PS)


@pytest.mark.parametrize("kind", ["out", "inout"])
def test_out_parameters_have_no_default_value(kind):
    msg = only(f"float f(float a, {kind} float b = 1.0) {{ b = a; return a; }}\n" + PS,
               "E0444", 1, 29 + len(kind))
    assert msg == f"'f': {kind} parameter 'b' cannot have a default value"


def test_array_parameters_give_their_size():
    msg = only("float f(float a[]) { return a[0]; }\n" + PS, "E0445", 1, 15)
    assert msg == "'f': array parameter 'a' must give its size"
    ok("float f(float a[2]) { return a[0]; }\n" + PS)


# --- initial values of uniforms --------------------------------------------------------------

@pytest.mark.parametrize("decl,col", [
    ("float a = 7;\nfloat4 b = a;\n", 12),
    ("float a = 7;\nfloat4 b = {1, 2, a, 4};\n", 19),
    ("cbuffer C { float a = 7; float4 b = a; };\n", None),
])
def test_uniform_initial_value_must_be_literal(decl, col):
    d = diags(decl + PS)
    (e,) = d.errors
    assert e.code == "E0446"
    assert e.message == ("initial value of 'b' must be a literal expression; it reads 'a' (only "
                         "literals and static const values are allowed)")
    if col is not None:
        assert (e.origin.line, e.origin.col) == (2, col)


def test_uniform_initial_value_may_use_literals_static_consts_and_intrinsics():
    ok("static const float k = 7;\nfloat4 b = {1, 2, k, 4};\nfloat c = -k * 2;\n"
       "float3 L = normalize(float3(1, 1, 1));\nfloat4x4 M = float4x4(1,0,0,0, 0,1,0,0, "
       "0,0,1,0, 0,0,0,1);\n" + PS)
    # statics are not uniforms: their initial values run in the shader
    ok("float a = 7;\nstatic float4 b = a;\n" + PS)


def test_uniform_initial_value_cannot_call_a_user_function():
    msg = only("float one() { return 1; }\nfloat u = one();\n" + PS, "E0446", 2, 11)
    assert msg == "initial value of 'u' must be a literal expression; it calls the function 'one'"


# --- statement attributes ------------------------------------------------------------------

@pytest.mark.parametrize("attrs,col,msg", [
    ("[loop] [unroll(1)]", 12, "attribute '[unroll]' cannot be combined with '[loop]'"),
    ("[fastopt] [unroll]", 15, "attribute '[unroll]' cannot be combined with '[fastopt]'"),
    ("[unroll] [unroll]", 14, "attribute '[unroll]' is given twice on one statement"),
])
def test_loop_attributes_that_exclude_each_other(attrs, col, msg):
    src = (f"float4 main() : COLOR {{ float r = 0;\n  {attrs} for (int i = 0; i < 4; i++) "
           "r += 1;\n  return r; }\n")
    assert only(src, "E0447", 2, col - 2) == msg
    ok("float4 main() : COLOR { float r = 0;\n  [unroll(4)] for (int i = 0; i < 4; i++) r += 1;\n"
       "  [loop] [fastopt] while (r < 8) r += 1;\n  return r; }\n")


def test_branch_attributes_that_exclude_each_other():
    src = "float4 u;\nfloat4 main() : COLOR {\n  [branch] [{}] if (u.x > 0) return 1;\n  return 0; }\n"
    assert only(src.replace("{}", "flatten"), "E0447", 3, 12) == (
        "attribute '[flatten]' cannot be combined with '[branch]'")
    assert only(src.replace("{}", "branch"), "E0447", 3, 12) == (
        "attribute '[branch]' is given twice on one statement")
    ok(src.replace("[{}] ", ""))


# --- ?: shapes -------------------------------------------------------------------------------

@pytest.mark.parametrize("cond,operands", [
    ("float4", "float2x2"), ("float2x2", "float4"), ("float3", "float4"), ("float4", "float4x1"),
])
def test_conditional_condition_shape(cond, operands):
    src = (f"{cond} c;\n{operands} a, b;\nfloat4 main() : COLOR {{\n  {operands} r = c ? a : b;\n"
           "  return 0; }\n")
    msg = only(src, "E0448", 4, 8 + len(operands))
    assert msg.startswith(f"the condition of '?:' is '{cond}' but its operands are '{operands}'")


@pytest.mark.parametrize("cond,operands", [
    ("float", "float4"), ("float4", "float"), ("float2x2", "float2x2"), ("float4", "float1x4"),
    ("bool3", "float3"),
])
def test_conditional_condition_shapes_that_fit(cond, operands):
    ok(f"{cond} c;\n{operands} a, b;\nfloat4 main() : COLOR {{ {operands} r = c ? a : b; "
       "return 0; }\n")


def test_conditional_matrix_operands_must_nest():
    msg = only("float2x4 a;\nfloat3x2 b;\nfloat4 main() : COLOR { float2x2 r = 0 ? a : b; "
               "return 0; }\n", "E0417", 3, 38)
    assert msg == "'?:' operands 'float2x4' and 'float3x2' are incompatible"
    ok("float3x3 a;\nfloat2x2 b;\nfloat4 main() : COLOR { float2x2 r = 1 ? a : b; return 0; }\n")


# --- overload resolution -----------------------------------------------------------------------

@pytest.mark.parametrize("decls,arg", [
    ("void f(float a) {}\nvoid f(float1 a) {}", "x"),              # float and float1 are one
    ("void f(float a);\nvoid f(float1 a) {}", "x"),                # even as a prototype
    ("void f(int a) {}\nvoid f(float a) {}", "true"),              # bool is as far from both
    ("void f(int a) {}\nvoid f(uint a) {}", "3"),                  # an unsuffixed literal too
    ("void f(float3 a) {}\nvoid f(float2 a) {}", "float4(x, x, x, x)"),  # two truncations
    ("void f(float3 a) {}\nvoid f(float4 a) {}", "x"),             # two splats
    ("void f(float2x2 a) {}\nvoid f(float4 a) {}", "float4(x, x, x, x)"),  # same count
    ("void f(float4x3 a) {}\nvoid f(float2x2 a) {}", "(float4x4)x"),
    # minimum precision: two narrowings of a float are equally far, however much they narrow
    ("void f(min16float a) {}\nvoid f(min10float a) {}", "x"),
    ("void f(min16float a) {}\nvoid f(min10float a) {}", "half(x)"),
    ("void f(min16int a) {}\nvoid f(min12int a) {}", "int(x)"),
])
def test_ambiguous_overloads(decls, arg):
    src = f"{decls}\nfloat4 main() : COLOR {{ float x = 1;\n  f({arg});\n  return 0; }}\n"
    d = diags(src)
    (e,) = d.errors
    assert (e.code, e.origin.line, e.origin.col) == ("E0405", 4, 3)
    assert e.message.startswith("ambiguous call to 'f' with (")
    assert len(e.notes) == 2 and all(m.startswith("candidate: void f(") for m, _ in e.notes)


@pytest.mark.parametrize("decls,arg,picked", [
    ("float f(float a) { return 1; }\nfloat f(float2 a) { return 2; }", "x", 1),   # exact
    ("float f(half4 a) { return 1; }\nfloat f(float2 a) { return 2; }", "float4(x, x, x, x)", 1),
    ("float f(float4 a) { return 1; }\nfloat f(int2 a) { return 2; }", "int4(1, 2, 3, 4)", 1),
    ("float f(float2 a) { return 1; }\nfloat f(double a) { return 2; }", "x", 1),  # splat first
    ("float f(half a) { return 1; }\nfloat f(double a) { return 2; }", "x", 2),    # widen > narrow
    ("float f(int a) { return 1; }\nfloat f(uint a) { return 2; }", "3u", 2),
    ("float f(float a, float b) { return 1; }\nfloat f(float3 a, float3 b) { return 2; }",
     "x, half3(x, x, x)", 2),                                     # a truncation loses
    # minimum-precision types are their own types: a change of sign beats a narrowing to
    # min16int/min16uint, an exact min16int match beats the promotion to int, and a narrowing
    # within the integers beats a change of class.
    ("float f(uint a) { return 1; }\nfloat f(min16int a) { return 2; }", "int(x)", 1),
    ("float f(min16uint a) { return 1; }\nfloat f(int a) { return 2; }", "uint(x)", 2),
    ("float f(min16int a) { return 1; }\nfloat f(int a) { return 2; }", "min16int(x)", 1),
    ("float f(int a) { return 1; }\nfloat f(min16int a) { return 2; }", "min16int(x)", 2),
    ("float f(min16int a) { return 1; }\nfloat f(float a) { return 2; }", "int(x)", 1),
])
def test_overload_picks_the_best(decls, arg, picked):
    comp = api.front_end(f"{decls}\nfloat4 main() : COLOR {{ float x = 1; return f({arg}); }}\n",
                         path="t.fx")
    call = next(c for c in comp.checked.calls.values()
                if getattr(c, "name", None) == "f")
    fs = comp.checked.functions["f"]
    assert call is fs[picked - 1]


@pytest.mark.parametrize("a,b,redefined", [
    ("min16int", "int", False), ("min12int", "min16int", False), ("min16uint", "uint", False),
    ("min16float", "half", False), ("min16float", "min10float", False),
    ("min16float2", "min16float2", True), ("dword", "uint", True),
])
def test_minimum_precision_types_are_distinct_in_signatures(a, b, redefined):
    """``f(min16int)`` and ``f(int)`` are two overloads; a repeated spelling is a
    redefinition (E0403 at the second definition)."""
    src = (f"float f({a} x) {{ return 1; }}\nfloat f({b} x) {{ return 2; }}\n"
           "float4 main() : COLOR { return 0; }\n")
    if redefined:
        only(src, "E0403", 2, 7)
    else:
        ok(src)


def test_minimum_precision_types_compute_as_their_full_type():
    comp = api.front_end("float4 main() : COLOR { min16int i = 3; min16float h = 0.5;\n"
                         "  return i * h; }\n", path="t.fx")
    ret = comp.checked.function("main")[0].decl.body.stmts[2].value
    assert comp.checked.type_of(ret) == T.HALF
    assert T.parse_builtin("min16int2") == T.vec("int", 2)
    assert str(T.parse_builtin("min16int2")) == "min16int2"


# --- swizzles, conversions, intrinsic arguments, template spellings ------------------------------

def test_matrix_swizzle_uses_one_form():
    msg = only("float4 main() : COLOR { float3x2 m = 0;\n  float2 p = m._11_m00;\n  return 0; }\n",
               "E0411", 2, 14)
    assert msg == ("invalid matrix swizzle '._11_m00' on 'float3x2' (zero-based _mRC and "
                   "one-based _RC subscripts cannot be mixed)")
    ok("float4 main() : COLOR { float3x2 m = 0; float2 p = m._11_21 + m._m00_m10; return 0; }\n")


@pytest.mark.parametrize("ret,value,good", [
    ("float1x3", "float4(1, 2, 3, 4)", True),     # a vector is a row: it shrinks into 1xN
    ("float3x1", "float4(1, 2, 3, 4)", False),    # ... but not into Nx1
    ("float3x1", "float3(1, 2, 3)", True),        # the same count converts either way
    ("float3", "float4x1(1, 2, 3, 4)", True),     # Nx1 and 1xN shrink into vectors
    ("float3", "float1x4(1, 2, 3, 4)", True),
    ("float3x1", "float1x4(1, 2, 3, 4)", False),  # matrices must nest: 1x4 holds no 3x1
    ("float1x3", "float4x1(1, 2, 3, 4)", False),
    ("float3x1", "float4x1(1, 2, 3, 4)", True),
])
def test_matrix_vector_shape_conversions(ret, value, good):
    src = f"{ret} f() {{ return {value}; }}\nfloat4 main() : COLOR {{ f(); return 0; }}\n"
    if good:
        ok(src)
    else:
        msg = only(src, "E0416", 1, 23)
        assert msg.startswith(f"cannot convert from '{value.split('(')[0]}' to '{ret}'")


@pytest.mark.parametrize("eta", ["float1x4", "float4x1"])
def test_refract_eta_is_no_matrix(eta):
    msg = only(f"float4 r, n;\n{eta} i;\nfloat4 main() : COLOR {{ return refract(r, n, i); }}\n",
               "E0404", 3, 32)
    assert msg.endswith("eta must be a scalar, not a matrix")


@pytest.mark.parametrize("spelled", ["vector<float>", "matrix<float>", "matrix<float, 4>"])
def test_vector_and_matrix_templates_are_given_whole_or_not_at_all(spelled):
    d = diags(f"float4 main() : COLOR {{ {spelled} v = 0; return 0; }}\n")
    (e,) = d.errors
    assert (e.code, e.origin.line, e.origin.col) == ("E0219", 1, 25)
    assert e.message.startswith(f"'{spelled.split('<')[0]}' needs all its template arguments")
    ok("float4 main() : COLOR { vector v = 1; matrix m = 0; vector<float, 3> w = 0; "
       "matrix<float, 2, 3> n = 0; return v; }\n")
