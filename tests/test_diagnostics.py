"""Diagnostics rendering (caret, msvc, json), FxcError, and the CLI's internal-error path.

Each rendering test compares the whole rendered text, so a change in layout shows in the diff.
"""
from __future__ import annotations

import json

import pytest

from fxc import cli
from fxc.diagnostics import CODES, Diagnostic, Diagnostics, FxcError, Severity
from fxc.source import Origin, SourceMap, Span

SRC = "float4 Color = {1, 0, 0, 1};\nfloat4 PS() : COLOR {\n\treturn Colour;\n}\n"


def sink(text: str = SRC, file: str = "a.fx") -> Diagnostics:
    return Diagnostics(source_map=SourceMap.identity(text, file))


def test_caret_under_the_column_with_a_range_from_a_span():
    d = sink()
    start = SRC.index("Colour")
    d.error("E0401", "undeclared identifier 'Colour'", Span(start, start + 6))
    assert d.render() == (
        "a.fx:3:9: error[E0401]: undeclared identifier 'Colour'\n"
        " 3 | \treturn Colour;\n"
        "   | \t       ^^^^^^")


def test_tabs_are_kept_in_the_caret_line():
    text = "\t\tx = @;\n"
    d = sink(text)
    d.error("E0201", "unexpected character '@'", Origin("a.fx", 1, 7))
    src_line, caret_line = d.render().splitlines()[1:]
    assert caret_line == "   | \t\t    ^"
    # Under a terminal's tab stops the caret is below the '@' whatever the tab width.
    for width in (4, 8):
        assert caret_line.expandtabs(width).index("^") == src_line.expandtabs(width).index("@")


def test_a_span_over_several_lines_gets_a_single_caret():
    d = sink()
    d.error("E0204", "bad", Span(SRC.index("float4 PS"), SRC.index("}\n", 40) + 1))
    assert d.items[0].end_col is None
    assert d.render().splitlines()[1:] == [" 2 | float4 PS() : COLOR {", "   | ^"]


def test_caret_past_the_end_of_the_line_is_padded():
    d = sink("float a = (1 + 2\n")
    d.error("E0203", "unexpected end of file", Origin("a.fx", 1, 20))
    assert d.render().splitlines()[2] == "   | " + " " * 19 + "^"


def test_notes_with_and_without_a_location():
    d = sink()
    d.error("E0403", "redefinition of 'Color'", Origin("a.fx", 2, 8), notes=(
        ("previous definition is here", Origin("a.fx", 1, 8)), ("names are global", None)))
    assert d.render() == (
        "a.fx:2:8: error[E0403]: redefinition of 'Color'\n"
        " 2 | float4 PS() : COLOR {\n"
        "   |        ^\n"
        "a.fx:1:8: note: previous definition is here\n"
        " 1 | float4 Color = {1, 0, 0, 1};\n"
        "   |        ^\n"
        "note: names are global")


def test_no_source_line_for_unknown_files_or_lines_and_no_location_at_all():
    d = sink()
    d.error("E0111", "bad #if", Origin("<command line>", 1, 3))
    d.warning("W0101", "#warning", Origin("a.fx", 99, 1))
    d.error("E0001", "cannot read 'x.fx'")
    assert d.render() == ("<command line>:1:3: error[E0111]: bad #if\n"
                          "a.fx:99:1: warning[W0101]: #warning\n"
                          "fxc: error[E0001]: cannot read 'x.fx'")


def test_line_numbers_of_different_widths_align_the_bar():
    text = "\n" * 99 + "float a = @;\n"
    d = sink(text)
    d.error("E0201", "unexpected character '@'", Origin("a.fx", 100, 11))
    assert d.render().splitlines()[1:] == [" 100 | float a = @;", "     |           ^"]


def test_only_newline_ends_a_line_form_feed_does_not():
    # The preprocessor counts lines by '\n'; the rendered line must be the same line.
    text = "float a;\n\f\nfloat b = @;\r\n"
    d = sink(text)
    d.error("E0201", "unexpected character '@'", Origin("a.fx", 3, 11))
    assert d.render().splitlines()[1:] == [" 3 | float b = @;", "   |           ^"]


def test_files_given_to_the_sink_take_precedence_over_the_source_map():
    d = Diagnostics(files={"inc.fxh": "// inc\nbad here\n"})
    d.error("E0204", "unexpected 'here'", Origin("inc.fxh", 2, 5))
    assert d.render().splitlines()[1:] == [" 2 | bad here", "   |     ^"]


