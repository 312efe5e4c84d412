"""Error against the iteration count (fxc.analysis.iterations) and fp16 evaluation of half code
(fxc.analysis.halfprec), issue 14 item 3: planted loops and half expressions, checked against
numpy float16/float32/float64 computations of the same formulas."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from fxc import cli
from fxc.analysis import halfprec, iterations

FX = pathlib.Path(__file__).parents[1] / "fx" / "numerics"
SAMPLES = pathlib.Path(__file__).parents[2] / "samples"
F16, F32, F64 = np.float16, np.float32, np.float64


def _naive(x: float, k: int, t: type) -> float:
    s = t(0)
    for i in range(k):
        s = t(s + t(t(x) / t(i + 1)))
    return float(s)


def _bits(v32: float, v64: float) -> float:
    err = abs(v32 - v64)
    return float(np.clip(24 + np.log2(err / abs(v64)), 0, 24)) if err else 0.0


def test_naive_sum_error_grows_with_k_and_the_compensated_sum_stays_flat():
    rep = iterations.iterations(FX / "loops.fx")
    assert rep.skipped == []
    naive, kahan = rep.loops
    assert (naive.line, kahan.line) == (8, 13) and naive.iterations == kahan.iterations == 256
    assert set(naive.series) == {"naive"} and set(kahan.series) == {"sum", "c"}
    s = naive.series["naive"]
    assert [p.k for p in s] == list(range(1, 257)) and all(p.lanes == 256 for p in s)
    # grows: the running max of bits lost over the first 4 iterations is well below the last's
    assert max(p.max_bits for p in s[:4]) + 2 <= s[-1].max_bits
    assert s[-1].max_abs > 10 * max(p.max_abs for p in s[:4])
    # flat: Kahan's sum stays within half a bit of float64 at every iteration
    assert max(p.max_bits for p in kahan.series["sum"]) <= 0.5
    # the worst lane of the naive sum, recomputed in numpy float32/float64
    w = naive.worst["naive"]
    x = w["inputs"]["TEXCOORD0"][0]
    assert w["k"] == 256
    assert w["float32"] == [_naive(x, 256, F32)] and w["float64"] == [pytest.approx(
        _naive(x, 256, F64), rel=1e-15)]
    assert s[-1].max_bits == pytest.approx(_bits(_naive(x, 256, F32), _naive(x, 256, F64)),
                                           abs=0.01)


def test_uniform_trip_count_and_pom_ray_march(capsys, monkeypatch):
    # The text table wraps at the console width, and its first column holds the file's path:
    # a fixed, wide console makes the checks below independent of where the checkout lives.
    monkeypatch.setenv("COLUMNS", "250")
    rep = iterations.iterations(FX / "loops.fx", uniforms={"Steps": [16]})
    assert [x.iterations for x in rep.loops] == [16, 16]
    pom = iterations.iterations(SAMPLES / "pom.fx", uniforms={"NumSteps": [60]})
    [march] = pom.loops
    assert march.text.startswith("for (int i = 0; i < NumSteps;") and march.iterations == 60
    assert {"rayDepth", "prevDepth", "hitDepth", "prevSurface"} <= set(march.series)
    ray = march.series["rayDepth"]
    # lanes leave the march as they hit the height field; rayDepth accumulates 1/60 steps
    assert ray[0].lanes == 256 and ray[-1].lanes < ray[0].lanes
    assert ray[0].max_bits == 0.0 and max(p.max_bits for p in ray) > 1.0
    assert cli.main(["stability", str(SAMPLES / "pom.fx"), "--iterations", "--set",
                     "NumSteps=60", "--bits", "0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["loops"][0]["iterations"] == 60 and data["loops"][0]["where"].endswith(":195:5")
    assert cli.main(["stability", str(FX / "loops.fx"), "--iterations", "--bits", "0"]) == 0
    out = capsys.readouterr().out
    assert "loops.fx:8:5" in out and "256: 3.9" in out
    with pytest.raises(SystemExit):
        cli.main(["stability", str(FX / "loops.fx"), "--iterations", "--set", "Steps"])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_half_reports_fp16_overflow_and_lost_term_not_the_safe_lines():
    rep = halfprec.half_changes(FX / "half.fx", tol=0.01)
    assert rep.uses_half and rep.skipped == []
    got = {(c.line, c.col): c for c in rep.changes}
    assert set(got) == {(10, 15), (11, 14)}          # not line 12 (within 1%) nor 13 (float)
    sq, d = got[(10, 15)], got[(11, 14)]
    assert sq.expression == "x * x" and sq.kind == "Inf" and sq.rel_error == 1.0
    u = sq.inputs["TEXCOORD0"]
    x16 = F16(F32(u[0]) * F32(300))                  # the float product rounded to half
    assert np.isinf(x16 * x16) and sq.half == [np.inf]
    x32 = F32(u[0]) * F32(300)
    assert sq.float32 == [float(x32 * x32)] and abs(float(x32)) < 65504 ** 0.5 * 1.2
    assert d.expression == "(one + k * e) - one" and d.kind == "collapse"
    k = d.inputs["TEXCOORD0"][1]
    d16 = (F16(1) + F16(k) * F16(0.001)) - F16(1)    # 1 + 1e-3*k rounds back to 1 in fp16
    d32 = (F32(1) + F32(k) * F32(0.001)) - F32(1)
    assert d.half == [float(d16)] == [0.0] and d.float32 == [float(d32)]
    # the safe line: fp16 rounding alone, never near 1% (numpy over the same input range)
    ks = np.linspace(-1, 1, 4001).astype(F32)
    ok16 = F16(ks.astype(F16) * F16(0.5) + F16(2)).astype(F64)
    ok32 = (ks * F32(0.5) + F32(2)).astype(F64)
    assert np.max(np.abs(ok16 - ok32) / np.abs(ok32)) < 0.01
    # a looser tolerance reports less; code without half is not checked at all
    assert halfprec.half_changes(FX / "half.fx", tol=2.0).changes == []
    assert not halfprec.half_changes(FX / "cancel.fx").uses_half


def test_half_cli_table_json_and_off(capsys):
    assert cli.main(["stability", str(FX / "half.fx"), "--bits", "0"]) == 0
    out = capsys.readouterr().out
    assert "half.fx:10:15" in out and "half.fx:11:14" in out and "half.fx:12:" not in out
    assert cli.main(["stability", str(FX / "half.fx"), "--bits", "0", "--json",
                     "--half-tol", "0.01"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {c["where"].split("half.fx:")[1] for c in data["half"]["changes"]} == \
        {"10:15", "11:14"}
    assert cli.main(["stability", str(FX / "half.fx"), "--bits", "0", "--half-tol", "0",
                     "--json"]) == 0
    assert "half" not in json.loads(capsys.readouterr().out)
    assert cli.main(["stability", str(FX / "half.fx"), "--bits", "0", "--strict"]) == 1
    capsys.readouterr()
