"""Malformed effects through the real command line: every one gives a located error, no traceback.

Input:  one small file per case in tests/malformed/ (plus the includes under inc/ they need).
Checked: ``fxc check FILE`` (in-process through ``fxc.cli``, and for a few cases the installed
console script) exits 1; stderr holds ``file:line:col: error[CODE]: message`` with the exact line
and column, then the source line and a caret under that column; nothing says 'Traceback' or
'internal error'. Errors from included files and from macro bodies name the right file and line
and carry the "in expansion of macro" notes; several errors in one file are all reported; the
``json`` and ``msvc`` diagnostics formats give the same locations. ``ROBUST`` inputs are odd
rather than wrong: whatever a stage decides, it must say it with located diagnostics, not crash.

A case that fails because of a bug in another stage stays here as a strict xfail whose reason
names the module and the cause; drop the mark when the stage is fixed (strict: an unexpected
pass fails the run, so the marks cannot go stale).

Each expected location was chosen by reading the source (where a user would look), not copied
from the compiler's output.
"""
from __future__ import annotations

import fnmatch
import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import needs
import pytest

from fxc import cli
from fxc.diagnostics import CODES

HERE = Path(__file__).parents[1] / "malformed"
INC = HERE / "inc"
FXC_SCRIPT = Path(sys.executable).parent / "fxc"

HEAD_RE = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): "
                     r"(?P<sev>error|warning|note)(?:\[(?P<code>[EW]\d{4})\])?: (?P<msg>.*)$")


@dataclass(frozen=True)
class Case:
    name: str            # file in tests/malformed/ (without .fx)
    code: str            # or a pattern (E03??) where the stage has no code for it yet
    line: int
    col: int | tuple[int, ...]    # a tuple: any of these columns is right
    words: tuple[str, ...] = ()   # the message must contain each of these
    width: int | None = None      # caret width, where the range is clearly one token
    notes: tuple[tuple[str, str, int, int], ...] = ()  # (words, file, line, col), in order
    file: str | None = None       # the file the error is in, when not the main file
    errors: int = 1               # how many errors the run reports (no cascades)
    xfail: str | None = None

    @property
    def path(self) -> Path:
        return HERE / f"{self.name}.fx"

    @property
    def where(self) -> Path:
        return HERE / self.file if self.file else self.path


def main_file(name: str) -> str:
    return str(HERE / f"{name}.fx")


