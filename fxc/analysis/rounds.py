"""``fxc accuracy FILE -t TECH --whole --rounds N``: a whole technique's error against the float64
reference as a function of its round count (repeated blurs, feedback targets).

Input:  what ``fxc.analysis.whole.whole_accuracy`` takes, the number of rounds N and what a
        round is (``by``):
        - a parameter name P: the technique's script repeats passes ``LoopByCount=P`` times
          (blur.fx's Repeat: each round reads the previous round's target); round k renders the
          technique with P = k, on the GPU and in the reference, each from fresh targets;
        - ``"frames"``: round k is the k-th frame of one run; render targets keep their contents
          from frame to frame on both sides (feedback targets: a trail, an accumulation, a
          simulation read and written every frame).
        ``by=None`` picks the parameter when the technique's script has exactly one
        ``LoopByCount`` over a parameter, else frames.
Output: ``RoundsReport``: per round k = 1..N the three comparisons of ``whole``'s report
        (``total``: GPU vs ideal float64 targets; ``formats``: emulated formats vs ideal, what
        the declared target formats cost by themselves; ``arithmetic``: GPU vs emulated
        formats, what float32 arithmetic, filtering and rasterisation add), and the first round
        whose total error exceeds the threshold. A total that grows with k while ``arithmetic``
        stays flat is error the target formats accumulate (8-bit rounding of a slow feedback);
        a growing ``arithmetic`` is float32 drift.

Why here and not in ``fxc stability --iterations``: that command compares one shader entry in
float32 and float64 in the interpreter, lane by lane, without the GPU, targets or the
technique script; a round of a technique is passes through render targets, whose error only
the whole-technique comparison (GPU against the float64 reference) sees.
Invariants: both sides render the same rounds with the same parameter values, inputs and
frames (``whole.prepare``); parameter rounds never reuse targets of another count, frame
rounds always do.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis.reference import reference_technique
from fxc.analysis.refimage import Comparison, TechniqueReference
from fxc.analysis.whole import Prepared, WholeReport, prepare, report
from fxc.diagnostics import CODES
from fxc.runtime.errors import error

CODES.update({"E0577": "accuracy --rounds: bad round count or round parameter"})

MAX_ROUNDS = 256


@dataclass(slots=True)
class Round:
    k: int
    total: Comparison
    formats: Comparison
    arithmetic: Comparison

    def to_json(self) -> dict[str, Any]:
        return {"k": self.k, "total": self.total.to_json(), "formats": self.formats.to_json(),
                "arithmetic": self.arithmetic.to_json()}


@dataclass(slots=True)
class RoundsReport:
    path: str
    technique: str
    device: str
    size: tuple[int, int]
    threshold: float
    by: str                        # 'frames' or the LoopByCount parameter
    rounds: list[Round] = field(default_factory=list)
    first_round_over: int | None = None
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "technique": self.technique, "device": self.device,
                "size": list(self.size), "threshold": self.threshold, "by": self.by,
                "rounds": [r.to_json() for r in self.rounds],
                "first_round_over": self.first_round_over, "notes": self.notes}


def loop_params(technique: Any) -> list[str]:
    """The parameters the technique's script loops by (``LoopByCount=P``, P not a number), in
    script order, each once."""
    from fxc.runtime.script import Loop, structure
    out: list[str] = []

    def walk(block: list[Any]) -> None:
        for item in block:
            if isinstance(item, Loop):
                try:
                    float(item.count_param)
                except ValueError:
                    if item.count_param not in out:
                        out.append(item.count_param)
                walk(item.body)
    walk(structure(list(technique.script or [])))
    return out


def rounds_accuracy(path: str, technique: str | None, rounds: int, *, by: str | None = None,
                    size: tuple[int, int] | None = None, params: dict[str, Any] | None = None,
                    input: np.ndarray | None = None, threshold: float = 2.0 / 255.0,
                    gpu: bool | None = None, defines: dict[str, str] | None = None,
                    include_dirs: tuple[str, ...] = ()) -> RoundsReport:
    """The error per round count, rounds 1..``rounds`` (module docstring)."""
    if not 1 <= rounds <= MAX_ROUNDS:
        raise error("E0577", f"--rounds {rounds}: expected 1 to {MAX_ROUNDS}")
    kw: dict[str, Any] = dict(size=size, input=input, gpu=gpu, defines=defines,
                              include_dirs=include_dirs)
    params = dict(params or {})
    pr = prepare(path, technique, params=params, **kw)
    tech = pr.fx.effect.technique(pr.technique)
    loops = loop_params(tech)
    notes: list[str] = []
    if by is None:
        by = loops[0] if len(loops) == 1 else "frames"
        if len(loops) > 1:
            notes.append(f"the script loops by {', '.join(loops)}: rounds are frames "
                         f"(--rounds-of NAME picks one)")
    elif by != "frames" and by not in loops:
        known = ", ".join(loops) or "none"
        raise error("E0577", f"--rounds-of {by}: the script of technique '{pr.technique}' has no "
                    f"LoopByCount={by} (its loop parameters: {known}; or 'frames')")
    if by != "frames" and by in params:
        raise error("E0577", f"--rounds-of {by}: --set {by} is given too (the rounds set it)")
    out = RoundsReport(pr.setup.effect, pr.technique, pr.rt.renderer, pr.size, threshold, by,
                       notes=notes)
    if by == "frames":
        _frames(pr, rounds, threshold, out)
    else:
        for k in range(1, rounds + 1):
            # a fresh load (fresh targets) on the same runtime for every count
            pk = prepare(path, pr.technique, params={**params, by: k}, rt=pr.rt, **kw)
            rep = _one(pk, threshold)
            out.rounds.append(Round(k, rep.total, rep.formats, rep.arithmetic))
            out.notes += [n for n in rep.notes if n not in out.notes]
    for r in out.rounds:
        if out.first_round_over is None and r.total.max_abs > threshold:
            out.first_round_over = r.k
    return out


def _one(pr: Prepared, threshold: float) -> WholeReport:
    """One render of the technique (fresh targets) against its two references."""
    passes: list[tuple[str, np.ndarray]] = []
    image = pr.fx.technique(pr.technique).render(size=pr.size, input=pr.input, passes=passes,
                                                 mesh=pr.mesh, frame=pr.frame(), clear=pr.clear)
    ideal = reference_technique(pr.fx, pr.technique, frame=pr.frame(), **pr.ref_kw())
    emu = reference_technique(pr.fx, pr.technique, frame=pr.frame(), emulate_formats=True,
                              **pr.ref_kw())
    return report(pr, image, passes, ideal, emu, threshold)


def _frames(pr: Prepared, rounds: int, threshold: float, out: RoundsReport) -> None:
    """Rounds as frames of one run: the GPU's image after each frame, the references' through
    ``on_frame``; targets persist on both sides."""
    run = pr.fx.technique(pr.technique)
    f_gpu = pr.frame()
    gpu: list[tuple[np.ndarray, list[tuple[str, np.ndarray]]]] = []
    for _ in range(rounds):
        passes: list[tuple[str, np.ndarray]] = []
        image = run.render(size=pr.size, input=pr.input, passes=passes, mesh=pr.mesh,
                           frame=f_gpu, clear=pr.clear)
        gpu.append((image, passes))
    refs: dict[bool, list[TechniqueReference]] = {False: [], True: []}
    for emulate in (False, True):
        got = refs[emulate]

        def keep(_k: int, r: TechniqueReference, got: list[TechniqueReference] = got) -> None:
            got.append(r)
        reference_technique(pr.fx, pr.technique, frame=pr.frame(), emulate_formats=emulate,
                            frames=rounds, on_frame=keep, **pr.ref_kw())
    for k, ((image, passes), ideal, emu) in enumerate(zip(gpu, refs[False], refs[True]), 1):
        rep = report(pr, image, passes, ideal, emu, threshold)
        out.rounds.append(Round(k, rep.total, rep.formats, rep.arithmetic))
        out.notes += [n for n in rep.notes if n not in out.notes]

