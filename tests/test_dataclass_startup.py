"""What ``dataclasses`` does at a cold ``fxc compile``'s start-up, counted.

Every class ``dataclasses`` processes on that path pays ``_process_class`` once per process
(fxc/codecache.py caches only the compile of its generated methods). A class without a
docstring also pays ``inspect.signature`` there, to invent one (``Name(field: type, ...)``):
52 such classes cost bloom.fx -> spirv ~7.5-12 ms, so each of them has a docstring of its own.
These tests count that work (no wall clock): the classes processed, and the signatures taken.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import needs

# Counts _process_class and the inspect.signature calls made inside it, then runs the command.
_PROBE = """\
import dataclasses, inspect, json, sys
processed, invented, inside = [], [], []
process, signature = dataclasses._process_class, inspect.signature
def counting_process(cls, *args, **kwargs):
    processed.append(cls.__module__ + "." + cls.__qualname__)
    inside.append(cls)
    try:
        return process(cls, *args, **kwargs)
    finally:
        inside.pop()
def counting_signature(obj, *args, **kwargs):
    if inside:
        invented.append(processed[-1])
    return signature(obj, *args, **kwargs)
dataclasses._process_class = counting_process
inspect.signature = counting_signature
from fxc.cli import main
rc = main(sys.argv[1:])
print(json.dumps({"rc": rc, "processed": processed, "invented": invented}))
"""

SAMPLES = os.path.join(os.path.dirname(__file__), "..", "samples")

# After giving the cold path's classes docstrings: bloom.fx -> spirv processes 80 classes
# (the AST's are generated code, fxc/front/ast_gen.py, and never reach dataclasses).
MAX_PROCESSED = 80


def _cold_compile(tmp_path: object, sample: str, target: str) -> dict[str, object]:
    needs.tools(*needs.TARGET_TOOLS[target])
    env = dict(os.environ, FXC_CACHE_DIR=os.path.join(str(tmp_path), "cache"))
    out: dict[str, object] = {}
    # Counted the second time: the first also builds the parser table (lark: one class more)
    # and fills the dataclass code cache, which every later cold compile finds there.
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", _PROBE, "compile",
                            os.path.join(SAMPLES, sample), "--all", "-T", target, "--no-cache",
                            "-o", os.path.join(str(tmp_path), "out")],
                           env=env, capture_output=True, text=True, timeout=300)
        out = json.loads(r.stdout.strip().splitlines()[-1])
        assert out["rc"] == 0, r.stderr
    return out


def test_a_cold_spirv_compile_invents_no_dataclass_docstring(tmp_path):
    out = _cold_compile(tmp_path, "bloom.fx", "spirv")
    processed = out["processed"]
    assert isinstance(processed, list)
    # the probe sees the command's classes (fxc.diagnostics is the first), not its own
    assert "fxc.program.Program" in processed and "fxc.sema.types.Numeric" in processed
    assert len(processed) <= MAX_PROCESSED, sorted(processed)
    # before: 52 of them had no docstring, and each cost an inspect.signature
    assert out["invented"] == []


def test_a_cold_glsl_compile_invents_no_dataclass_docstring(tmp_path):
    out = _cold_compile(tmp_path, "squarewave.fx", "glsl330")
    processed = out["processed"]
    assert isinstance(processed, list) and len(processed) <= MAX_PROCESSED, sorted(processed)
    assert out["invented"] == []


def test_the_docstrings_do_not_change_what_a_dataclass_is():
    import dataclasses

    from fxc.program import OutputInfo
    from fxc.sema.types import FLOAT, ArrayType, Numeric, VoidType

    a = ArrayType(FLOAT, 4)
    assert a == ArrayType(Numeric("float"), 4) and hash(a) == hash(ArrayType(FLOAT, 4))
    assert repr(a).startswith("ArrayType(elem=Numeric(base='float'")
    assert dataclasses.replace(a, size=2).size == 2
    assert [f.name for f in dataclasses.fields(ArrayType)] == ["elem", "size"]
    assert repr(VoidType()) == "VoidType()" and VoidType() == VoidType()
    o = OutputInfo("o", "COLOR0", "float4")
    assert not hasattr(o, "__dict__") and o.location == 0
    assert repr(o) == "OutputInfo(name='o', semantic='COLOR0', type='float4', location=0)"
    assert ArrayType.__doc__ is not None and not ArrayType.__doc__.startswith("ArrayType(")