CASES = [
    # --- preprocessor -----------------------------------------------------------------------
    Case("pp_unterminated_comment", "E0101", 2, 1, ("unterminated", "comment")),
    Case("pp_missing_include", "E0103", 2, 10, ("nothere.fxh", "searched", str(HERE))),
    Case("pp_include_cycle", "E0104", 1, 10,
         ("include cycle: cycle_b.fxh -> cycle_a.fxh -> cycle_b.fxh",), file="inc/cycle_a.fxh",
         notes=(("the cycle is entered here", "pp_include_cycle.fx", 2, 10),)),
    Case("pp_endif_without_if", "E0105", 3, 2, ("#endif without #if",)),
    Case("pp_unterminated_if", "E0106", 2, 2, ("missing #endif",)),  # the name, like E0105
    Case("pp_else_after_else", "E0107", 5, 4, ("#else after #else",)),
    Case("pp_bad_if_expr", "E0111", 2, 16, ("end of #if expression",)),
    Case("pp_div_zero", "E0112", 2, 7, ("division by zero",)),
    Case("pp_unknown_directive", "E0113", 2, 2, ("#incldue",)),
    Case("pp_error_directive", "E0114", 2, 2, ("#error QUALITY must be defined",)),
    Case("pp_bad_paste", "E0115", 2, 12, ("pasting 'x' and '+'",),
         notes=(("in expansion of macro 'JOIN'", "pp_bad_paste.fx", 2, 7),)),
    # The runaway is reported at the invocation the user wrote, not somewhere inside it.
    Case("pp_macro_runaway", "E0116", 33, 11, ("runs away",)),
    # F(F(F(...))) 300 deep: stopped at the 202nd F (the 201st nested argument list), by the
    # preprocessor's own limit, whatever Python's recursion limit is (fxc/sema/check.py raises it).
    Case("pp_nested_too_deep", "E0116", 2, 413, ("nested more than 200 deep",), width=1),
    # Mutual recursion stops by the hide-set rule; the name left over is then unknown, and the
    # notes walk the invocation chain back to the line the user wrote.
    Case("pp_macro_recursion", "E0204", 2, 11, ("unknown type name 'A'",),
         notes=(("in expansion of macro 'B'", "pp_macro_recursion.fx", 1, 11),
                ("in expansion of macro 'A'", "pp_macro_recursion.fx", 4, 1))),
    Case("pp_macro_arg_count", "E0109", 3, 30, ("'MADD' takes 3 arguments, but 2 given",)),
    Case("pp_unterminated_macro_args", "E0110", 2, 11, ("unterminated argument list", "'SQ'")),
    Case("pp_unterminated_string", "E0102", 1, 14, ("missing terminating quote",)),
    Case("pp_bad_line", "E0108", 1, 7, ("#line number 0 is out of range",), width=1),
    # 'INC\Broken_Lib.FXH' names inc/broken_lib.fxh (Windows content): found by ignoring case,
    # so the error is the one inside it, under the name on disk.
    Case("pp_include_wrong_case", "E0404", 3, 12, ("intrinsic 'dot'",),
         file="inc/broken_lib.fxh",
         notes=(("included from here", "pp_include_wrong_case.fx", 2, 10),)),
    # --- syntax -----------------------------------------------------------------------------
    # A missing ';' is blamed just after the token it should follow.
    Case("syn_missing_semicolon_global", "E0202", 1, 28, ("expected ';' after declaration",)),
    Case("syn_missing_semicolon_statement", "E0202", 3, 25, ("expected ';' after statement",)),
    Case("syn_missing_semicolon_struct", "E0202", 3, 26,
         ("expected ';' after member declaration",)),
    Case("syn_missing_brace", "E0204", 5, 1, ("'}' missing",), width=9,
         notes=(("this '{' is never closed", "syn_missing_brace.fx", 2, 21),)),
    Case("syn_stray_brace", "E0204", 3, 1, ("unexpected '}'",), width=1),
    Case("syn_unbalanced_parens", "E0204", 3, 32, ("expected ')' before ';'",),
         notes=(("to match this '('", "syn_unbalanced_parens.fx", 3, 20),)),
    Case("syn_bad_annotation", "E0204", 3, 19, ("expected an expression",)),
    Case("syn_missing_pass_body", "E0209", 3, 11, ("a pass needs a body",)),
    Case("syn_keyword_as_name", "E0205", 2, 7, ("'technique' is a reserved word",), width=9),
    Case("syn_bad_cast", "E0204", 3, 20, ("expected ')'",), width=5,
         notes=(("to match this '('", "syn_bad_cast.fx", 3, 12),)),
    Case("syn_garbage_at", "E0201", 2, 36, ("unexpected character '@'",), width=1),
    Case("syn_garbage_dollar", "E0201", 2, 7, ("unexpected character '$'",), width=1),
    Case("syn_unterminated_string", "E0102", 2, 21, ("missing terminating quote",)),
    # End of file inside a block: blamed at the end of the last token, noting the open '{'.
    Case("syn_unterminated_technique", "E0203", 4, 43, ("unterminated block",),
         notes=(("'{' opened here", "syn_unterminated_technique.fx", 3, 12),)),
    Case("syn_state_without_equals", "E0206", 4, 17, ("expected '='",), width=4),
    Case("syn_setter_without_argument", "E0207", 4, 9, ("'SetPixelShader' needs an argument",)),
    # --- effect model -----------------------------------------------------------------------
    Case("fx_unknown_render_state", "E0301", 4, 9, ("unknown render state 'ZEnabel'", "ZEnable"),
         width=7),
    Case("fx_bad_state_value", "E0302", 4, 20, ("'Sideways'", "CullMode", "NONE", "CW", "CCW"),
         width=8),
    Case("fx_unknown_sampler_state", "E0301", 5, 5, ("unknown sampler state 'AdressU'",
                                                      "AddressU"), width=7),
    Case("fx_sampler_missing_texture", "E0307", 3, 15, ("'Texx' is not a texture",)),
    Case("fx_compile_missing_entry", "E0305", 4, 23, ("'PSMain'",)),
    Case("fx_profile_mismatch", "E0312", 4, 24, ("'ps_2_0'", "vertex shader")),
    Case("fx_unknown_profile", "E0315", 4, 23, ("'ps_9_9' is not a shader profile", "ps_3_0")),
    Case("fx_duplicate_technique", "E0303", 3, 1, ("technique 'T' is defined twice",),
         notes=(("first defined here", "fx_duplicate_technique.fx", 2, 1),)),
    Case("fx_duplicate_pass", "E0304", 4, 5, ("pass 'P' is defined twice",),
         notes=(("first defined here", "fx_duplicate_pass.fx", 3, 5),)),
    Case("fx_compile_wrong_args", "E0424", 4, 23, ("'Tint' has 1 uniform parameter", "2"),
         notes=(("declared here", "fx_compile_wrong_args.fx", 1, 8),)),
    Case("fx_shader_not_compiled", "E0306", 4, 23, ("PixelShader takes",), width=1),
    Case("fx_sampler_not_state", "E0314", 2, 18, ("'Samp'", "sampler_state"), width=3),
    Case("fx_set_missing_blend_state", "E0310", 4, 23, ("BlendState",), width=7),
    Case("fx_state_index_range", "E0309", 4, 9, ("ColorWriteEnable",)),
    # Script errors point into the string literal, at the command.
    Case("fx_bad_script_command", "E0640", 2, 40, ("unknown script command 'Drawx'",)),
    Case("fx_script_bad_value", "E0648", 2, 40, ("'Draw=Everything'", "Geometry")),
    Case("fx_script_no_equals", "E0641", 2, 32, ("'Pass P' has no '='",)),
    Case("fx_script_pass_in_pass", "E0649", 3, 31, ("only allowed in a technique",)),
    Case("fx_global_script_missing_technique", "E0650", 3, 22, ("'Technique=Main'",)),
    Case("fx_loop_without_end", "E0644", 3, 32, ("LoopByCount=Count", "LoopEnd")),
    Case("fx_loopend_without_loop", "E0643", 2, 40, ("'LoopEnd' without",)),
    Case("fx_script_not_string", "E0651", 2, 30, ("Script must be a string",), width=3),
    # --- types ------------------------------------------------------------------------------
    Case("ty_unknown_identifier", "E0401", 3, 12, ("'Colour'", "did you mean 'Color'"), width=6),
    Case("ty_wrong_arg_count", "E0404", 3, 12, ("'Shade'", "(float)"),
         notes=(("candidate: float Shade(float x, float y)", "ty_wrong_arg_count.fx", 1, 1),)),
    Case("ty_intrinsic_wrong_types", "E0404", 4, 12, ("intrinsic 'dot'", "sampler2D")),
    Case("ty_ambiguous_call", "E0405", 3, 30, ("ambiguous call to 'Len'",),
         notes=(("candidate: float Len(float2 v)", "ty_ambiguous_call.fx", 1, 1),
                ("candidate: float Len(float3 v)", "ty_ambiguous_call.fx", 2, 1))),
    Case("ty_assign_uniform", "E0407", 3, 5, ("uniform 'Color' of cbuffer 'Params'", "static"),
         width=5),
    Case("ty_not_an_lvalue", "E0408", 3, 6, ("not an lvalue",), width=5),
    Case("ty_void_in_expression", "E0413", 2, 30, ("void value",)),
    Case("ty_bad_operands", "E0417", 3, 30, ("'*'", "'sampler2D'")),
    Case("ty_bad_array_size", "E0418", 1, 15, ("array size",), width=1),
    Case("ty_return_without_value", "E0419", 2, 5, ("must return a value of type 'float4'",)),
    Case("ty_index_scalar", "E0420", 3, 12, ("cannot index", "'float'")),
    Case("ty_unknown_method", "E0421", 2, 30, ("'Sampel'",)),
    Case("ty_assign_const", "E0406", 3, 5, ("const variable 'Gain'",), width=4),
    Case("ty_missing_return", "E0409", 1, 7, ("'Pick'", "not all control paths"), width=4),
    Case("ty_recursion", "E0410", 1, 7, ("Fact -> Fact",), width=4),
    Case("ty_invalid_swizzle", "E0411", 3, 12, ("'.xyq'",)),
    Case("ty_unknown_member", "E0415", 6, 19, ("no member 'colour'", "did you mean 'color'")),
    Case("ty_redefinition", "E0403", 3, 1, ("redefinition of 'Gain'",),
         notes=(("previous definition", "ty_redefinition.fx", 1, 1),)),
    Case("ty_constructor_arity", "E0412", 2, 12, ("needs 4 components, got 3",)),
    Case("ty_break_outside_loop", "E0414", 4, 9, ("'break' outside a loop",)),
    # HLSL converts a matrix to a vector only when it is 1xN or Nx1 (fxc.exe: X3017).
    # fxc.exe: X3504 array index out of bounds (a constant index into a vector or matrix).
    Case("ty_index_out_of_bounds", "E0423", 3, 14, ("out of bounds", "7"), width=1),
    Case("ty_matrix_to_vector", "E0416", 3, 16, ("'float4x4'", "'float4'"), width=5),
    # fxc.exe: "void variables not allowed"; the caret is under the name.
    Case("ty_void_variable", "E0425", 3, 10, ("'nothing'", "void variables not allowed"),
         width=7),
    # --- errors from included files and macro bodies ----------------------------------------
    # each with the #include that brought it in (gcc's "In file included from")
    Case("inc_error_in_include", "E0404", 3, 12, ("intrinsic 'dot'",), file="inc/broken_lib.fxh",
         notes=(("included from here", "inc_error_in_include.fx", 2, 10),)),
    Case("inc_syntax_error_in_include", "E0202", 2, 17, ("expected ';' after statement",),
         file="inc/syntax_lib.fxh",
         notes=(("included from here", "inc_syntax_error_in_include.fx", 1, 10),)),
    Case("macro_error_in_expansion", "E0401", 1, 28, ("'Gain'",), width=4,
         notes=(("in expansion of macro 'BRIGHTEN'", "macro_error_in_expansion.fx", 4, 12),)),
    Case("macro_state_in_expansion", "E0302", 1, 58, ("'Maybe'", "AlphaBlendEnable"), width=5,
         notes=(("in expansion of macro 'OPAQUE_STATES'", "macro_state_in_expansion.fx", 5, 9),)),
]


