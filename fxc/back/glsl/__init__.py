"""The GLSL writer: one lowered stage (``fxc.ir.stage.StageIR``) -> GLSL 3.30, GLSL 4.50 (for
SPIR-V through glslang) or GLSL ES 3.00 source.

Input:  a ``StageIR`` and a target's options (``names.GLSL330`` / ``GLSL450`` / ``ESSL300``).
Output: GLSL text per stage (``writer``), a linked program of both stages with every name the
        runtime needs (``program.write_program`` / ``lower_pass``).
The writer is a walk over the IR with a namer, one module a concern, in the order data flows:
``namer`` spells the IR's source identities (functions, globals, structs, samplers, interface
variables by semantic) as GLSL names and numbers texture units and varying locations;
``names`` holds dialect options, reserved words and literals; ``types`` declarations and the
explicit form of each implicit conversion; ``flatten`` and ``matrix`` the storage of arrays of
arrays and of row-major matrices; ``lvalue`` stores; ``expr`` and ``calls`` expressions,
intrinsic and method calls; ``stmt`` statements and functions; ``writer`` one stage;
``program`` both stages, linked.
Invariants: the writer never changes the IR it reads (tests/test_architecture.py); this package
imports nothing on import (each caller imports the module it needs, so the cache-hit path
of ``fxc compile`` loads none of it).
"""
