"""The compile cache's direct mode (fxc/build/direct.py): a hit that runs no preprocessor, and
every change that could alter the preprocessed text (an edited include or main file, a new
file shadowing an include, a case-insensitive lookup) is a miss or is never recorded; a
compile's warnings are recorded and a hit prints them again, byte-identical. Counted: calls of the preprocessor and of the compiler, never time."""
from __future__ import annotations

import pathlib

import pytest

from fxc import cache as C
from fxc.cache import EffectCache
from fxc.cli import main

FX = """float4 Tint;
#include "lib.fxh"
float4 PS() : COLOR { return Tint * K; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
"""

pytestmark = pytest.mark.tools("glslangValidator")


@pytest.fixture
def counts(monkeypatch):
    """How many times this process preprocessed and compiled (cold)."""
    import fxc.build.job as J
    from fxc.front import preprocess as P
    got = {"pp": 0, "compile": 0}
    real_pp, real_compile = P.preprocess, J._compile

    def pp(*a, **k):
        got["pp"] += 1
        return real_pp(*a, **k)

    def comp(*a):
        got["compile"] += 1
        return real_compile(*a)
    monkeypatch.setattr(P, "preprocess", pp)
    monkeypatch.setattr(J, "_compile", comp)
    return got


@pytest.fixture
def proj(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "lib.fxh").write_text("static const float K = 0.5;\n")
    (tmp_path / "e.fx").write_text(FX)
    return tmp_path


def compile_(proj, *extra):
    return main(["compile", str(proj / "e.fx"), "-T", "glsl330", "-o", str(proj / "out"), "-q",
                 "-I", str(proj / "inc"), "--cache-dir", str(proj / "cache"),
                 "-MD", *extra])


def frag(proj) -> str:
    return (proj / "out" / "T.P.frag.glsl").read_text()


def test_a_hit_runs_no_preprocessor_and_writes_the_same_outputs(proj, counts):
    assert compile_(proj) == 0 and counts == {"pp": 1, "compile": 1}
    first, dep = frag(proj), (proj / "out" / "manifest.d").read_text()
    assert str(proj / "inc" / "lib.fxh") in dep
    st = EffectCache(proj / "cache").stats()
    assert (st.entries, st.direct) == (1, 1)
    (proj / "out" / "T.P.frag.glsl").unlink()
    (proj / "out" / "manifest.d").unlink()
    assert compile_(proj) == 0 and counts == {"pp": 1, "compile": 1}      # direct hit
    assert frag(proj) == first
    assert (proj / "out" / "manifest.d").read_text() == dep               # same depfile


def test_an_edited_include_misses(proj, counts):
    assert compile_(proj) == 0
    (proj / "inc" / "lib.fxh").write_text("static const float K = 0.25;\n")
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 2}
    assert "0.25" in frag(proj)
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 2}      # recorded anew


def test_an_edited_main_file_misses(proj, counts):
    assert compile_(proj) == 0
    (proj / "e.fx").write_text(FX.replace("Tint * K", "Tint * K * 2.0"))
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 2}


def test_a_new_file_that_shadows_an_include_misses(proj, counts):
    # lib.fxh was found in the -I folder after looking in the effect's own folder; a lib.fxh
    # created there now wins, so the old result must not be answered.
    assert compile_(proj) == 0
    (proj / "lib.fxh").write_text("static const float K = 0.125;\n")
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 2}
    assert "0.125" in frag(proj)
    assert str(proj / "lib.fxh") in (proj / "out" / "manifest.d").read_text()


def test_back_to_an_earlier_state_is_a_preprocessed_hit(proj, counts):
    assert compile_(proj) == 0
    (proj / "inc" / "lib.fxh").write_text("static const float K = 0.25;\n")
    assert compile_(proj) == 0
    (proj / "inc" / "lib.fxh").write_text("static const float K = 0.5;\n")
    # the direct record now names the 0.25 result and fails its check: preprocess, then the
    # first result is still in the cache (no compile)
    assert compile_(proj) == 0 and counts == {"pp": 3, "compile": 2}
    assert "0.25" not in frag(proj)