def run_check(capsys, *argv: str) -> tuple[int, str, str]:
    rc = cli.main(["check", *argv])
    out, err = capsys.readouterr()
    return rc, out, err


def headers(err: str) -> list[re.Match]:
    return [m for m in map(HEAD_RE.match, err.splitlines()) if m is not None]


def source_line(path: Path, line: int) -> str:
    return path.read_text(encoding="utf-8").splitlines()[line - 1]


def assert_caret(lines: list[str], i: int, path: Path, line: int, col: int,
                 width: int | None = None) -> None:
    """``lines[i]`` is a header; the next two lines are ' N | source' and the caret line."""
    src, caret = lines[i + 1], lines[i + 2]
    prefix = f" {line} | "
    assert src == prefix + source_line(path, line), (src, path, line)
    bar = " " * (len(str(line)) + 1) + " | "
    assert caret.startswith(bar), caret
    marks = caret[len(bar):]
    assert marks.index("^") == col - 1, (caret, col)
    assert marks.strip(" \t") == "^" * len(marks.strip(" \t")), caret
    if width is not None:
        assert len(marks.strip(" \t")) == width, (caret, width)


def assert_clean(*texts: str) -> None:
    for t in texts:
        assert "Traceback" not in t and "internal error" not in t, t


def _param(c: Case):
    marks = [pytest.mark.xfail(reason=c.xfail, strict=True)] if c.xfail else []
    return pytest.param(c, id=c.name, marks=marks)


