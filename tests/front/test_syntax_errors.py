"""Syntax errors: each malformed input gives a located E02xx error (line, column, message),
never an exception; recovery reports one error per broken declaration."""
from __future__ import annotations

import pytest

from fxc import cli
from fxc.diagnostics import Diagnostics, Severity
from fxc.front.parse import MAX_ERRORS, parse
from fxc.source import Preprocessed, SourceMap


def errors_of(src: str) -> list:
    diags = Diagnostics()
    parse(Preprocessed(src, SourceMap.identity(src, "bad.fx")), diags)
    return [d for d in diags.items if d.severity is Severity.ERROR]


# (id, source, line, column, code, words the message must contain)
CASES = [
    ("missing-semicolon-global", "float a = 1\nfloat b;", 1, 12, "E0202",
     "expected ';' after declaration"),
    ("missing-semicolon-statement", "float4 PS() : COLOR {\n    float x = 1\n    return x;\n}",
     2, 16, "E0202", "expected ';' after statement"),
    ("missing-semicolon-state", "technique T { pass P { ZEnable = true } }", 1, 38, "E0202",
     "expected ';' after state assignment"),
    ("missing-semicolon-sampler-state", "sampler s = sampler_state { Texture = <t> };", 1, 42,
     "E0202", "after state assignment"),
    ("missing-semicolon-after-struct", "struct S { float a; }\nfloat b;", 1, 22, "E0202",
     "expected ';' after declaration"),
    ("missing-semicolon-struct-member", "struct S { float a float b; };", 1, 19, "E0202",
     "after member declaration"),
    ("missing-brace-function", "float4 PS() : COLOR {\n    return 1;\n\ntechnique T { pass P { } }",
     4, 1, "E0204", "unexpected 'technique' (is a '}' missing before it?)"),
    ("unterminated-technique", "technique T {\n  pass P {\n    ZEnable = true;\n", 3, 20,
     "E0203", "unterminated block"),
    ("unterminated-function", "float4 PS() : COLOR { return 1;", 1, 32, "E0203",
     "unterminated block"),
    ("eof-in-expression", "float a = (1 + 2", 1, 17, "E0203", "unexpected end of file"),
    ("annotation-missing-type", 'float a < UIName = "x"; > = 1;', 1, 11, "E0204",
     "missing type before 'UIName'"),
    ("annotation-bad-value", 'float a < string UIName = ; > = 1;', 1, 27, "E0204",
     "expected an expression"),
    ("stray-character", "float a; @ float b;", 1, 10, "E0201", "unexpected character '@'"),
    ("stray-token-top-level", "float a; ) float b;", 1, 10, "E0204",
     "unexpected ')', expected a declaration"),
    ("stray-token-statement", "void f() { x = 1; ] }", 1, 19, "E0204", "unexpected ']'"),
    ("state-without-equals", "technique T { pass P { ZEnable true; } }", 1, 32, "E0206",
     "expected '=' after the state name"),
    ("state-without-value", "technique T { pass P { ZEnable = ; } }", 1, 34, "E0206",
     "expected a value after '='"),
    ("state-bad-index", "technique T { pass P { BlendEnable[i] = TRUE; } }", 1, 36, "E0204",
     "unexpected name 'i'"),
    ("pass-without-body", "technique T { pass P; }", 1, 21, "E0209",
     "a pass needs a body"),
    ("technique-without-body", "technique T;", 1, 12, "E0209", "a technique needs a body"),
    ("declaration-in-technique", "technique T { float x; }", 1, 15, "E0204",
     "in technique, expected 'pass' or '}'"),
    ("bad-cast", "float4 PS() : COLOR { return (float4 1; }", 1, 38, "E0204",
     "expected ')' after the type in a cast"),
    ("unbalanced-parens", "float4 PS() : COLOR { return max((1, 2); }", 1, 40, "E0204",
     "expected ')' before ';'"),
    ("unbalanced-parens-if", "void f() { if (a { } }", 1, 18, "E0204", "expected ')'"),
    ("keyword-as-variable", "float if = 1;", 1, 7, "E0205", "'if' is a reserved word"),
    ("keyword-as-function", "float4 return() { return 0; }", 1, 8, "E0205",
     "'return' is a reserved word"),
    ("keyword-as-parameter", "void f(float in) {}", 1, 14, "E0205", "'in' is a reserved word"),
    ("keyword-as-struct-name", "struct pass { float a; };", 1, 8, "E0205",
     "'pass' is a reserved word"),
    ("unterminated-string", 'string s = "abc;', 1, 12, "E0201", "unterminated string"),
    ("trailing-comma-params", "float f(float a,) { return a; }", 1, 17, "E0204",
     "expected a type"),
    ("double-operator", "float a = 1 + * 2;", 1, 15, "E0204", "expected an expression"),
    ("missing-initialiser", "float a = ;", 1, 11, "E0204", "expected an expression"),
    ("init-list-unclosed", "float a[2] = {1, 2;", 1, 19, "E0204", "expected ',' or '}'"),
    ("init-list-missing-comma", "float3 n[2] = { {1, 2 3}, {4, 5, 6} };", 1, 23, "E0204",
     "unexpected number '3' in initialiser list, expected ',' or '}'"),
    ("missing-semicolon-nested-block", "void f() {\n  { x = 1\n  }\n}", 2, 10, "E0202",
     "expected ';' after statement"),
    ("unknown-type", "Foo x;", 1, 1, "E0204", "unknown type name 'Foo'"),
    ("unknown-type-local", "void f() {\n  Foo x = 1;\n}", 2, 3, "E0204",
     "unknown type name 'Foo'"),
    ("else-without-if", "void f() { else x = 1; }", 1, 12, "E0204",
     "unexpected 'else' without a matching 'if'"),
    ("compile-without-entry", "technique T { pass P { VertexShader = compile vs_2_0 ; } }",
     1, 54, "E0204", "expected a function name after 'compile vs_2_0'"),
    ("empty-register", "float4 c : register();", 1, 21, "E0204", "unexpected ')'"),
    ("missing-semantic", "float4 PS() : { return 0; }", 1, 15, "E0204", "unexpected '{'"),
    ("setter-without-argument", "technique10 T { pass P { SetPixelShader(); } }", 1, 26,
     "E0207", "'SetPixelShader' needs an argument"),
]


