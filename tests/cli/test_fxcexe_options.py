"""fxc.exe options a build line written for fxc.exe carries: /Zpr and /Zpc set the default
matrix packing (the D3D register map in the manifest follows it, as fxc.exe's), the options
fxc cannot honour are taken with a note, and @FILE response files are read as fxc.exe and
gcc read them."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from fxc.cli.fxcexe import NOTED
from runcli import fxc as run

# float4x3: 3 registers column_major, 4 row_major, so the constants after it move too
FX = """float4x3 M;
float4 K;
float4 VS(float4 p : POSITION) : POSITION { return float4(mul(p, M), 1) + K; }
float4 PS() : COLOR { return K; }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""


@pytest.fixture
def proj(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "e.fx").write_text(FX)
    (tmp_path / "pragma.fx").write_text("#pragma pack_matrix(row_major)\n" + FX)
    return tmp_path


def _registers(folder: Path) -> dict[str, list[int]]:
    [prog] = json.loads((folder / "manifest.json").read_text())["programs"]
    return {u["parameter"]: u["d3d"]["registers"] for u in prog["uniforms"]}


def test_zpr_is_a_pack_matrix_pragma_on_the_first_line(proj: Path) -> None:
    assert run("compile", "e.fx", "--all", "-o", "col")[0] == 0
    assert run("compile", "pragma.fx", "--all", "-o", "prag")[0] == 0
    # /Zpr after a column_major compile of the same text: the cache must not answer it
    assert run("compile", "e.fx", "--all", "-o", "zpr", "/Zpr")[0] == 0
    assert run("compile", "e.fx", "--all", "-o", "zpc", "/Zpc")[0] == 0
    assert run("compile", "e.fx", "--all", "-o", "ours", "--pack-matrix", "row_major")[0] == 0
    assert _registers(proj / "zpr") == _registers(proj / "prag") == _registers(proj / "ours")
    assert _registers(proj / "zpr") != _registers(proj / "col") == _registers(proj / "zpc")
    assert _registers(proj / "col")["M"][1] == 3 and _registers(proj / "zpr")["M"][1] == 4


def test_the_effects_own_pragma_still_changes_the_packing(proj: Path) -> None:
    (proj / "back.fx").write_text("#pragma pack_matrix(column_major)\n" + FX)
    assert run("compile", "back.fx", "--all", "-o", "back", "/Zpr")[0] == 0
    assert run("compile", "e.fx", "--all", "-o", "col")[0] == 0
    assert _registers(proj / "back") == _registers(proj / "col")


@pytest.mark.parametrize("option", sorted(NOTED))
def test_each_option_fxc_cannot_honour_is_taken_with_a_note(proj: Path, option: str) -> None:
    rc, _, err = run("/T", "ps_3_0", "/E", "PS", f"/{option}", "/Fo", "noted.glsl", "e.fx")
    assert rc == 0, err
    assert f"fxc: note: /{option} " in err
    assert run("/T", "ps_3_0", "/E", "PS", "/Fo", "plain.glsl", "e.fx")[0] == 0
    assert (proj / "noted.glsl").read_bytes() == (proj / "plain.glsl").read_bytes()


def test_a_response_file_holds_options_one_a_line_or_quoted_words(proj: Path) -> None:
    (proj / "my include").mkdir()
    (proj / "my include" / "k.fxh").write_text("float4 Extra;\n")
    (proj / "inc.fx").write_text('#include "k.fxh"\n' + FX)
    (proj / "fxc.rsp").write_text("/T ps_3_0\n/E PS\n/Zpr\n@more.rsp\n")
    (proj / "more.rsp").write_text('/I "my include" /Fo rsp.glsl\n')
    rc, _, err = run("@fxc.rsp", "inc.fx")
    assert rc == 0, err
    assert run("/T", "ps_3_0", "/E", "PS", "/Zpr", "/I", "my include", "/Fo", "direct.glsl",
               "inc.fx")[0] == 0
    assert (proj / "rsp.glsl").read_bytes() == (proj / "direct.glsl").read_bytes()