def test_macro_expansion_chain_becomes_notes_innermost_first():
    text = "#define A B\n#define B oops\nA x;\n"
    outer = Origin("m.fx", 3, 1)
    mid = Origin("m.fx", 1, 11, expanded_from=outer, macro="A")
    inner = Origin("m.fx", 2, 11, expanded_from=mid, macro="B")
    d = sink(text, "m.fx")
    diag = d.error("E0204", "unknown type name 'oops'", inner)
    assert diag.notes == (("in expansion of macro 'B'", mid), ("in expansion of macro 'A'", outer))
    assert d.render() == (
        "m.fx:2:11: error[E0204]: unknown type name 'oops'\n"
        " 2 | #define B oops\n"
        "   |           ^\n"
        "m.fx:1:11: note: in expansion of macro 'B'\n"
        " 1 | #define A B\n"
        "   |           ^\n"
        "m.fx:3:1: note: in expansion of macro 'A'\n"
        " 3 | A x;\n"
        "   | ^")


def test_an_identical_diagnostic_is_kept_once():
    # `#define TWICE(x) ADD(x, x)` with an undeclared x: both uses map to the same place.
    d = sink()
    first = d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9))
    again = d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9))
    d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 10))
    d.warning("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9))
    assert again == first
    assert [(x.severity, x.origin.col) for x in d.items] == [
        (Severity.ERROR, 9), (Severity.ERROR, 10), (Severity.WARNING, 9)]


def test_msvc_style():
    d = sink()
    d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9),
            notes=(("did you mean 'Color'?", Origin("a.fx", 1, 8)), ("plain", None)))
    d.warning("W0580", "asm shaders are not supported", Origin("a.fx", 2, 1))
    d.error("E0001", "cannot read 'x.fx'")
    assert d.render("msvc") == (
        "a.fx(3,9): error X0401: undeclared identifier 'Colour'\n"
        "a.fx(1,8): note: did you mean 'Color'?\n"
        "note: plain\n"
        "a.fx(2,1): warning X0580: asm shaders are not supported\n"
        "fxc: error X0001: cannot read 'x.fx'")


def test_json_style():
    d = sink()
    d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9),
            notes=(("did you mean 'Color'?", Origin("a.fx", 1, 8)),))
    d.error("E0001", "cannot read 'x.fx'")
    assert json.loads(d.render("json")) == [
        {"severity": "error", "code": "E0401", "message": "undeclared identifier 'Colour'",
         "location": {"file": "a.fx", "line": 3, "column": 9},
         "notes": [{"message": "did you mean 'Color'?",
                    "location": {"file": "a.fx", "line": 1, "column": 8}}]},
        {"severity": "error", "code": "E0001", "message": "cannot read 'x.fx'",
         "location": None, "notes": []}]
    assert json.loads(Diagnostics().render("json")) == []


def test_sink_properties_and_extend():
    a, b = sink(), Diagnostics(files={"b.fx": "x\n"})
    a.warning("W0101", "#warning hi", Origin("a.fx", 1, 1))
    assert not a.has_errors and a.errors == []
    b.error("E0204", "bad", Origin("b.fx", 1, 1))
    a.extend(b)
    assert a.has_errors and [d.code for d in a.errors] == ["E0204"]
    assert a.render().splitlines()[-2:] == [" 1 | x", "   | ^"]  # b's file text came along


def test_fxc_error_message_is_the_first_error_rendered():
    d = sink()
    d.warning("W0101", "#warning first", Origin("a.fx", 1, 1))
    d.error("E0401", "undeclared identifier 'Colour'", Origin("a.fx", 3, 9))
    d.error("E0401", "second", Origin("a.fx", 3, 9))
    e = FxcError(d)
    assert e.diagnostics is d
    assert str(e) == ("a.fx:3:9: error[E0401]: undeclared identifier 'Colour'\n"
                      " 3 | \treturn Colour;\n"
                      "   | \t       ^")
    assert str(FxcError(Diagnostics())) == "fxc error"


def test_every_code_is_well_formed():
    import fxc.sema.check, fxc.effect.build, fxc.effect.sas  # noqa: F401  (stages merge their codes in)
    for code, text in CODES.items():
        assert len(code) == 5 and code[0] in "EW" and code[1:].isdigit(), code
        assert text and text == text.strip(), code


def test_diagnostic_is_frozen():
    d = Diagnostic(Severity.ERROR, "E0204", "x")
    with pytest.raises(AttributeError):
        d.code = "E0205"  # type: ignore[misc]


