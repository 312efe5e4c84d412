"""One effect -> its output files, in memory: the unit of work of ``fxc compile``.

Input:  an effect path and ``JobOptions`` (target, techniques or one entry point, defines,
        include folders, cache settings).
Output: ``JobResult``: output file name -> bytes (in write order), the path-free manifest of
        its programs, every file the compile read (for depfiles), the rendered diagnostics.
        Never raises ``FxcError``: a failed compile is ``ok=False`` with its diagnostics.

Steps: with the cache on, first the direct-mode lookup (fxc/build/direct.py: the main file's
text and the include lookups an earlier compile recorded, re-checked; a hit needs no
preprocessor); then preprocess once (its text is the cache key's main part) -> cache lookup ->
on a miss: parse, check, build the effect, lower every pass (Python, one after the other),
then run the external tools of all passes (at once, in threads, where each waits on its own
glslangValidator/naga/spirv-cross process; one after the other with glslang in process), then
store the result when the compile had no error (its warnings with it), and the direct record
when a hit could replay it exactly (with the warnings as printed: a hit prints them again,
byte-identical, without the front end).

Invariants:
- Output names: ``<technique>.<pass>.<vert|frag>.<ext>``; with an entry point (``-E``)
  ``<entry>.<vert|frag>.<ext>`` and that one stage only (no default vertex shader is added:
  it was not asked for).
- The result does not depend on the current directory or on how paths were typed: no path
  goes into the files or the programs' manifest (the writer adds the relative source path).
- SPIR-V: the modules are the files; their disassembly is not made (``finish(...,
  disassemble=False)``: nothing here writes it).
"""
from __future__ import annotations

import os

from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits
from fxc.record import Record

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

    from fxc.program import Program

CODES.update({
    "W0701": "glslangValidator not found: the emitted GLSL is not validated",
})

TARGETS = ("glsl330", "glsl450", "essl300", "spirv", "wgsl", "msl")
GLSL_TARGETS = ("glsl330", "glsl450", "essl300")
EXT = {"glsl330": "glsl", "glsl450": "glsl", "essl300": "glsl", "spirv": "spv",
       "wgsl": "wgsl", "msl": "metal"}
# What each target's output depends on (the cache key): libfxcglslang is glslang in process,
# which checks the GLSL and makes the SPIR-V where it is built (fxc/back/tools/glslang_lib.py).
TOOLS = {"glsl330": ("glslangValidator", "libfxcglslang"),
         "glsl450": ("glslangValidator", "libfxcglslang"),
         "essl300": ("glslangValidator", "libfxcglslang"),
         "spirv": ("glslangValidator", "libfxcglslang"),
         "wgsl": ("glslangValidator", "libfxcglslang", "naga"),
         "msl": ("glslangValidator", "libfxcglslang", "spirv-cross")}


def is_profile(target: str) -> bool:
    """Whether -T names a shader profile (ps_3_0, ps_2_a, vs_4_0_level_9_1, cs_5_0, fx_2_0):
    the entry's lowering says which of them fxc can compile (fxc/ir/lower.py). A regular
    expression compiled here, when -E asks: a cache hit of a whole effect imports no ``re``."""
    import re
    return re.match(r"^[a-z]{2}_\d_[0-9a-z_]+$", target) is not None