def test_there_are_at_least_40_cases_and_every_file_is_used():
    assert len(CASES) >= 40
    assert len({c.name for c in CASES}) == len(CASES)
    used = {c.name for c in CASES} | set(ROBUST) | {"fx_asm_shader_warning", "multi_errors",
                                       "pp_extra_tokens", "syn_bad_utf8",
                                       "multi_errors_after_init_list", "multi_type_errors",
                                       "multi_effect_errors"}
    assert {p.stem for p in HERE.glob("*.fx")} == used
    import fxc.sema.check, fxc.effect.build, fxc.effect.sas  # noqa: F401  (stages merge their codes in)
    for c in CASES:
        assert c.code in CODES or "?" in c.code, c.code


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_malformed_gives_located_error(case: Case, capsys, monkeypatch):
    monkeypatch.delenv("FXC_DEBUG", raising=False)
    rc, out, err = run_check(capsys, str(case.path))
    assert_clean(out, err)
    assert rc == 1, err
    lines = err.splitlines()
    errs = [m for m in headers(err) if m["sev"] == "error"]
    assert len(errs) == case.errors, err
    first = errs[0]
    cols = case.col if isinstance(case.col, tuple) else (case.col,)
    assert (first["file"], int(first["line"])) == (str(case.where), case.line), err
    assert int(first["col"]) in cols, err
    assert fnmatch.fnmatchcase(first["code"], case.code), err
    col = int(first["col"])
    for w in case.words:
        assert w in first["msg"], (w, first["msg"])
    i = lines.index(first.group(0))
    assert_caret(lines, i, case.where, case.line, col, case.width)
    # The located notes follow the error, in order, each with its own source line and caret
    # (notes without a location, like "passes: P", are one line and are skipped here).
    located = []
    for j in range(i + 3, len(lines)):
        m = HEAD_RE.match(lines[j])
        if m is not None and m["sev"] != "note":
            break
        if m is not None:
            located.append((j, m))
    assert len(located) == len(case.notes), err
    for (j, m), (words, fname, line, col) in zip(located, case.notes):
        assert words in m["msg"], (words, m["msg"])
        assert (m["file"], int(m["line"]), int(m["col"])) == (str(HERE / fname), line, col)
        assert_caret(lines, j, HERE / fname, line, col)


