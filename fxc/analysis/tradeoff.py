"""``fxc tradeoff``: error against GPU time over the variants of a technique.

Input:  an effect (.fx: a post-process effect on an input image, or an object effect on the
        default sphere) or a scene (.toml), the ``--vary`` axes (``fxc.analysis.variants``),
        the number of timed renders per variant, the output size, a device preference.
Output: ``TradeoffReport``: one ``Row`` per variant (its settings, the median and every sample
        of its GPU time, its error against the reference image: max abs, RMS, PSNR, worst
        pixel) sorted by time, the Pareto front marked; ``to_json()``.

Invariants:
- Every variant renders in a fresh ``Runtime`` on the one shared GL context (its effects are
  compiled with the variant's macros and render-target edits; parameters are set as
  ``fxc render --set`` sets them), once untimed (programs link, drivers compile lazily), then
  ``reps`` times, the variants in turn (round robin: a change of load hits all alike). A render's time is the sum of its GPU timer queries (``GL_TIME_ELAPSED``,
  one per technique run: ``Runtime.timer_query``); the reported time is the median of the
  ``reps`` renders. Wall-clock time is never used; a device without timer queries is an error
  (E0576).
- The output is read from a float frame buffer (A32B32G32R32F unless the scene names a format),
  so the final 8-bit write does not hide or add error; render targets keep their declared
  formats.
- The reference image is the float64 evaluation of the most accurate variant
  (``variants.best_index``) by ``fxc.analysis.reference`` (ideal targets: each target's range,
  no rounding; the same frame-buffer format and clear colour as the GPU run; derivatives and
  texture levels of detail from 2x2 quads) where the subject is one post-process effect on an
  input image, or a scene of one object (its mesh, world, camera, lights, textures, clear
  colour: pom.toml); only a scene of several effects, which the reference does not compose,
  is compared with that variant's own GPU image, and ``reference`` says "gpu" so the report
  never passes one for the other.
- Errors are over every channel of every pixel; PSNR is against a peak of 1.0.
- With ``precision`` varied and a float64 reference, every variant also gets its own reference
  image evaluated at its precision (float64 for ``float``, real fp16 for ``half``:
  ``fxc.analysis.fp16``) compared with the most accurate variant's float64 image
  (``Row.ref_max_abs``/``ref_rms``): the error of its settings and of fp16 arithmetic, without
  the device's. It shows fp16's cost on devices that compute mediump as float32 (llvmpipe and
  most desktop GPUs), where the GPU column cannot; it is 0 for the most accurate variant.
"""
from __future__ import annotations

import dataclasses
import os
import statistics
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from fxc.analysis.variants import (Axis, Variant, best_index, expand, param_value, pareto_front,
                                   parse_vary, vary_error)
from fxc.effect.model import Effect
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits
from fxc.runtime.errors import error

METRICS = ("rms", "max")
FRAME_FORMAT = "A32B32G32R32F"     # the output is read unquantised (module docstring)


@dataclass(slots=True)
class Row:
    label: str
    settings: dict[str, str]
    time_ms: float                       # median of the samples
    samples_ms: list[float]
    queries: int                         # timer queries read for the samples (one per run of
                                         # a technique: several in a scene)
    max_abs: float
    rms: float
    psnr: float
    worst: dict[str, Any]                # pixel (x, y from the top-left), channel, gpu, reference
    best: bool = False                   # the most accurate variant (the reference's)
    pareto: bool = False
    # The variant's own reference (float64, or fp16 for precision=half) against the best's
    # float64 image (module docstring); None unless precision is varied.
    ref_max_abs: float | None = None
    ref_rms: float | None = None

    def error(self, metric: str) -> float:
        return self.rms if metric == "rms" else self.max_abs

    def to_json(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        d["psnr"] = None if not np.isfinite(self.psnr) else self.psnr
        return d


@dataclass(slots=True)
class TradeoffReport:
    path: str
    technique: str
    size: tuple[int, int]
    device: str
    reps: int
    metric: str
    reference: str                       # 'float64' | 'gpu'
    best: str                            # label of the most accurate variant
    axes: list[dict[str, Any]]
    rows: list[Row] = field(default_factory=list)    # sorted by time
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "technique": self.technique, "size": list(self.size),
                "device": self.device, "reps": self.reps, "metric": self.metric,
                "reference": self.reference, "best": self.best, "axes": self.axes,
                "variants": [r.to_json() for r in self.rows], "notes": self.notes}


