"""Runs parsed shader_test files: compile with fxc, draw on moderngl, probe with ULP compares.

Input:  ``ShaderTestFile``s, the shader models to run (2.0, 3.0, 4.0), a ``CompileFn`` (by
        default fxc's own: front end + ``fxc.back.glsl.program.lower_entry``) and a ``GLBackend``.
Output: one ``CaseResult`` per [test] block per shader model, plus one per shader section that
        must be rejected (``fail``) or that no [test] block uses (it must still compile).
Invariants:
- The whole file runs once per shader model, in order, as vkd3d's shader_runner does: state
  (shaders, samplers, srvs, constants, the render target) carries over between [test] blocks.
- Markers describing another implementation (``todo``, ``bug``) are ignored; ``fail(cond)``
  means our compiler must reject the shader; ``notimpl`` means d3dcompiler does not implement
  it, so its tests are skipped; ``if(cond)`` lines run only when cond holds.
- An exception inside one case never stops the run: it becomes an ``error`` result carrying the
  message. A file that does not parse is one ``error`` result.
- Position-independent pixel shaders (no VPOS/SV_Position/TEXCOORD/derivatives, default vertex
  shader) render to a 4x4 target (every pixel alike) and probe coordinates are scaled; otherwise
  the target is 640x480. A small target grows to full size when needed (its pixels spread out);
  once full size it stays, so content carried between draws is never lost.
"""
from __future__ import annotations

import re
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

import numpy as np

from fxc.analysis import ulp
from fxc.conformance.conditions import Env
from fxc.conformance.errors import CannotRun, DrawFailed, GLRejected
from fxc.conformance.parser import (RT_HEIGHT, RT_WIDTH, SHADER_STAGES, Broken, DrawQuad, Other,
                                    Probe, Require, Sampler, Shader, ShaderTestFile,
                                    ShaderTestSyntaxError, Srv, Test, Uniform, Unsupported,
                                    parse_file, take_qualifiers)
from fxc.conformance.registers import ConstantFile, implicit_registers, sampler_slots

SMALL = 4
DEFAULT_MODELS = (2.0, 3.0, 4.0)   # SM4 support reaches our whole suite
# Sections that change what a draw does: tests after them are skipped (we cannot honour them).
# [uav N] and [rtv N] for N > 0 only add outputs (their probes are skipped); [rtv 0] is ours
# when it is the default target (_default_rtv).
_DRAW_SECTIONS = ("rtv", "dsv", "vb", "input layout", "hull shader", "domain shader",
                  "geometry shader")
# [rtv 0] formats our RGBA32F target stands for: fxc writes an integer output as its value, so
# an i32/u32 probe reads the value (exact up to 2^24, as float32 holds it).
_RTV_FORMATS = ("r32g32b32a32-float", "r32g32b32a32-sint", "r32g32b32a32-uint")
# The default vertex stage feeds TEXCOORDn with the D3D texture coordinate of the position.
_POSITION_RE = re.compile(r"\b(vpos|sv_position|position\d*|texcoord\d*|ddx\w*|ddy\w*|fwidth)\b",
                          re.I)


class CompileRejected(Exception):
    """The compiler rejected the shader (the normal way to fail); ``str()`` is the diagnostics."""


CompileFn = Callable[[str, str, str, tuple[str, ...]], Any]   # (source, path, profile, options)
# Called before each section runs: (shader model, index of the section in the file). A worker
# process reports it to its parent, which then knows which case was running if the worker dies.
SectionHook = Callable[[float, int], None]
# Sections not to run, (shader model, section index) -> the reason: the parent of a worker that
# died in them. Each becomes one ``error`` result; the rest of the file runs as usual.
Poison = dict[tuple[float, int], str]
GL_REJECTED = "internal error in the GLSL writer (fxc.back.glsl.writer): the GL driver rejects the " \
              "emitted shader: "


@dataclass(slots=True)
class ProbeFailure:
    line: int
    text: str
    x: int
    y: int
    expected: tuple[float, ...]
    got: tuple[float, ...]
    ulps: int
    distance: int

    def to_json(self) -> dict:
        def f(v: float) -> float | str:
            return v if np.isfinite(v) else repr(float(v))
        return {"line": self.line, "probe": self.text, "x": self.x, "y": self.y,
                "expected": [f(v) for v in self.expected], "got": [f(v) for v in self.got],
                "ulps": self.ulps, "distance": self.distance}


