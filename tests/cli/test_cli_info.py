"""``fxc check`` / ``fxc info``: exit codes, messages and the JSON model."""
import json
from pathlib import Path

import pytest

from fxc.cli import main
from fxc.cli.quick import DIAGNOSTICS_FORMATS
from fxc.diagnostics import Diagnostics

FX = Path(__file__).parents[1] / "fx" / "effect"


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_check_ok_counts_techniques_passes_warnings(capsys):
    rc, out, err = run(capsys, "check", str(FX / "blur.fx"))
    assert rc == 0
    assert out.strip() == f"{FX / 'blur.fx'}: ok (1 technique, 3 passes, 3 warnings)"
    assert "warning[W0640]" in err and "blur.fx:51:6" in err


def test_check_werror_fails_on_warnings(capsys):
    rc, out, err = run(capsys, "check", "-W", str(FX / "blur.fx"))
    assert rc == 1 and out == ""
    assert "treated as errors" in err
    rc, out, _ = run(capsys, "check", "-W", str(FX / "phong.fx"))
    assert rc == 0 and "ok (1 technique, 1 pass, 0 warnings)" in out


def test_check_error_exit_1_with_caret_and_msvc(capsys, tmp_path):
    bad = tmp_path / "bad.fx"
    bad.write_text("float4 PS() : COLOR { return 1; }\n"
                   "technique T { pass P { CullMode = Sideways; PixelShader = compile ps_2_0 PS(); } }\n")
    rc, out, err = run(capsys, "check", str(bad))
    assert rc == 1 and out == ""
    assert f"{bad}:2:35: error[E0302]: 'Sideways' is not a valid value for 'CullMode'" in err
    assert "^^^^^^^^" in err
    rc, _, err = run(capsys, "check", "--diagnostics-format", "msvc", str(bad))
    assert rc == 1 and f"{bad}(2,35): error X0302:" in err


def test_check_json_diagnostics(capsys):
    rc, _, err = run(capsys, "check", "--diagnostics-format", "json", str(FX / "blur.fx"))
    assert rc == 0
    items = json.loads(err)
    assert [i["code"] for i in items] == ["W0640", "W0641", "W0641"]
    assert items[0]["location"] == {"file": str(FX / "blur.fx"), "line": 51, "column": 6}


def test_check_defines_reach_the_preprocessor(capsys, tmp_path):
    f = tmp_path / "d.fx"
    f.write_text("#ifdef BROKEN\ntechnique T { pass P { ZEnable = Maybe; } }\n#endif\n")
    assert run(capsys, "check", str(f))[0] == 0
    assert run(capsys, "check", "-D", "BROKEN", str(f))[0] == 1


def test_info_json_is_the_effect(capsys):
    rc, out, _ = run(capsys, "info", "--json", str(FX / "dx10.fx"))
    assert rc == 0
    j = json.loads(out)
    assert [t["name"] for t in j["techniques"]] == ["Main10", "Plain", "technique2"]
    assert j["techniques"][1]["group"] == "Extra"
    tint = next(p for p in j["parameters"] if p["name"] == "Tint")
    assert tint["initial"] == [1.0, 0.5, 0.25, 1.0]
    assert tint["used_by"] == ["Main10/p0", "Plain/P0", "technique2/p0"]
    assert j["samplers"][0]["states"]["Filter"] == "MIN_MAG_MIP_LINEAR"
    assert "_compile" not in j


def test_info_tables(capsys):
    rc, out, _ = run(capsys, "info", str(FX / "blur.fx"))
    assert rc == 0
    for text in ("Parameters", "Textures", "Samplers", "Techniques", "ViewportSize",
                 "VIEWPORTPIXELSIZE", "A16B16G16R16F", "Blur_Horz", "ps_2_0 HorzPS()",
                 "SrcBlend=SRCALPHA", "Pass=Blur_Vert;", "Technique=Main?Main10;"):
        assert text in out, text


def test_info_missing_file(capsys):
    rc, out, err = run(capsys, "info", "/nonexistent/x.fx")
    assert rc == 1 and "E0001" in err


_TEXTURED = """texture DiffuseTex <
    string UIName = "Diffuse";
    string ResourceName = "Textures\\\\Bricks.PNG";
>;
sampler2D Samp = sampler_state { Texture = <DiffuseTex>; };
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(Samp, uv); }
technique Main { pass P0 { PixelShader = compile ps_3_0 PS(); } }
"""


def test_check_warns_at_the_resource_name_of_a_missing_texture(capsys, tmp_path):
    fx = tmp_path / "tex.fx"
    fx.write_text(_TEXTURED)
    rc, out, err = run(capsys, "check", str(fx))
    assert rc == 0 and out.strip() == f"{fx}: ok (1 technique, 1 pass, 1 warning)"
    # located at the annotation's value (line 3, column 27), with a caret under it
    assert f"{fx}:3:27: warning[W0314]: texture 'DiffuseTex': image file" in err
    assert err.splitlines()[2] == "   |                           ^"
    rc, _, _ = run(capsys, "check", "-W", str(fx))
    assert rc == 1


def test_check_finds_a_resource_name_as_the_runtime_does(capsys, tmp_path):
    # Windows separators and letter case are tolerated, and -I folders are searched
    fx = tmp_path / "tex.fx"
    fx.write_text(_TEXTURED)
    lib = tmp_path / "lib" / "textures"
    lib.mkdir(parents=True)
    (lib / "bricks.png").write_bytes(b"")
    rc, out, err = run(capsys, "check", "-I", str(tmp_path / "lib"), str(fx))
    assert rc == 0 and "W0314" not in err and "0 warnings" in out
    (tmp_path / "textures").mkdir()
    (tmp_path / "textures" / "bricks.png").write_bytes(b"")
    rc, out, err = run(capsys, "check", str(fx))
    assert rc == 0 and err == "" and "0 warnings" in out


