"""``fxc conformance``: run vkd3d-style ``.shader_test`` files against fxc's compiler.

Pipeline: parser (the format) -> runner (per shader model: compile with fxc.back.glsl.program.lower_entry,
draw with gl.GLBackend on moderngl, probe with ulp) -> report (rich table, JSON) -> cli.
conditions evaluates ``sm<4``-style qualifiers; registers maps the flat constant file of
``uniform <offset>`` lines onto the compiler's UniformInfo registers. The suite lives in
tests/conformance/ (with EXPECTED_FAILURES.txt), checked by tests/conformance/test_conformance_suite.py.
"""
