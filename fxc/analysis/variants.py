"""Variants of an effect for ``fxc tradeoff``: ``--vary`` axes, their combinations, the most
accurate combination and the Pareto front of (time, error). Plain data; no GL, no rendering.

Input:  ``--vary NAME=v1,v2,...`` texts and the ``Effect`` they apply to.
Output: ``Axis`` (one resolved ``--vary``: what kind of thing NAME is and its values),
        ``Variant`` (one combination: a value per axis, with what it changes: parameter values,
        ``-D`` macros, render-target edits, the precision), ``pareto_front`` (indices).

Kinds of NAME, resolved in this order:
- ``precision`` (values ``float`` and ``half``): how the variant computes;
- ``TARGET.ViewportRatio`` / ``TARGET.Format``: a render target's declared size ratio (one number
  for both axes, or ``sx:sy``) or D3D format (``A8R8G8B8``, ``A16B16G16R16F``, ...);
- a parameter (a uniform) of the effect, by name: the value is set like ``fxc render --set``;
- a macro: a name the effect's source text (its files and includes) mentions that is not a
  parameter; each value is given as ``-D NAME=value`` (the effect is compiled once per value).
Values are separated by ``,``, or by ``|`` when the text has one (so vector values can keep
their commas: ``Tint=1,0,0|0,1,0``).

Invariants:
- Combinations are the cartesian product of the axes in command-line order, the last axis
  varying fastest; each variant's label is ``NAME=value`` joined by spaces.
- The most accurate value of an axis (``best_value``) is: ``float`` for precision; the largest
  ratio; the format with the most bits per channel; for parameters and macros the largest
  number (more taps, steps, rounds: the convention of every seed sample), or the last value
  listed when they are not all numbers. ``--best NAME=VALUE`` overrides it.
- ``pareto_front`` keeps a point when no other point is at most as slow and at most as wrong
  and strictly better in one of the two.
"""
from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field
from typing import Any, Sequence

from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.effect.model import Effect

CODES.update({
    "E0575": "bad --vary or --best (unknown name, kind or value)",
    "E0576": "trade-off: a variant cannot be rendered or compared",
})

TARGET_FIELDS = ("ViewportRatio", "Format")
PRECISIONS = ("float", "half")

# How exactly a colour format stores a channel (runtime/formats.py storage types), best last.
_FORMAT_RANK = {"f1": 1, "nu2": 2, "f2": 3, "f4": 4}


def vary_error(message: str) -> FxcError:
    d = Diagnostics()
    d.error("E0575", message)
    return FxcError(d)


@dataclass(frozen=True, slots=True)
class Axis:
    name: str                       # as written: "Passes", "BloomMap1.ViewportRatio", ...
    kind: str                       # 'param' | 'macro' | 'target' | 'precision'
    values: tuple[str, ...]
    target: str | None = None       # kind 'target': the texture
    field: str | None = None        # kind 'target': 'ViewportRatio' | 'Format'

    @property
    def best_value(self) -> str:
        """The value this axis's most accurate variant takes (module docstring)."""
        if self.kind == "precision":
            return "float"
        if self.kind == "target" and self.field == "Format":
            from fxc.runtime.formats import lookup
            return max(self.values, key=lambda v: _FORMAT_RANK.get(lookup(v).dtype, 0))
        nums = [_number(v) for v in self.values]
        known = [n for n in nums if n is not None]
        if len(known) == len(nums):
            return self.values[max(range(len(known)), key=lambda i: known[i])]
        return self.values[-1]


@dataclass(slots=True)
class Variant:
    settings: tuple[tuple[str, str], ...]            # (axis name, value), in axis order
    params: dict[str, str] = field(default_factory=dict)
    defines: dict[str, str] = field(default_factory=dict)
    # target name -> {'ViewportRatio': (sx, sy)} and/or {'Format': 'A16B16G16R16F'}
    targets: dict[str, dict[str, Any]] = field(default_factory=dict)
    precision: str = "float"

    @property
    def label(self) -> str:
        return " ".join(f"{k}={v}" for k, v in self.settings) or "(default)"

    def apply_targets(self, effect: Effect) -> None:
        """Edit the effect's render-target declarations as this variant asks (before any
        target is allocated: the runtime and the reference read these fields). An effect
        without that target (another effect of a scene) is left as it is."""
        for name, edits in self.targets.items():
            tex = next((t for t in effect.textures if t.name == name), None)
            if tex is None:
                continue
            if "ViewportRatio" in edits:
                tex.viewport_ratio = edits["ViewportRatio"]
                tex.dimensions = None        # a ratio replaces fixed Dimensions
            if "Format" in edits:
                tex.format = edits["Format"]


def _number(v: str) -> float | None:
    try:
        return float(v.rstrip("fF")) if v.strip() else None
    except ValueError:
        return None


def split_values(text: str) -> tuple[str, ...]:
    sep = "|" if "|" in text else ","
    vals = tuple(v.strip() for v in text.split(sep))
    if not vals or any(not v for v in vals):
        raise vary_error(f"--vary: empty value in {text!r}")
    if len(set(vals)) != len(vals):
        raise vary_error(f"--vary: a value is listed twice in {text!r}")
    return vals


