"""Spellings a user brings from fxc's other commands and from fxc.exe, tried on a fresh clone.

Each test pins what the session-8 new-user walk found: an option one command takes and its
neighbour refused (``fxc render -t``), and fxc.exe options a build line carries
(``/WX``, ``/Gec``) that were usage errors. Every test here fails on the code before it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from runcli import fxc as run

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
