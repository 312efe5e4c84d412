"""Tests for fxc.front.preprocess: directives, C macro semantics, exact origins, located errors."""
from __future__ import annotations

import os
import re

import pytest

from fxc.diagnostics import CODES, Diagnostics, Severity
from fxc.front.preprocess import lex, preprocess
from fxc.source import Origin, Preprocessed

HERE = os.path.dirname(os.path.dirname(__file__))
PP = os.path.join(HERE, "pp")


def run(src: str, files: dict[str, str] | None = None, defines: dict[str, str] | None = None,
        include_dirs: list[str] | None = None, path: str = "main.fx"
        ) -> tuple[Preprocessed, Diagnostics]:
    """Preprocess ``src``; ``files`` (path -> text) stands in for the file system."""
    diags = Diagnostics()
    store = dict(files or {})

    def read(p: str) -> str:
        return store[os.path.normpath(p)]

    res = preprocess(src, path, defines=defines or {}, include_dirs=include_dirs or [],
                     diags=diags, read_file=read)
    diags.source_map = res.source_map
    return res, diags


def toks(res: Preprocessed) -> list[str]:
    """The output as a lexer sees it."""
    return [t.text for t in lex(res.text, "") if t.kind != "nl"]


def words(res: Preprocessed) -> str:
    return " ".join(toks(res))


def origin(res: Preprocessed, token: str, nth: int = 0) -> Origin:
    """Origin of the ``nth`` occurrence of ``token`` (as a whole token) in the output."""
    pat = re.escape(token)
    if token[0].isalnum() or token[0] == "_":
        pat = r"(?<![\w.])" + pat + r"(?![\w])"
    hits = [m.start() for m in re.finditer(pat, res.text)]
    assert len(hits) > nth, f"{token!r} not found {nth + 1} times in {res.text!r}"
    return res.source_map.origin(hits[nth])


def where(o: Origin) -> tuple[str, int, int]:
    return (o.file, o.line, o.col)


def only_error(diags: Diagnostics, code: str) -> tuple[int, int]:
    errs = [d for d in diags.items if d.severity is Severity.ERROR]
    assert [d.code for d in errs] == [code], diags.render()
    assert errs[0].origin is not None
    return errs[0].origin.line, errs[0].origin.col


# --- basics --------------------------------------------------------------------------------

def test_comments_removed_strings_verbatim_lines_kept():
    src = ('float a; // line comment\n'
           '/* block\n   comment */ float b;\n'
           'string s = "not // a comment /* either */";\n'
           "float c;\n")
    res, diags = run(src)
    assert not diags.items
    assert words(res) == 'float a ; float b ; string s = "not // a comment /* either */" ; ' \
                         'float c ;'
    assert res.text.count("\n") == src.count("\n")
    assert where(origin(res, "c")) == ("main.fx", 5, 7)
    assert where(origin(res, "b")) == ("main.fx", 3, 21)


def test_source_map_text_and_files():
    res, _ = run('#include "a.fxh"\nx\n', files={"a.fxh": "y\n"})
    assert res.source_map.text == res.text
    assert res.source_map.files == {"main.fx": '#include "a.fxh"\nx\n', "a.fxh": "y\n"}
    assert res.includes == ["main.fx", "a.fxh"]
    offs = res.source_map._offsets
    assert offs == sorted(offs) and len(offs) == 2


def test_pp_numbers_and_punctuators_lex_as_one_token():
    res, _ = run("a = 1.0f + 1e-3 + .5 + 0x1F + 1u; b <<= 2; c >>= 1; d->e; f(...); g::h;\n")
    assert toks(res) == ["a", "=", "1.0f", "+", "1e-3", "+", ".5", "+", "0x1F", "+", "1u",
                         ";", "b", "<<=", "2", ";", "c", ">>=", "1", ";", "d", "->", "e", ";",
                         "f", "(", "...", ")", ";", "g", "::", "h", ";"]


def test_tokens_from_macros_do_not_merge():
    res, _ = run("#define M -\n#define E 1\n#define N x\n-M E.5 N+1 N N\n")
    assert toks(res) == ["-", "-", "1", ".5", "x", "+", "1", "x", "x"]


