"""Diagnostics about a stage's semantics: where they point (the semantic as written, not the
function)."""
from __future__ import annotations

import pytest

from runcli import fxc


def check(tmp_path, src: str, *args: str) -> tuple[int, str]:
    f = tmp_path / "t.fx"
    f.write_text(src)
    rc, out, err = fxc("check", f, *args)
    return rc, (out + err).replace(str(tmp_path) + "/", "")


def one_function(tmp_path, src: str, profile: str) -> tuple[int, str]:
    f = tmp_path / "t.fx"
    f.write_text(src)
    rc, out, err = fxc("compile", f, "-E", "main", "-T", profile, "-o", tmp_path / "o.glsl")
    return rc, (out + err).replace(str(tmp_path) + "/", "")


# --- where a semantic error points ----------------------------------------------------------

@pytest.mark.parametrize("src,where,caret", [
    # a return semantic, a struct member's, an out parameter's
    ("float4 main(float4 c : COLOR0) : COLR0 { return c; }", "t.fx:1:34:", "^^^^^"),
    ("struct O { float4 c : COLOR0; float4 d : BLAH; };\n"
     "O main(float4 x : TEXCOORD0) { O o; o.c = x; o.d = x; return o; }", "t.fx:1:42:", "^^^^"),
    ("float4 main(float4 x : TEXCOORD0, out float4 d : FOO1) : COLOR { d = x; return x; }",
     "t.fx:1:50:", "^^^^"),
])
def test_a_bad_output_semantic_is_reported_at_the_semantic(tmp_path, src, where, caret):
    rc, text = one_function(tmp_path, src, "ps_3_0")
    assert rc != 0
    line = next(ln for ln in text.splitlines() if "error[E0504]" in ln)
    assert line.startswith(where), text
    assert caret in text and "^" * (len(caret) + 1) not in text


def test_a_profile_error_about_an_input_semantic_is_at_the_semantic(tmp_path):
    rc, text = one_function(tmp_path, "float4 main(float2 p : VPOS) : COLOR { return p.xyxy; }",
                            "ps_2_0")
    assert rc != 0
    assert "t.fx:1:24: error[E0506]: input semantic VPOS (needs ps_3_0)" in text, text