@dataclass(slots=True)
class Subject:
    """What is varied: the scene that renders it and the one effect the axes apply to."""
    scene: Any                           # fxc.runtime.scene.Scene
    effect_path: str                     # absolute path of the varied effect
    effect: Effect                       # loaded with the base defines (axes resolve on it)
    technique: str | None
    input: np.ndarray | None
    post_only: bool                      # one post-process effect on an input image


def load_subject(path: str, technique: str | None, *, defines: dict[str, str] | None = None,
                 include_dirs: Sequence[str] = (), input_image: str | None = None,
                 limits: Limits = DEFAULT_LIMITS) -> Subject:
    from fxc import api
    from fxc.runtime.scene import PostEffect, default_scene, load_scene
    defines = dict(defines or {})
    if path.lower().endswith(".toml"):
        scene = load_scene(path)
        entries: list[Any] = [*scene.post, *scene.objects]
        if not entries:
            raise error("E0576", f"{path}: the scene has no effect to vary")
        loaded = []
        for e in entries:
            eff = api.load(scene.rel(e.effect), defines={**e.defines, **defines} or None,
                           include_dirs=[scene.rel(d) for d in scene.include_dirs]
                           + list(include_dirs), limits=limits)
            loaded.append((e, eff))
        pick = next(((e, eff) for e, eff in loaded
                     if technique is None or any(t.name == technique for t in eff.techniques)),
                    None)
        if pick is None:
            raise error("E0576", f"{path}: no effect of the scene has a technique '{technique}'")
        entry, effect = pick
        effect_path = os.path.abspath(scene.rel(entry.effect))
        for e, _ in loaded:
            if os.path.abspath(scene.rel(e.effect)) == effect_path:
                e.defines = {**e.defines, **defines}
    else:
        effect = api.load(path, defines=defines or None, include_dirs=list(include_dirs),
                          limits=limits)
        sg = effect.standards_global
        is_post = sg is not None and (sg.script_order.lower() == "postprocess"
                                      or sg.script_class.lower() == "scene")
        scene = default_scene(path, is_post, input_image)
        every: list[Any] = [*scene.post, *scene.objects]
        for e in every:
            e.defines = dict(defines)
        effect_path = os.path.abspath(path)
        if input_image is not None and not is_post:
            raise error("E0576", f"--input: {path} is not a post-process effect")
    if technique is not None and not any(t.name == technique for t in effect.techniques):
        names = ", ".join(t.name for t in effect.techniques)
        raise error("E0576", f"{effect.path}: no technique '{technique}' (techniques: {names})")
    scene.include_dirs = [os.path.abspath(d) for d in [*scene.include_dirs, *include_dirs]]
    image = _input_image(scene)
    post_only = (not scene.objects and len(scene.post) == 1 and image is not None
                 and isinstance(scene.post[0], PostEffect))
    return Subject(scene, effect_path, effect, technique, image, post_only)


def _input_image(scene: Any) -> np.ndarray | None:
    """The scene's input image as SceneRenderer reads it (one array for every variant and the
    reference alike)."""
    from fxc.runtime.scene import gradient
    from fxc.runtime.textures import read_image
    if scene.input_image is None:
        return None
    if scene.input_image == "<gradient>":
        return gradient()
    p = scene.rel(scene.input_image)
    if not os.path.exists(p):
        raise error("E0576", f"input image '{p}' not found")
    return np.asarray(read_image(p).faces[0][0], dtype=np.float32)