@dataclass(slots=True)
class CaseResult:
    file: str
    line: int
    sm: float
    kind: str                     # 'test' (a [test] block) or 'compile' (a shader section)
    status: str                   # 'pass', 'fail', 'skip', 'error'
    reason: str = ""              # why skipped / what failed / the error message
    failures: list[ProbeFailure] = field(default_factory=list)

    @property
    def key(self) -> str:
        """Stable id used by EXPECTED_FAILURES.txt: ``file.shader_test:LINE:smX.Y``."""
        return f"{self.file.replace(chr(92), '/').rsplit('/', 1)[-1]}:{self.line}:sm{self.sm:.1f}"

    def to_json(self) -> dict:
        return {"file": self.file, "line": self.line, "sm": self.sm, "kind": self.kind,
                "status": self.status, "reason": self.reason, "id": self.key,
                "failures": [f.to_json() for f in self.failures]}


def profile_for(stage: str, sm: float) -> str:
    prefix = {"pixel": "ps", "vertex": "vs"}[stage]
    major, minor = str(f"{sm:.1f}").split(".")
    return f"{prefix}_{major}_{minor}"


def fxc_compile(source: str, path: str, profile: str, options: tuple[str, ...]) -> Any:
    """Compile entry ``main`` with fxc for ``profile``; raise CompileRejected on errors."""
    from fxc import api
    from fxc.diagnostics import Diagnostics, FxcError
    from fxc.back.glsl import program as lower
    try:
        comp = api.front_end(source, path=path, check=True)
        diags = Diagnostics(source_map=comp.diagnostics.source_map)
        program = lower.lower_entry(comp, "main", profile, "glsl330", diags, default_vs=True)
        if diags.has_errors:
            raise FxcError(diags)
    except FxcError as e:
        raise CompileRejected(e.diagnostics.render("caret")) from None
    return program


def shader_text(sec: Shader, path: str, options: tuple[str, ...]) -> str:
    """The shader with a ``#line`` so diagnostics point into the .shader_test file."""
    head = ""
    if "row-major" in options:
        head += "#pragma pack_matrix(row_major)\n"
    elif "column-major" in options:
        head += "#pragma pack_matrix(column_major)\n"
    return f'{head}#line {sec.source_line} "{path}"\n{sec.source}'


@dataclass(slots=True)
class _Stage:
    section: Shader
    expect: str                   # 'ok', 'fail', 'notimpl', 'unavailable' (see ``why``)
    program: Any = None
    error: str | None = None      # rejected: the diagnostics
    crash: str | None = None      # the compiler raised something else
    used: bool = False
    why: str = ""                 # 'unavailable': why the runner cannot use this stage


@dataclass(slots=True)
class _State:
    sm: float
    env: Env
    skip: str | None = None       # from [require]
    options: tuple[str, ...] = ()
    stages: dict[str, _Stage] = field(default_factory=dict)
    samplers: dict[int, Sampler] = field(default_factory=dict)
    srvs: dict[int, Srv] = field(default_factory=dict)
    constants: ConstantFile = field(default_factory=ConstantFile)
    blocked: str | None = None    # an unsupported section that changes drawing
    unusable: dict[str, str] = field(default_factory=dict)  # 'srv 3' -> why draws cannot run
    image: np.ndarray | None = None
    scale: tuple[float, float] = (1.0, 1.0)


def _holds(quals, name: str, env: Env) -> bool:
    return any(q.name == name and q.cond.holds(env) for q in quals)


def _if_ok(quals, env: Env) -> bool:
    return all(q.cond.holds(env) for q in quals if q.name == "if")