def parse_vary(text: str, effect: Effect) -> Axis:
    """One ``--vary NAME=v1,v2,...`` resolved against ``effect`` (module docstring)."""
    name, sep, rest = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise vary_error(f"--vary {text!r}: expected NAME=v1,v2,...")
    values = split_values(rest)
    if name.lower() == "precision":
        bad = [v for v in values if v not in PRECISIONS]
        if bad:
            raise vary_error(f"--vary precision: unknown value {bad[0]!r} (expected float, half)")
        return Axis("precision", "precision", values)
    tex_name, dot, fld = name.partition(".")
    if dot:
        fields = {f.lower(): f for f in TARGET_FIELDS}
        if fld.lower() not in fields:
            raise vary_error(f"--vary {name}: a render target can vary ViewportRatio or Format, "
                             f"not {fld!r}")
        tex = next((t for t in effect.textures if t.name == tex_name), None)
        if tex is None or not (tex.render_target or tex.depth_target):
            targets = ", ".join(t.name for t in effect.textures if t.render_target) or "none"
            raise vary_error(f"--vary {name}: '{tex_name}' is not a render target of "
                             f"{effect.path} (render targets: {targets})")
        f = fields[fld.lower()]
        axis = Axis(name, "target", values, target=tex_name, field=f)
        for v in values:                     # bad values fail before anything renders
            _target_value(axis, v)
        return axis
    if any(p.name == name for p in effect.parameters):
        for v in values:
            param_value(effect, name, v)
        return Axis(name, "param", values)
    if _mentions(effect, name):
        return Axis(name, "macro", values)
    raise vary_error(f"--vary {name}: not a parameter of {effect.path}, nor a name its source "
                     f"mentions (a -D macro), nor precision or TARGET.ViewportRatio/Format")


def param_value(effect: Effect, name: str, text: str) -> Any:
    """The value ``text`` gives parameter ``name`` (as ``fxc render --set`` reads it: numbers
    separated by commas or spaces, ``true``/``false``); ints for int parameters."""
    p = effect.parameter(name)
    parts = [x for x in text.replace(",", " ").split() if x]
    low = [x.lower() for x in parts]
    if low in (["true"], ["false"]):
        return low == ["true"]
    try:
        nums: list[Any] = [float(x.rstrip("fF")) for x in parts]
    except ValueError:
        raise vary_error(f"--vary {name}: parameter '{name}' ({p.type}): cannot parse "
                         f"{text!r}") from None
    if not nums:
        raise vary_error(f"--vary {name}: empty value")
    if str(p.type).startswith(("int", "uint", "bool")):
        nums = [int(n) for n in nums]
    return nums[0] if len(nums) == 1 else nums


def _mentions(effect: Effect, name: str) -> bool:
    if not re.fullmatch(r"[A-Za-z_]\w*", name):
        return False
    comp = getattr(effect, "_compilation", None)
    sm = getattr(getattr(comp, "diagnostics", None), "source_map", None)
    texts = list(getattr(sm, "files", {}).values()) if sm is not None else []
    pat = re.compile(rf"\b{re.escape(name)}\b")
    return any(pat.search(t) for t in texts)


def _target_value(axis: Axis, v: str) -> Any:
    if axis.field == "Format":
        from fxc.runtime.formats import lookup
        try:
            info = lookup(v)
        except FxcError:
            raise vary_error(f"--vary {axis.name}: unknown format {v!r}") from None
        if info.depth or not info.render_target:
            raise vary_error(f"--vary {axis.name}: {v!r} is not a colour render-target format")
        return info.name
    parts = v.split(":")
    nums = [_number(p) for p in parts]
    if len(parts) > 2 or any(n is None or not 0 < n <= 16 for n in nums):
        raise vary_error(f"--vary {axis.name}: {v!r} is not a ratio (a number in (0, 16], or "
                         f"sx:sy)")
    sx = float(nums[0])  # type: ignore[arg-type]
    return (sx, float(nums[-1]))  # type: ignore[arg-type]


def variant_of(axes: Sequence[Axis], values: Sequence[str]) -> Variant:
    v = Variant(tuple((a.name, val) for a, val in zip(axes, values)))
    for a, val in zip(axes, values):
        if a.kind == "param":
            v.params[a.name] = val
        elif a.kind == "macro":
            v.defines[a.name] = val
        elif a.kind == "precision":
            v.precision = val
        else:
            assert a.target is not None and a.field is not None
            v.targets.setdefault(a.target, {})[a.field] = _target_value(a, val)
    return v


def expand(axes: Sequence[Axis]) -> list[Variant]:
    """Every combination, the last axis varying fastest."""
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise vary_error("--vary: the same name is varied twice")
    return [variant_of(axes, combo) for combo in itertools.product(*(a.values for a in axes))]


def best_index(axes: Sequence[Axis], variants: Sequence[Variant],
               best: dict[str, str] | None = None) -> int:
    """The index of the most accurate variant: every axis at its ``best_value`` unless
    ``best`` (``--best NAME=VALUE``) names another value."""
    best = dict(best or {})
    unknown = set(best) - {a.name for a in axes}
    if unknown:
        raise vary_error(f"--best {sorted(unknown)[0]}: not one of the varied names")
    want = []
    for a in axes:
        v = best.get(a.name, a.best_value)
        if v not in a.values:
            raise vary_error(f"--best {a.name}={v}: not one of its values ({', '.join(a.values)})")
        want.append((a.name, v))
    return next(i for i, var in enumerate(variants) if list(var.settings) == want)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points (time, error) that no other point dominates (module docstring);
    in the order given."""
    front = []
    for i, (t, e) in enumerate(points):
        dominated = any(t2 <= t and e2 <= e and (t2 < t or e2 < e)
                        for j, (t2, e2) in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return front
