"""SAS ``Script`` strings (NVIDIA DXSAS 0.86, as FX Composer ran them) -> ``ScriptCommand`` lists.

Input:  the script text (``"RenderColorTarget0=ScnMap;Clear=Color;Pass=p0;"``), where it sits
        (``origin_at(i)`` gives the user-file position of character ``i``) and which script it is
        (``'global'`` for STANDARDSGLOBAL, ``'technique'`` or ``'pass'``).
Output: ``effect.ScriptCommand`` list; problems go to the ``Diagnostics`` sink (E06xx/W06xx),
        each located at the exact column of the command inside the string literal.

Invariants:
- Command names are canonical (case-insensitive input): ``RenderColorTarget0..3`` become
  ``RenderColorTarget`` with ``index``; ``Clear=Color0..3`` becomes value ``Color`` + index;
  ``Clear`` and ``Draw`` values are canonical (``Color``/``Depth``/``Stencil``,
  ``Geometry``/``Scene``/``Buffer``); other values are kept as written (trimmed).
- ``Technique=A?B:C`` stays one command whose value is the whole ``A?B:C``.
- ``ClearColor`` / ``ClearDepth`` (tolerated by FX Composer) read as ``ClearSetColor`` /
  ``ClearSetDepth`` with a warning. A missing ``;`` before a known command
  (``"RenderColorTarget0=" "Draw=Buffer;"`` joins to ``RenderColorTarget0=Draw=Buffer;``) is read
  as two commands with a warning, since FX Composer ran such scripts.
- Loops balance: every ``LoopEnd`` closes a ``LoopByCount`` (or ``LoopUntilNull``/``LoopByType``).
- ``check_references`` checks names against the effect (passes, textures, parameters); a
  missing name is a warning with a defined behaviour (see there), as in FX Composer.
- ``Clear=Depth0`` / ``Clear=Stencil0`` read as ``Clear=Depth`` / ``Stencil`` (W0648).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Iterable

from fxc.codecache import regex
from fxc.diagnostics import Diagnostics
from fxc.effect.model import Location, ScriptCommand, Texture
from fxc.source import Origin, slot_setters

# Origin unquoted (a string here is a typing.ForwardRef: tests/cli/test_startup.py says why not)
OriginAt = Callable[[int], Origin | None]

# Every DXSAS 0.86 script command, lower-case -> canonical spelling.
COMMANDS: dict[str, str] = {c.lower(): c for c in (
    "RenderColorTarget", "RenderDepthStencilTarget", "ClearSetColor", "ClearSetDepth",
    "ClearSetStencil", "Clear", "ScriptExternal", "Pass", "Draw", "LoopByCount", "LoopEnd",
    "LoopGetIndex", "LoopGetColor", "LoopGetValue", "LoopUntilNull", "LoopByType", "Technique",
    "RenderPort", "Hint", "GeometryList", "ScriptSignature")}
ALIASES: dict[str, str] = {"clearcolor": "ClearSetColor", "cleardepth": "ClearSetDepth",
                           "clearstencil": "ClearSetStencil"}
LOOP_OPENERS = ("LoopByCount", "LoopUntilNull", "LoopByType")
CLEAR_VALUES = {"color": "Color", "depth": "Depth", "stencil": "Stencil"}
DRAW_VALUES = {"geometry": "Geometry", "scene": "Scene", "buffer": "Buffer"}
_INDEXED = regex(r"^(rendercolortarget|color)([0-3])$", re.I)


@dataclass(frozen=True, slots=True)
class _Seg:
    """A piece of a SAS script and its offset in the script."""
    text: str
    start: int          # offset of text[0] in the script

    def __init__(self, text: str, start: int) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per piece of every script
        _seg_text(self, text)
        _seg_start(self, start)


_seg_text, _seg_start = slot_setters(_Seg)


def _origin(origin_at: OriginAt | None, i: int) -> Origin | None:
    return None if origin_at is None else origin_at(i)


def _loc(o: Origin | None) -> Location | None:
    return None if o is None else Location(o.file, o.line, o.col)


def origin_of(cmd: ScriptCommand) -> Origin | None:
    loc = cmd.location
    return None if loc is None else Origin(loc.file, loc.line, loc.col)


class _Out:
    """The commands parsed so far and, beside each, the full ``Origin`` of its text:
    ``ScriptCommand.location`` keeps only file:line:col, and diagnostics need the macro
    expansion chain (``Origin.expanded_from``) for their 'in expansion of macro' notes."""

    def __init__(self) -> None:
        self.cmds: list[ScriptCommand] = []
        self.origins: list[Origin | None] = []

    def add(self, cmd: ScriptCommand, where: Origin | None) -> None:
        self.cmds.append(cmd)
        self.origins.append(where)


def parse_script(text: str, diags: Diagnostics, origin_at: OriginAt | None = None,
                 context: str = "technique",
                 origins: list[Origin | None] | None = None) -> list[ScriptCommand]:
    """Parse one Script string; see the module docstring. When ``origins`` is given, the
    ``Origin`` of each returned command is appended to it (same order), for
    ``check_references``."""
    out = _Out()
    for seg in _segments(text):
        _parse_segment(seg, diags, origin_at, context, out)
    _check_loops(out.cmds, diags, out.origins)
    if origins is not None:
        origins.extend(out.origins)
    return out.cmds


def _segments(text: str) -> Iterable[_Seg]:
    pos = 0
    for piece in text.split(";"):
        lead = len(piece) - len(piece.lstrip())
        body = piece.strip()
        if body:
            yield _Seg(body, pos + lead)
        pos += len(piece) + 1


def _parse_segment(seg: _Seg, diags: Diagnostics, origin_at: OriginAt | None, context: str,
                   out: _Out) -> None:
    where = _origin(origin_at, seg.start)
    name, eq, value = seg.text.partition("=")
    name = name.strip()
    if not eq:
        if name.lower() == "loopend":
            out.add(ScriptCommand("LoopEnd", "", 0, _loc(where)), where)
            return
        diags.error("E0641", f"script command '{name}' has no '=' (write '{name}=value;')", where)
        return
    if not name:
        diags.error("E0642", "script command with an empty name (text before '=' is missing)",
                    where)
        return
    value_start = seg.start + len(seg.text) - len(value) + (len(value) - len(value.lstrip()))
    value = value.strip()
    # A missing ';' before a known command: "RenderColorTarget0=Draw=Buffer".
    head, eq2, _rest = value.partition("=")
    if eq2 and _canonical(head.strip()) is not None:
        diags.warning("W0641", f"missing ';' after '{name}='; read as two script commands",
                      where)
        _emit(name, "", where, diags, context, out)
        _parse_segment(_Seg(value, value_start), diags, origin_at, context, out)
        return
    _emit(name, value, where, diags, context, out)


def _canonical(name: str) -> tuple[str, int] | None:
    low = name.lower()
    m = _INDEXED.match(low)
    if m and m.group(1) == "rendercolortarget":
        return "RenderColorTarget", int(m.group(2))
    if low in COMMANDS:
        return COMMANDS[low], 0
    return None


def _emit(name: str, value: str, where: Origin | None, diags: Diagnostics, context: str,
          out: _Out) -> None:
    canon = _canonical(name)
    if canon is None and name.lower() in ALIASES:
        real = ALIASES[name.lower()]
        diags.warning("W0640", f"'{name}' is not a DXSAS command; read as '{real}' "
                      "(FX Composer tolerated it)", where)
        canon = (real, 0)
    if canon is None:
        diags.error("E0640", f"unknown script command '{name}'", where,
                    notes=((f"known commands: {', '.join(COMMANDS.values())}", None),))
        return
    command, index = canon
    if command == "Pass" and context != "technique":
        diags.error("E0649", "'Pass=' is only allowed in a technique's Script", where)
        return
    if command == "Technique" and context != "global":
        diags.error("E0649", "'Technique=' is only allowed in the STANDARDSGLOBAL Script", where)
        return
    if command in ("LoopUntilNull", "LoopByType"):
        diags.warning("W0642", f"'{command}' is accepted but its loop runs once", where)
    if command == "Clear":
        m = _INDEXED.match(value)
        if m and m.group(1).lower() == "color":
            value, index = "Color", int(m.group(2))
        elif value.lower() in CLEAR_VALUES:
            value = CLEAR_VALUES[value.lower()]
        elif value[:-1].lower() in ("depth", "stencil") and value[-1:] in "0123":
            # 'Clear=Depth0' (FX Composer ran it): there is one depth-stencil buffer.
            real = CLEAR_VALUES[value[:-1].lower()]
            diags.warning("W0648", f"'Clear={value}': there is one {real.lower()} buffer; read "
                          f"as 'Clear={real}'", where)
            value = real
        else:
            diags.error("E0648", f"'Clear={value}': expected Color, Color0..3, Depth or Stencil",
                        where)
            return
    elif command == "Draw":
        if value.lower() not in DRAW_VALUES:
            diags.error("E0648", f"'Draw={value}': expected Geometry, Scene or Buffer", where)
            return
        value = DRAW_VALUES[value.lower()]
    out.add(ScriptCommand(command, value, index, _loc(where)), where)


def _where(cmds: list[ScriptCommand], origins: list[Origin | None] | None,
           i: int) -> Origin | None:
    """The full origin of command i when known (macro notes), else its Location's."""
    if origins is not None and i < len(origins) and origins[i] is not None:
        return origins[i]
    return origin_of(cmds[i])