def test_backslash_newline_define_keeps_line_count():
    src = "#define A 1 + \\\n  2\nfloat x = A;\n"
    res, _ = run(src)
    assert res.text.count("\n") == 3
    assert toks(res) == ["float", "x", "=", "1", "+", "2", ";"] and res.text.startswith("\n\nfloat x = 1")
    assert where(origin(res, "2")) == ("main.fx", 2, 3)


# --- macros --------------------------------------------------------------------------------

def test_object_like_define_and_undef():
    res, _ = run("#define N 4\nN\n#undef N\nN\n")
    assert toks(res) == ["4", "N"]


def test_function_like_macro_and_name_without_paren():
    res, _ = run("#define SQ(x) ((x)*(x))\nSQ(a+1) SQ ; SQ\n(2)\n")
    assert toks(res) == ["(", "(", "a", "+", "1", ")", "*", "(", "a", "+", "1", ")", ")",
                         "SQ", ";", "(", "(", "2", ")", "*", "(", "2", ")", ")"]


def test_arguments_span_lines_and_newlines_survive():
    res, _ = run("#define F(a, b) a b\nF(x,\n  y)\nz\n")
    assert toks(res) == ["x", "y", "z"]
    assert res.text.count("\n") == 4
    assert where(origin(res, "z")) == ("main.fx", 4, 1)


def test_nested_parentheses_and_commas_in_arguments():
    res, _ = run("#define F(a, b) [a|b]\nF((1, 2), g(3, 4))\n")
    assert words(res) == "[ ( 1 , 2 ) | g ( 3 , 4 ) ]"


def test_stringize():
    res, _ = run('#define S(x) #x\nS(  a   +\tb ) S("q\\n") S() S(\'c\')\n')
    assert toks(res) == ['"a + b"', r'"\"q\\n\""', '""', "\"'c'\""]


def test_paste_and_placemarkers():
    src = ("#define CAT(a, b) a ## b\n#define V(n) float##n\n"
           "CAT(x, y) CAT(, z) CAT(w, ) CAT(1., 0f) V(4) CAT(<, <=)\n")
    res, diags = run(src)
    assert not diags.items
    assert toks(res) == ["xy", "z", "w", "1.0f", "float4", "<<="]


def test_arguments_expanded_before_substitution_except_with_hash():
    src = ("#define X 1\n#define S(x) #x\n#define XS(x) S(x)\n#define C(a) a ## X\n"
           "S(X) XS(X) C(Y) C(X)\n")
    res, _ = run(src)
    assert toks(res) == ['"X"', '"1"', "YX", "XX"]


def test_self_reference_not_reexpanded():
    src = ("#define foo foo + 1\n#define a b\n#define b a\n#define f(x) f(x) + x\n"
           "foo a b f(2)\n")
    res, _ = run(src)
    assert toks(res) == ["foo", "+", "1", "a", "b", "f", "(", "2", ")", "+", "2"]


def test_rescan_picks_up_following_tokens_c99_example():
    # C99 6.10.3.5 example 3 (partial): f(2)(9) -> 2*9*g
    src = "#define f(a) a*g\n#define g(a) f(a)\nf(2)(9)\n"
    res, _ = run(src)
    assert toks(res) == ["2", "*", "9", "*", "g"]


def test_macro_producing_function_like_name_then_args():
    src = "#define ID(x) x\n#define G ID\nG(5) ID(ID)(6)\n"
    res, _ = run(src)
    assert toks(res) == ["5", "ID", "(", "6", ")"]  # as gcc: the inner ID is painted


def test_variadic_macros():
    src = ("#define V(fmt, ...) f(fmt, __VA_ARGS__)\n#define G(fmt, ...) g(fmt, ## __VA_ARGS__)\n"
           "#define S(...) #__VA_ARGS__\nV(a, b, c) V(a) G(x) G(x, y) S(1, 2)\n")
    res, diags = run(src)
    assert not diags.errors
    assert words(res) == 'f ( a , b , c ) f ( a , ) g ( x ) g ( x , y ) "1, 2"'