# --- the CLI's error paths -------------------------------------------------------------------

GOOD = ("float4 Color = {1, 0, 0, 1};\nfloat4 PS() : COLOR { return Color; }\n"
        "technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")


@pytest.fixture
def good(tmp_path):
    p = tmp_path / "good.fx"
    p.write_text(GOOD)
    return p


def boom(args):
    raise RuntimeError("boom in the checker")


def test_internal_error_exits_3_without_traceback(monkeypatch, capsys, good):
    import fxc.cli.info
    monkeypatch.delenv("FXC_DEBUG", raising=False)
    monkeypatch.setattr(fxc.cli.info, "run", boom)
    assert cli.main(["check", str(good)]) == 3
    out, err = capsys.readouterr()
    assert out == ""
    assert err == ("fxc: internal error: RuntimeError: boom in the checker "
                   "(set FXC_DEBUG=1 for a traceback)\n")
    assert "Traceback" not in err


def test_fxc_debug_lets_the_exception_through(monkeypatch, good):
    import fxc.cli.info
    monkeypatch.setenv("FXC_DEBUG", "1")
    monkeypatch.setattr(fxc.cli.info, "run", boom)
    with pytest.raises(RuntimeError, match="boom"):
        cli.main(["check", str(good)])


def test_internal_error_in_a_stage_is_reported_not_raised(monkeypatch, capsys, good):
    import fxc.sema.check
    monkeypatch.delenv("FXC_DEBUG", raising=False)

    def broken(*a, **k):
        raise KeyError("symbol")
    monkeypatch.setattr(fxc.sema.check, "check", broken)
    assert cli.main(["check", str(good)]) == 3
    _, err = capsys.readouterr()
    assert err.startswith("fxc: internal error: KeyError: 'symbol'") and "Traceback" not in err


def test_fxc_error_from_a_command_is_rendered_in_the_chosen_format(monkeypatch, capsys, good):
    import fxc.cli.compile
    d = Diagnostics(files={str(good): GOOD})
    d.error("E0703", "glslang rejected the emitted GLSL", Origin(str(good), 2, 8))

    def fail(args):
        raise FxcError(d)
    monkeypatch.setattr(fxc.cli.compile, "run", fail)
    assert cli.main(["compile", str(good)]) == 1
    _, err = capsys.readouterr()
    assert err == (f"{good}:2:8: error[E0703]: glslang rejected the emitted GLSL\n"
                   " 2 | float4 PS() : COLOR { return Color; }\n"
                   "   |        ^\n")
    assert cli.main(["compile", "--diagnostics-format", "msvc", str(good)]) == 1
    _, err = capsys.readouterr()
    assert err == f"{good}(2,8): error X0703: glslang rejected the emitted GLSL\n"


def test_keyboard_interrupt_exits_130(monkeypatch, good):
    import fxc.cli.info

    def interrupted(args):
        raise KeyboardInterrupt
    monkeypatch.setattr(fxc.cli.info, "run", interrupted)
    assert cli.main(["check", str(good)]) == 130


def test_byte_order_mark_does_not_shift_columns(capsys, tmp_path):
    p = tmp_path / "bom.fx"
    p.write_bytes(b"\xef\xbb\xbffloat a = @;\n")
    assert cli.main(["check", str(p)]) == 1
    _, err = capsys.readouterr()
    assert err.splitlines() == [f"{p}:1:11: error[E0201]: unexpected character '@'",
                                " 1 | float a = @;", "   |           ^"]


def test_form_feed_in_a_file_keeps_lines_right(capsys, tmp_path):
    p = tmp_path / "ff.fx"
    p.write_text("float a;\n\f\nfloat b = @;\n")
    assert cli.main(["check", str(p)]) == 1
    _, err = capsys.readouterr()
    assert err.splitlines() == [f"{p}:3:11: error[E0201]: unexpected character '@'",
                                " 3 | float b = @;", "   |           ^"]


# --- characters a terminal would not show as written ---------------------------------------

def test_bytes_that_are_not_utf8_show_as_hex_with_the_caret_under_the_column():
    # The file was read with errors='surrogateescape': the Latin-1 byte 0xE9 is U+DCE9.
    raw = b'string s = "caf\xe9"; float x = @;\nfloat\xff y;\n'
    text = raw.decode("utf-8", "surrogateescape")
    d = sink(text)
    d.error("E0201", "unexpected character '@'", Origin("a.fx", 1, text.index("@") + 1))
    d.error("E0201", "unexpected character '\udcff'", Origin("a.fx", 2, 6))
    assert d.render() == (
        "a.fx:1:30: error[E0201]: unexpected character '@'\n"
        ' 1 | string s = "caf\\xe9"; float x = @;\n'
        "   |                                 ^\n"
        "a.fx:2:6: error[E0201]: unexpected character '\\xff'\n"
        " 2 | float\\xff y;\n"
        "   |      ^^^^")
    src_line, caret = d.render().splitlines()[1:3]
    assert caret.index("^") == src_line.index("@")
    d.render().encode("utf-8")  # no lone surrogate is left to print


