"""HLSL's ``#pragma warning`` (fxc/warning_pragma.py): a new-user trial's legacy effect said
``#pragma warning(disable: 3206)`` (fxc.exe's X3206, implicit truncation: fxc's W0401), which
fxc ignored without a word, so ``/WX`` failed it. The pragma's specifiers act from its line on,
as fxc.exe reads the file; fxc.exe's numbers map to fxc's codes only where the meaning is the
same, and any other number is noted, never dropped silently."""
from __future__ import annotations

import pytest

from diagnose import diags
from runcli import fxc as run

TRUNC = "float2 f(float4 v) { float2 t = v; return t; }\n"      # W0401 at column 33


def seen(src: str) -> list[tuple[str, str, int]]:
    return [(d.severity.value, d.code, d.origin.line) for d in diags(src).items]


def test_disable_hides_the_warning_from_the_pragmas_line_on():
    assert seen(TRUNC) == [("warning", "W0401", 1)]
    assert seen("#pragma warning(disable: 3206)\n" + TRUNC) == []
    assert seen("#pragma warning( disable : X3206 )\n" + TRUNC) == []
    assert seen("#pragma warning(disable: W0401)\n" + TRUNC) == []     # fxc's own code too
    # a truncation above the pragma is reported, one below it is not
    assert seen(TRUNC + "#pragma warning(disable: 3206)\n" + TRUNC.replace("f(", "g(")) \
        == [("warning", "W0401", 1)]
    # default turns it back on below; a level (1-4) does too, as in fxc.exe
    for on in ("default", "3"):
        assert seen("#pragma warning(disable: 3206)\n" + TRUNC + f"#pragma warning({on}: 3206)\n"
                    + TRUNC.replace("f(", "g(")) == [("warning", "W0401", 4)]


def test_error_and_once_and_several_specifiers_in_one_pragma():
    assert seen("#pragma warning(error: 3206)\n" + TRUNC) == [("error", "W0401", 2)]
    two = TRUNC + TRUNC.replace("f(", "g(")
    assert seen("#pragma warning(once: 3206)\n" + two) == [("warning", "W0401", 2)]
    assert seen("#pragma warning(disable: 4000; error: 3206)\n" + two) == [
        ("note", "W0108", 1), ("error", "W0401", 2), ("error", "W0401", 3)]


def test_a_number_fxc_has_no_warning_for_is_noted_once_and_a_malformed_pragma_warned():
    d = diags("#pragma warning(disable: 4000 3206)\n#pragma warning(disable: 4000)\n" + TRUNC)
    assert [(x.severity.value, x.code, x.origin.line) for x in d.items] == [("note", "W0108", 1)]
    assert "fxc.exe's 4000" in d.items[0].message
    for bad, why in [(" push", "expected '('"), ("(push)", "unknown specifier 'push'"),
                     ("(pop)", "no push or pop"), ("(disable 3206)", "unknown specifier"),
                     ("(disable:)", "names no warning"),
                     ("(disable: abc)", "'abc' is not a warning number")]:
        d = diags(f"#pragma warning{bad}\n" + TRUNC)
        got = [(x.code, x.origin.line) for x in d.items]
        assert got == [("W0107", 1), ("W0401", 2)], (bad, got)
        assert why in d.items[0].message, d.items[0].message


@pytest.mark.parametrize("pragma, rc", [("disable", 0), ("default", 1)])
def test_wx_passes_a_legacy_effect_that_disables_the_warning(tmp_path, monkeypatch, pragma, rc):
    """The trial's command: ``fxc /T ps_3_0 /E ps /WX /Fo out.glsl misc.fx`` exited 1 with
    W0401 although the file disables X3206."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "misc.fx").write_text(f"#pragma warning({pragma}: 3206)\nsampler2D s1;\n"
                                      "float4 ps(float2 uv : TEXCOORD0) : COLOR {\n"
                                      "    float2 t = tex2D(s1, uv);\n"
                                      "    return t.xyxy; }\n")
    code, out, err = run("/T", "ps_3_0", "/E", "ps", "/WX", "/Fo", "out.glsl", "misc.fx")
    assert code == rc, err
    assert ("W0401" in err) == (rc == 1)
    assert (tmp_path / "out.glsl").exists() == (rc == 0)


def test_p_writes_the_pragma_back_so_its_output_warns_as_the_effect_does(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "w.fx").write_text(TRUNC + "#pragma warning( disable : 3206 )\n"
                                   + TRUNC.replace("f(", "g("))
    code, _, err = run("/P", "w.i", "w.fx")
    assert code == 0, err
    text = (tmp_path / "w.i").read_text()
    assert "#pragma warning( disable : 3206 )" in text, text
    (tmp_path / "again.fx").write_text(text)
    assert [(x.code, x.origin.line) for x in diags(text).items] == [("W0401", 1)]


def test_fxcs_own_code_and_an_unmapped_number_in_a_new_process(tmp_path):
    """In a new ``fxc`` process the preprocessor runs before fxc/sema and fxc/ir have added
    their warnings to the code table: ``disable: W0401`` was then taken for an unknown number
    (a W0108 note, W0401 shown, -W failed), and a process that had imported them (a server's
    child, a batch's second effect) recorded the other result in the cache. And the note of
    an unmapped number (``disable: 3571``, common in legacy effects) counted as a warning, so
    -W failed an effect that warns of nothing. Whole processes, as a build runs them."""
    import os
    import subprocess
    import sys
    (tmp_path / "own.fx").write_text("#pragma warning(disable: W0401)\n" + TRUNC
                                     + "float4 main() : COLOR { return f(1).xyxy; }\n")
    (tmp_path / "unmapped.fx").write_text("#pragma warning(disable: 3571)\n"
                                          "float4 main() : COLOR { return 1; }\n")
    env = dict(os.environ, FXC_NO_SERVER="1", FXC_CACHE_DIR=str(tmp_path / "cache"))
    for name, note in (("own", False), ("unmapped", True)):
        for attempt in ("compiled", "from the cache"):
            r = subprocess.run([sys.executable, "-m", "fxc", "compile", "-W", f"{name}.fx",
                                "/T", "ps_3_0", "-o", f"{name}.glsl"], cwd=tmp_path, env=env,
                               capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, (name, attempt, r.stderr)
            assert "W0401" not in r.stderr and ("W0108" in r.stderr) == note, r.stderr
