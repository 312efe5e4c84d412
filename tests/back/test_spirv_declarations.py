"""``spirv.interface`` and ``spirv.reflect`` decode a module's declarations only (the
instructions before its first OpFunction): the work counted against the whole module, and
the answers the same as from every instruction, for every pass of the samples."""
from __future__ import annotations

import pathlib

import pytest

import fxc.api as api
from fxc.back.tools import spirv
from fxc.diagnostics import Diagnostics

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _modules() -> list[bytes]:
    out = []
    for name in ("bloom", "normalmap", "multitexture"):
        e = api.load(ROOT / "samples" / f"{name}.fx")
        comp = e._compilation
        for t in e.techniques:
            for p in t.passes:
                d = Diagnostics(source_map=comp.diagnostics.source_map)
                prog = api.emit_target(comp, t.name, p.name, "spirv", d)
                out += [s.binary for s in (prog.vertex, prog.fragment) if s is not None]
    return out


def _count(spv: bytes) -> int:
    words, i, n = len(spv) // 4, 5, 0
    while i < words:
        i += int.from_bytes(spv[4 * i:4 * i + 4], "little") >> 16
        n += 1
    return n


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_declarations_give_what_the_whole_module_gives(monkeypatch):
    mods = _modules()
    assert len(mods) >= 10
    got = [(spirv.interface(m), spirv.reflect(m)) for m in mods]
    decoded = [len(spirv._declarations(m)) for m in mods]
    # a module is mostly function bodies: under half of its instructions are read
    assert sum(decoded) * 2 < sum(_count(m) for m in mods)
    monkeypatch.setattr(spirv, "OP_FUNCTION", -1)          # never met: every instruction
    monkeypatch.setattr(spirv, "_DECLARED", {})            # (decoded again, not remembered)
    assert [(spirv.interface(m), spirv.reflect(m)) for m in mods] == got
    assert all(len(spirv._declarations(m)) == _count(m) for m in mods)


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_a_module_is_decoded_once_for_the_link_check_and_the_reflection(monkeypatch):
    mods = _modules()[:4]
    calls: list[bytes] = []
    decode = spirv._decode_declarations
    monkeypatch.setattr(spirv, "_DECLARED", {})
    monkeypatch.setattr(spirv, "_decode_declarations", lambda m: calls.append(m) or decode(m))
    for m in mods:
        assert spirv.check_link(mods[0], m, Diagnostics()) in (True, False)
        spirv.reflect(m)
        spirv.reflect(bytes(bytearray(m)))          # the same bytes in another object
    assert sorted(calls) == sorted(set(mods))
    # bounded: a long-running process keeps at most DECLARED_MAX modules
    monkeypatch.setattr(spirv, "DECLARED_MAX", 2)
    monkeypatch.setattr(spirv, "_DECLARED", {})
    for m in mods:
        spirv.interface(m)
        assert len(spirv._DECLARED) <= 2