def test_quad_fxh_style_macro():
    src = ("#define DECLARE_QUAD_TEX(TexName, SampName, PixFmt) texture TexName : "
           "RENDERCOLORTARGET < float2 ViewPortRatio = {1,1}; string Format = PixFmt; >; "
           "sampler2D SampName = sampler_state { texture = <TexName>; };\n"
           'DECLARE_QUAD_TEX(gSceneTex, gSceneSamp, "X8R8G8B8")\n')
    res, diags = run(src)
    assert not diags.items
    assert words(res) == ('texture gSceneTex : RENDERCOLORTARGET < float2 ViewPortRatio = '
                          '{ 1 , 1 } ; string Format = "X8R8G8B8" ; > ; sampler2D gSceneSamp = '
                          'sampler_state { texture = < gSceneTex > ; } ;')
    # Body tokens point into the #define, arguments at the invocation.
    tex = origin(res, "texture")
    assert where(tex) == ("main.fx", 1, 53)
    assert tex.macro == "DECLARE_QUAD_TEX"
    assert tex.expanded_from is not None and where(tex.expanded_from) == ("main.fx", 2, 1)
    arg = origin(res, "gSceneTex", 1)
    assert where(arg) == ("main.fx", 2, 18)
    assert arg.macro == "DECLARE_QUAD_TEX" and where(arg.expanded_from) == ("main.fx", 2, 1)
    fmt = origin(res, '"X8R8G8B8"')
    assert where(fmt) == ("main.fx", 2, 41)


def test_nested_expansion_origin_chain():
    src = "#define INNER q\n#define OUTER(x) x INNER\nOUTER(p)\n"
    res, _ = run(src)
    q = origin(res, "q")
    assert where(q) == ("main.fx", 1, 15) and q.macro == "INNER"
    inv = q.expanded_from
    assert inv is not None and where(inv) == ("main.fx", 2, 20) and inv.macro == "OUTER"
    assert inv.expanded_from is not None and where(inv.expanded_from) == ("main.fx", 3, 1)


def test_predefined_macros():
    src = "#define L __LINE__\nFXC __FILE__\nL\n__LINE__\n#ifdef FXC\nyes\n#endif\n"
    res, _ = run(src)
    assert toks(res) == ["1", '"main.fx"', "3", "4", "yes"]
    res, _ = run("__STDC__ _WIN32 __HLSL_VERSION\n")
    assert toks(res) == ["__STDC__", "_WIN32", "__HLSL_VERSION"]


def test_command_line_defines():
    res, _ = run("A B C\n", defines={"A": "1", "B": "x + y", "C": ""})
    assert toks(res) == ["1", "x", "+", "y"]


# --- conditionals --------------------------------------------------------------------------

@pytest.mark.parametrize("expr, value", [
    ("1 + 2 * 3 == 7", True), ("(1 + 2) * 3 == 7", False), ("10 / 3 == 3 && 10 % 3 == 1", True),
    ("-7 / 2 == -3", True), ("1 << 4 == 16 && 256 >> 4 == 16", True), ("0x10 == 16", True),
    ("010 == 8", True), ("1u + 2L == 3", True), ("!0 && ~0 == -1", True),
    ("UNKNOWN == 0", True), ("UNKNOWN", False), ("1 ? 2 : 0", True), ("0 ? 1 : 0", False),
    ("(3 > 2) + (2 >= 2) + (1 < 2) + (2 <= 1) == 3", True), ("5 & 3 | 8 ^ 1", True),
    ("defined(FXC) && defined FXC", True), ("defined NOPE || !defined(FXC)", False),
    ("0 && 1 / 0", False), ("1 || 1 / 0", True), ("0 ? 1 / 0 : 1", True),
    ("'A' == 65", True), ("TWO * 2 == 4", True), ("F(3) == 4", True),
])
def test_if_expressions(expr, value):
    res, diags = run(f"#define TWO 2\n#define F(x) (x + 1)\n#if {expr}\nyes\n#else\nno\n#endif\n")
    assert not diags.items, diags.render()
    assert toks(res) == (["yes"] if value else ["no"])


def test_elif_else_chain_and_nesting():
    src = ("#define V 2\n#if V == 1\none\n#elif V == 2\ntwo\n#  if 0\n  nested\n#  else\n"
           "  inner\n#  endif\n#elif V == 2\nagain\n#else\nother\n#endif\n"
           "#if 0\n#if 1\nhidden\n#else\nhidden2\n#endif\n#elif 1\nshown\n#endif\n")
    res, diags = run(src)
    assert not diags.items
    assert toks(res) == ["two", "inner", "shown"]
    assert res.text.count("\n") == src.count("\n")