class JobOptions(Record):
    """What to compile and how (plain records, fxc/record.py: a cache hit imports this module
    and no ``dataclasses``)."""

    __slots__ = ("target", "techniques", "all", "entry", "default_entry", "profile", "defines",
                 "include_dirs", "pack_matrix", "diagnostics_format", "cache", "cache_dir",
                 "limits")
    target: str
    techniques: list[str]
    all: bool
    entry: str | None
    # ``entry`` is fxc.exe's default, main (-T PROFILE without -E): only a missing main's
    # message says so, so it is not in the cache key (a result with an error is never stored)
    default_entry: bool
    profile: str | None                    # with ``entry``: vs_3_0, ps_2_0, ...
    defines: dict[str, str]
    include_dirs: list[str]
    pack_matrix: str | None                # /Zpr, /Zpc: 'row_major' | 'column_major'
    diagnostics_format: str
    cache: bool
    cache_dir: str | None
    # Work bounds and the path policy (fxc/limits.py). In the cache key: a hit must not
    # skip a refusal that tighter limits would make (a result with a diagnostic is never
    # stored, so looser limits never replay one either).
    limits: Limits

    def __init__(self, target: str = "glsl330", techniques: list[str] | None = None,
                 all: bool = False, entry: str | None = None, default_entry: bool = False,
                 profile: str | None = None,
                 defines: dict[str, str] | None = None, include_dirs: list[str] | None = None,
                 pack_matrix: str | None = None, diagnostics_format: str = "caret", cache: bool = True,
                 cache_dir: str | None = None, limits: Limits = DEFAULT_LIMITS) -> None:
        self.target = target
        self.techniques = [] if techniques is None else techniques
        self.all = all
        self.entry = entry
        self.default_entry = default_entry
        self.profile = profile
        self.defines = {} if defines is None else defines
        self.include_dirs = [] if include_dirs is None else include_dirs
        self.pack_matrix = pack_matrix
        self.diagnostics_format = diagnostics_format
        self.cache = cache
        self.cache_dir = cache_dir
        self.limits = limits


class JobResult(Record):
    __slots__ = ("path", "ok", "files", "programs", "deps", "diagnostics", "errors", "warnings",
                 "cached", "entry_points", "single", "programs_json", "resources")
    path: str
    ok: bool
    files: dict[str, bytes]
    programs: list[dict[str, Any]]
    # the programs as the manifest's JSON spells them (manifest.programs_text), when known
    programs_json: str | None
    deps: list[str]
    diagnostics: str
    errors: int
    warnings: int
    cached: bool
    entry_points: int
    single: str | None                     # the one product of an ``-E`` compile
    # the textures' ResourceName files, as the effect spells them: not read by the compile,
    # but the user's files all the same (``--Fe`` never overwrites one: fxc/cli/compile.py)
    resources: list[str]

    def __init__(self, path: str, ok: bool = False, files: dict[str, bytes] | None = None,
                 programs: list[dict[str, Any]] | None = None, deps: list[str] | None = None,
                 diagnostics: str = "", errors: int = 0, warnings: int = 0,
                 cached: bool = False, entry_points: int = 0,
                 single: str | None = None, programs_json: str | None = None,
                 resources: list[str] | None = None) -> None:
        self.path = path
        self.ok = ok
        self.files = {} if files is None else files
        self.programs = [] if programs is None else programs
        self.deps = [] if deps is None else deps
        self.diagnostics = diagnostics
        self.errors = errors
        self.warnings = warnings
        self.cached = cached
        self.entry_points = entry_points
        self.single = single
        self.programs_json = programs_json
        self.resources = [] if resources is None else resources


def _safe(name: str) -> str:
    import re
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "_"


def _warnings(items: list[Any]) -> int:
    """How many of ``items`` are warnings (what -W fails on): a note (W0108, a pragma's
    number fxc has no warning for) is said, but is not a warning of the effect."""
    from fxc.diagnostics import Severity
    return sum(1 for d in items if d.severity is Severity.WARNING)


def _fail(result: JobResult, diags: Diagnostics, fmt: str) -> JobResult:
    result.ok = False
    result.diagnostics = diags.render(fmt)
    result.errors = len(diags.errors)
    result.warnings = _warnings(diags.items)
    return result


def _error(code: str, message: str) -> Diagnostics:
    d = Diagnostics()
    d.error(code, message)
    return d