def test_asm_shader_is_a_warning_not_an_error(capsys):
    path = HERE / "fx_asm_shader_warning.fx"
    rc, out, err = run_check(capsys, str(path))
    assert_clean(out, err)
    assert rc == 0, err
    (w,) = headers(err)
    assert (w["sev"], w["code"], int(w["line"]), int(w["col"])) == ("warning", "W0580", 3, 23)
    assert "asm" in w["msg"]
    assert_caret(err.splitlines(), 0, path, 3, 23)
    assert out.strip() == f"{path}: ok (1 technique, 1 pass, 1 warning)"
    # -W makes the warning fail the check.
    rc, out, err = run_check(capsys, "-W", str(path))
    assert rc == 1 and "treated as errors" in err
    # JSON on stderr, the summary still on stdout.
    rc, out, err = run_check(capsys, "--diagnostics-format", "json", str(path))
    assert rc == 0 and "ok (1 technique," in out
    (d,) = json.loads(err)
    assert (d["severity"], d["code"], d["location"]) == (
        "warning", "W0580", {"file": str(path), "line": 3, "column": 23})


def test_extra_tokens_after_conditional_directives_are_located_warnings(capsys):
    # gcc: "extra tokens at end of #endif directive"; the tokens are ignored, the file is ok.
    path = HERE / "pp_extra_tokens.fx"
    rc, out, err = run_check(capsys, str(path))
    assert_clean(out, err)
    assert rc == 0, err
    got = [(m["sev"], m["code"], int(m["line"]), int(m["col"]), m["msg"]) for m in headers(err)]
    assert got == [
        ("warning", "W0105", 2, 21, "extra tokens at end of #ifdef directive"),
        ("warning", "W0105", 4, 7, "extra tokens at end of #else directive"),
        ("warning", "W0105", 6, 8, "extra tokens at end of #endif directive")]
    lines = err.splitlines()
    for k, (_, _, line, col, _) in enumerate(got):
        assert_caret(lines, 3 * k, path, line, col, width=1)
    assert out.strip() == f"{path}: ok (1 technique, 1 pass, 3 warnings)"


