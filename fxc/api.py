"""The public entry points: ``fxc.load`` and ``fxc.compile_pass``.

The pipeline (one direction, see DESIGN.md):
    preprocess -> parse -> check -> effect model -> (lazily, per pass) lower -> emit
Each stage adds to one ``Diagnostics`` sink; ``FxcError`` is raised when errors make the next
stage meaningless. Nothing here prints; the CLI renders diagnostics.

Input:  an effect's source (a path, or its text with ``path=``), defines, include folders and
        ``Limits``; for ``compile_pass``, a ``Compilation``, a technique, a pass and a target.
Output: ``front_end`` -> ``Compilation`` (preprocessed, parsed and checked module with its
        diagnostics); ``load`` -> ``fxc.effect.Effect`` whose ``compile`` lowers a pass on
        first use; ``compile_pass`` -> ``fxc.program.Program`` (kept per pass and target);
        ``emit_target`` -> that pass for any target (SPIR-V, WGSL, MSL: fxc/back/targets.py).
Invariants: this is the runtime's only door into the compiler (tests/test_architecture.py);
        each stage's modules are imported on first use, so a cache hit loads no compiler.
"""
from __future__ import annotations

import os

from fxc.diagnostics import Diagnostics, FxcError
from fxc import reads
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits, limit_hint, looks_like_effect
from fxc.record import Record

TYPE_CHECKING = False
if TYPE_CHECKING:   # annotations only: a cache hit reads sources through here without the model
    from typing import Any

    from fxc.effect.model import Effect
    from fxc.program import Program


class Compilation(Record):
    """Everything the compiler knows about one loaded effect (kept behind ``Effect._compile``).
    A plain record (fxc/record.py): a cache hit imports this module for ``read_source``."""

    __slots__ = ("path", "diagnostics", "limits", "module", "checked", "effect", "programs",
                 "stages", "written")
    path: str
    diagnostics: Diagnostics
    limits: Limits
    module: Any                 # ast.Module
    checked: Any                # check.CheckedModule
    effect: Effect | None
    programs: dict[tuple[str, str, str], Any]
    # fxc.ir.lower's stages lowered so far (passes that share a shader lower it once)
    stages: dict[Any, Any]
    # fxc.back.glsl.program's stages written so far (... and write it once per target)
    written: dict[Any, Any]

    def __init__(self, path: str, diagnostics: Diagnostics, limits: Limits = DEFAULT_LIMITS,
                 module: Any = None, checked: Any = None, effect: Effect | None = None,
                 programs: dict[tuple[str, str, str], Any] | None = None) -> None:
        self.path = path
        self.diagnostics = diagnostics
        self.limits = limits
        self.module = module
        self.checked = checked
        self.effect = effect
        self.programs = {} if programs is None else programs
        self.stages = {}
        self.written = {}


def read_source(source: str | os.PathLike, path: str | None,
                limits: Limits = DEFAULT_LIMITS) -> tuple[str, str]:
    """``source`` is a path to a .fx file unless it contains a newline or ``path`` is given.

    A file is read only up to the ``source-size`` limit (E0119 past it) and refused without
    being quoted when it does not look like HLSL (E0118)."""
    if path is not None or (isinstance(source, str) and ("\n" in source or "{" in source)):
        return str(source), path or "<input>"
    p = os.fspath(source)
    d = Diagnostics()
    try:
        with open(p, encoding="utf-8", errors="surrogateescape") as f:
            text = f.read(limits.source_size + 1)
        reads.note(p)
    except OSError as e:
        d.error("E0001", f"cannot read '{p}': {e.strerror}")
        raise FxcError(d) from None
    except ValueError:  # a NUL byte in the path: no file system can name it
        d.error("E0001", f"cannot read {p!r}: the file name contains a NUL byte")
        raise FxcError(d) from None
    if len(text) > limits.source_size:
        d.error("E0119", f"'{p}' is larger than {limits.source_size} bytes "
                f"({limit_hint('source_size', limits)})")
        raise FxcError(d)
    if not looks_like_effect(text):
        d.error("E0118", f"'{p}' is not an effect source (its contents are not shown)")
        raise FxcError(d)
    return text, p


