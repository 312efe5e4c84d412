"""The SAS script interpreter (NVIDIA DXSAS 0.86 as FX Composer ran it).

Input:  ``ScriptCommand`` lists from the Effect (technique, pass and STANDARDSGLOBAL scripts)
        and a ``ScriptHost`` that does the GL work (render.py) or records calls (tests).
Output: calls on the host, in script order.

Invariants:
- ``LoopByCount=p`` ... ``LoopEnd`` nest; ``LoopGetIndex=p`` writes the innermost counter into
  parameter p; counts above ``MAX_LOOP`` (1024) are an E0609 error; unbalanced loops too.
- Work is bounded in total, not per loop (three nested loops of 1024 are 10^9 passes): one run
  executes at most ``script-passes`` passes and ``script-commands`` commands (fxc/limits.py,
  ``--limit``); past either it stops with E0609 naming the limit, before the pass that would
  exceed it runs.
- A technique without a Script runs its passes in order; a pass without a Script is
  ``Draw=Geometry``. ``Pass=`` inside a pass script, or ``Draw`` outside a pass, is E0610.
- ``RenderPort``, ``Hint``, ``GeometryList``, ``RenderView`` and ``ScriptSignature`` are
  accepted with one warning each (W0603).
- Every error is an ``FxcError`` located at the command (E06xx), never a traceback.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from fxc.runtime.errors import Warnings, error
from fxc.effect.model import Effect, Location, Pass, ScriptCommand, Technique
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits, limit_hint

MAX_LOOP = 1024
_ACCEPTED = {"renderport", "hint", "geometrylist", "renderview", "scriptsignature",
             "scriptexternal_ignored"}


class ScriptHost(Protocol):
    def begin_pass(self, p: Pass) -> None: ...
    def end_pass(self, p: Pass) -> None: ...
    def set_color_target(self, index: int, texture: str | None, loc: Location | None) -> None: ...
    def set_depth_target(self, texture: str | None, loc: Location | None) -> None: ...
    def set_clear(self, what: str, param: str, loc: Location | None) -> None: ...
    def clear(self, what: str, index: int | None, loc: Location | None) -> None: ...
    def draw(self, what: str, loc: Location | None) -> None: ...
    def external(self, what: str, loc: Location | None) -> None: ...
    def param_value(self, name: str, loc: Location | None) -> Any: ...
    def set_param(self, name: str, value: Any, loc: Location | None) -> None: ...


@dataclass(slots=True)
class Loop:
    count_param: str
    body: list[Any]
    loc: Location | None


def structure(cmds: list[ScriptCommand]) -> list[Any]:
    """Nest LoopByCount ... LoopEnd into ``Loop`` blocks; validate balance."""
    root: list[Any] = []
    stack: list[tuple[list[Any], Loop | None]] = [(root, None)]
    for c in cmds:
        cmd = c.command.lower()
        if cmd == "loopbycount":
            loop = Loop(c.value.strip(), [], c.location)
            stack[-1][0].append(loop)
            stack.append((loop.body, loop))
        elif cmd == "loopend":
            if len(stack) == 1:
                raise error("E0609", "LoopEnd without a matching LoopByCount", c.location)
            stack.pop()
        else:
            stack[-1][0].append(c)
    if len(stack) > 1:
        unclosed = stack[-1][1]
        assert unclosed is not None  # only the root frame has no Loop
        raise error("E0609", f"LoopByCount={unclosed.count_param} has no LoopEnd",
                    unclosed.loc)
    return root


def technique_candidates(value: str) -> list[str]:
    """``Technique=A?B:C`` (and DXSAS's ``Technique=Technique?A:B``) -> ['A', 'B', 'C']."""
    v = value.strip()
    head, sep, rest = v.partition("?")
    if sep and head.strip().lower() == "technique":
        v = rest
    return [x.strip() for x in v.replace("?", ":").split(":") if x.strip()]


def choose_technique(effect: Effect, requested: str | None, valid: Any,
                     warnings: Warnings | None = None) -> Technique:
    """The technique to run: ``requested``; else the first valid of the STANDARDSGLOBAL
    ``Technique=`` list; else the first technique whose passes all compile (``valid(t)``).
    Each technique passed over is a W0605 naming why (when one is then chosen)."""
    if requested:
        try:
            return effect.technique(requested)
        except KeyError:
            names = ", ".join(t.name for t in effect.techniques) or "none"
            raise error("E0612", f"no technique '{requested}' in {effect.path} (techniques: "
                                 f"{names})") from None
    reasons: list[str] = []
    sg = effect.standards_global
    if sg is not None:
        for c in sg.script:
            if c.command.lower() != "technique":
                continue
            for name in technique_candidates(c.value):
                try:
                    t = effect.technique(name)
                except KeyError:
                    raise error("E0608", f"STANDARDSGLOBAL script names technique '{name}', "
                                         f"which does not exist", c.location) from None
                why = valid(t)
                if why is None:
                    return t
                reasons.append(f"{name}: {why}")
                if warnings is not None:
                    warnings.warn("W0605", f"technique '{name}' skipped: {why}", c.location)
    skipped: list[tuple[Technique, str]] = []
    for t in effect.techniques:
        why = valid(t)
        if why is None:
            # said as the Script's fallback says it: `fxc render` of an effect whose first
            # technique is asm drew the second without a word of why
            for s, reason in skipped:
                if warnings is not None:
                    warnings.warn("W0605", f"technique '{s.name}' skipped: {reason} "
                                           f"(running '{t.name}', the first that can run)",
                                  s.location)
            return t
        skipped.append((t, why))
        reasons.append(f"{t.name}: {why}")
    raise error("E0612", f"no technique of {effect.path} can run"
                         + (": " + "; ".join(reasons) if reasons else " (it has none)"))


@dataclass(slots=True)
class Interpreter:
    effect: Effect
    technique: Technique
    host: ScriptHost
    warnings: Warnings
    loop_index: list[int] = field(default_factory=list)
    current_pass: Pass | None = None
    commands_run: int = 0
    passes_run: int = 0
    limits: Limits = DEFAULT_LIMITS

    def run(self) -> None:
        if self.technique.script is None:
            for p in self.technique.passes:
                self.run_pass(p)
            return
        self.exec_block(structure(self.technique.script), in_pass=False)

    def run_pass(self, p: Pass) -> None:
        self.passes_run += 1
        if self.passes_run > self.limits.script_passes:
            raise error("E0609", f"the scripts of this render run more than "
                                 f"{self.limits.script_passes} passes (nested loops multiply; "
                                 f"{limit_hint('script_passes', self.limits)})", p.location)
        self.host.begin_pass(p)
        self.current_pass = p
        try:
            if p.script is None:
                self.host.draw("Geometry", p.location)
            else:
                self.exec_block(structure(p.script), in_pass=True)
        finally:
            self.current_pass = None
            self.host.end_pass(p)

    def _count(self, loop: Loop) -> int:
        raw = loop.count_param
        try:
            value: Any = float(raw)
        except ValueError:
            value = self.host.param_value(raw, loop.loc)
        if isinstance(value, (list, tuple)):
            value = value[0] if value else 0
        try:
            n = int(float(value))
        except (TypeError, ValueError):
            raise error("E0609", f"LoopByCount={raw}: value {value!r} is not a number",
                        loop.loc) from None
        if n > MAX_LOOP:
            raise error("E0609", f"LoopByCount={raw} is {n}; the limit is {MAX_LOOP}", loop.loc)
        return max(0, n)

    def exec_block(self, block: list[Any], in_pass: bool) -> None:
        for item in block:
            if isinstance(item, Loop):
                n = self._count(item)
                self.loop_index.append(0)
                try:
                    for i in range(n):
                        self.loop_index[-1] = i
                        self.tick(item.loc)   # an empty body still costs an iteration
                        self.exec_block(item.body, in_pass)
                finally:
                    self.loop_index.pop()
            else:
                self.exec_command(item, in_pass)

    def tick(self, loc: Location | None) -> None:
        """Count one command or loop iteration against ``script-commands``."""
        self.commands_run += 1
        if self.commands_run > self.limits.script_commands:
            raise error("E0609", f"the scripts of this render run more than "
                                 f"{self.limits.script_commands} commands and loop iterations "
                                 f"(nested loops multiply; "
                                 f"{limit_hint('script_commands', self.limits)})", loc)

    def exec_command(self, c: ScriptCommand, in_pass: bool) -> None:
        self.tick(c.location)
        cmd, value, loc = c.command.lower(), c.value.strip(), c.location
        if cmd in ("rendercolortarget", "rendercolortarget0", "rendercolortarget1",
                   "rendercolortarget2", "rendercolortarget3"):
            idx = c.index if cmd == "rendercolortarget" else int(cmd[-1])
            if not 0 <= idx <= 3:
                raise error("E0610", f"RenderColorTarget{idx}: index must be 0..3", loc)
            self.host.set_color_target(idx, value or None, loc)
        elif cmd == "renderdepthstenciltarget":
            self.host.set_depth_target(value or None, loc)
        elif cmd in ("clearsetcolor", "clearsetdepth", "clearsetstencil"):
            self.host.set_clear(cmd[8:], value, loc)
        elif cmd == "clear":
            self._clear(value, c.index, loc)
        elif cmd == "pass":
            if in_pass:
                raise error("E0610", "Pass= inside a pass script", loc)
            try:
                p = self.technique.pass_(value)
            except KeyError:
                names = ", ".join(p.name for p in self.technique.passes)
                raise error("E0608", f"technique '{self.technique.name}' has no pass '{value}' "
                                     f"(passes: {names})", loc) from None
            self.run_pass(p)
        elif cmd == "draw":
            kind = value.lower()
            if kind not in ("geometry", "scene", "buffer"):
                raise error("E0610", f"Draw={value}: expected Geometry, Scene or Buffer", loc)
            if not in_pass:
                raise error("E0610", f"Draw={value} outside a pass (use Pass=name)", loc)
            self.host.draw(kind.capitalize(), loc)
        elif cmd == "scriptexternal":
            self.host.external(value or "color", loc)
        elif cmd == "loopgetindex":
            if not self.loop_index:
                raise error("E0609", f"LoopGetIndex={value} outside a loop", loc)
            self.host.set_param(value, float(self.loop_index[-1]), loc)
        elif cmd == "technique":
            self.warnings.warn("W0603", "Technique= is only meaningful in the STANDARDSGLOBAL "
                                        "script: ignored", loc)
        elif cmd in _ACCEPTED:
            self.warnings.warn("W0603", f"script command {c.command}={c.value} accepted but not "
                                        f"implemented", loc)
        else:
            raise error("E0610", f"unknown script command '{c.command}'", loc)

    def _clear(self, value: str, index: int, loc: Location | None) -> None:
        v = value.lower()
        if v == "color":
            self.host.clear("color", index if index else None, loc)
        elif v in ("color0", "color1", "color2", "color3"):
            self.host.clear("color", int(v[-1]), loc)
        elif v in ("depth", "stencil"):
            self.host.clear(v, None, loc)
        elif v in ("depthstencil", "colordepth"):
            for w in (("depth", "stencil") if v == "depthstencil" else ("color", "depth")):
                self.host.clear(w, None, loc)
        else:
            raise error("E0610", f"Clear={value}: expected Color, Color0..3, Depth or Stencil", loc)