def test_bytes_that_are_not_utf8_show_as_hex_escapes_with_the_caret_in_place(capsys):
    """Line 1 holds é and è in Latin-1 inside a string, then an error; line 2 a stray 0xFF."""
    path = HERE / "syn_bad_utf8.fx"
    rc, out, err = run_check(capsys, str(path))
    assert_clean(out, err)
    assert rc == 1
    assert "\\udc" not in err and not any(0xDC80 <= ord(c) <= 0xDCFF for c in err)
    assert err.splitlines() == [
        f"{path}:1:43: error[E0201]: unexpected character '@'",
        ' 1 | string Label = "caf\\xe9 cr\\xe8me"; float Gain = @;',
        "   | " + " " * 48 + "^",
        f"{path}:2:35: error[E0201]: unexpected character '\\xff'",
        " 2 | float4 PS() : COLOR { return Gain \\xff; }",
        "   | " + " " * 34 + "^^^^"]
    # Under the escapes the caret is below the '@' the column names (43 characters in).
    src, caret = err.splitlines()[1:3]
    assert caret.index("^") == src.index("@")
    # JSON and msvc carry the same escaped message (JSON must stay valid UTF-8 text).
    rc, out, err = run_check(capsys, "--diagnostics-format", "json", str(path))
    err.encode("utf-8")
    assert [d["message"] for d in json.loads(err)] == [
        "unexpected character '@'", "unexpected character '\\xff'"]
    rc, out, err = run_check(capsys, "--diagnostics-format", "msvc", str(path))
    assert err.splitlines()[1] == f"{path}(2,35): error X0201: unexpected character '\\xff'"


# Inputs that are odd rather than wrong (or wrong only in a value): each must give located
# diagnostics (an error or a warning, whichever the stage decides) and never an internal error.
ROBUST: dict[str, str | None] = {  # name -> xfail reason (None: passes)
    "fx_bad_dimensions": None,
    "fx_bad_viewport_ratio": None,
    "rb_big_int_literal": None,
    "rb_int_literal_overflow": None,
    "rb_long_expression": None,
}


def test_bad_render_target_size_annotations_are_located_warnings(capsys):
    for name, code, col in (("fx_bad_dimensions", "W0312", 56),
                            ("fx_bad_viewport_ratio", "W0313", 61)):
        rc, out, err = run_check(capsys, main_file(name))
        assert rc == 0, err
        (m,) = headers(err)
        assert (m["sev"], m["code"], int(m["line"]), int(m["col"])) == ("warning", code, 1, col)
        assert_caret(err.splitlines(), 0, HERE / f"{name}.fx", 1, col)


@pytest.mark.parametrize("name", [
    pytest.param(n, id=n, marks=[pytest.mark.xfail(reason=r, strict=True)] if r else [])
    for n, r in ROBUST.items()])
def test_odd_input_gives_located_diagnostics_not_an_internal_error(name: str, capsys):
    path = main_file(name)
    rc, out, err = run_check(capsys, path)
    assert_clean(out, err)
    assert rc in (0, 1), err
    for ln in err.splitlines():
        if "error[" in ln or "warning[" in ln:
            assert HEAD_RE.match(ln) and ln.startswith(path + ":"), ln
    if rc == 0:  # and it compiles, with located errors if any
        rc = cli.main(["compile", "--all", path])
        out, err = capsys.readouterr()
        assert_clean(out, err)
        assert rc in (0, 1), err
        assert rc == 0 or headers(err), err


def test_compile_reports_located_errors(capsys, tmp_path):
    path = HERE / "ty_matrix_to_vector.fx"
    rc = cli.main(["compile", "--all", str(path), "-o", str(tmp_path)])
    out, err = capsys.readouterr()
    assert_clean(out, err)
    assert rc == 1
    errs = [m for m in headers(err) if m["sev"] == "error"]
    assert errs and (errs[0]["file"], int(errs[0]["line"]), int(errs[0]["col"])) == (
        str(path), 3, 16), err