def test_ifdef_ifndef_and_include_guard_like_usage():
    res, _ = run("#ifdef A\na\n#endif\n#ifndef A\nnota\n#endif\n#define A\n#ifdef A\nhas\n#endif\n")
    assert toks(res) == ["nota", "has"]


def test_skipped_groups_are_not_checked():
    src = "#if 0\ndon't stop\n#bogus directive\n#error nope\n#endif\nok\n"
    res, diags = run(src)
    assert not diags.items and toks(res) == ["ok"]


# --- includes ------------------------------------------------------------------------------

def test_include_inlined_with_exact_origins():
    files = {"lib/a.fxh": "#pragma once\n  float libA;\n#include \"b.fxh\"\n",
             "lib/b.fxh": "float libB;\n"}
    src = '#include "lib/a.fxh"\n#include "lib\\a.fxh"\nfloat after;\n'
    res, diags = run(src, files)
    assert not diags.items
    assert toks(res) == ["float", "libA", ";", "float", "libB", ";", "float", "after", ";"]
    assert where(origin(res, "libA")) == (os.path.normpath("lib/a.fxh"), 2, 9)
    assert where(origin(res, "libB")) == (os.path.normpath("lib/b.fxh"), 1, 7)
    assert where(origin(res, "after")) == ("main.fx", 3, 7)
    assert res.includes == ["main.fx", os.path.normpath("lib/a.fxh"),
                            os.path.normpath("lib/b.fxh")]


def test_include_guards_work_naturally():
    files = {"g.fxh": "#ifndef G\n#define G\nint g;\n#endif\n"}
    res, diags = run('#include "g.fxh"\n#include "g.fxh"\n', files)
    assert not diags.items and toks(res) == ["int", "g", ";"]


def test_include_from_disk_angle_backslash_and_local_folder_first():
    path = os.path.join(PP, "main.fx")
    with open(path) as f:
        text = f.read()
    diags = Diagnostics()
    res = preprocess(text, path, defines={}, include_dirs=[os.path.join(PP, "incA")],
                     diags=diags)
    assert not diags.items, diags.render()
    out = words(res)
    assert out.count("float4 QuadVS") == 1  # the guard stops the second include
    assert "texture gSceneTex : RENDERCOLORTARGET" in out
    assert "float Which = 0 ;" in out  # the including file's folder wins over -I
    quad = os.path.join(PP, "include", "Quad.fxh")
    assert res.includes == [path, quad, os.path.join(PP, "shared.fxh")]
    assert where(origin(res, "QuadVS")) == (quad, 9, 8)
    samp = origin(res, "sampler2D")
    assert where(samp) == (quad, 7, 5) and where(samp.expanded_from) == (path, 4, 1)
    assert quad in res.source_map.files


@pytest.mark.parametrize("dirs, which", [(["incA", "incB"], "1"), (["incB", "incA"], "2")])
def test_include_dirs_searched_in_order(dirs, which):
    path = os.path.join(PP, "sub", "order.fx")
    with open(path) as f:
        text = f.read()
    diags = Diagnostics()
    res = preprocess(text, path, defines={}, include_dirs=[os.path.join(PP, d) for d in dirs],
                     diags=diags)
    assert not diags.items, diags.render()
    assert f"float Which = {which} ; float B = 3 ;" in words(res)


def test_include_macro_name():
    res, diags = run('#define HDR "h.fxh"\n#include HDR\n', {"h.fxh": "h\n"})
    assert not diags.items and toks(res) == ["h"]


def test_missing_include_lists_searched_paths():
    res, diags = run('x\n  #include "nope.fxh"\ny\n', include_dirs=["inc1", "inc2"])
    assert only_error(diags, "E0103") == (2, 12)
    msg = diags.errors[0].message
    assert "nope.fxh" in msg and "inc1" in msg and "inc2" in msg
    assert toks(res) == ["x", "y"]


def test_include_cycle_reports_depth_error_once():
    files = {"a.fxh": '#include "b.fxh"\n', "b.fxh": '#include "a.fxh"\n'}
    res, diags = run('#include "a.fxh"\nend\n', files)
    errs = diags.errors
    assert [d.code for d in errs] == ["E0104"]
    assert "include cycle" in errs[0].message
    assert errs[0].origin.line == 1 and errs[0].origin.col == 10
    assert toks(res) == ["end"]


