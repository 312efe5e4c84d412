"""The stage interface's conversions are decided once, in fxc.ir.interface (``IOVar.conv``:
kind 'input', the register's type to the entry's view; 'output', the view to the register's
type), and the GLSL writer declares and converts by that record: planting a different
register type changes the declaration and the conversion that the writer emits.

The expected registers are D3D's: a vertex attribute is a float vector of the view's size
(D3D9 converts vertex data to float), a varying a float4 register (int4 for an integer one),
a colour target float4, a built-in its system value's type.
"""
from __future__ import annotations

import numpy as np

from execgl import run
from fxc import api
from fxc.back.glsl.program import lower_entry
from fxc.diagnostics import Diagnostics
from fxc.ir import interface
from fxc.ir.lower import lower_entry_stage
from fxc.sema import types as T

VS = ("void main(float3 p : POSITION, int k : BLENDINDICES, out float4 o : POSITION,\n"
      "          out float2 t : TEXCOORD0, out int i : TEXCOORD1) { o = float4(p, 1); t = p.xy;"
      " i = k; }\n")
PS = ("float4 main(float2 t : TEXCOORD0, float2 vp : VPOS, int i : TEXCOORD1) : COLOR0\n"
      "{ return float4(t, vp.x, i); }\n")


def _records(src: str, profile: str) -> tuple[list[tuple[str, str, str, str]], ...]:
    comp = api.front_end(src, path="t.fx")
    ir = lower_entry_stage(comp, "main", profile, Diagnostics())
    return tuple([(v.semantic, v.conv.kind, str(v.conv.src), str(v.conv.dst)) for v in vs
                  if v.conv is not None] for vs in (ir.inputs, ir.outputs))


def test_every_interface_variable_carries_its_register_conversion():
    ins, outs = _records(VS, "vs_3_0")
    assert ins == [("POSITION0", "input", "float3", "float3"),
                   ("BLENDINDICES0", "input", "float", "int")]
    assert outs == [("POSITION0", "output", "float4", "float4"),
                    ("TEXCOORD0", "output", "float2", "float4"),
                    ("TEXCOORD1", "output", "int", "int4")]
    ins, outs = _records(PS, "ps_3_0")
    assert ins == [("TEXCOORD0", "input", "float4", "float2"),
                   ("VPOS0", "input", "float2", "float2"),
                   ("TEXCOORD1", "input", "int4", "int")]
    assert outs == [("COLOR0", "output", "float4", "float4")]


def test_the_writer_declares_and_converts_by_the_interface_record(monkeypatch):
    src = "float4 main(float2 t : TEXCOORD0) : COLOR0 { return float4(t, 0, 1); }\n"

    def code() -> str:
        comp = api.front_end(src, path="t.fx")
        prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
        assert prog.fragment is not None and prog.vertex is not None
        return prog.fragment.code + prog.vertex.code

    plain = code()
    assert "in vec4 v_TEXCOORD0;" in plain and "= v_TEXCOORD0.xy;" in plain
    real = interface.register_type

    def planted(v):   # a varying of three components
        return T.vec("float", 3) if v.kind == "varying" else real(v)

    monkeypatch.setattr(interface, "register_type", planted)
    got = code()
    assert "in vec3 v_TEXCOORD0;" in got and "= v_TEXCOORD0.xy;" in got
    assert "out vec3 v_TEXCOORD0;" in got     # the default vertex stage reads the record too


def test_a_narrow_register_is_widened_as_d3d_reads_it():
    # VPOS is a float2 register: a float4 view of it reads (x, y, 0, 1)
    src = "float4 main(float4 vp : VPOS) : COLOR0 { return float4(vp.zw, 0.5, 0.5); }\n"
    comp = api.front_end(src, path="t.fx")
    prog = lower_entry(comp, "main", "ps_3_0", "glsl330", Diagnostics())
    px = run(prog, size=(2, 2))
    np.testing.assert_allclose(px[..., :2], np.broadcast_to([0.0, 1.0], (2, 2, 2)), atol=0)