def locations(err: str) -> list[tuple[str, int, int, str]]:
    return [(m["file"], int(m["line"]), int(m["col"]), m["code"])
            for m in headers(err) if m["sev"] == "error"]


def test_several_errors_in_one_file_are_all_reported(capsys):
    """Recovery at ';' and '}': one error per broken declaration, in source order."""
    rc, out, err = run_check(capsys, main_file("multi_errors"))
    assert_clean(out, err)
    assert rc == 1
    f = main_file("multi_errors")
    assert locations(err) == [(f, 1, 15, "E0202"), (f, 3, 21, "E0201"), (f, 4, 19, "E0202"),
                              (f, 5, 35, "E0201")]


def test_errors_after_a_missing_semicolon_after_an_init_list_are_reported(capsys):
    rc, out, err = run_check(capsys, main_file("multi_errors_after_init_list"))
    assert_clean(out, err)
    assert rc == 1
    f = main_file("multi_errors_after_init_list")
    assert locations(err) == [(f, 1, 24, "E0202"), (f, 3, 21, "E0201")]


def test_several_type_errors_are_all_reported(capsys):
    rc, out, err = run_check(capsys, main_file("multi_type_errors"))
    assert_clean(out, err)
    assert rc == 1
    f = main_file("multi_type_errors")
    assert locations(err) == [(f, 2, 15, "E0401"), (f, 3, 16, "E0412"), (f, 4, 12, "E0411"),
                              (f, 4, 21, "E0401")]


def test_several_effect_model_errors_are_all_reported(capsys):
    rc, out, err = run_check(capsys, main_file("multi_effect_errors"))
    assert_clean(out, err)
    assert rc == 1
    f = main_file("multi_effect_errors")
    assert sorted(locations(err)) == [(f, 2, 51, "E0301"), (f, 6, 9, "E0301"),
                                      (f, 7, 20, "E0302"), (f, 8, 23, "E0305")]
    # A script naming a missing pass is a warning (FX Composer went on), reported beside them.
    assert f"{f}:4:40: warning[W0645]" in err


JSON_CASES = ["pp_missing_include", "syn_missing_brace", "fx_bad_state_value",
              "ty_unknown_identifier", "inc_error_in_include", "macro_error_in_expansion",
              "pp_macro_recursion", "multi_type_errors", "multi_effect_errors"]


def expected_caret(capsys, name: str) -> list[dict]:
    """The caret run's errors and notes as (file, line, col) — what json and msvc must match."""
    _, _, err = run_check(capsys, main_file(name))
    out = []
    for ln in err.splitlines():
        if ln.startswith("note: "):  # a note without a location
            out.append({"sev": "note", "code": None, "file": None, "line": None, "col": None,
                        "msg": ln[len("note: "):]})
        elif (m := HEAD_RE.match(ln)) is not None:
            out.append({"sev": m["sev"], "code": m["code"], "file": m["file"],
                        "line": int(m["line"]), "col": int(m["col"]), "msg": m["msg"]})
    return out


@pytest.mark.parametrize("name", JSON_CASES)
def test_json_format_has_the_same_locations(name: str, capsys):
    want = expected_caret(capsys, name)
    rc, out, err = run_check(capsys, "--diagnostics-format", "json", main_file(name))
    assert rc == 1
    assert_clean(out, err)
    data = json.loads(err)
    got = []
    for d in data:
        assert set(d) >= {"severity", "code", "message", "location", "notes"}
        loc = d["location"]
        got.append({"sev": d["severity"], "code": d["code"], "file": loc["file"],
                    "line": loc["line"], "col": loc["column"], "msg": d["message"]})
        for n in d["notes"]:
            nl = n["location"] or {"file": None, "line": None, "column": None}
            got.append({"sev": "note", "code": None, "file": nl["file"], "line": nl["line"],
                        "col": nl["column"], "msg": n["message"]})
    assert got == want