# --- #line, #pragma, #error, #warning --------------------------------------------------------

def test_line_directive_changes_origins():
    res, diags = run('a\n#line 100 "gen.fx"\nb\n  c __LINE__ __FILE__\n#line 7\nd\n')
    assert not diags.items
    assert where(origin(res, "a")) == ("main.fx", 1, 1)
    assert where(origin(res, "b")) == ("gen.fx", 100, 1)
    assert where(origin(res, "c")) == ("gen.fx", 101, 3)
    assert toks(res)[3:5] == ["101", '"gen.fx"']
    assert where(origin(res, "d")) == ("gen.fx", 7, 1)


def test_error_after_line_directive_is_located_there():
    _, diags = run('#line 50 "x.fx"\n\n#error boom\n')
    assert only_error(diags, "E0114") == (51, 2)
    assert diags.errors[0].origin.file == "x.fx"


def test_pragmas():
    src = ("#pragma pack_matrix(row_major)\nfloat4x4 m;\n#pragma pack_matrix( column_major )\n"
           "#pragma warning(disable: 3205)\n#pragma def(ps_2_0, c0, 0, 0, 0, 0)\n"
           '#pragma message("hello")\n#pragma frobnicate\n')
    res, diags = run(src)
    assert [(n, v) for n, v, _ in res.pragmas] == [("pack_matrix", "row_major"),
                                                   ("pack_matrix", "column_major")]
    assert res.pragmas[0][2] == 0
    assert res.pragmas[1][2] == res.text.index(";") + 2  # after "m;\n"
    # fxc.exe's 3205 (conversion to a smaller type) is no fxc warning: a note, no rule
    assert [(d.severity, d.code) for d in diags.items] == [(Severity.NOTE, "W0108"),
                                                          (Severity.NOTE, "W0104"),
                                                          (Severity.WARNING, "W0102")]
    assert "hello" in diags.items[1].message
    assert (diags.items[2].origin.line, diags.items[2].origin.col) == (7, 9)


def test_error_and_warning_directives():
    _, diags = run("ok\n  #error Need shader model 3\n#warning  careful now\n")
    assert [d.code for d in diags.items] == ["E0114", "W0101"]
    e, w = diags.items
    assert e.message == "#error Need shader model 3" and (e.origin.line, e.origin.col) == (2, 4)
    assert w.severity is Severity.WARNING and w.message == "#warning careful now"


# --- errors, each located ------------------------------------------------------------------

@pytest.mark.parametrize("src, code, line, col", [
    ("a\n  /* never closed\nb\n", "E0101", 2, 3),
    ('a\nstring s = "open;\nb\n', "E0102", 2, 12),
    ("a\n#endif\n", "E0105", 2, 2),
    ("#else\n", "E0105", 1, 2),
    ("x\n  #if 1\ny\n", "E0106", 2, 4),  # at the directive name, as E0105/E0107
    ("#if 1\n#else\n#else\n#endif\n", "E0107", 3, 2),
    ("#if 1\n#else\n#elif 1\n#endif\n", "E0107", 3, 2),
    ("#define 3 x\n", "E0108", 1, 9),
    ("#define F(a, a) a\n", "E0108", 1, 14),
    ("#define F(a b) a\n", "E0108", 1, 13),
    ("#define F(a) ## a\n", "E0108", 1, 14),
    ("#define F(a) #b\n", "E0108", 1, 14),
    ("#define F(a, b) a\nq F(1)\n", "E0109", 2, 3),
    ("#define F(a) a\nF(1, 2)\n", "E0109", 2, 1),
    ("#define F(a) a\nx F(1, (2)\n", "E0110", 2, 3),
    ("#if 1 +\n#endif\n", "E0111", 1, 7),
    ("#if (1\n#endif\n", "E0111", 1, 6),
    ("#if 1.5\n#endif\n", "E0111", 1, 5),
    ("#if\n#endif\n", "E0111", 1, 2),
    ("#if 4 / (2 - 2)\n#endif\n", "E0112", 1, 7),
    ("#elsif 1\n", "E0113", 1, 2),
    ("#error stop here\n", "E0114", 1, 2),
    ("#define C(a, b) a ## b\nC(+, /)\n", "E0115", 2, 3),
])
def test_located_errors(src, code, line, col):
    res, diags = run(src)
    assert only_error(diags, code) == (line, col)
    assert code in CODES
    text = diags.render()
    assert f"main.fx:{line}:{col}: error[{code}]" in text