def _check_loops(cmds: list[ScriptCommand], diags: Diagnostics,
                 origins: list[Origin | None] | None = None) -> None:
    open_: list[int] = []
    for i, c in enumerate(cmds):
        if c.command in LOOP_OPENERS:
            open_.append(i)
        elif c.command == "LoopEnd":
            if not open_:
                diags.error("E0643", "'LoopEnd' without a matching 'LoopByCount'",
                            _where(cmds, origins, i))
            else:
                open_.pop()
    for i in open_:
        c = cmds[i]
        diags.error("E0644", f"'{c.command}={c.value}' has no matching 'LoopEnd'",
                    _where(cmds, origins, i))


# --- references --------------------------------------------------------------------------------

def technique_alternatives(value: str) -> list[str]:
    """``Main?Main10:Main11`` -> ['Main', 'Main10', 'Main11'] (the first valid one runs).
    NVIDIA's shader library writes ``Technique=Technique?Main:Main10``: a leading
    ``Technique?`` only introduces the list, so it is dropped."""
    alts = [t.strip() for t in re.split(r"[?:]", value) if t.strip()]
    if len(alts) > 1 and alts[0].lower() == "technique" and "?" in value:
        alts = alts[1:]
    return alts


def check_references(cmds: list[ScriptCommand], diags: Diagnostics, *,
                     pass_names: Iterable[str] = (), textures: dict[str, Texture] | None = None,
                     parameters: Iterable[str] = (), techniques: Iterable[str] = (),
                     origins: list[Origin | None] | None = None) -> None:
    """Check the names a script uses. ``textures`` maps name -> ``effect.Texture``;
    ``origins`` (from ``parse_script``) locates each command with its macro expansion chain.

    FX Composer warned and went on where a script names something the effect lacks; so does
    fxc, with a located warning and this defined behaviour (``cmds``/``origins`` are edited in
    place, so the runtime only sees commands it can run):
    - ``Pass=missing`` (W0645): the command is dropped, the other passes run;
    - ``RenderColorTarget0=missing`` / ``RenderDepthStencilTarget=missing`` (W0646): read as the
      empty value, i.e. the frame buffer (or the default depth buffer) stays bound;
    - ``ClearSetColor|Depth|Stencil=missing``, ``LoopGetIndex|Color|Value=missing`` (W0647):
      dropped (the clear value stays what it was, black / 1.0 / 0 at the start);
    - ``LoopByCount=missing`` (W0647): the loop body runs once.
    """
    passes, params, techs = set(pass_names), set(parameters), set(techniques)
    texs = textures or {}
    kept: list[ScriptCommand] = []
    kept_origins: list[Origin | None] = []
    for i, c in enumerate(cmds):
        where = _where(cmds, origins, i)
        v = c.value
        if c.command == "Pass" and v not in passes:
            diags.warning("W0645", f"'Pass={v}': no pass named '{v}' in this technique; the "
                          "command is skipped", where,
                          notes=((f"passes: {', '.join(sorted(passes)) or '(none)'}", None),))
            continue
        elif c.command in ("RenderColorTarget", "RenderDepthStencilTarget") and v:
            tex = texs.get(v)
            if tex is None:
                bound = "frame buffer" if c.command == "RenderColorTarget" else "default depth"
                diags.warning("W0646", f"'{c.command}={v}': no texture named '{v}'; the "
                              f"{bound} stays bound", where)
                c = ScriptCommand(c.command, "", c.index, c.location)
            elif c.command == "RenderColorTarget" and not tex.render_target:
                diags.warning("W0643", f"texture '{v}' is used as a colour target but lacks the "
                              "RenderColorTarget semantic", where)
            elif c.command == "RenderDepthStencilTarget" and not tex.depth_target:
                diags.warning("W0643", f"texture '{v}' is used as a depth target but lacks the "
                              "RenderDepthStencilTarget semantic", where)
        elif c.command in ("ClearSetColor", "ClearSetDepth", "ClearSetStencil", "LoopByCount",
                           "LoopGetIndex", "LoopGetColor", "LoopGetValue"):
            if v not in params and not (c.command == "LoopByCount" and _is_number(v)):
                if c.command == "LoopByCount":
                    diags.warning("W0647", f"'{c.command}={v}': no parameter named '{v}'; the "
                                  "loop runs once", where)
                    c = ScriptCommand(c.command, "1", c.index, c.location)
                else:
                    diags.warning("W0647", f"'{c.command}={v}': no parameter named '{v}'; the "
                                  "command is skipped", where)
                    continue
        elif c.command == "Technique":
            alts = technique_alternatives(v)
            if not any(a in techs for a in alts):
                diags.error("E0650", f"'Technique={v}': names no technique of this effect",
                            where, notes=((f"techniques: {', '.join(sorted(techs))}", None),))
        kept.append(c)
        kept_origins.append(where)
    cmds[:] = kept
    if origins is not None:
        origins[:] = kept_origins


def _is_number(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False
