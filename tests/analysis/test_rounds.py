"""Error per round count of a whole technique (fxc/analysis/rounds.py, ``fxc accuracy --whole
--rounds N``): tests/fx/reference/drift.fx carries a value through 8-bit targets round after
round, by LoopByCount and by frames (a feedback target), and numpy predicts each round's error:
the float64 recurrence against the same recurrence rounded to 8 bits after every round."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from fxc import cli
from fxc.analysis.rounds import loop_params, rounds_accuracy
from fxc.diagnostics import FxcError

import needs

DRIFT = pathlib.Path(__file__).parents[1] / "fx" / "reference" / "drift.fx"
# drift.fx's parameters as its source writes them (the float64 reference takes the decimals;
# the GPU their float32 roundings, within the 1e-6 of the GPU's tolerance below)
GAIN = np.array([1.0, 1.0, 0.9])
BIAS = np.array([0.0011764706, 0.0027450980, 0.05])
START = np.array([0.4, 0.2, 0.6])
N = 8


def _unorm8(x: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(x, 0.0, 1.0) * 255.0) / 255.0


def _predicted(start: np.ndarray) -> list[float]:
    """Max abs error after rounds 1..N: x_k = clamp(x * Gain + Bias) in float64 (ideal targets)
    against q_k, the same with each round's result rounded to 8 bits (A and B are A8R8G8B8);
    the final copy to the 8-bit frame buffer keeps q_k; alpha is 1 on both sides."""
    x, q = np.clip(start, 0.0, 1.0), _unorm8(start)
    out = []
    for _ in range(N):
        x = np.clip(x * GAIN + BIAS, 0.0, 1.0)
        q = _unorm8(q * GAIN + BIAS)
        out.append(float(np.abs(q - x).max()))
    return out


@pytest.mark.parametrize("technique,by,start", [
    ("Rounds", "Rounds", START),             # LoopByCount=Rounds from the clear colour
    ("Feedback", "frames", np.zeros(3)),     # one round a frame; targets start at 0
])
def test_error_per_round_is_the_8bit_recurrence_numpy_predicts(technique, by, start):
    needs.gl_context()
    rep = rounds_accuracy(str(DRIFT), technique, N, size=(8, 8))
    assert rep.by == by and [r.k for r in rep.rounds] == list(range(1, N + 1))
    want = _predicted(start)
    # The error grows: the red channel's 0.3/255 a round never survives the 8-bit rounding.
    assert all(b > a for a, b in zip(want, want[1:]))
    for r, w in zip(rep.rounds, want):
        # Tolerances: 1e-9 for the emulated-vs-ideal references (float64 like the prediction);
        # 1e-6 for the GPU (float32 parameters and arithmetic, its 8-bit values read back as
        # float32).
        assert r.formats.max_abs == pytest.approx(w, abs=1e-9)
        assert r.total.max_abs == pytest.approx(w, abs=1e-6)
        assert r.arithmetic.max_abs < 1e-6
    # 2/255 is first exceeded where numpy says
    assert rep.first_round_over == next(k for k, w in enumerate(want, 1) if w > 2 / 255)


def test_round_parameter_is_found_and_checked():
    import fxc
    eff = fxc.load(str(DRIFT))
    assert loop_params(eff.technique("Rounds")) == ["Rounds"]
    assert loop_params(eff.technique("Feedback")) == []
    needs.gl_context()
    with pytest.raises(FxcError) as e:
        rounds_accuracy(str(DRIFT), "Rounds", 2, by="Steps", size=(4, 4))
    assert e.value.diagnostics.items[0].code == "E0577"
    assert "LoopByCount=Steps" in str(e.value) and "Rounds" in str(e.value)
    with pytest.raises(FxcError) as e:
        rounds_accuracy(str(DRIFT), "Rounds", 0, size=(4, 4))
    assert e.value.diagnostics.items[0].code == "E0577"


def test_cli_rounds_json_and_table(capsys):
    needs.gl_context()
    assert cli.main(["accuracy", str(DRIFT), "-t", "Feedback", "--rounds", "3", "--size", "4x4",
                     "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["by"] == "frames" and [r["k"] for r in out["rounds"]] == [1, 2, 3]
    for r, w in zip(out["rounds"], _predicted(np.zeros(3))):
        assert r["total"]["max_abs"] == pytest.approx(w, abs=1e-6)
    assert cli.main(["accuracy", str(DRIFT), "-t", "Rounds", "--rounds", "2", "--size", "4x4"]) == 0
    text = capsys.readouterr().out
    assert "LoopByCount=Rounds" in text and "first round over" in text