def test_error_inside_macro_expansion_has_note():
    _, diags = run("#define C(a, b) a ## b\n\nC(+, /)\n")
    d = diags.errors[0]
    assert d.notes and d.notes[0][0] == "in expansion of macro 'C'"
    assert d.notes[0][1].line == 3


def test_runaway_expansion_is_an_error_not_a_hang():
    from fxc.limits import Limits
    defs = "#define X0 a a\n" + "".join(f"#define X{i + 1} X{i} X{i}\n" for i in range(40))
    diags = Diagnostics()
    res = preprocess(defs + "ok X40\n", "main.fx", defines={}, include_dirs=[], diags=diags,
                     limits=Limits(expansion_steps=20000))
    diags.source_map = res.source_map
    assert only_error(diags, "E0116") == (42, 4)  # the invocation that ran away
    assert "limit expansion-steps=20000" in diags.errors[0].message
    assert toks(res)[0] == "ok"
    # Bounded by counting: it stopped at the step budget (2^41 invocations otherwise).
    assert res.work["steps"] == 20001


def test_several_errors_in_one_run_and_recovery():
    src = ("#endif\n#define\n#bogus\nfloat a;\n#if 1/0\nhidden\n#endif\n"
           "#define F(x) x\nF(1,2) float b;\n")
    res, diags = run(src)
    assert [d.code for d in diags.errors] == ["E0105", "E0108", "E0113", "E0112", "E0109"]
    assert toks(res) == ["float", "a", ";", "float", "b", ";"]


def test_unterminated_if_points_at_each_open_if():
    _, diags = run("#ifdef A\n#else\n#if 1\n")
    assert [(d.code, d.origin.line) for d in diags.errors] == [("E0106", 1), ("E0106", 3)]


def test_redefinition_warns_with_previous_location():
    _, diags = run("#define A 1\n#define A 1\n#define A 2\n")
    assert [d.code for d in diags.items] == ["W0103"]
    assert diags.items[0].origin.line == 3 and diags.items[0].notes[0][1].line == 1


BLOCK = """// Blinn-Phong lighting, copy {i}
float4x4 WorldViewProj{i} : WORLDVIEWPROJECTION < string UIWidget = "None"; >;
texture DiffTex{i} < string ResourceName = "default_color.dds"; >;
sampler2D DiffSamp{i} = sampler_state { Texture = <DiffTex{i}>; MinFilter = Linear; };
float4 PS{i}(float2 uv : TEXCOORD0) : COLOR0
{
    /* scale and sample */
    float4 c = tex2D(DiffSamp{i}, uv) * SCALE(2.0, 0.5f);
    return c;
}
"""


def test_speed_20k_lines():
    src = "#define SCALE(a, b) ((a) * (b))\n" + "".join(BLOCK.replace("{i}", str(i)) for i in range(2000))
    res, diags = run(src)
    assert not diags.items
    assert res.text.count("\n") == src.count("\n")
    assert words(res).endswith("float4 c = tex2D ( DiffSamp1999 , uv ) * ( ( 2.0 ) * ( 0.5f ) ) ; "
                               "return c ; }")
    assert where(origin(res, "DiffSamp1999", 1)) == ("main.fx", 19999, 22)
    # The work is linear: one expansion per SCALE use, 9 tokens each ("( ( 2.0 ) * ( 0.5f ) )") (a clock under
    # load would say nothing; these counts are the same on every machine).
    assert res.work == {"steps": 2000, "tokens": 2000 * 9, "source_bytes": len(src)}


def test_failed_paste_keeps_both_tokens():
    res, diags = run("#define C(a, b) a ## b\nC(+, /) C(x, 1)\n")
    assert [d.code for d in diags.errors] == ["E0115"]
    assert toks(res) == ["+", "/", "x1"]


