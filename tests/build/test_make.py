"""The README's Make pattern rule, with real GNU Make: builds, rebuilds exactly the effects
whose include changed, then has nothing to do (the manifest is the folder's stamp)."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time

import pytest

RULES = """FX      := $(wildcard fx/*.fx)
SHADERS := $(FX:fx/%.fx=build/shaders/%/manifest.json)
all: $(SHADERS)
build/shaders/%/manifest.json: fx/%.fx
\t$(FXC) compile $< --all -T spirv -I fx/include -o $(@D) -MD -MF $(@D).d -q
-include $(SHADERS:/manifest.json=.d)
"""
FX = """#include "{inc}"
float4 PS() : COLOR {{ return Tint; }}
technique T {{ pass P {{ PixelShader = compile ps_2_0 PS(); }} }}
"""


def make(proj) -> set[str]:
    exe = shutil.which("make")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("make is missing")
        pytest.skip("make not installed")
    fxc = os.path.join(os.path.dirname(sys.executable), "fxc")
    r = subprocess.run([exe, f"FXC={fxc}"], cwd=proj, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return set(re.findall(r"compile fx/(\w+)\.fx", r.stdout))


def test_the_rules_are_the_readmes(tmp_path):
    """RULES is the README's Make block as written, with fxc as $(FXC) (this venv's)."""
    from pathlib import Path
    text = (Path(__file__).parents[2] / "README.md").read_text()
    block = re.search(r"```make\n(.*?)```", text, re.S).group(1)
    assert block.replace("\tfxc compile", "\t$(FXC) compile") == RULES


def test_readme_pattern_rule(tmp_path):
    (tmp_path / "fx" / "include").mkdir(parents=True)
    (tmp_path / "fx" / "include" / "one.fxh").write_text("float4 Tint;\n")
    (tmp_path / "fx" / "include" / "two.fxh").write_text("float4 Tint;\n")
    (tmp_path / "fx" / "a.fx").write_text(FX.format(inc="one.fxh"))
    (tmp_path / "fx" / "b.fx").write_text(FX.format(inc="two.fxh"))
    (tmp_path / "Makefile").write_text(RULES)
    assert make(tmp_path) == {"a", "b"}
    assert make(tmp_path) == set()
    # an edit to one.fxh after the build, without waiting: age everything else instead
    now = time.time()
    for p in tmp_path.rglob("*"):
        if p.is_file():
            os.utime(p, (now - 2000, now - 2000))
    for name in ("a", "b"):
        os.utime(tmp_path / "build" / "shaders" / name / "manifest.json", (now - 1000, now - 1000))
    os.utime(tmp_path / "fx" / "include" / "one.fxh", (now - 500, now - 500))
    assert make(tmp_path) == {"a"}
    assert make(tmp_path) == set()
    assert (tmp_path / "build" / "shaders" / "b" / "T.P.frag.spv").exists()
    # a deleted shader file is made again, by its effect's rule only
    (tmp_path / "build" / "shaders" / "b" / "T.P.frag.spv").unlink()
    assert make(tmp_path) == {"b"}
    assert (tmp_path / "build" / "shaders" / "b" / "T.P.frag.spv").exists()
    assert make(tmp_path) == set()
