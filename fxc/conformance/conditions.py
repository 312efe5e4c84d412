"""Conditions of the shader_test format: ``sm<4``, ``sm>=3.0 & !glsl | llvmpipe``.

Input:  the text between the parentheses of ``fail(...)``, ``todo(...)``, ``bug(...)``,
        ``if(...)`` and ``notimpl(...)`` qualifiers.
Output: a ``Condition`` (disjunctive normal form) evaluated against an ``Env`` (the shader model
        being run and the backend tags that hold).
Invariants (vkd3d's tests/shader_runner.c semantics):
- ``&`` binds tighter than ``|``; there are no parentheses inside a condition.
- ``sm>=X`` holds when the model being run is >= X; ``sm<X`` when it is < X. ``X`` may be
  written ``4`` for ``4.0``.
- A tag holds when it is one of ``Env.tags``; unknown tags are simply false (and ``!tag`` true).
- An empty or missing condition always holds.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

SHADER_MODELS: tuple[float, ...] = (2.0, 3.0, 4.0, 4.1, 5.0, 5.1, 6.0, 6.2)

_MODEL_RE = re.compile(r"(\d+)(?:\.(\d+))?")


class ConditionError(ValueError):
    """A condition that does not follow the grammar."""


def parse_model(text: str) -> float:
    """'3.0' -> 3.0, '4' -> 4.0, '4.1' -> 4.1; raises ConditionError for anything else."""
    m = _MODEL_RE.fullmatch(text.strip())
    if not m:
        raise ConditionError(f"malformed shader model '{text.strip()}'")
    return float(f"{m.group(1)}.{m.group(2) or 0}")


@dataclass(frozen=True, slots=True)
class Atom:
    kind: str          # 'sm>=', 'sm<' or 'tag'
    model: float = 0.0
    tag: str = ""
    negate: bool = False

    def holds(self, env: "Env") -> bool:
        if self.kind == "sm>=":
            return env.sm >= self.model
        if self.kind == "sm<":
            return env.sm < self.model
        return (self.tag in env.tags) != self.negate

    def __str__(self) -> str:
        if self.kind == "tag":
            return ("!" if self.negate else "") + self.tag
        return f"{self.kind}{self.model:g}"


@dataclass(frozen=True, slots=True)
class Condition:
    """Disjunction of conjunctions; ``terms == ()`` means "always"."""
    terms: tuple[tuple[Atom, ...], ...] = ()

    def holds(self, env: "Env") -> bool:
        if not self.terms:
            return True
        return any(all(a.holds(env) for a in conj) for conj in self.terms)

    def __str__(self) -> str:
        return " | ".join(" & ".join(str(a) for a in conj) for conj in self.terms)


ALWAYS = Condition()


@dataclass(frozen=True, slots=True)
class Env:
    sm: float
    tags: frozenset[str] = field(default_factory=frozenset)


def _atom(text: str) -> Atom:
    t = text.strip()
    if t.startswith("sm>="):
        return Atom("sm>=", parse_model(t[4:]))
    if t.startswith("sm<"):
        return Atom("sm<", parse_model(t[3:]))
    negate = t.startswith("!")
    name = t[1:].strip() if negate else t
    if not re.fullmatch(r"[A-Za-z_][\w.<>=-]*", name):
        raise ConditionError(f"invalid qualifier argument '{t}'")
    return Atom("tag", tag=name, negate=negate)


def parse_condition(text: str) -> Condition:
    """Parse the inside of ``(...)``; ``''`` gives ALWAYS."""
    if not text.strip():
        return ALWAYS
    terms = []
    for disj in text.split("|"):
        atoms = tuple(_atom(a) for a in disj.split("&"))
        terms.append(atoms)
    return Condition(tuple(terms))