def front_end(source: str | os.PathLike, *, defines: dict[str, str] | None = None,
              include_dirs: list[str] | tuple[str, ...] = (), path: str | None = None,
              check: bool = True, preprocessed: Any = None,
              limits: Limits = DEFAULT_LIMITS, pack_matrix: str | None = None) -> Compilation:
    """Preprocess, parse and (optionally) type-check; raises FxcError on errors.

    ``preprocessed``: the ``Preprocessed`` result of this very source with these options,
    already made by the caller (``fxc compile`` preprocesses once to make its cache key);
    it must have had no errors. ``limits``: work bounds and the path policy (fxc/limits.py).
    ``pack_matrix``: the default matrix packing (``preprocess.preprocess``'s)."""
    from fxc.front import parse, preprocess
    text, path = read_source(source, path, limits)
    diags = Diagnostics()
    if preprocessed is not None:
        pp = preprocessed
    else:
        pp = preprocess.preprocess(text, path, defines=defines or {},
                                   include_dirs=list(include_dirs), diags=diags, limits=limits,
                                   pack_matrix=pack_matrix)
    diags.source_map = pp.source_map
    if diags.has_errors:
        raise FxcError(diags)
    module = parse.parse(pp, diags, limits=limits)
    if diags.has_errors:
        raise FxcError(diags)
    comp = Compilation(path, diags, limits, module=module)
    if check:
        from fxc.sema import check as checker
        comp.checked = checker.check(module, diags)
        if diags.has_errors:
            raise FxcError(diags)
    return comp


def load(source: str | os.PathLike, *, defines: dict[str, str] | None = None,
         include_dirs: list[str] | tuple[str, ...] = (), path: str | None = None,
         limits: Limits = DEFAULT_LIMITS) -> Effect:
    """Load an effect from a path (or from text, with ``path`` naming it) into an ``Effect``.

    Raises ``FxcError`` (with every diagnostic) on errors; warnings are in
    ``effect_diagnostics(effect)``. ``limits`` bounds the work and the paths (fxc/limits.py).
    """
    comp = front_end(source, defines=defines, include_dirs=include_dirs, path=path,
                     limits=limits)
    effect = build(comp)
    if comp.diagnostics.has_errors:
        raise FxcError(comp.diagnostics)
    return effect


def build(comp: Compilation) -> Effect:
    """Build the Effect model of a checked compilation and wire its lazy ``compile``; errors
    are left in ``comp.diagnostics`` (``load`` raises on them, ``fxc check`` reports them)."""
    from fxc.effect.build import build_effect
    effect = build_effect(comp.module, comp.diagnostics, checked=comp.checked)
    comp.effect = effect
    effect._compile = lambda tech, pass_name, target="glsl330": compile_pass(comp, tech, pass_name, target)
    effect._compilation = comp
    return effect


def compile_all(effect: Effect, target: str = "glsl330") -> int:
    """Compile every pass that has HLSL shaders (asm passes were already warned about);
    errors go to the compilation's diagnostics. Returns the number of passes compiled."""
    compiled = 0
    for tech in effect.techniques:
        for p in tech.passes:
            if p.has_asm:
                continue
            try:
                effect.compile(tech.name, p.name, target)
                compiled += 1
            except FxcError:
                pass
    return compiled


def compile_pass(comp: Compilation, technique: str, pass_name: str, target: str = "glsl330"):
    """Lower and emit one pass (cached per target); raises FxcError on errors."""
    key = (technique, pass_name, target)
    if key not in comp.programs:
        from fxc.back.glsl.program import lower_pass
        diags = Diagnostics(source_map=comp.diagnostics.source_map)
        try:
            program = lower_pass(comp, technique, pass_name, target, diags)
        finally:  # lowering may raise FxcError itself: its diagnostics still belong to the effect
            comp.diagnostics.extend(diags)
        if diags.has_errors:
            raise FxcError(diags)
        comp.programs[key] = program
    return comp.programs[key]