def test_guarded_mutual_includes_are_not_a_cycle():
    files = {"a.fxh": '#ifndef A\n#define A\n#include "b.fxh"\nint a;\n#endif\n',
             "b.fxh": '#ifndef B\n#define B\n#include "a.fxh"\nint b;\n#endif\n'}
    res, diags = run('#include "a.fxh"\n', files)
    assert not diags.items and toks(res) == ["int", "b", ";", "int", "a", ";"]


def test_crlf_bom_and_tabs():
    src = "\ufeff#define A 1\r\nfloat\tx = A;\r\n\tfloat y;\r\n"
    res, diags = run(src)
    assert not diags.items
    assert toks(res) == ["float", "x", "=", "1", ";", "float", "y", ";"]
    assert where(origin(res, "x")) == ("main.fx", 2, 7)  # a tab is one column
    assert where(origin(res, "y")) == ("main.fx", 3, 8)


def test_function_like_macro_name_used_as_plain_identifier():
    # HLSL code often names a variable like a function-like macro; it must stay untouched.
    res, _ = run("#define lerp(a, b, t) mix(a, b, t)\nfloat lerp = 1; lerp(x, y, 0.5);\n")
    assert toks(res) == ["float", "lerp", "=", "1", ";", "mix", "(", "x", ",", "y", ",", "0.5",
                         ")", ";"]


FRAGMENTS = ["#define F(a, b) a ## b\n", "#define G(...) #__VA_ARGS__\n", "F(", "G(", ")", ",",
             "(", "#if 1\n", "#if\n", "#else\n", "#elif 0\n", "#endif\n", "#include \"x\"\n",
             '"str', "'c'", "/*", "*/", "//\n", "\\\n", "#line 9\n", "#pragma pack_matrix(\n",
             "#error e\n", "x", "1.0f", "##", "#", "\n", " ", "#define\n", "#undef F\n",
             "defined", "__LINE__", "#if 1/0\n", "#ifdef\n", "@", "F(1,2,3)", "#bogus\n"]


def test_garbage_never_raises_and_map_stays_consistent():
    import random
    rng = random.Random(1234)
    for _ in range(300):
        src = "".join(rng.choice(FRAGMENTS) for _ in range(rng.randint(1, 40)))
        res, diags = run(src, {"x": "F(q, r)\n"})
        sm = res.source_map
        assert sm.text == res.text
        assert sm._offsets == sorted(set(sm._offsets))
        for d in diags.items:
            assert d.code in CODES and d.origin is not None
        for o in sm._origins:
            assert o.line >= 1 and o.col >= 1


def test_deeply_nested_invocations_do_not_crash():
    res, diags = run("#define F(x) (x)\n" + "F(" * 2000 + "1" + ")" * 2000 + "\n")
    assert [d.code for d in diags.items] == ["E0116"]
    res, diags = run("#define F(x) (x)\n" + "F(" * 50 + "1" + ")" * 50 + "\n")
    assert not diags.items and toks(res) == ["("] * 50 + ["1"] + [")"] * 50


# --- include paths whose letter case differs from the disk (Windows content) --------------