def test_a_caret_range_over_an_escaped_byte_covers_the_escape():
    text = "float a\udce9b = 1;\n"
    d = sink(text)
    d.error("E0401", "bad name", Span(6, 9))
    assert d.render().splitlines()[1:] == [" 1 | float a\\xe9b = 1;", "   |       ^^^^^^"]


def test_control_characters_in_messages_and_lines_are_escaped_in_every_format():
    text = "float a = \x00;\n"
    d = sink(text)
    d.error("E0201", "unexpected character '\x00'", Origin("a.fx", 1, 11),
            notes=(("bell \x07 here", Origin("a.fx", 1, 1)),))
    assert d.render().splitlines()[:3] == [
        "a.fx:1:11: error[E0201]: unexpected character '\\x00'",
        " 1 | float a = \\x00;",
        "   |           ^^^^"]
    assert "a.fx:1:1: note: bell \\x07 here" in d.render()
    assert d.render("msvc").splitlines() == [
        "a.fx(1,11): error X0201: unexpected character '\\x00'", "a.fx(1,1): note: bell \\x07 here"]
    (j,) = json.loads(d.render("json"))
    assert j["message"] == "unexpected character '\\x00'"
    assert j["notes"][0]["message"] == "bell \\x07 here"
    assert "\x00" not in d.render() and "\x07" not in d.render("msvc")


def test_tabs_and_newlines_in_messages_are_kept_plain_text_is_unchanged():
    d = Diagnostics()
    msg = "glslang:\n\tERROR: 0:3: 'x' : undeclared identifier"
    d.error("E0703", msg)
    assert d.render() == "fxc: error[E0703]: " + msg
    assert json.loads(d.render("json"))[0]["message"] == msg


def test_bidi_controls_are_escaped_and_wide_characters_take_two_columns():
    # A right-to-left override would reorder the shown line (CVE-2021-42574).
    text = "float \u202eab = 1; // \u8272\u5f69 @\n"
    d = sink(text)
    d.error("E0201", "unexpected character '@'", Origin("a.fx", 1, text.index("@") + 1))
    src_line, caret = d.render().splitlines()[1:]
    assert src_line == " 1 | float \\u202eab = 1; // \u8272\u5f69 @"
    # Each CJK character is two terminal columns wide (4 for the two, then the space).
    assert caret == "   | " + " " * (len("float \\u202eab = 1; // ") + 4 + 1) + "^"


def test_a_file_name_with_undecodable_bytes_is_printable():
    name = b"caf\xe9.fx".decode("utf-8", "surrogateescape")
    d = Diagnostics(files={name: "x\n"})
    d.error("E0204", "bad", Origin(name, 1, 1))
    assert d.render().splitlines()[0] == "caf\\xe9.fx:1:1: error[E0204]: bad"
    assert d.render("msvc") == "caf\\xe9.fx(1,1): error X0204: bad"


def test_a_later_stages_message_of_the_same_fact_replaces_the_earlier_one():
    # Compiling an asm pass says E0501 where loading the effect warned W0580: one message per
    # fact in every sink (compile, render, check), whichever comes first and however merged.
    at, elsewhere = Origin("a.fx", 2, 48), Origin("a.fx", 9, 48)
    load = sink()
    load.warning("W0580", "asm shaders are not supported", at)
    load.warning("W0580", "asm shaders are not supported", elsewhere)
    compiled = sink()
    compiled.error("E0501", "asm shaders are not compiled by fxc", at)
    load.extend(compiled)
    assert [(d.code, d.origin.line) for d in load.items] == [("W0580", 9), ("E0501", 2)]
    load.warning("W0580", "asm shaders are not supported", at)        # after it: not added
    assert [(d.code, d.origin.line) for d in load.items] == [("W0580", 9), ("E0501", 2)]
    one = sink()
    one.warning("W0580", "asm shaders are not supported", at)
    one.error("E0501", "asm shaders are not compiled by fxc", at)
    assert [d.code for d in one.items] == ["E0501"]