class Runner:
    def __init__(self, compile_fn: CompileFn | None = None, backend: Any = None,
                 models: Iterable[float] = DEFAULT_MODELS, tags: Iterable[str] = ()) -> None:
        self.compile_fn = compile_fn or fxc_compile
        self._backend = backend
        self.models = tuple(models)
        self.extra_tags = frozenset(tags)

    @property
    def backend(self):
        if self._backend is None:
            from fxc.conformance.gl import GLBackend
            self._backend = GLBackend()
        return self._backend

    # --- files ---------------------------------------------------------------------------
    def run_path(self, path: str, poison: Poison | None = None,
                 on_section: SectionHook | None = None) -> list[CaseResult]:
        try:
            f = parse_file(path, strict=False)    # a bad section is its own error
        except ShaderTestSyntaxError as e:
            return [CaseResult(path, e.line, 0.0, "file", "error", f"syntax: {e.message}")]
        except OSError as e:
            return [CaseResult(path, 0, 0.0, "file", "error", f"cannot read: {e.strerror}")]
        if not f.sections:
            # e.g. an .fx or an empty file passed by mistake: "0 tests, exit 0" would hide it.
            return [CaseResult(path, 1, 0.0, "file", "error",
                               "no shader or [test] sections: not a shader_test file")]
        return self.run_file(f, poison, on_section)

    def run_file(self, f: ShaderTestFile, poison: Poison | None = None,
                 on_section: SectionHook | None = None) -> list[CaseResult]:
        out: list[CaseResult] = []
        for sm in self.models:
            out += self.run_model(f, sm, poison, on_section)
        return out

    def run_model(self, f: ShaderTestFile, sm: float, poison: Poison | None = None,
                  on_section: SectionHook | None = None) -> list[CaseResult]:
        tags = set(self.extra_tags) | {"glsl", "opengl"}
        try:
            tags |= set(getattr(self.backend, "tags", ()))
        except Exception:   # no GL context: every draw fails later, with the reason
            pass
        st = _State(sm, Env(sm, frozenset(tags)))
        out: list[CaseResult] = []
        for index, sec in enumerate(f.sections):
            kind = "test" if isinstance(sec, Test) else "compile"
            if poison and (sm, index) in poison:
                out.append(CaseResult(f.path, sec.line, sm, kind, "error", poison[(sm, index)]))
                old = st.stages.pop(sec.stage, None) if isinstance(sec, Shader) else None
                if old is not None:           # later draws must not use the stage before it
                    self._retire(f, old, st, out)
                continue
            if on_section is not None:
                on_section(sm, index)
            try:
                self._section(f, sec, st, out)
            except Exception as e:  # isolation: one broken case never stops the run
                out.append(CaseResult(f.path, sec.line, sm, kind, "error", _crash(e)))
        for stage in st.stages.values():
            self._retire(f, stage, st, out)
        return out

    # --- sections ------------------------------------------------------------------------
    def _section(self, f: ShaderTestFile, sec, st: _State, out: list[CaseResult]) -> None:
        if isinstance(sec, Require):
            st.skip, st.options = _require_skip(sec, st.sm), sec.options
        elif isinstance(sec, Shader):
            self._shader(f, sec, st, out)
        elif isinstance(sec, Sampler):
            st.samplers[sec.index] = sec
            st.unusable.pop(f"sampler {sec.index}", None)
        elif isinstance(sec, Srv):
            st.srvs[sec.index] = sec
            st.unusable.pop(f"srv {sec.index}", None)
        elif isinstance(sec, Broken):
            self._broken(f, sec, st, out)
        elif isinstance(sec, Unsupported):
            if sec.name == "rtv 0" and _default_rtv(sec):
                pass
            elif sec.name.startswith(_DRAW_SECTIONS) and not re.fullmatch(r"rtv [1-9]\d*",
                                                                          sec.name):
                st.blocked = sec.name
            elif st.skip is None and not sec.name.startswith(("uav", "rtv")):
                out.append(CaseResult(f.path, sec.line, st.sm, "compile", "skip",
                                      f"unsupported section [{sec.name}]"))
        elif isinstance(sec, Test):
            out.append(self._test(f, sec, st))

    def _broken(self, f: ShaderTestFile, sec: Broken, st: _State, out: list[CaseResult]) -> None:
        """A section that did not parse: its error, and what depends on it cannot run."""
        why = f"[{sec.name}] at line {sec.line} did not parse"
        out.append(CaseResult(f.path, sec.line, st.sm, "test" if sec.name == "test" else "compile",
                              "error", f"syntax: line {sec.error_line}: {sec.message}"))
        words = sec.name.split()
        if len(words) >= 2 and words[1] == "shader" and words[0] in SHADER_STAGES:
            self._unavailable(f, Shader(sec.line, words[0], (), "", sec.line + 1), why, st, out)
        elif words[:1] in (["srv"], ["sampler"]):
            st.unusable[sec.name] = why
        elif words == ["require"]:
            st.skip = why

    def _unavailable(self, f: ShaderTestFile, sec: Shader, why: str, st: _State,
                     out: list[CaseResult]) -> None:
        """A stage the runner cannot build: draws that would use it are skipped with ``why``."""
        old = st.stages.pop(sec.stage, None)
        if old is not None:
            self._retire(f, old, st, out)
        st.stages[sec.stage] = _Stage(sec, "unavailable", why=why)

    def _shader(self, f: ShaderTestFile, sec: Shader, st: _State, out: list[CaseResult]) -> None:
        if sec.stage == "effect":   # standalone (fx_2_0 compile checks): not ours to run
            if st.skip is None:
                out.append(CaseResult(f.path, sec.line, st.sm, "compile", "skip",
                                      "unsupported section [effect]"))
            return
        if sec.form:
            why = f"{sec.stage} shader given as {sec.form} bytecode (the runner compiles HLSL)"
            if sec.stage in ("pixel", "vertex"):
                self._unavailable(f, sec, why, st, out)
            if st.skip is None:
                out.append(CaseResult(f.path, sec.line, st.sm, "compile", "skip", why))
            return
        if sec.stage == "compute":  # only dispatches use it (and they are skipped)
            if st.skip is None:
                out.append(CaseResult(f.path, sec.line, st.sm, "compile", "skip",
                                      "compute shaders are not run"))
            return
        if sec.stage not in ("pixel", "vertex"):
            st.blocked = f"{sec.stage} shader"
            return
        old = st.stages.pop(sec.stage, None)
        if old is not None:
            self._retire(f, old, st, out)
        if st.skip is not None:
            return
        expect = ("fail" if _holds(sec.qualifiers, "fail", st.env) else
                  "notimpl" if _holds(sec.qualifiers, "notimpl", st.env) else "ok")
        stage = _Stage(sec, expect)
        try:
            stage.program = self.compile_fn(shader_text(sec, f.path, st.options), f.path,
                                            profile_for(sec.stage, st.sm), st.options)
        except CompileRejected as e:
            stage.error = str(e)
        except Exception as e:
            stage.crash = _crash(e)
        st.stages[sec.stage] = stage
        if expect == "fail":
            out.append(self._fail_case(f, stage, st))

    def _fail_case(self, f: ShaderTestFile, stage: _Stage, st: _State) -> CaseResult:
        line = stage.section.line
        if stage.crash:
            return CaseResult(f.path, line, st.sm, "compile", "error", stage.crash)
        if stage.error is not None:
            return CaseResult(f.path, line, st.sm, "compile", "pass", "rejected as expected")
        return CaseResult(f.path, line, st.sm, "compile", "fail",
                          "shader compiled but D3D rejects it (marked fail)")

    def _retire(self, f: ShaderTestFile, stage: _Stage, st: _State, out: list[CaseResult]) -> None:
        """A shader no [test] used must still compile (vkd3d checks every shader section)."""
        if stage.used or stage.expect != "ok":
            return
        line = stage.section.line
        if stage.crash:
            out.append(CaseResult(f.path, line, st.sm, "compile", "error", stage.crash))
        elif stage.error is not None:
            out.append(CaseResult(f.path, line, st.sm, "compile", "fail",
                                  "rejected a valid shader:\n" + stage.error))
        else:
            out.append(CaseResult(f.path, line, st.sm, "compile", "pass"))

    # --- [test] ----------------------------------------------------------------------------
    def _test(self, f: ShaderTestFile, sec: Test, st: _State) -> CaseResult:
        def result(status: str, reason: str = "", failures=None) -> CaseResult:
            return CaseResult(f.path, sec.line, st.sm, "test", status, reason, failures or [])

        if st.skip is not None:
            return result("skip", st.skip)
        if st.blocked:
            return result("skip", f"unsupported section [{st.blocked}]")
        live = [d for d in sec.directives if _if_ok(d.qualifiers, st.env)]
        for d in live:
            if isinstance(d, Other):
                word = take_qualifiers(d.text, ("todo", "bug", "if"))[1].split()[0]
                return result("skip", f"unsupported directive '{word}'")
            if isinstance(d, Probe) and d.target != "rtv 0":
                return result("skip", f"unsupported probe target '{d.target}'")
        if st.unusable and any(isinstance(d, DrawQuad) for d in live):
            return result("skip", next(iter(st.unusable.values())))
        draws = any(isinstance(d, DrawQuad) for d in live)
        stages = st.stages
        if draws:
            if "pixel" not in stages:
                return result("skip", "draw without a pixel shader")
            for s in stages.values():
                s.used = True
                if s.expect == "unavailable":
                    return result("skip", s.why)
                if s.expect == "fail":
                    return result("skip", "shader expected to fail compilation")
                if s.expect == "notimpl":
                    return result("skip", "shader marked notimpl (d3dcompiler rejects it)")
            for s in stages.values():
                if s.crash:
                    return result("error", f"{s.section.stage} shader: {s.crash}")
                if s.error is not None:
                    return result("fail", f"{s.section.stage} shader (line {s.section.line}) "
                                  f"was rejected:\n{s.error}")
        failures: list[ProbeFailure] = []
        try:
            for d in live:
                if isinstance(d, Uniform):
                    st.constants.write(d.offset, d.words())
                elif isinstance(d, DrawQuad):
                    self._draw(st)
                elif isinstance(d, Probe):
                    if st.image is None:
                        return result("error", f"line {d.line}: probe before any draw")
                    pf = _probe(d, st)
                    if pf is not None:
                        failures.append(pf)
        except GLRejected as e:
            return result("error", GL_REJECTED + str(e))
        except DrawFailed as e:
            return result("fail", f"draw failed: {e}")
        except CannotRun as e:
            return result("skip", str(e))
        if failures:
            return result("fail", f"{len(failures)} probe(s) failed", failures)
        return result("pass")

    def _draw(self, st: _State) -> None:
        ps = st.stages["pixel"]
        vs = st.stages.get("vertex")
        exact = vs is not None or bool(_POSITION_RE.search(ps.section.source))
        if st.image is not None and st.image.shape[:2] == (RT_HEIGHT, RT_WIDTH):
            exact = True         # once full size, stay: the content may vary per pixel
        w, h = (RT_WIDTH, RT_HEIGHT) if exact else (SMALL, SMALL)
        if st.image is not None and st.image.shape[:2] != (h, w):
            # small -> full: every pixel of a small target is alike, so spread it out
            sh, sw = st.image.shape[:2]
            st.image = st.image[(np.arange(h) * sh) // h][:, (np.arange(w) * sw) // w]
        slots: dict[str, tuple[int, int]] = {}
        for stage in (ps, vs):
            if stage is not None:
                prog = stage.program
                code = "\n".join(x.code for x in (prog.fragment, prog.vertex) if x is not None)
                implicit = implicit_registers(prog.samplers, code, st.sm,
                                              stage.section.source)
                for info in prog.samplers:
                    slots.setdefault(info.name, sampler_slots(info, stage.section.source, st.sm,
                                                              implicit.get(info.name)))
        st.image = self.backend.draw(vs.program if vs else None, ps.program, st.constants, st.sm,
                                     st.samplers, st.srvs, (w, h), st.image, slots,
                                     tuple(shader_text(x.section, "", st.options)
                                           for x in (ps, vs) if x is not None))
        st.scale = (w / RT_WIDTH, h / RT_HEIGHT)


def _default_rtv(sec: Unsupported) -> bool:
    """``[rtv 0]`` describing a target ours stands for: 2D 640x480, four 32-bit channels."""
    fmt = size = None
    for text in sec.body:
        if text.startswith("format"):
            fmt = "-".join(text[len("format"):].split())
        elif text.startswith("size"):
            size = re.sub(r"\s+", "", text[len("size"):])
        else:
            return False
    return fmt in _RTV_FORMATS and size in (None, f"(2d,{RT_WIDTH},{RT_HEIGHT})")


def _require_skip(req: Require, sm: float) -> str | None:
    if req.min_sm is not None and sm < req.min_sm:
        return f"needs shader model >= {req.min_sm:g}"
    if req.max_sm is not None and sm >= req.max_sm:
        return f"needs shader model < {req.max_sm:g}"
    if req.unknown:
        return f"unsupported requirement '{req.unknown[0]}'"
    return None


def _probe(d: Probe, st: _State) -> ProbeFailure | None:
    img = st.image
    assert img is not None
    sx, sy = st.scale
    l, t, r, b = d.rect
    if not (0 <= l < r <= RT_WIDTH and 0 <= t < b <= RT_HEIGHT):
        raise ValueError(f"line {d.line}: probe rectangle {d.rect} is outside the "
                         f"{RT_WIDTH}x{RT_HEIGHT} target")
    h, w = img.shape[:2]
    x0, y0 = int(l * sx), int(t * sy)
    x1, y1 = max(int(np.ceil(r * sx)), x0 + 1), max(int(np.ceil(b * sy)), y0 + 1)
    region = img[y0:min(y1, h), x0:min(x1, w)]
    n = len(d.values)
    expected = np.array(d.values, dtype=np.float32)
    got = region[..., :n]
    dist = ulp.distance(np.broadcast_to(expected, got.shape), got)
    per_pixel = dist.max(axis=-1) if dist.size else dist
    bad = np.argwhere(per_pixel > d.ulps)
    if not len(bad):
        return None
    py, px = bad[0]
    # On a scaled (position-independent) target every pixel is alike: report the probe's own.
    gx, gy = (x0 + px, y0 + py) if (sx, sy) == (1.0, 1.0) else (l, t)
    return ProbeFailure(d.line, d.text, int(gx), int(gy), tuple(float(v) for v in expected),
                        tuple(float(v) for v in got[py, px]), d.ulps, int(per_pixel[py, px]))


def _crash(e: BaseException) -> str:
    tb = traceback.extract_tb(e.__traceback__)
    where = f" at {tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno}" if tb else ""
    return f"{type(e).__name__}: {e}{where}"