def test_json_of_a_clean_file_is_an_empty_list(capsys, tmp_path):
    ok = tmp_path / "ok.fx"
    ok.write_text("float4 Color = {1, 0, 0, 1};\nfloat4 PS() : COLOR { return Color; }\n"
                  "technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    rc, out, err = run_check(capsys, "--diagnostics-format", "json", str(ok))
    assert rc == 0 and json.loads(err) == []
    assert out.strip() == f"{ok}: ok (1 technique, 1 pass, 0 warnings)"


@pytest.mark.parametrize("name", JSON_CASES)
def test_msvc_format_has_the_same_locations(name: str, capsys):
    want = expected_caret(capsys, name)
    rc, out, err = run_check(capsys, "--diagnostics-format", "msvc", main_file(name))
    assert rc == 1
    assert_clean(out, err)
    got = []
    for ln in err.splitlines():
        if ln.startswith("note: "):
            got.append({"sev": "note", "code": None, "file": None, "line": None, "col": None,
                        "msg": ln[len("note: "):]})
            continue
        m = re.match(r"^(.+?)\((\d+),(\d+)\): (error|warning|note)(?: X(\d{4}))?: (.*)$", ln)
        assert m is not None, ln  # msvc style prints no source lines or carets
        # msvc style drops the letter: X#### is E#### on an error, W#### on a warning
        code = None if m[5] is None else ("W" if m[4] == "warning" else "E") + m[5]
        got.append({"sev": m[4], "code": code, "file": m[1], "line": int(m[2]),
                    "col": int(m[3]), "msg": m[6]})
    assert got == want


def test_missing_include_lists_every_searched_folder(capsys, tmp_path):
    rc, _, err = run_check(capsys, "-I", str(tmp_path), main_file("pp_missing_include"))
    assert rc == 1
    (m,) = headers(err)[:1]
    assert str(HERE) in m["msg"] and str(tmp_path) in m["msg"]


def test_define_on_the_command_line_silences_the_error_directive(capsys):
    rc, out, err = run_check(capsys, "-D", "QUALITY=2", main_file("pp_error_directive"))
    assert "error[" not in err
    assert rc == 0, err


def test_error_in_a_command_line_define_shows_the_define(capsys):
    rc, out, err = run_check(capsys, "-D", "QUALITY=2", "-D", "GAIN=1 +",
                             main_file("pp_error_directive"))
    assert rc == 0, err  # GAIN is never used: no error
    path = HERE / "inc" / "uses_gain.fx"
    rc, out, err = run_check(capsys, "-D", "QUALITY=2", "-D", "GAIN=@", str(path))
    assert rc == 1
    assert_clean(out, err)
    assert err.splitlines()[:6] == [
        "<command line>:2:6: error[E0201]: unexpected character '@'",
        " 2 | GAIN=@",
        "   |      ^",
        f"{path}:1:14: note: in expansion of macro 'GAIN'",
        " 1 | float Gain = GAIN;",
        "   |              ^"]


def test_unreadable_file_is_an_error_without_location(capsys, tmp_path):
    rc, out, err = run_check(capsys, str(tmp_path / "nope.fx"))
    assert rc == 1 and out == ""
    assert_clean(err)
    assert err.startswith("fxc: error[E0001]: cannot read") and "nope.fx" in err


SCRIPT_CASES = ["pp_include_cycle", "syn_missing_semicolon_statement", "fx_unknown_render_state",
                "ty_recursion", "macro_error_in_expansion"]


@pytest.mark.parametrize("name", SCRIPT_CASES)
def test_console_script(name: str):
    if not FXC_SCRIPT.exists():
        needs.missing(f"console script {FXC_SCRIPT} not installed (make setup)")
    case = next(c for c in CASES if c.name == name)
    p = subprocess.run([str(FXC_SCRIPT), "check", str(case.path)], capture_output=True,
                       text=True, timeout=120, env={"PATH": "/usr/bin:/bin"})
    assert_clean(p.stdout, p.stderr)
    assert p.returncode == 1, p.stderr
    head = f"{case.where}:{case.line}:{case.col}: error[{case.code}]: "
    lines = p.stderr.splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith(head))
    assert_caret(lines, i, case.where, case.line, case.col, case.width)
