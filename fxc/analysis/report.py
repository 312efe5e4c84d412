"""The records the numerical analyses report: plain data with ``to_json()``.

Input:  filled in by ``fxc.analysis.stability``, ``accuracy``, ``iterations`` and ``halfprec``.
Output: ``StabilityReport`` (``Issue``: where finite operands produced NaN/Inf, with the
        ``Trigger`` inputs; ``Loss``: where float32 loses more than ``bits`` bits against
        float64) and ``AccuracyReport`` (GPU and wall time of a pass's pixel shader next to its
        error against the float64 interpreter); ``Site``: a place in one pass's code, the first
        fields of the other analyses' records.
Invariant: a record's JSON is ``dataclasses.asdict`` in field order, each located item with its
``where`` (file:line:col) added last.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(slots=True)
class Site:
    """A source location in the code one stage of a pass runs."""
    technique: str
    pass_name: str
    stage: str            # 'vertex' | 'pixel'
    entry: str
    file: str
    line: int
    col: int

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


def located_json(report: Any, *lists: str) -> dict:
    """``asdict(report)`` with each item of the named lists given its ``where``."""
    d = asdict(report)
    for name in lists:
        for j, x in zip(d[name], getattr(report, name)):
            j["where"] = x.where
    return d


@dataclass(slots=True)
class Trigger:
    input: str            # 'IN.normal', 'uniform materialShininess', 'texture normalMap'
    value: str            # '0', '1e38', 'NaN', 'ordinary inputs', ...
    lanes: int


# Not a Site: ``function`` stands between the entry and the location (the JSON's field order).
@dataclass(slots=True)
class Issue:
    technique: str
    pass_name: str
    stage: str            # 'vertex' | 'pixel'
    entry: str
    function: str         # the function the expression is in
    file: str
    line: int
    col: int
    expression: str
    kind: str             # 'NaN' | 'Inf'
    lanes: int
    triggers: list[Trigger] = field(default_factory=list)
    also: list[str] = field(default_factory=list)     # other 'Tech/pass' with the same issue
    precision: str = "float32"                        # where it happens: float32/float64/both

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    @property
    def ordinary(self) -> bool:
        return any(t.value == "ordinary inputs" for t in self.triggers)


@dataclass(slots=True)
class Loss(Site):
    """Float32 loses more than ``StabilityReport.bits`` bits against float64 here first."""
    expression: str
    bits: float                  # worst lane's bits lost (of float32's 24)
    lanes: int
    trigger: Trigger             # the worst lane's input group
    inputs: dict[str, list[float]] = field(default_factory=dict)   # the worst lane's inputs
    float32: list[float] = field(default_factory=list)
    float64: list[float] = field(default_factory=list)
    suggestion: str | None = None
    kind: str = "rounding"       # the worst lane's: 'rounding' | 'collapse' | 'Inf' | 'NaN'
    kinds: list[str] = field(default_factory=list)   # every lane's kind (stable_forms)
    also: list[str] = field(default_factory=list)


@dataclass(slots=True)
class StabilityReport:
    path: str
    precision: str
    issues: list[Issue] = field(default_factory=list)
    losses: list[Loss] = field(default_factory=list)
    bits: float | None = None                            # the loss threshold (None: not run)
    checked: list[str] = field(default_factory=list)     # 'Tech/pass vertex LightingVS (N lanes)'
    skipped: list[str] = field(default_factory=list)     # what could not be interpreted, and why
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return located_json(self, "issues", "losses")


@dataclass(slots=True)
class AccuracyReport:
    path: str
    technique: str
    pass_name: str
    entry: str
    device: str
    software: bool
    size: tuple[int, int]
    reps: int
    gpu_time_ms: float | None          # median GL_TIME_ELAPSED per draw
    wall_time_ms: float                # median draw + finish
    lanes: int                         # pixels compared (not discarded, finite reference)
    max_abs: float
    max_rel: float
    max_ulp: int
    mean_ulp: float
    f32_max_ulp: int                   # float32 interpreter vs float64: rounding alone
    nonfinite_mismatch: int            # pixels where exactly one of GPU/reference is NaN/Inf
    worst: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return asdict(self)


def expression_text(sm: Any, node: Any) -> str:
    """The source text of ``node`` (expanded text, whitespace collapsed), as reports show it."""
    return " ".join(sm.text[node.span.start:node.span.end].split())