@pytest.mark.parametrize("encoding, bom", [("utf-16-le", b"\xff\xfe"),
                                           ("utf-16-be", b"\xfe\xff"),
                                           ("utf-8", b"\xef\xbb\xbf")])
def test_a_response_file_with_a_byte_order_mark_is_read_in_its_encoding(proj: Path, encoding,
                                                                        bom) -> None:
    """A UTF-16 response file (as Windows build tools write them, and MSVC's cl reads) was
    read as UTF-8: "unknown command '\\udcff\\udcfe/T'". Its byte-order mark says the
    encoding (UTF-16 LE, BE; UTF-8's mark, which was the first word's start, too), CRLF
    lines as Windows writes them; the compile is the one of the same options typed."""
    text = "/T ps_3_0\r\n/E PS\r\n/Fo rsp.glsl\r\n"
    (proj / "w.rsp").write_bytes(bom + text.encode(encoding))
    rc, _, err = run("@w.rsp", "e.fx")
    assert rc == 0, err
    assert run("/T", "ps_3_0", "/E", "PS", "/Fo", "direct.glsl", "e.fx")[0] == 0
    assert (proj / "rsp.glsl").read_bytes() == (proj / "direct.glsl").read_bytes()


@pytest.mark.parametrize("files, said", [
    ({}, "cannot read response file 'a.rsp': No such file or directory"),
    ({"a.rsp": "/T ps_3_0\n/E 'PS\n"}, "a.rsp:2: No closing quotation (response file)"),
    ({"a.rsp": "@b.rsp\n", "b.rsp": "@a.rsp\n"}, "response file 'a.rsp' names itself"),
    ({"a.rsp": "/T ps_3_0\n".encode("utf-16-le")}, "response file 'a.rsp' is not text (UTF-16 "
                                                     "without a byte-order mark, or binary)"),
])
def test_a_bad_response_file_is_a_usage_error_that_names_it(proj: Path, files, said) -> None:
    for name, text in files.items():
        if isinstance(text, bytes):
            (proj / name).write_bytes(text)
        else:
            (proj / name).write_text(text)
    rc, _, err = run("@a.rsp", "e.fx")
    assert rc == 2
    assert said in err and "Traceback" not in err


PP_FX = """#define SQ(x) ((x)*(x))
#include "pp.fxh"
float4x3 M;
float4 PS(float2 uv : TEXCOORD0) : COLOR
{
    float3 c = SQ(Tint);
    return float4(mul(float4(c, 1), M), 1) + Extra;
}
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
"""


def test_p_writes_the_effect_as_preprocessed_with_line_markers(proj: Path) -> None:
    """/P's file compiles as the effect does: the include and macros expanded, each line
    placed where it was written (a warning in it names the effect's own line), the packing
    of /Zpr written into it."""
    (proj / "pp.fx").write_text(PP_FX)
    (proj / "pp.fxh").write_text("float4 Tint;\n\nfloat4 Extra;\n")
    rc, _, err = run("/P", "out.i", "/Zpr", "pp.fx")
    assert rc == 0, err
    text = (proj / "out.i").read_text()
    assert text.splitlines()[:2] == ['#line 1 "pp.fx"', "#pragma pack_matrix(row_major)"]
    assert '#line 1 "pp.fxh"' in text and "((Tint)*(Tint))" in text and "#include" not in text
    (proj / "again.fx").write_text(text)
    rc, _, err_i = run("compile", "again.fx", "--all", "-o", "from_i", "--no-cache")
    rc2, _, err_fx = run("compile", "pp.fx", "--all", "-o", "from_fx", "/Zpr", "--no-cache")
    assert rc == rc2 == 0, err_i + err_fx
    # the truncation warning of line 6, said at pp.fx:6 from both
    assert "pp.fx:6:" in err_i and "pp.fx:6:" in err_fx
    assert _registers(proj / "from_i") == _registers(proj / "from_fx")


