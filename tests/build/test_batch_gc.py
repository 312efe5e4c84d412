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


# A compile the process ends after (fxc/cli/ending.py run_main: the fxc command, a server's
# child) leaves the batch's reference cycles to the exit: no collection runs after the batch;
# the same compile called as a function (a test, a host) collects as before.
_ENDING_PROBE = """
import gc, json, sys
from fxc.build import batch
from fxc.cli import ending, main
n = [0]
gc.callbacks.append(lambda phase, info: phase == "stop" and n.__setitem__(0, n[0] + 1))
real, at_end = batch._run, []
def spy(*a, **k):
    r = real(*a, **k)
    at_end.append(n[0])
    return r
batch._run = spy
args = sys.argv[2:]
rc = ending.run_main(lambda: main(args)) if sys.argv[1] == "ends" else main(args)
junk = [[i] for i in range(5000)]           # what would trigger a young collection
for i in range(200):
    a = []; b = [a]; a.append(b)            # cycles
print(json.dumps({"rc": rc, "after": n[0] - at_end[0], "enabled": gc.isenabled()}))
"""


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("how", ["ends", "called"])
def test_a_process_that_ends_leaves_the_batchs_cycles_to_the_exit(tmp_path, how):
    env = dict(os.environ, FXC_CACHE_DIR=str(tmp_path / "cache"))
    args = ["compile", str(ROOT / "samples" / "bloom.fx"), str(ROOT / "samples" / "blur.fx"),
            "--all", "-T", "glsl330", "-o", str(tmp_path / "o"), "-q", "--no-cache"]
    r = subprocess.run([sys.executable, "-c", _ENDING_PROBE, how, *args], env=env,
                       capture_output=True, text=True, timeout=300)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rc"] == 0, r.stderr
    if how == "ends":
        assert out == {"rc": 0, "after": 0, "enabled": False}
    else:
        assert out["enabled"] and out["after"] >= 1     # the caller's collector, as before
    assert sorted(os.listdir(tmp_path / "o")) == ["bloom", "blur"]


_FORK_PROBE = """
import json, os
from fxc.cli import ending
seen = [ending.process_ends()]
def command():
    seen.append(ending.process_ends())
    pid = os.fork()
    if pid == 0:
        os._exit(3 if ending.process_ends() else 0)
    seen.append(os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]))
    return 0
rc = ending.run_main(command)
print(json.dumps([rc, seen]))
"""


def test_a_forked_process_is_not_the_one_that_ends():
    # the compile server forks its daemon inside a command run by run_main: the daemon's
    # own warm-up compile must not leave its collector off for the hours it serves
    r = subprocess.run([sys.executable, "-c", _FORK_PROBE], capture_output=True, text=True,
                       timeout=60)
    assert json.loads(r.stdout.strip().splitlines()[-1]) == [0, [False, True, 0]], r.stderr


# The batch of the samples in a process that ends (run_main) and called as a function: the
# objects frozen after the first compile (the compiler it imported) and the collections
# during the rest of the batch.
_FREEZE_PROBE = """
import gc, json, sys
from fxc.build import batch
from fxc.cli import ending, main
n, frozen = [0], []
gc.callbacks.append(lambda phase, info: phase == "stop" and n.__setitem__(0, n[0] + 1))
real = batch.compile_one
def spy(path, opts):
    r = real(path, opts)
    frozen.append((gc.get_freeze_count(), n[0]))
    return r
batch.compile_one = spy
args = sys.argv[2:]
rc = ending.run_main(lambda: main(args)) if sys.argv[1] == "ends" else main(args)
print(json.dumps({"rc": rc, "frozen": frozen}))
"""


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("how", ["ends", "called"])
def test_a_process_that_ends_freezes_the_compiler_after_the_first_compile(tmp_path, how):
    env = dict(os.environ, FXC_CACHE_DIR=str(tmp_path / "cache"))
    # named inputs, not the samples folder: a folder that grows past the young threshold's
    # worth of garbage would fail the last assertion without any regression
    inputs = [str(ROOT / "samples" / f) for f in ("bloom.fx", "blur.fx", "cartoon.fx",
                                                   "phong.fx", "pom.fx")]
    args = ["compile", *inputs, "--all", "-T", "glsl330", "-o", str(tmp_path / "o"), "-q",
            "--no-cache"]
    r = subprocess.run([sys.executable, "-c", _FREEZE_PROBE, how, *args], env=env,
                       capture_output=True, text=True, timeout=300)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rc"] == 0, r.stderr
    (first, _), (second, after_first), *rest = out["frozen"]
    if how == "ends":
        assert first == 0 and second > 20_000        # frozen once the first compile is done
        assert all(f == second for f, _ in rest)     # once: later garbage stays collectable
        # the four later effects (~3,000 objects each) do not reach the young threshold
        assert rest[-1][1] == after_first, out
    else:
        assert all(f == 0 for f, _ in out["frozen"])   # a host's objects are its own
