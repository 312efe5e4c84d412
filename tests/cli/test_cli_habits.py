"""Spellings a user brings from fxc's other commands and from fxc.exe, tried on a fresh clone.

Each test pins what the session-8 new-user walk found: an option one command takes and its
neighbour refused (``fxc render -t``), and fxc.exe options a build line carries
(``/WX``, ``/Gec``) that were usage errors, and a render that ran another technique than the
first without a word of why. Every test here fails on the code before it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from runcli import break_compiles, fxc as run

# Two techniques drawing two constant colours: which one ran is read off the image.
TWO_FX = """float4 QuadVS(float4 p : POSITION) : POSITION { return p; }
float4 Red() : COLOR { return float4(1, 0, 0, 1); }
float4 Blue() : COLOR { return float4(0, 0, 1, 1); }
technique A { pass P { VertexShader = compile vs_2_0 QuadVS(); PixelShader = compile ps_2_0 Red(); } }
technique B { pass P { VertexShader = compile vs_2_0 QuadVS(); PixelShader = compile ps_2_0 Blue(); } }
"""


@pytest.fixture
def proj(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "two.fx").write_text(TWO_FX)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _read_png(path: Path) -> np.ndarray:
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGBA"))


@pytest.mark.parametrize("flag", ["-t", "--technique"])
def test_render_takes_dash_t_as_the_other_commands_do(proj: Path, flag: str) -> None:
    # `fxc compile/stability/accuracy/tradeoff -t B` all work; `fxc render -t B` was
    # "unrecognized arguments: -t B" (exit 2)
    rc, out, err = run("render", "two.fx", flag, "B", "--mesh", "quad", "--size", "8x8",
                       "-o", "b.png")
    assert rc == 0, err
    assert "technique B" in out
    img = _read_png(proj / "b.png")
    # the whole image is B's colour, exactly (8-bit, constant output)
    assert (img == np.array([0, 0, 255, 255], np.uint8)).all()


# One W0401 (implicit truncation) in the pixel shader; otherwise a plain effect.
WARN_FX = """float4 QuadVS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { float3 c = float4(0.25, 0.5, 0.75, 1); return float4(c, 1); }
technique T { pass P { VertexShader = compile vs_2_0 QuadVS(); PixelShader = compile ps_2_0 PS(); } }
"""


@pytest.fixture
def warn(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "warn.fx").write_text(WARN_FX)
    (tmp_path / "two.fx").write_text(TWO_FX)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path


@pytest.mark.parametrize("spelling", [["-W"], ["/WX"], ["-WX"]])
def test_warnings_as_errors_fail_the_input_and_write_nothing(warn: Path,
                                                            spelling: list[str]) -> None:
    # fxc.exe's /WX was "unrecognized fxc.exe option" (exit 2), and compile had no -W at all
    # (only check did): a build that wants warnings to fail had no way to say so
    rc, out, err = run("/T", "ps_2_0", "/E", "PS", *spelling, "/Fo", "ps.glsl", "warn.fx")
    assert rc == 1, err
    assert "warning[W0401]" in err and "warn.fx: 1 warning treated as errors (-W)" in err
    assert not (warn / "ps.glsl").exists()
    # a whole effect into a folder, with a depfile: neither is written
    rc, out, err = run("compile", "warn.fx", *spelling, "-o", "build", "-MD")
    assert rc == 1 and "treated as errors" in err
    assert not (warn / "build" / "manifest.json").exists()
    assert not (warn / "build" / "manifest.d").exists()
    # without it the same lines succeed (the warning is printed, the output written)
    rc, out, err = run("/T", "ps_2_0", "/E", "PS", "/Fo", "ps.glsl", "warn.fx")
    assert rc == 0 and "warning[W0401]" in err and (warn / "ps.glsl").is_file()


def test_warnings_as_errors_hold_on_a_cache_hit_and_in_a_batch(warn: Path) -> None:
    # the compile without -W fills the cache; the -W line then answers from it and must
    # still fail, from the warning count the hit replays
    assert run("compile", "warn.fx", "-o", "first", "-q")[0] == 0
    rc, out, err = run("compile", "warn.fx", "-W", "-o", "second", "-q")
    assert rc == 1 and "1 warning treated as errors (-W)" in err
    assert not (warn / "second" / "manifest.json").exists()
    # a batch: the warning-free effect is written, the other fails the run and is named
    rc, out, err = run("compile", "warn.fx", "two.fx", "-W", "-o", "batch")
    assert rc == 1
    assert (warn / "batch" / "two" / "manifest.json").is_file()
    assert not (warn / "batch" / "warn").exists()
    assert "1 failed: warn.fx" in err


def test_json_diagnostics_are_one_document_with_w_and_in_a_batch(warn: Path) -> None:
    """--diagnostics-format json: stderr parses as ONE array, the -W failure (E0510) in it as
    an error of the command's; it was an array per input, then plain lines (the -W line, the
    summary table) after them."""
    import json
    rc, out, err = run("compile", "warn.fx", "two.fx", "-W", "-o", "batch",
                       "--diagnostics-format", "json")
    assert rc == 1
    items = json.loads(err)                         # the whole of stderr
    assert [d["code"] for d in items] == ["W0401", "E0510"]
    assert items[1] == {"severity": "error", "code": "E0510", "location": None, "notes": [],
                        "message": "warn.fx: 1 warning treated as errors (-W)"}
    assert items[0]["location"]["file"].endswith("warn.fx")
    assert (warn / "batch" / "two" / "manifest.json").is_file()
    assert not (warn / "batch" / "warn").exists()
    # one input, and fxc check, the same
    rc, out, err = run("compile", "warn.fx", "-W", "-o", "one", "--diagnostics-format", "json")
    assert rc == 1 and [d["code"] for d in json.loads(err)] == ["W0401", "E0510"]
    rc, out, err = run("check", "warn.fx", "-W", "--diagnostics-format", "json")
    assert rc == 1 and [d["code"] for d in json.loads(err)] == ["W0401", "E0510"]
    # without -W: the warnings only, still one document, the outputs written
    rc, out, err = run("compile", "warn.fx", "two.fx", "-o", "ok", "--diagnostics-format",
                       "json")
    assert rc == 0 and [d["code"] for d in json.loads(err)] == ["W0401"]


def test_json_diagnostics_hold_an_input_whose_compile_broke(warn: Path, monkeypatch) -> None:
    """One input's internal error (E0000, which fxc.build.batch writes as a plain line) is an
    entry of the one JSON array, and the batch goes on; it ended it with a JSONDecodeError."""
    import json
    break_compiles(monkeypatch, "warn.fx", "planted")
    rc, out, err = run("compile", "warn.fx", "two.fx", "-o", "b", "--no-cache",
                       "--diagnostics-format", "json")
    assert rc == 1
    (item,) = json.loads(err)
    assert item["code"] == "E0000" and "RuntimeError: planted" in item["message"]
    assert (warn / "b" / "two" / "manifest.json").is_file()


def test_gec_is_accepted_with_a_note(warn: Path) -> None:
    # /Gec asks for the D3D9 syntax, which fxc always accepts; it was a usage error (exit 2)
    rc, out, err = run("/T", "ps_2_0", "/E", "Red", "/Gec", "/Fo", "red.glsl", "two.fx")
    assert rc == 0, err
    assert "fxc: note: /Gec" in err
    assert "// fxc: Red (ps_2_0), fragment stage" in (warn / "red.glsl").read_text()


# The first technique is asm (not runnable), the second HLSL: a render runs the second.
ASM_FIRST_FX = """float4 QuadVS(float4 p : POSITION) : POSITION { return p; }
float4 Blue() : COLOR { return float4(0, 0, 1, 1); }
technique Old { pass P0 { PixelShader = asm { ps_1_1
    mov r0, v0
}; } }
technique New { pass P { VertexShader = compile vs_2_0 QuadVS(); PixelShader = compile ps_2_0 Blue(); } }
"""


def test_a_technique_passed_over_is_named_and_a_good_render_prints_no_error(proj: Path) -> None:
    # `fxc render` ran 'New' without saying why 'Old' was passed over (the Script's own
    # fallback said so, the first-runnable choice did not), and printed Old's compile
    # errors as error[E0501] lines beside "wrote ...", exit 0
    (proj / "asm.fx").write_text(ASM_FIRST_FX)
    rc, out, err = run("render", "asm.fx", "--mesh", "quad", "--size", "4x4", "-o", "a.png")
    assert rc == 0, err
    assert "technique New" in out
    assert "error[" not in err
    assert ("asm.fx:3:1: warning[W0605]: technique 'Old' skipped: pass 'P0' does not compile "
            "(asm.fx:3:41: E0501 asm shaders are not compiled by fxc (write the stage in HLSL)) (running 'New', the first "
            "that can run)") in err
    assert (_read_png(proj / "a.png") == np.array([0, 0, 255, 255], np.uint8)).all()


def test_render_technique_prints_only_that_techniques_warnings(proj: Path) -> None:
    # `fxc render --technique New` printed Old's W0580 (a technique it did not render);
    # an effect-wide warning (here an unknown #pragma) is still printed.
    (proj / "asm.fx").write_text(ASM_FIRST_FX + "#pragma no_such_pragma\n")
    rc, out, err = run("render", "asm.fx", "--mesh", "quad", "--size", "4x4", "-o", "a.png")
    assert rc == 0, err
    # no --technique: Old was considered, and W0605 says why (its pass's E0501, which replaces
    # the load's W0580 at that place: the fact once)
    assert "warning[W0605]: technique 'Old' skipped" in err and "W0580" not in err
    rc, out, err = run("render", "asm.fx", "--technique", "New", "--mesh", "quad",
                       "--size", "4x4", "-o", "a.png")
    assert rc == 0, err
    assert "technique New" in out
    assert "W0580" not in err and "asm.fx:3:" not in err
    assert "asm.fx:7:9: warning[W0102]" in err          # effect-wide: kept
    assert (_read_png(proj / "a.png") == np.array([0, 0, 255, 255], np.uint8)).all()
    # a function only the technique not rendered calls: its warning is that technique's
    # (fxc compile -t's rule, fxc/effect/scope.py), one New calls too is New's
    (proj / "two.fx").write_text(
        "float Gray(float4 c) { float g = c; return g; }\n"
        "float Half(float4 c) { float h = c; return h * 0.5; }\n"
        + ASM_FIRST_FX.replace("technique Old { pass P0 { PixelShader = asm { ps_1_1\n"
                               "    mov r0, v0\n}; } }",
                               "technique Old { pass P0 { PixelShader = compile ps_2_0 "
                               "OldPS(); } }")
        .replace("float4 Blue() : COLOR { return float4(0, 0, 1, 1); }",
                 "float4 Blue() : COLOR { return float4(0, 0, Half(2), 1); }\n"
                 "float4 OldPS() : COLOR { return Gray(1) + Half(1); }"))
    rc, out, err = run("render", "two.fx", "--technique", "New", "--mesh", "quad",
                       "--size", "4x4", "-o", "b.png")
    assert rc == 0, err
    assert "two.fx:1:" not in err and "two.fx:2:34: warning[W0401]" in err, err


def test_an_effect_name_first_says_whether_the_file_is_there(proj: Path) -> None:
    # `fxc nothere.fx` said "'nothere.fx' is a file, not a command" of a file that is not there
    rc, out, err = run("nothere.fx")
    assert rc == 2
    assert "'nothere.fx' is not a command (and there is no such file): 'fxc check" in err
    rc, out, err = run("two.fx")
    assert rc == 2 and "'two.fx' is a file, not a command: 'fxc check two.fx' checks it" in err


UNUSED_TEX_FX = """texture Used < string ResourceName = "used.png"; >;
texture Unused < string ResourceName = "default_color.dds"; >;
sampler2D S = sampler_state { Texture = <Used>; };
sampler2D U = sampler_state { Texture = <Unused>; };
float4 QuadVS(float4 p : POSITION) : POSITION { return p; }
float4 PS() : COLOR { return tex2D(S, float2(0.5, 0.5)); }
technique T { pass P { VertexShader = compile vs_2_0 QuadVS(); PixelShader = compile ps_2_0 PS(); } }
"""


def test_check_looks_for_the_files_of_sampled_textures_only(proj: Path) -> None:
    # W0314 said "fxc render needs --texture Unused=FILE" of a texture no pass samples: render
    # never loads it (and check -W failed on it). NVIDIA's library effects declare such
    # textures (a default_color.dds for a technique that does not sample it)
    (proj / "tex.fx").write_text(UNUSED_TEX_FX)
    rc, out, err = run("check", "tex.fx")
    assert rc == 0
    assert "texture 'Used': image file 'used.png' not found" in err and "Unused" not in err
    assert "tex.fx: ok (1 technique, 1 pass, 1 warning)" in out
    from PIL import Image
    Image.new("RGBA", (1, 1), (0, 0, 255, 255)).save(proj / "used.png")
    rc, out, err = run("check", "-W", "tex.fx")
    assert rc == 0 and err == "" and "0 warnings" in out
    # and render indeed needs no file for it
    rc, out, err = run("render", "tex.fx", "--mesh", "quad", "--size", "2x2", "-o", "t.png")
    assert rc == 0, err
    assert (_read_png(proj / "t.png") == np.array([0, 0, 255, 255], np.uint8)).all()