def disk(tmp_path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def run_disk(tmp_path, src: str, include_dirs: list[str] | None = None
             ) -> tuple[Preprocessed, Diagnostics]:
    diags = Diagnostics()
    res = preprocess(src, str(tmp_path / "main.fx"), defines={},
                     include_dirs=include_dirs or [], diags=diags)
    return res, diags


def test_include_matches_every_path_component_ignoring_case(tmp_path):
    disk(tmp_path, {"include/quad.fxh": "float quad;\n", "libs/Common/util.fxh": "float util;\n"})
    res, diags = run_disk(tmp_path, '#include "Include\\Quad.fxh"\n#include <COMMON/Util.FXH>\n',
                          include_dirs=[str(tmp_path / "LIBS")])
    assert not diags.items, diags.render()
    assert words(res) == "float quad ; float util ;"
    # The file is known by its name on disk (origins, includes, caret lines).
    quad, util = str(tmp_path / "include" / "quad.fxh"), str(tmp_path / "libs/Common/util.fxh")
    assert res.includes[1:] == [quad, util]
    assert where(origin(res, "quad")) == (quad, 1, 7)


def test_an_exact_match_wins_and_a_folder_leading_nowhere_is_backed_out_of(tmp_path):
    disk(tmp_path, {"Include/Quad.fxh": "float upper;\n", "include/quad.fxh": "float lower;\n",
                    "Include/only_upper.fxh": "float u2;\n",
                    "include/only_lower.fxh": "float l2;\n"})
    res, diags = run_disk(tmp_path, '#include "include/quad.fxh"\n#include "Include/Quad.fxh"\n'
                                    '#include "include/ONLY_UPPER.fxh"\n'
                                    '#include "Include/only_lower.fxh"\n')
    assert not diags.items, diags.render()
    # Exact names first; then Include/ (exact) lacks only_lower.fxh, found in include/.
    assert words(res) == "float lower ; float upper ; float u2 ; float l2 ;"


def test_two_spellings_of_one_file_are_one_file_for_pragma_once(tmp_path):
    disk(tmp_path, {"inc/once.fxh": "#pragma once\nfloat once;\n"})
    res, diags = run_disk(tmp_path, '#include "inc/once.fxh"\n#include "INC\\ONCE.FXH"\n')
    assert not diags.items and words(res) == "float once ;"


def test_no_match_in_any_case_is_still_e0103(tmp_path):
    disk(tmp_path, {"include/quad.fxh": "float quad;\n"})
    res, diags = run_disk(tmp_path, 'x\n#include "Include/Quadd.fxh"\n')
    assert [(d.code, d.origin.line, d.origin.col) for d in diags.items] == [("E0103", 2, 10)]


# --- extra tokens after a directive --------------------------------------------------------

def warnings_of(diags: Diagnostics) -> list[tuple[str, int, int, str]]:
    return [(d.code, d.origin.line, d.origin.col, d.message) for d in diags.items]


def test_extra_tokens_after_conditionals_warn_at_the_first_extra_token():
    src = ("#define A\n#ifdef A B\nyes\n#else  C D\nno\n#endif A\n"
           "#ifndef Z junk\nz\n#endif\n#undef A extra\n#ifdef A\nstill\n#endif\n")
    res, diags = run(src)
    assert warnings_of(diags) == [
        ("W0105", 2, 10, "extra tokens at end of #ifdef directive"),
        ("W0105", 4, 8, "extra tokens at end of #else directive"),
        ("W0105", 6, 8, "extra tokens at end of #endif directive"),
        ("W0105", 7, 11, "extra tokens at end of #ifndef directive"),
        ("W0105", 10, 10, "extra tokens at end of #undef directive")]
    assert all(d.severity is Severity.WARNING for d in diags.items) and "W0105" in CODES
    assert toks(res) == ["yes", "z"]  # the extra tokens change nothing


def test_extra_tokens_are_not_reported_in_skipped_groups_or_after_comments():
    src = ("#if 0\n#ifdef A B\n#else C\n#endif D\n#endif\n"
           "#ifdef A // a comment is not a token\n#else /* nor */\n#endif // this\n")
    res, diags = run(src)
    assert not diags.items, diags.render()


def test_conditional_errors_all_point_at_the_directive_name():
    _, diags = run("  #  endif\n#if 1\n#else\n  # else\n#endif\n  #  ifdef X\n")
    assert [(d.code, d.origin.line, d.origin.col) for d in diags.errors] == [
        ("E0105", 1, 6), ("E0107", 4, 5), ("E0106", 6, 6)]


@pytest.mark.parametrize("indent", [77, 78, 79, 80, 81])
def test_a_lines_indentation_is_kept_up_to_column_80(indent):
    """A line's first token keeps its indentation in the expanded text when it starts at
    column 80 or before (pp_macros.INDENT_KEPT), whether it is the file's own token
    (pp_directives.plain writes it) or a macro's (pp_macros emit, by the invocation's
    column); deeper, the line starts at column 1. Its origin is its column either way."""
    pad = " " * indent
    kept = pad if indent + 1 <= 80 else ""
    res, diags = run(f"#define M w\nfloat a;\n{pad}float x;\n{pad}M y;\n")
    assert not diags.items
    lines = res.text.split("\n")
    assert lines[2] == f"{kept}float x;" and lines[3] == f"{kept}w y;"
    assert where(origin(res, "x")) == ("main.fx", 3, indent + 7)
    assert where(origin(res, "y")) == ("main.fx", 4, indent + 3)