def compile_effect(path: str, opts: JobOptions) -> JobResult:
    """Compile ``path`` with ``opts``; see the module docstring."""
    result = JobResult(path)
    fmt = opts.diagnostics_format
    why = _not_an_effect(path)
    if why:
        return _fail(result, why, fmt)
    from fxc import api
    try:
        text, _ = api.read_source(path, None, opts.limits)
    except FxcError as e:
        return _fail(result, e.diagnostics, fmt)
    cache: Any = None
    found: Any = None
    key = dkey = ""
    parts: list[str] = []
    if opts.cache:
        from fxc.build import direct
        from fxc.cache import EffectCache, compiler_fingerprint, make_key, tool_fingerprint
        cache = EffectCache(opts.cache_dir) if opts.cache_dir else EffectCache.default()
        parts = [compiler_fingerprint(), tool_fingerprint(TOOLS[opts.target]), opts.target,
                 repr(sorted(opts.defines.items())), repr(opts.techniques), str(opts.all),
                 str(opts.entry), str(opts.profile), repr(opts.limits), str(opts.pack_matrix)]
        # Direct mode (fxc/build/direct.py): the main file's text and the include lookups
        # recorded by an earlier miss, re-checked, name the result without preprocessing.
        dkey = direct.direct_key(make_key, path, text,
                                 [*parts, repr(list(opts.include_dirs))])
        found = direct.lookup(cache, dkey, opts.limits)
        printed = found.replay(fmt) if found is not None else None
        if found is not None and printed is not None:
            hit = cache.get(found.key)
            # the record and the entry agree on how many warnings the compile gave (the
            # text printed is the record's, as the compile printed it: direct.py)
            if hit is not None and len(hit.meta.get("warnings", [])) == found.warnings:
                result.deps = found.deps
                _from_entry(result, hit)
                result.diagnostics, result.warnings = printed, found.warnings
                return result
    pdiags = Diagnostics()
    from fxc.front import preprocess
    recorder: Any = None
    if cache is not None:
        from fxc.build.pp_record import RecordingPreprocessor
        recorder = RecordingPreprocessor(opts.defines, list(opts.include_dirs), pdiags, None,
                                         opts.limits)
    pp = preprocess.preprocess(text, path, defines=opts.defines,
                               include_dirs=list(opts.include_dirs), diags=pdiags,
                               limits=opts.limits, handler=recorder,
                               pack_matrix=opts.pack_matrix)
    result.deps = list(dict.fromkeys(pp.includes or [path]))
    if pdiags.has_errors:
        pdiags.source_map = pp.source_map
        return _fail(result, pdiags, fmt)

    def remember() -> None:
        """The direct entry for this compile, when a hit could replay it exactly (its
        warnings as printed, in this format)."""
        if recorder is not None and recorder.replayable:
            direct.record(cache, dkey, key, result.deps, recorder.roots, recorder.lookups,
                          fmt, result.diagnostics, result.warnings, found)

    if cache is not None:
        key = make_key(*parts, repr(pp.pragmas), pp.text)
        hit = cache.get(key)
        if hit is not None:
            _from_entry(result, hit)
            warnings = unpack_diagnostics(hit.meta.get("warnings", []), result.deps)
            if warnings:
                replay = Diagnostics(source_map=pp.source_map, items=warnings)
                result.diagnostics = replay.render(fmt)
                result.warnings = _warnings(warnings)
            remember()
            return result
    diags = Diagnostics()
    try:
        programs, effect, diags = _compile(path, opts, pp if not pdiags.items else None)
    except FxcError as e:
        return _fail(result, e.diagnostics, fmt)
    _fill(result, programs, effect, opts)
    result.ok = True
    if diags.items:
        result.diagnostics = diags.render(fmt)
        result.warnings = _warnings(diags.items)
    if cache is not None:
        from fxc.cache import Entry
        cache.put(key, Entry(result.files, {
            "programs": result.programs, "programs_json": result.programs_json,
            "entry_points": result.entry_points, "single": result.single,
            "resources": result.resources,
            "warnings": pack_diagnostics(diags.items, result.deps)}))
        remember()
    return result


def _from_entry(result: JobResult, hit: Any) -> JobResult:
    """``result`` filled from a cache entry (its warnings are the caller's)."""
    result.ok, result.cached = True, True
    result.files = hit.files
    result.programs = list(hit.meta.get("programs", []))
    text = hit.meta.get("programs_json")
    result.programs_json = text if isinstance(text, str) else None
    result.entry_points = int(hit.meta.get("entry_points", 0))
    result.single = hit.meta.get("single")
    result.resources = [str(r) for r in hit.meta.get("resources", [])]
    return result