def test_a_torn_direct_record_is_a_miss_removed_and_rewritten(proj, counts):
    assert compile_(proj) == 0
    c = EffectCache(proj / "cache")
    [rec] = [pathlib.Path(e.path) for e in c._walk() if e.name.endswith(C.DIRECT_SUFFIX)]
    good = rec.read_bytes()
    rec.write_bytes(good[:-5])
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 1}      # result still there
    assert rec.read_bytes() == good


def test_a_record_whose_result_was_removed_compiles_again(proj, counts):
    assert compile_(proj) == 0
    c = EffectCache(proj / "cache")
    [res] = [pathlib.Path(e.path) for e in c._walk() if e.name.endswith(C.SUFFIX)]
    res.unlink()
    assert compile_(proj) == 0 and counts == {"pp": 2, "compile": 2}
    assert res.exists()


def test_case_insensitive_includes_are_never_recorded(proj, counts):
    (proj / "e.fx").write_text(FX.replace('"lib.fxh"', '"LIB.fxh"'))
    assert compile_(proj) == 0 and compile_(proj) == 0
    assert counts == {"pp": 2, "compile": 1}           # the hit preprocessed
    assert EffectCache(proj / "cache").stats().direct == 0


# A preprocessor warning (W0101) and a checker warning (W0401, implicit truncation)
WARNS = FX.replace("float4 PS() : COLOR { return Tint * K; }",
                   "float4 PS() : COLOR { float3 c = Tint; return float4(c, K); }") \
    + "#warning look\n"


def test_a_compile_with_warnings_is_recorded_and_a_hit_prints_them_byte_identical(
        proj, counts, capsys):
    (proj / "e.fx").write_text(WARNS)
    assert main(["compile", str(proj / "e.fx"), "-T", "glsl330", "-o", str(proj / "cold"),
                 "-q", "-I", str(proj / "inc"), "--no-cache"]) == 0
    cold = capsys.readouterr().err
    assert "warning[W0101]" in cold and "warning[W0401]" in cold and "^" in cold
    assert compile_(proj) == 0
    assert capsys.readouterr().err == cold
    n = dict(counts)
    assert compile_(proj) == 0                          # the direct hit
    assert counts == n                                  # no preprocessor, no compiler
    assert capsys.readouterr().err == cold              # the same text, the same status
    assert EffectCache(proj / "cache").stats().direct == 1
    # Another format: the record lacks it, so the preprocessed key answers (rendered with the
    # source map) and the record gains it; the caret text stays recorded.
    assert main(["compile", str(proj / "e.fx"), "-T", "glsl330", "-o", str(proj / "cold"),
                 "-q", "-I", str(proj / "inc"), "--no-cache",
                 "--diagnostics-format", "msvc"]) == 0
    msvc = capsys.readouterr().err
    assert "warning X0401" in msvc
    counts["pp"] = counts["compile"] = 0
    for _ in range(2):
        assert compile_(proj, "--diagnostics-format", "msvc") == 0
        assert capsys.readouterr().err == msvc
    assert counts == {"pp": 1, "compile": 0}            # the first preprocessed, then a hit
    assert compile_(proj) == 0 and capsys.readouterr().err == cold
    assert counts == {"pp": 1, "compile": 0}
    # an edit that removes the warnings: the record's text is not replayed
    (proj / "e.fx").write_text(FX)
    assert compile_(proj) == 0 and capsys.readouterr().err == ""
    assert compile_(proj) == 0 and capsys.readouterr().err == ""
    assert counts == {"pp": 2, "compile": 1}


def test_another_current_folder_or_spelling_is_not_a_direct_hit(proj, counts, monkeypatch):
    assert compile_(proj) == 0
    monkeypatch.chdir(proj)
    assert main(["compile", "e.fx", "-T", "glsl330", "-o", "out", "-q", "-I", "inc",
                 "--cache-dir", str(proj / "cache")]) == 0
    assert counts == {"pp": 2, "compile": 1}              # the preprocessed key still hits
    assert main(["compile", "e.fx", "-T", "glsl330", "-o", "out", "-q", "-I", "inc",
                 "--cache-dir", str(proj / "cache")]) == 0
    assert counts == {"pp": 2, "compile": 1}              # and now has its own record