def variant_scene(subject: Subject, v: Variant) -> Any:
    """A copy of the subject's scene whose entries for the varied effect carry ``v``'s macros."""
    sc = subject.scene
    out = dataclasses.replace(sc, objects=[dataclasses.replace(o) for o in sc.objects],
                              post=[dataclasses.replace(p) for p in sc.post])
    for e in [*out.objects, *out.post]:
        if os.path.abspath(sc.rel(e.effect)) == subject.effect_path:
            e.defines = {**e.defines, **v.defines}
    return out


RuntimeFactory = Callable[[], Any]


class VariantRun:
    """One variant's runtime and scene: ``__init__`` renders once untimed (programs link,
    drivers compile lazily, targets are allocated), ``timed()`` renders once more and returns
    that render's GPU time in ms (the sum of its timer queries). ``image``: the last render.
    ``essl``: compile the passes as GLSL ES 3.00 (highp, or mediump for ``precision=half``)
    instead of GLSL 3.30."""

    def __init__(self, subject: Subject, v: Variant, *, size: tuple[int, int] | None,
                 make_runtime: RuntimeFactory, essl: bool = False) -> None:
        rt = make_runtime()
        rt.effect_edits.append(v.apply_targets)
        if essl or v.precision == "half":
            from fxc.back.glsl.names import with_default_float_precision
            rt.program_target = "essl300"
            prec = "mediump" if v.precision == "half" else "highp"
            rt.shader_edits.append(lambda _stage, code: with_default_float_precision(code, prec))
        self.rt = rt
        self.variant = v
        self.scene = variant_scene(subject, v)
        self.kw: dict[str, Any] = dict(size=size, overrides=dict(v.params), input=subject.input,
                                       technique=subject.technique, format=FRAME_FORMAT)
        self.image: np.ndarray = rt.render_scene(self.scene, **self.kw)
        self.times: list[float] = []

    def timed(self) -> float:
        from fxc.runtime.render import RenderStats
        stats = RenderStats()
        self.image = self.rt.render_scene(self.scene, stats=stats, **self.kw)
        if stats.gpu_ms is None:
            raise error("E0576", f"{self.rt.renderer}: no GPU timer queries (GL_TIME_ELAPSED): the "
                        f"trade-off needs them (wall-clock time is not used)")
        self.times.append(float(stats.gpu_ms))
        return self.times[-1]


def compare_images(img: np.ndarray, ref: np.ndarray) -> tuple[float, float, float, dict[str, Any]]:
    """(max abs, RMS, PSNR, worst pixel) of ``img`` against ``ref`` (HxWx4, top row first)."""
    a = np.asarray(img, dtype=np.float64)
    b = np.asarray(ref, dtype=np.float64)
    if a.shape != b.shape:
        raise error("E0576", f"a variant's image is {a.shape[1]}x{a.shape[0]}, the reference "
                    f"{b.shape[1]}x{b.shape[0]}")
    d = np.abs(a - b)
    d = np.where(np.isnan(d), np.inf, d)
    i = int(np.argmax(d))
    y, x, c = np.unravel_index(i, d.shape)
    max_abs = float(d.flat[i])
    rms = float(np.sqrt(np.mean(np.square(d)))) if np.isfinite(max_abs) else float("inf")
    psnr = float("inf") if rms == 0 else (20.0 * np.log10(1.0 / rms) if np.isfinite(rms)
                                          else float("-inf"))
    worst = {"pixel": [int(x), int(y)], "channel": "rgba"[int(c)], "gpu": float(a[y, x, c]),
             "reference": float(b[y, x, c])}
    return max_abs, rms, psnr, worst


