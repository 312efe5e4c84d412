"""Golden GLSL: tests/fx/core_*.fx compiled for every pass to glsl330 / glsl450 / essl300 must
equal tests/golden/<target>/<fx>.<tech>.<pass>.<vert|frag>.glsl (regenerate with
FXC_UPDATE_GOLDEN=1 and review the diff); every golden file is validated by glslangValidator."""
from __future__ import annotations

import os
import pathlib
import subprocess

import pytest

from fxc import api

HERE = pathlib.Path(__file__).parents[2]
INPUTS = sorted((HERE / "fx").glob("core_*.fx"))
TARGETS = {"glsl330": [], "glsl450": ["-V", "-o", "/dev/null"], "essl300": []}


def _programs(fx: pathlib.Path, target: str):
    effect = api.load(str(fx))
    for t in effect.techniques:
        for p in t.passes:
            yield effect.compile(t.name, p.name, target)


@pytest.mark.parametrize("target", list(TARGETS))
@pytest.mark.parametrize("fx", INPUTS, ids=[p.stem for p in INPUTS])
def test_golden(fx, target):
    folder = HERE / "golden" / target
    for prog in _programs(fx, target):
        for st, ext in ((prog.vertex, "vert"), (prog.fragment, "frag")):
            path = folder / f"{fx.stem}.{prog.technique}.{prog.pass_name}.{ext}.glsl"
            if os.environ.get("FXC_UPDATE_GOLDEN"):
                folder.mkdir(parents=True, exist_ok=True)
                path.write_text(st.code)
            assert path.read_text() == st.code, f"{path} differs (FXC_UPDATE_GOLDEN=1 to accept)"
            r = subprocess.run(["glslangValidator", *TARGETS[target], "-S", ext, str(path)],
                               capture_output=True, text=True)
            assert r.returncode == 0, r.stdout