def emit_target(comp: Any, technique: str, pass_name: str, target: str, diags: Diagnostics,
                *, validate: bool = True) -> Program:
    """Compile one pass of ``comp`` (an ``api.Compilation``) for ``target``.

    ``target`` is one of ``fxc.back.targets.TARGETS``; the GLSL comes from ``compile_pass``
    (cached in ``comp``) and ``fxc.back.targets.finish`` makes the target from it. ``validate=False`` skips the glslang check of the GLSL
    targets (SPIR-V and beyond always run the tools, which is how they are made). Raises
    ``FxcError(diags)`` when this call added an error. Typical use (``fxc compile``)::

        effect = fxc.api.load("blur.fx")
        comp = effect._compilation
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        prog = emit_target(comp, "Main", "Blur_Horz", "spirv", d)
        prog.fragment.binary      # the SPIR-V module; prog.fragment.code: its disassembly
        fxc.back.targets.stage_files(prog, "Main.Blur_Horz")   # {'Main.Blur_Horz.frag.spv': b'...', ...}
    """
    from fxc.back.targets import GLSL_SOURCE, TARGETS, finish
    n_errors = len(diags.errors)
    if target not in TARGETS:
        diags.error("E0707", f"unknown target '{target}' (expected one of {', '.join(TARGETS)})")
        raise FxcError(diags)
    glsl = _glsl_program(comp, technique, pass_name, GLSL_SOURCE[target], diags)
    sm = comp.diagnostics.source_map
    files = list(sm.files) if sm is not None else []
    if sm is not None and diags.source_map is None:
        diags.source_map = sm
    program = finish(glsl, target, diags, file=comp.path, files=files, validate=validate)
    if program is None or len(diags.errors) > n_errors:
        raise FxcError(diags)
    return program


def _glsl_program(comp: Any, technique: str, pass_name: str, glsl_target: str,
                  diags: Diagnostics) -> Program:
    try:
        return compile_pass(comp, technique, pass_name, glsl_target)
    except FxcError as e:
        if e.diagnostics is not diags:
            diags.extend(e.diagnostics)
        raise FxcError(diags) from None


def effect_diagnostics(effect: Effect) -> Diagnostics:
    return effect._compilation.diagnostics  # type: ignore[attr-defined]


def technique_diagnostics(effect: Effect, techniques: list[str]) -> Diagnostics:
    """``effect_diagnostics`` less the warnings about what only the other techniques compile
    (fxc/effect/scope.py: ``fxc compile -t``, ``fxc render --technique``)."""
    from fxc.effect.scope import for_techniques
    comp = effect._compilation
    return for_techniques(comp.diagnostics, comp.module, comp.checked, effect, techniques)


def procedural_texture(effect: Effect, name: str) -> tuple[str, list[Any]] | None:
    """The texels of texture ``name`` when its annotations name a fill function (a D3DX
    texture shader, ``string function = "fill_fn"``): (kind, faces) as
    ``fxc.analysis.procedural.Fill`` gives them; None for other textures. Raises ``FxcError``
    (E0618, at the texture) when the fill cannot run."""
    from fxc.analysis import procedural
    tex = effect.texture(name)
    if procedural.fill_function(tex) is None:
        return None
    try:
        f = procedural.fill(effect, tex)
    except procedural.ProceduralError as e:
        from fxc.source import Origin
        diags = Diagnostics()
        loc = tex.location
        diags.error("E0618", str(e), None if loc is None else Origin(loc.file, loc.line, loc.col))
        raise FxcError(diags) from None
    return f.kind, f.faces
