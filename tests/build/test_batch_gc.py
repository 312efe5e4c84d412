"""A batch compile runs few cycle collections (fxc/build/batch.py ``YOUNG_THRESHOLD``): the
compiler's objects live until each compile ends, so CPython's default young generation
(700) traversed them ~100 times in a batch of the samples. Counted with ``gc.callbacks``
in a fresh process; and the caller's threshold is put back afterwards."""
from __future__ import annotations

import gc
import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

_PROBE = """
import gc, json, sys
n = [0]
gc.callbacks.append(lambda phase, info: phase == "stop" and n.__setitem__(0, n[0] + 1))
from fxc.cli import main
before = gc.get_threshold()
rc = main(sys.argv[1:])
print(json.dumps({"rc": rc, "collections": n[0], "kept": gc.get_threshold() == before}))
"""


@pytest.mark.tools("glslangValidator")
def test_a_batch_of_the_samples_runs_few_collections(tmp_path):
    env = dict(os.environ, FXC_CACHE_DIR=str(tmp_path / "cache"))
    args = ["compile", str(ROOT / "samples"), "--all", "-T", "glsl330", "-o",
            str(tmp_path / "o"), "-q", "--no-cache"]
    subprocess.run([sys.executable, "-c", _PROBE, *args], env=env, capture_output=True,
                   timeout=300)                      # builds the parser table (lark)
    r = subprocess.run([sys.executable, "-c", _PROBE, *args], env=env, capture_output=True,
                       text=True, timeout=300)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rc"] == 0, r.stderr
    assert out["kept"]                               # the threshold is put back
    # ~100 with CPython's default threshold; the start-up before the batch runs a few
    assert out["collections"] <= 30, out


def test_the_callers_threshold_is_put_back_after_a_batch(tmp_path):
    from fxc.build import batch
    from fxc.build.job import JobOptions
    before = gc.get_threshold()
    seen = []
    fx = tmp_path / "e.fx"
    fx.write_text("float4 PS() : COLOR { return 1; }\ntechnique T { pass P { "
                  "PixelShader = compile ps_2_0 PS(); } }\n")
    batch.run([str(fx)], JobOptions(cache=False),
              on_result=lambda i, r: seen.append(gc.get_threshold()[0]))
    assert seen == [max(batch.YOUNG_THRESHOLD, before[0])]
    assert gc.get_threshold() == before
