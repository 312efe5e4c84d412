"""``fxc compile``: files per pass and stage plus manifest.json, written atomically; -E mode."""
from __future__ import annotations

import json
import os

from fxc.cli import main

FX = """float4x4 WVP; float4 Tint;
float4 VS(float4 p : POSITION) : POSITION { return mul(p, WVP); }
float4 PS() : COLOR { return Tint; }
float4 PS2() : COLOR { return 1; }
technique A { pass P0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); }
              pass P1 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS2(); } }
technique B { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS2(); } }
"""


def test_compile_all_writes_files_and_manifest(tmp_path):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    out = tmp_path / "out"
    assert main(["compile", str(src), "--all", "-o", str(out)]) == 0
    names = sorted(os.listdir(out))
    assert names == ["A.P0.frag.glsl", "A.P0.vert.glsl", "A.P1.frag.glsl", "A.P1.vert.glsl",
                     "B.P.frag.glsl", "B.P.vert.glsl", "manifest.json"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert [(m["technique"], m["pass_name"]) for m in manifest] == [("A", "P0"), ("A", "P1"), ("B", "P")]
    assert [u["parameter"] for u in manifest[1]["uniforms"]] == ["WVP"]        # DCE per pass
    assert (out / "A.P0.frag.glsl").read_text() == manifest[0]["fragment"]["code"]


def test_compile_one_technique_to_stdout(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-t", "B"]) == 0
    out = capsys.readouterr().out
    assert "// ---- B.P.vert.glsl" in out and "#version 330 core" in out and "A.P0" not in out


def test_compile_entry_with_profile(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-E", "PS", "-T", "ps_3_0"]) == 0
    out = capsys.readouterr().out
    assert "vec4 PS()" in out and "fxc: default vertex shader" in out


def test_unknown_technique_is_a_diagnostic(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-t", "Nope"]) == 1
    assert "error[E0502]: no technique 'Nope' (have: A, B)" in capsys.readouterr().err