def test_p_writes_nothing_on_an_error_and_never_over_a_file_it_read(proj: Path) -> None:
    (proj / "bad.fx").write_text('#include "missing.fxh"\n')
    rc, _, err = run("/P", "bad.i", "bad.fx")
    assert rc == 1 and "bad.fx:1:" in err and not (proj / "bad.i").exists()
    (proj / "inc.fx").write_text('#include "k.fxh"\n' + FX)
    (proj / "k.fxh").write_text("float4 Extra;\n")
    rc, _, err = run("/P", "k.fxh", "inc.fx")
    assert rc == 1 and "E0507" in err
    assert (proj / "k.fxh").read_text() == "float4 Extra;\n"
    rc, _, err = run("/P", "x.i", "inc.fx", "-o", "out")
    assert rc == 1 and "E0509" in err and not (proj / "x.i").exists()


def test_fc_lists_each_stage_as_code_or_spirv_disassembly(proj: Path) -> None:
    """/Fc (--listing): beside /Fo, the stage's code under its file's name; a SPIR-V module
    as spirv-dis writes it."""
    import subprocess

    from tests import needs
    needs.tools(*needs.TARGET_TOOLS["spirv"])
    rc, _, err = run("/T", "ps_3_0", "/E", "PS", "--lang", "spirv", "/Fo", "ps.spv",
                     "/Fc", "ps.asm", "e.fx")
    assert rc == 0, err
    dis = subprocess.run([needs.on_path("spirv-dis"), "ps.spv"], capture_output=True,
                         text=True, check=True).stdout
    listing = (proj / "ps.asm").read_text()
    assert listing.splitlines()[0].startswith("// ") and listing.splitlines()[0].endswith(".spv")
    assert listing.split("\n", 1)[1].rstrip() == dis.rstrip()
    # a whole effect into a folder: every file, in the manifest's order
    assert run("compile", "e.fx", "--all", "-o", "out", "--listing", "all.txt")[0] == 0
    files = json.loads((proj / "out" / "manifest.json").read_text())["files"]
    text = (proj / "all.txt").read_text()
    assert [line[3:] for line in text.splitlines() if line.startswith("// T.")] == files
    for f in files:
        assert (proj / "out" / f).read_text().rstrip() in text


def test_a_listing_is_one_compiles_and_never_over_a_file_it_read(proj: Path) -> None:
    (proj / "f.fx").write_text(FX)
    rc, _, err = run("compile", "e.fx", "f.fx", "-o", "out", "--listing", "l.txt")
    assert rc == 1 and "E0509" in err and not (proj / "l.txt").exists()
    rc, _, err = run("compile", "e.fx", "--all", "-o", "out", "--listing", "e.fx")
    assert rc == 1 and "E0507" in err and (proj / "e.fx").read_text() == FX