def _pack_origin(o: Any, files: list[str]) -> Any:
    """An Origin as plain data, its file as an index into the files read (so a hit replays
    it with the paths of the run that hits, however they were typed)."""
    if o is None:
        return None
    f: Any = files.index(o.file) if o.file in files else o.file
    return [f, o.line, o.col, _pack_origin(o.expanded_from, files), o.macro]


def _unpack_origin(d: Any, files: list[str]) -> Any:
    from fxc.source import Origin
    if d is None:
        return None
    f, line, col, exp, macro = d
    name = files[f] if isinstance(f, int) and 0 <= f < len(files) else str(f)
    return Origin(name, int(line), int(col), _unpack_origin(exp, files), macro)


def pack_diagnostics(items: list[Any], files: list[str]) -> list[Any]:
    """Warnings as plain data for the cache (a compile with an error is never stored). The
    cache key holds the preprocessed text, so the positions are the same in a run that hits."""
    return [[d.severity.value, d.code, d.message, _pack_origin(d.origin, files), d.end_col,
             [[m, _pack_origin(o, files)] for m, o in d.notes]] for d in items]


def unpack_diagnostics(data: list[Any], files: list[str]) -> list[Any]:
    from fxc.diagnostics import Diagnostic, Severity
    out = []
    for sev, code, message, origin, end_col, notes in data:
        out.append(Diagnostic(Severity(sev), code, message, _unpack_origin(origin, files),
                              end_col, tuple((m, _unpack_origin(o, files)) for m, o in notes)))
    return out


def _not_an_effect(path: str) -> Diagnostics | None:
    """E0001 for input that is plainly not an effect (a scene, binary, UTF-16); None for one
    to compile."""
    from fxc.limits import not_an_effect
    why = not_an_effect(path)
    return _error("E0001", why) if why else None


def _validate(target: str, diags: Diagnostics) -> bool:
    """False (after one W0701) when GLSL output cannot be validated for lack of glslang
    (glslang in process checks every GLSL target: fxc/back/tools/glslang_lib.py)."""
    if target not in GLSL_TARGETS:
        return True
    # glslang in process first: where it is built, no search of PATH for the binary
    from fxc.back.tools.glslang import in_process
    from fxc.back.tools.locate import find_tool, missing_message
    if in_process() is not None or find_tool("glslangValidator") is not None:
        return True
    diags.warning("W0701", missing_message("glslangValidator") + "; the GLSL is written "
                  "without validation")
    return False