@pytest.mark.parametrize("src,line,col,code,words", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_syntax_error_is_located(src, line, col, code, words):
    errs = errors_of(src)
    assert errs, "no error reported"
    first = errs[0]
    assert (first.code, first.origin.line, first.origin.col) == (code, line, col), first
    assert words in first.message, first.message


def test_unterminated_block_points_at_the_open_brace():
    (err,) = errors_of("technique T {\n  pass P {\n    ZEnable = true;\n")
    assert [(o.line, o.col) for _, o in err.notes] == [(2, 10)]
    assert "opened here" in err.notes[0][0]


def test_missing_close_brace_notes_the_unclosed_block():
    (err,) = errors_of("float4 PS() : COLOR {\n    return 1;\n\ntechnique T { pass P { } }")
    assert [(o.line, o.col) for _, o in err.notes] == [(1, 21)]
    assert "never closed" in err.notes[0][0]


def test_unbalanced_paren_notes_the_open_paren():
    (err,) = errors_of("float4 PS() : COLOR { return max((1, 2); }")
    assert [(o.line, o.col) for _, o in err.notes] == [(1, 33)]


def test_recovery_reports_one_error_per_broken_declaration():
    src = ("float a = ;\n"
           "float4 PS() : COLOR { return 1 }\n"
           "float b = 2;\n"
           "technique T { pass P { VertexShader = compile vs_2_0 ; } }\n"
           "float c = 3\n"
           "float d;\n")
    errs = errors_of(src)
    assert [(e.code, e.origin.line) for e in errs] == [
        ("E0204", 1), ("E0202", 2), ("E0204", 4), ("E0202", 5)]


def test_recovery_keeps_the_good_declarations():
    diags = Diagnostics()
    src = "float a;\nfloat b = ;\nfloat c;\nvoid f() { x = ; }\nfloat d;\n"
    m = parse(Preprocessed(src, SourceMap.identity(src, "r.fx")), diags)
    assert [i.name for i in m.items] == ["a", "c", "d"]
    assert len(diags.errors) == 2


def test_no_knock_on_error_after_a_bad_annotation():
    # The ';' inside the annotation ends the blanked region early; the '> = 1;' left over
    # must not give a second error.
    errs = errors_of('float a < UIName = "x"; > = 1;\nfloat b;')
    assert len(errs) == 1


def test_too_many_errors_stops_with_a_note():
    src = "".join(f"float v{i} = ;\n" for i in range(MAX_ERRORS + 5))
    errs = errors_of(src)
    assert len(errs) == MAX_ERRORS + 1
    assert errs[-1].code == "E0208"
    assert [e.origin.line for e in errs[:3]] == [1, 2, 3]


def test_missing_last_annotation_semicolon_is_only_a_warning():
    diags = Diagnostics()
    src = 'float a < string UIName = "x" > = 1;'
    m = parse(Preprocessed(src, SourceMap.identity(src, "w.fx")), diags)
    assert not diags.has_errors
    (w,) = diags.items
    assert (w.code, w.origin.line, w.origin.col) == ("W0201", 1, 30)
    assert m.items[0].annotations[0].value.value == "x" and m.items[0].init.value == 1


@pytest.mark.parametrize("src", [
    "", "\n\n", ";", "}", "{", "(", ")", "<", ">", "technique", "pass", "struct", "float",
    "float4 f(", "\"", "asm {", "sampler_state", "technique T { pass P { X = <", "#", "0x",
    "1.#INF", "float a = 1.0.;", "cbuffer {", "typedef", "[numthreads(", "\x00", "float a\x01;",
])
def test_garbage_never_raises(src):
    errors_of(src)           # must not raise; errors (if any) are diagnostics


# ---------------------------------------------------------------------- through the CLI

def run_check(tmp_path, capsys, name: str, src: str) -> tuple[int, str]:
    path = tmp_path / name
    path.write_text(src)
    rc = cli.main(["check", str(path)])
    return rc, capsys.readouterr().err


def test_cli_reports_missing_semicolon_with_caret(tmp_path, capsys):
    rc, err = run_check(tmp_path, capsys, "semi.fx", "float a = 1\nfloat b;\n")
    assert rc == 1
    lines = err.splitlines()
    assert lines[0].endswith("semi.fx:1:12: error[E0202]: expected ';' after declaration")
    assert lines[1] == " 1 | float a = 1"
    assert lines[2] == "   |            ^"


def test_cli_reports_every_broken_declaration(tmp_path, capsys):
    rc, err = run_check(tmp_path, capsys, "two.fx",
                        "float a = ;\nfloat4 PS() : COLOR { return 1 }\n")
    assert rc == 1
    heads = [ln for ln in err.splitlines() if ": error[" in ln]
    assert [h.split(": error")[0].rsplit(":", 2)[1:] for h in heads] == [["1", "11"],
                                                                         ["2", "31"]]
    assert "Traceback" not in err


def test_cli_reports_unterminated_block_with_note(tmp_path, capsys):
    rc, err = run_check(tmp_path, capsys, "open.fx",
                        "technique T {\n    pass P {\n        ZEnable = true;\n")
    assert rc == 1
    assert "error[E0203]: unterminated block" in err
    assert "open.fx:2:12: note: '{' opened here" in err
    assert " 2 |     pass P {" in err and "   |            ^" in err


def test_cli_check_of_a_macro_expanded_error_points_into_the_user_file(tmp_path, capsys):
    rc, err = run_check(tmp_path, capsys, "macro.fx",
                        "#define DECL(x) float x\nDECL(a)\nfloat b;\n")
    assert rc == 1
    assert "error[E0202]" in err and "Traceback" not in err


def test_missing_semicolon_after_init_list_does_not_hide_later_errors():
    # The ';' is noticed at the next declaration; the broken one is the initialiser before it.
    errs = errors_of("float4 C = {1, 0, 0, 1}\nfloat Scale = 2;\nfloat4 Bad = { 1, 2 @ };\n")
    assert [(e.code, e.origin.line, e.origin.col) for e in errs] == [("E0202", 1, 24),
                                                                    ("E0201", 3, 21)]


def test_missing_semicolon_is_repaired_and_keeps_both_declarations():
    diags = Diagnostics()
    src = "float a = 1\nfloat b = 2;\nfloat c;\n"
    m = parse(Preprocessed(src, SourceMap.identity(src, "k.fx")), diags)
    assert [i.name for i in m.items] == ["a", "b", "c"] and len(diags.errors) == 1


def test_mutated_effects_give_located_diagnostics_never_exceptions():
    """Random edits of the fixture effects (fixed seed): every outcome is a parse with
    located diagnostics, no exception and no internal error."""
    import pathlib
    import random

    fx = sorted((pathlib.Path(__file__).parents[1] / "fx").glob("*.fx"))
    sources = [p.read_text() for p in fx]
    rng = random.Random(1234)
    pieces = list("{}()[];,.<>=+-*/!~?:\"#@") + [
        "pass", "technique", "struct", "float4", "compile", "asm", "sampler_state", ">>=",
        "1.0.", "0x", "\n", "return", "else", "}}", "{{"]
    for _ in range(40):
        s = rng.choice(sources)
        for _ in range(rng.randint(1, 4)):
            p = rng.randrange(len(s))
            if rng.random() < 0.5:
                s = s[:p] + s[p + rng.randint(1, 10):]
            else:
                s = s[:p] + rng.choice(pieces) + s[p:]
        diags = Diagnostics()
        parse(Preprocessed(s, SourceMap.identity(s, "m.fx")), diags)
        assert all(d.origin is not None for d in diags.items)
        assert not any(d.code == "E0000" for d in diags.items), diags.render()


@pytest.mark.parametrize("src, line, col, before", [
    ("float4 x = foo(a\nfloat y;", 1, 17, "'float'"),
    ("float4 PS() : COLOR {\n    float4 c = tex2D(s, uv\n    return c;\n}", 2, 27, "return"),
])
def test_missing_close_paren_at_end_of_line_is_one_error(src, line, col, before):
    """QA: a call left open at the end of a line was blamed on a missing ';' first and then a
    missing ')' at the same place: two errors, the wrong one first. Expected: one error,
    "expected ')'", just after the last argument, with a note at the '('."""
    errs = errors_of(src)
    assert len(errs) == 1, [e.message for e in errs]
    e = errs[0]
    assert e.code == "E0204" and e.message.startswith("expected ')' before") and before in e.message
    assert (e.origin.line, e.origin.col) == (line, col)
    assert any("to match this '('" in n[0] for n in e.notes)


@pytest.mark.parametrize("src, name, hint", [
    ("flaot4 Color = {1, 1, 1, 1};", "flaot4", "float4"),
    ("float4 PS() : COLOR { flaot3 x = 1; return 1; }", "flaot3", "float3"),
    ("struct Light { float3 p; };\nfloat4 PS() : COLOR { Ligth l; return 1; }", "Ligth", "Light"),
    ("Textur2D t;", "Textur2D", "Texture2D"),
])
def test_a_misspelt_type_name_gets_a_did_you_mean(src: str, name: str, hint: str) -> None:
    (e,) = errors_of(src)
    assert e.code == "E0204"
    assert e.message == f"unknown type name '{name}'; did you mean '{hint}'?"


def test_an_unknown_type_name_far_from_any_gets_no_hint() -> None:
    (e,) = errors_of("Zebra x;")
    assert e.message == "unknown type name 'Zebra'"