def test_check_warns_for_a_resource_name_outside_the_allowed_folders(capsys, tmp_path):
    outside = tmp_path / "elsewhere.png"
    outside.write_bytes(b"")
    fx = tmp_path / "fx" / "tex.fx"
    fx.parent.mkdir()
    fx.write_text(_TEXTURED.replace("Textures\\\\Bricks.PNG", str(outside)))
    rc, _, err = run(capsys, "check", str(fx))
    assert rc == 0 and "W0314" in err and "--allow-path" in err
    rc, _, err = run(capsys, "check", "--allow-path", str(tmp_path), str(fx))
    assert rc == 0 and "W0314" not in err


def test_counts_are_spelt_singular_for_one(capsys, tmp_path):
    """'1 techniques, 1 passes', '1 issue(s)': every count the commands print goes through
    fxc.cli.options.counted."""
    from fxc.cli.options import counted
    assert [counted(n, w) for n, w in ((1, "pass"), (2, "pass"), (0, "technique"),
                                       (1, "precision loss"), (3, "precision loss"))] == \
        ["1 pass", "2 passes", "0 techniques", "1 precision loss", "3 precision losses"]
    fx = tmp_path / "n.fx"
    fx.write_text("float4 PS(float2 uv : TEXCOORD0) : COLOR {\n"
                  "    return float4(normalize(uv + float2(0, 1)), 0, 1);\n}\n"
                  "technique A { pass P0 { PixelShader = compile ps_3_0 PS(); } }\n"
                  "technique B { pass P0 { PixelShader = compile ps_3_0 PS(); }\n"
                  "              pass P1 { PixelShader = compile ps_3_0 PS(); } }\n")
    rc, out, _ = run(capsys, "check", str(fx))
    assert out.strip() == f"{fx}: ok (2 techniques, 3 passes, 0 warnings)"
    rc, out, _ = run(capsys, "stability", str(fx))
    lines = [x.strip() for x in out.splitlines()]
    assert "1 issue" in lines and "1 precision loss" in lines and "(s)" not in out


def test_check_warns_for_an_effect_without_a_technique(capsys, tmp_path):
    """`fxc check empty.fx` said 'ok' where compile (E0502) and render (E0612) refuse it."""
    for text in ("", "float4 PS() : COLOR { return 1; }\n"):
        fx = tmp_path / "e.fx"
        fx.write_text(text)
        rc, out, err = run(capsys, "check", str(fx))
        assert rc == 0 and out.strip() == f"{fx}: ok (0 techniques, 0 passes, 1 warning)"
        assert err.startswith(f"{fx}:1:1: warning[W0315]: '{fx}' has no technique")
        assert run(capsys, "check", "-W", str(fx))[0] == 1


def test_check_takes_a_folder_as_compile_does(capsys, tmp_path):
    """`fxc check shaders/` said "cannot read: Is a directory" where `fxc compile shaders/`
    compiles every .fx below it."""
    good = "float4 PS() : COLOR { return 1; }\ntechnique T { pass P { PixelShader = compile ps_3_0 PS(); } }\n"
    (tmp_path / "fx" / "sub").mkdir(parents=True)
    (tmp_path / "fx" / "a.fx").write_text(good)
    (tmp_path / "fx" / "sub" / "b.fx").write_text(good.replace("return 1;", "return x;"))
    (tmp_path / "fx" / "notes.txt").write_text("not an effect")
    rc, out, err = run(capsys, "check", str(tmp_path / "fx"))
    assert rc == 1
    assert out.strip() == f"{tmp_path / 'fx' / 'a.fx'}: ok (1 technique, 1 pass, 0 warnings)"
    assert f"{tmp_path / 'fx' / 'sub' / 'b.fx'}:1:30: error[E0401]" in err
    (tmp_path / "empty").mkdir()
    rc, out, err = run(capsys, "check", str(tmp_path / "empty"))
    assert rc == 1 and f"error[E0001]: no .fx effect in {tmp_path / 'empty'}" in err


@pytest.mark.parametrize("fmt", DIAGNOSTICS_FORMATS)
def test_check_of_a_folder_without_effects_says_so_in_the_chosen_format(capsys, tmp_path, fmt):
    """E0001 for an empty folder went through print() by hand: --diagnostics-format json and
    msvc got the caret line. It is now rendered as compile renders it, in every format."""
    (tmp_path / "empty").mkdir()
    d = Diagnostics()
    d.error("E0001", f"no .fx effect in {tmp_path / 'empty'}")
    want = d.render(fmt) + "\n"
    rc, out, err = run(capsys, "check", str(tmp_path / "empty"), "--diagnostics-format", fmt)
    assert (rc, out, err) == (1, "", want)
    rc, _, compile_err = run(capsys, "compile", str(tmp_path / "empty"),
                             "--diagnostics-format", fmt)
    assert (rc, compile_err) == (1, want)
    if fmt == "json":
        [item] = json.loads(err)
        assert (item["severity"], item["code"], item["location"]) == ("error", "E0001", None)
    elif fmt == "msvc":
        assert err == f"fxc: error X0001: no .fx effect in {tmp_path / 'empty'}\n"
    else:
        assert err == f"fxc: error[E0001]: no .fx effect in {tmp_path / 'empty'}\n"