def _compile(path: str, opts: JobOptions, pp: Any) -> tuple[list[Program], Any, Diagnostics]:
    """The programs, the effect model (None with an entry point) and every warning; raises
    FxcError with every error of every pass."""
    from fxc import api
    from fxc.back.targets import GLSL_SOURCE, finish
    if opts.target in GLSL_SOURCE:
        # glslang will check the GLSL or make SPIR-V from it: glslang in process builds its
        # built-in tables meanwhile (a thread)
        from fxc.back.tools.glslang import warm_up
        warm_up(GLSL_SOURCE[opts.target])
    comp = api.front_end(path, defines=opts.defines, include_dirs=opts.include_dirs,
                         preprocessed=pp, limits=opts.limits, pack_matrix=opts.pack_matrix)
    sm = comp.diagnostics.source_map
    files = list(sm.files) if sm is not None else []
    target = opts.target
    warn = Diagnostics(source_map=sm)
    validate = _validate(target, warn)
    if opts.entry:
        from fxc.back.glsl.program import lower_entry
        profile = opts.profile or ""
        d = Diagnostics(source_map=sm)
        glsl = lower_entry(comp, opts.entry, profile, GLSL_SOURCE[target], d, default_vs=False,
                           default_entry=opts.default_entry)
        prog = finish(glsl, target, d, file=comp.path, files=files, validate=validate,
                      disassemble=False)
        if prog is None or d.has_errors:
            d.extend(warn)
            raise FxcError(d)
        warn.extend(comp.diagnostics)
        warn.extend(d)
        return [prog], None, warn
    effect = api.build(comp)
    if comp.diagnostics.has_errors:
        raise FxcError(comp.diagnostics)
    have = [t.name for t in effect.techniques]
    if not have:
        # the effect's own lack, so at its top (as E0503's missing main and check's W0315):
        # a JSON diagnostic then has a location, a caret format line its file:1:1
        from fxc.source import Origin
        d = Diagnostics(source_map=sm)
        d.error("E0502", f"'{path}' has no technique to compile (an effect needs a "
                         "'technique Name { pass P { ... } }' block)", Origin(path, 1, 1))
        raise FxcError(d)
    names = have if opts.all or not opts.techniques else list(opts.techniques)
    for tname in names:
        if tname not in have:
            raise FxcError(_error("E0502", f"no technique '{tname}' (have: {', '.join(have)})"))
    # Lowering is Python: one pass after the other. The tools then run for all passes at once.
    jobs: list[tuple["Program | None", Diagnostics]] = []
    for tname in names:
        for p in effect.technique(tname).passes:
            if opts.all and p.has_asm:
                continue      # asm shaders: W0580 said this pass cannot run; --all goes on
            d = Diagnostics(source_map=sm)
            try:
                jobs.append((api.compile_pass(comp, tname, p.name, GLSL_SOURCE[target]), d))
            except FxcError as e:
                d.extend(e.diagnostics)
                jobs.append((None, d))

    def tool_step(job: "tuple[Program | None, Diagnostics]") -> "Program | None":
        glsl, d = job
        if glsl is None:
            return None
        return finish(glsl, target, d, file=comp.path, files=files, validate=validate,
                      disassemble=False)

    # Threads only where a tool step waits on a process (naga, spirv-cross; glslangValidator
    # without glslang in process): the in-process glslang runs one call at a time under its
    # lock, so a pool there would only add its start-up (concurrent.futures imports logging).
    from fxc.back.tools.glslang import in_process
    processes = target in ("wgsl", "msl") or (validate and in_process() is None)
    workers = min(len(jobs), os.cpu_count() or 1, 8) if processes else 1
    if workers > 1:
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(max_workers=workers) as pool:
            done = list(pool.map(tool_step, jobs))
    else:
        done = [tool_step(j) for j in jobs]
    # Diagnostics: the effect's own (warnings), then each pass's, in pass order, once each.
    all_d = Diagnostics(source_map=sm)
    # -t: what the techniques compiled reach, as fxc.exe says (fxc/effect/scope.py)
    from fxc.effect.scope import for_techniques
    all_d.extend(for_techniques(comp.diagnostics, comp.module, comp.checked, effect, names))
    for _, d in jobs:
        all_d.extend(d)
    all_d.extend(warn)
    if all_d.has_errors or any(p is None for p in done):
        if not all_d.has_errors:
            all_d.error("E0000", "a pass failed without a diagnostic")
        raise FxcError(all_d)
    return [p for p in done if p is not None], effect, all_d


def _fill(result: JobResult, programs: list[Program], effect: Any, opts: JobOptions) -> None:
    from fxc.build.manifest import program_entry, programs_text
    ext = EXT[opts.target]
    entries: set[tuple[str, str]] = set()
    for prog in programs:
        base = _safe(prog.pass_name) if opts.entry else \
            f"{_safe(prog.technique or 'entry')}.{_safe(prog.pass_name)}"
        names: dict[str, str] = {}
        for st, suffix in ((prog.vertex, "vert"), (prog.fragment, "frag")):
            if st is None:
                continue
            name = f"{base}.{suffix}.{ext}"
            data = st.binary if st.binary is not None and opts.target == "spirv" \
                else st.code.encode("utf-8")
            result.files[name] = data
            names[st.stage] = name
            entries.add((st.stage, st.entry))
        result.programs.append(program_entry(prog, effect, names))
    result.programs_json = programs_text(result.programs)
    result.resources = [t.resource_name for t in getattr(effect, "textures", ())
                        if t.resource_name]
    result.entry_points = len(entries)
    if opts.entry and len(result.files) == 1:
        result.single = next(iter(result.files))