def reference_image(subject: Subject, v: Variant, size: tuple[int, int], *,
                    limits: Limits, precision: str = "float64") -> tuple[Any, str]:
    """The float64 ``TechniqueReference`` of variant ``v`` (fxc.analysis.reference) and "", or
    None and why not (a scene of several effects). ``precision="float16"``: its shaders
    evaluated in real fp16 instead (``fxc.analysis.fp16``)."""
    sc = subject.scene
    if subject.post_only:
        entry: Any = sc.post[0]
    elif len(sc.objects) == 1 and not sc.post:
        entry = sc.objects[0]
    else:
        return None, ("a scene of several effects: the float64 reference runs one technique "
                      "at a time")
    from fxc import api
    from fxc.analysis import reference
    effect = api.load(subject.effect_path, defines={**entry.defines, **v.defines} or None,
                      include_dirs=list(sc.include_dirs), limits=limits)
    v.apply_targets(effect)
    params: dict[str, Any] = dict(entry.params)
    params.update({k: param_value(effect, k, val) for k, val in v.params.items()})
    tech = subject.technique or entry.technique
    c = sc.clear
    kw: dict[str, Any] = {}
    if not subject.post_only:            # the object as the scene draws it
        from fxc.runtime.geometry import get_mesh
        frame = sc.frame(size)
        frame.world = entry.world
        kw = {"mesh": get_mesh(entry.mesh, sc.base_dir), "frame": frame}
    ref = reference.reference_technique(effect, tech, size=size, params=params,
                                        input=subject.input,
                                        clear=(float(c[0]), float(c[1]), float(c[2]),
                                               float(c[3])),
                                        back_format=sc.format or FRAME_FORMAT,
                                        precision=precision,
                                        textures={k: sc.rel(t) for k, t in
                                                  entry.textures.items()}, **kw)
    return ref, ""


def compare_reference(img: np.ndarray, ref: Any) -> tuple[float, float, float, dict[str, Any]]:
    """(max abs, RMS, PSNR, worst pixel) against a float64 reference, by the reference's own
    ``compare`` (pixels of uncertain coverage left out)."""
    from fxc.analysis.reference import compare
    c = compare(img, ref)
    w = c.worst
    worst: dict[str, Any] = {}
    if w:
        diff = [abs(g - r) for g, r in zip(w["gpu"], w["reference"])]
        ch = int(np.argmax(diff))
        worst = {"pixel": [w["x"], w["y"]], "channel": "rgba"[ch], "gpu": w["gpu"][ch],
                 "reference": w["reference"][ch]}
    return float(c.max_abs), float(c.rmse), float(c.psnr), worst


def _half_twins(measured: Sequence[tuple[Variant, np.ndarray, list[float]]]
                ) -> list[tuple[np.ndarray, np.ndarray]]:
    """(half image, float image) of each half variant whose other settings a float one has."""
    def key(v: Variant) -> tuple:
        return tuple(kv for kv in v.settings if kv[0] != "precision")
    floats = {key(v): img for v, img, _ in measured if v.precision == "float"}
    return [(img, floats[key(v)]) for v, img, _ in measured
            if v.precision == "half" and key(v) in floats]