@pytest.mark.parametrize("line", [
    ["compile", "e.fx", "--all", "-o", "out", "--listing", "out/manifest.json"],
    ["compile", "e.fx", "--all", "-o", "out", "--listing", "out/T.P.frag.glsl"],
    ["/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "/Fc", "ps.glsl", "e.fx"],
    ["compile", "e.fx", "--all", "-o", "out", "--depfile", "d.d", "--listing", "d.d"],
    ["/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "-MD", "/Fc", "ps.d", "e.fx"],
    ["/T", "ps_3_0", "/E", "PS", "/Fh", "ps.h", "-MD", "/Fc", "ps.d", "e.fx"],
])
def test_a_listing_never_takes_the_place_of_another_output(proj: Path, line) -> None:
    """--listing out/manifest.json replaced the manifest with the listing (the next compile
    could not tell its stale files), exit 0; one over a shader file replaced the shader."""
    rc, _, err = run(*line)
    assert rc == 1 and "E0509" in err, err
    assert not (proj / "out").exists() and not (proj / "ps.glsl").exists()
    assert not (proj / "ps.d").exists() and not (proj / "ps.h").exists()


def test_a_listing_over_a_file_read_is_refused_before_anything_is_written(proj: Path) -> None:
    rc, _, err = run("compile", "e.fx", "--all", "-o", "out", "--listing", "e.fx")
    assert rc == 1 and "E0507" in err
    assert not (proj / "out" / "manifest.json").exists()       # the outputs were written first


WARNS = """float4 PS() : COLOR { float3 c = float4(1, 1, 1, 1); return float4(c, 1); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
"""


def test_fe_writes_the_warnings_and_errors_to_a_file_besides_stderr(proj: Path) -> None:
    """fxc.exe's /Fe FILE ("output warnings and errors to the given file") was refused as an
    unrecognized option, failing build lines written for fxc.exe. The file holds what stderr
    says of the compile, in its order: each warning and error with its location, from the
    cache as from a compile, the command's own errors, a note; empty for a clean compile (an
    earlier run's errors do not linger); stdout's listing and a batch's summary are not in it."""
    (proj / "w.fx").write_text(WARNS)
    rc, out, err = run("/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "/Fe", "ps.log", "/Zi",
                       "w.fx")
    assert rc == 0, err
    log = (proj / "ps.log").read_text()
    assert log == err and "w.fx:1:34: warning[W0401]" in log and "/Zi" in log, (log, err)
    assert "ps.glsl" in out and "ps.glsl" not in log
    rc, _, err2 = run("/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "/Feps.log", "/Zi", "w.fx")
    assert rc == 0 and err2 == err and (proj / "ps.log").read_text() == log     # a cache hit
    for line, said in [(["/E", "nope"], "error[E0503]: shader entry point 'nope'"),
                       (["/E", "PS", "--lang", "nolang"], "error[E0707]")]:
        rc, _, err = run("/T", "ps_3_0", *line, "/Fo", "ps.glsl", "-Fe", "ps.log", "e.fx")
        assert rc == 1 and said in err and (proj / "ps.log").read_text() == err, err
    rc, _, err = run("compile", "e.fx", "-T", "ps_3_0", "-E", "PS", "-o", "ps.glsl",
                     "--Fe", "ps.log", "--diagnostics-format", "msvc")
    assert rc == 0 and err == "" and (proj / "ps.log").read_bytes() == b""
    # a batch: every input's diagnostics, not the summary table
    rc, _, err = run("compile", "w.fx", "e.fx", "--all", "-o", "out", "--Fe", "all.log")
    log = (proj / "all.log").read_text()
    assert rc == 0 and "warning[W0401]" in log and "effects compiled" in err, err
    assert "effects compiled" not in log and log.strip() in err


@pytest.mark.parametrize("line, code", [
    (["/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "--Fe", "e.fx", "e.fx"], "E0507"),
    (["/T", "ps_3_0", "/E", "PS", "/Fo", "ps.glsl", "/Feps.glsl", "e.fx"], "E0509"),
    (["/T", "ps_3_0", "/E", "PS", "/Fh", "ps.h", "-MD", "/Fe", "ps.d", "e.fx"], "E0509"),
    (["compile", "e.fx", "--all", "-o", "out", "--Fe", "out/manifest.json"], "E0509"),
    (["/T", "ps_3_0", "/E", "nope", "/Fo", "ps.glsl", "/Fc", "l.txt", "/Fe", "l.txt", "e.fx"],
     "E0509"),
    # a file of a batch's effect's folder (its manifest) was replaced, exit 0
    (["compile", "e.fx", "pragma.fx", "--all", "-o", "out", "--Fe", "out/e/manifest.json"],
     "E0509"),
    # a folder: the compile ran, then "cannot write '.': Device or resource busy"
    (["compile", "e.fx", "--all", "-o", "out", "--Fe", "."], "E0507"),
    (["compile", "e.fx", "--all", "-o", "out", "--Fe", "sub/"], "E0507"),
    # an effect found in a folder named
    (["compile", ".", "-o", "out", "--Fe", "e.fx"], "E0507"),
])
def test_fe_never_takes_the_place_of_an_input_or_another_output(proj: Path, line, code) -> None:
    """--Fe naming the effect would have replaced it with its errors; naming another output,
    the output with them. Refused first (the error on stderr only), nothing written."""
    rc, _, err = run(*line)
    assert rc == 1 and code in err, err
    assert (proj / "e.fx").read_text() == FX
    assert not (proj / "out").exists() and not (proj / "ps.glsl").exists()
    assert not (proj / "ps.h").exists() and not (proj / "l.txt").exists()


INCLUDING = '#include "common.fxh"\n' + WARNS
TEXTURED = """texture T1 < string ResourceName = "tex.ppm"; >;
sampler S = sampler_state { Texture = <T1>; };
float4 PS(float2 uv : TEXCOORD0) : COLOR { float3 c = tex2D(S, uv); return float4(c, 1); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
"""


@pytest.mark.parametrize("line, kept", [
    (["compile", "main.fx", "--all", "-o", "o", "--Fe", "common.fxh"], "common.fxh"),
    (["/T", "ps_3_0", "/E", "PS", "/Fo", "ps.o", "/Fe", "common.fxh", "main.fx"], "common.fxh"),
    (["compile", "tex.fx", "--all", "-o", "o", "--Fe", "tex.ppm"], "tex.ppm"),
    (["compile", "main.fx", "--preprocess", "main.i", "--Fe", "common.fxh"], "common.fxh"),
])
def test_fe_never_overwrites_an_include_or_a_texture_the_effect_names(proj: Path, line,
                                                                        kept) -> None:
    """An include or a ResourceName texture is known once the effect is read: --Fe naming one
    had the warnings written over it (exit 0). It is refused when the command ends (E0507,
    exit 1), FILE not written, from a compile as from the cache."""
    (proj / "common.fxh").write_text("float4 K;\n")
    (proj / "main.fx").write_text(INCLUDING)
    (proj / "tex.ppm").write_text("P3\n1 1\n255\n0 0 0\n")
    (proj / "tex.fx").write_text(TEXTURED)
    before = (proj / kept).read_bytes()
    for _ in ("compiled", "cached"):
        rc, _, err = run(*line)
        assert rc == 1 and f"error[E0507]: cannot write --Fe '{kept}'" in err, err
        assert (proj / kept).read_bytes() == before


def test_fe_is_written_only_once_its_checks_passed(proj: Path) -> None:
    """An error raised before --Fe's checks (an empty -o) was written into FILE, which was
    the input: its text replaced by the error. FILE is kept only from its checks on."""
    (proj / "victim.fx").write_text(WARNS)
    rc, _, err = run("compile", "victim.fx", "-o", "", "--Fe", "victim.fx")
    assert rc == 1 and "E0507" in err and (proj / "victim.fx").read_text() == WARNS, err
    rc, _, err = run("compile", "victim.fx", "-o", "", "--Fe", "v.log")    # FILE is clear
    assert rc == 1 and (proj / "v.log").read_text() == err and "-o '' names no file" in err


def test_a_usage_error_leaves_fe_as_it_was(proj: Path) -> None:
    """A command line that cannot be read (exit 2) runs nothing and writes no FILE, an
    earlier run's errors in it included: what that line would read is unknown, so FILE
    cannot be checked against it (said.py), and truncating it could empty an input."""
    (proj / "ps.log").write_text("an earlier run's errors\n")
    rc, _, err = run("compile", "e.fx", "--all", "-o", "out", "--Fe", "ps.log", "--no-such")
    assert rc == 2 and (proj / "ps.log").read_text() == "an earlier run's errors\n", err