def tradeoff(path: str, vary: Sequence[str], *, technique: str | None = None, reps: int = 7,
             size: tuple[int, int] | None = None, gpu: bool | None = None,
             defines: dict[str, str] | None = None, include_dirs: Sequence[str] = (),
             input_image: str | None = None, best: dict[str, str] | None = None,
             metric: str = "rms", limits: Limits = DEFAULT_LIMITS,
             make_runtime: RuntimeFactory | None = None,
             keep_images: dict[str, np.ndarray] | None = None) -> TradeoffReport:
    """Render and time every combination of ``vary`` (module docstring). ``keep_images``:
    filled with label -> GPU image (tests, plots of the images)."""
    if reps < 1:
        raise vary_error(f"--reps {reps}: expected 1 or more")
    if metric not in METRICS:
        raise vary_error(f"--metric {metric}: expected one of {', '.join(METRICS)}")
    if not vary:
        raise vary_error("tradeoff: give at least one --vary NAME=v1,v2,...")
    subject = load_subject(path, technique, defines=defines, include_dirs=include_dirs,
                           input_image=input_image, limits=limits)
    axes: list[Axis] = [parse_vary(t, subject.effect) for t in vary]
    variants = expand(axes)
    ib = best_index(axes, variants, best)
    if make_runtime is None:
        from fxc.runtime.render import Runtime

        def make_runtime() -> Any:
            return Runtime(gpu=gpu, limits=limits)
    measured = []
    # With precision varied, float variants run GLSL ES too (highp), so that the precision is
    # the only difference between a float variant and its half twin.
    essl = any(a.kind == "precision" for a in axes)
    runs = [VariantRun(subject, v, size=size, make_runtime=make_runtime, essl=essl)
            for v in variants]
    # Round robin: every variant's k-th render runs next to the others' k-th, so a change of
    # the machine's load during the run (llvmpipe shares the CPU) falls on all of them alike.
    for _ in range(reps):
        for r in runs:
            r.timed()
    device = runs[0].rt.renderer if runs else ""
    for r in runs:
        measured.append((r.variant, r.image, r.times))
        if keep_images is not None:
            keep_images[r.variant.label] = r.image
    best_img = measured[ib][1]
    out_size = (int(best_img.shape[1]), int(best_img.shape[0]))
    ref, why = reference_image(subject, variants[ib], out_size, limits=limits)
    kind = "float64" if ref is not None else "gpu"
    notes = []
    if ref is None:
        notes.append(f"no float64 reference ({why}): errors are against the GPU image of the "
                     f"most accurate variant")
    else:
        notes += [f"reference: {n}" for n in ref.notes]
    rows = []
    for i, (v, img, times) in enumerate(measured):
        mx, rms, psnr, worst = compare_images(img, best_img) if ref is None else \
            compare_reference(img, ref)
        per_render = len(subject.scene.objects) + len(subject.scene.post)   # one query each
        rows.append(Row(v.label, dict(v.settings), statistics.median(times), times,
                        len(times) * per_render,
                        mx, rms, psnr, worst, best=i == ib))
    if essl and ref is not None:
        for i, (v, row) in enumerate(zip(variants, rows)):
            own = ref if i == ib else reference_image(
                subject, v, out_size, limits=limits,
                precision="float16" if v.precision == "half" else "float64")[0]
            row.ref_max_abs, row.ref_rms = compare_reference(own.image, ref)[:2]
    front = pareto_front([(r.time_ms, r.error(metric)) for r in rows])
    for i in front:
        rows[i].pareto = True
    rows.sort(key=lambda r: (r.time_ms, r.error(metric)))
    if essl:
        notes.append("precision: passes compiled as GLSL ES 3.00, float = highp, half = mediump "
                     "(the default precision of both stages)")
        if ref is not None:
            notes.append("ref err: each variant's own reference (float64; real fp16 for "
                         "precision=half, every float rounded after each operation) against "
                         "the float64 image of the most accurate variant")
        twins = _half_twins(measured)
        if twins and all(np.array_equal(a, b) for a, b in twins):
            notes.append(f"{device}: every half variant rendered the same image as its float "
                         f"twin: this device computes mediump as float32, so half's error here "
                         f"is float's (the fp16 cost shows only on GPUs with fp16 ALUs"
                         + (", and in the ref columns" if ref is not None else "") + ")")
    tech = technique or (subject.scene.post[0].technique if subject.scene.post else None) or ""
    return TradeoffReport(path, tech, out_size, device, reps, metric, kind, variants[ib].label,
                          [{"name": a.name, "kind": a.kind, "values": list(a.values),
                            "best": dict(variants[ib].settings)[a.name]} for a in axes],
                          rows, notes)
