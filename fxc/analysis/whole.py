"""``fxc accuracy FILE -t TECH --whole``: a whole technique on the GPU path against its float64
reference, with the error split into "target formats" and "float32 arithmetic".

Input:  an effect path, a technique, parameter values, an input image (post effects; default
        the samples' test image, else a gradient), the output size, the device preference.
Output: ``WholeReport`` (plain data, ``to_json()``): the device, three comparisons of the final
        image (``total``: GPU vs ideal float64 targets; ``formats``: emulated formats vs ideal,
        the error the declared target formats cause by themselves; ``arithmetic``: GPU vs
        emulated formats, what float32 arithmetic, filtering and rasterisation add), each with
        max abs error, PSNR, worst pixel; and per pass the GPU's colour target 0 against both
        references, with the first pass whose error exceeds the threshold.
Invariants: the GPU run and both references use the same ``LoadedEffect`` (parameter values,
        texture files, frame), so the differences are the pipeline's alone; ``formats`` and
        ``arithmetic`` split ``total`` through the emulated-formats run.

The GPU side is ``TechniqueRun.render(passes=...)`` (one readback per pass); the reference is
``fxc.analysis.reference.reference_technique`` on the same ``LoadedEffect`` (same parameter
values, texture files and frame), run twice (ideal, emulated).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis.reference import compare, reference_technique
from fxc.analysis.refimage import Comparison


@dataclass(slots=True)
class WholeReport:
    path: str
    technique: str
    device: str
    size: tuple[int, int]
    threshold: float
    total: Comparison
    formats: Comparison
    arithmetic: Comparison
    passes: list[dict[str, Any]] = field(default_factory=list)
    first_pass_over: str | None = None            # against the ideal reference
    first_pass_over_arithmetic: str | None = None  # against the emulated formats
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"path": self.path, "technique": self.technique, "device": self.device,
                "size": list(self.size), "threshold": self.threshold,
                "total": self.total.to_json(), "formats": self.formats.to_json(),
                "arithmetic": self.arithmetic.to_json(), "passes": self.passes,
                "first_pass_over": self.first_pass_over,
                "first_pass_over_arithmetic": self.first_pass_over_arithmetic,
                "notes": self.notes}


def default_input(path: str, size: tuple[int, int]) -> np.ndarray:
    """The image ``fxc render`` gives a post effect without ``--input``: the samples' test
    image when one is found beside the effect, else the gradient."""
    from fxc.runtime.scene import find_test_image, gradient
    found = find_test_image(os.path.dirname(os.path.abspath(path)))
    if found is not None:
        from fxc.runtime.textures import read_image
        return np.asarray(read_image(found).faces[0][0], np.float64)
    return np.asarray(gradient(size), np.float64)


@dataclass(slots=True)
class _Setup:
    effect: str
    technique: str | None
    params: dict[str, Any]
    size: tuple[int, int] | None
    input: np.ndarray | None = None
    mesh: str | None = None
    world: np.ndarray | None = None
    scene: Any = None
    notes: list[str] = field(default_factory=list)


def _from_scene(path: str) -> _Setup:
    """The first object (or, without objects, the first post effect) of a TOML scene, with
    its technique, parameters, mesh, world, camera, lights, clear colour and input image."""
    from fxc.runtime.scene import load_scene
    sc = load_scene(path)
    if sc.objects:
        o = sc.objects[0]
        s = _Setup(sc.rel(o.effect), o.technique, dict(o.params), sc.size, mesh=o.mesh,
                   world=o.world, scene=sc)
        if len(sc.objects) > 1 or sc.post:
            s.notes.append(f"{path}: only the first object ({o.effect}) is compared")
        return s
    if not sc.post:
        from fxc.runtime.errors import error
        raise error("E0613", f"{path}: the scene has no object and no post effect")
    p = sc.post[0]
    s = _Setup(sc.rel(p.effect), p.technique, dict(p.params), sc.size, scene=sc)
    if sc.input_image:
        from fxc.runtime.textures import read_image
        s.input = np.asarray(read_image(sc.rel(sc.input_image)).faces[0][0], np.float64)
    if len(sc.post) > 1:
        s.notes.append(f"{path}: only the first post effect ({p.effect}) is compared")
    return s


@dataclass(slots=True)
class Prepared:
    """A technique loaded on the GPU path with what its reference needs (one setup for
    ``whole_accuracy`` and ``fxc.analysis.rounds``)."""
    rt: Any                                   # fxc.runtime.Runtime
    fx: Any                                   # its LoadedEffect, parameter values set
    technique: str
    size: tuple[int, int]
    input: np.ndarray | None
    mesh: Any
    clear: tuple[float, float, float, float]
    setup: _Setup

    def frame(self) -> Any:
        """A fresh frame (camera, world, lights) as the scene sets it up; None: the default."""
        sc = self.setup.scene
        if sc is None:
            return None
        f = sc.frame(self.size)
        if self.setup.world is not None:
            f.world = self.setup.world
        return f

    def ref_kw(self) -> dict[str, Any]:
        return {"size": self.size, "input": self.input, "mesh": self.mesh, "clear": self.clear}


def prepare(path: str, technique: str | None, *, size: tuple[int, int] | None = None,
            params: dict[str, Any] | None = None, input: np.ndarray | None = None,
            gpu: bool | None = None, defines: dict[str, str] | None = None,
            include_dirs: tuple[str, ...] = (), rt: Any = None) -> Prepared:
    """``path``: an effect, or a TOML scene (its first object or post effect, as the scene
    sets it up: technique, parameters, mesh, camera, clear colour, input image). ``rt``: a
    ``Runtime`` to load it in (default a new one on ``gpu``'s device)."""
    from fxc.runtime import Runtime
    setup = _from_scene(path) if path.lower().endswith(".toml") else \
        _Setup(path, None, {}, None)
    size = size or setup.size or (256, 256)
    rt = rt if rt is not None else Runtime(gpu)
    fx = rt.load(setup.effect, defines=defines, include_dirs=include_dirs)
    for k, v in {**setup.params, **(params or {})}.items():
        fx.set(k, v)
    tech = fx.choose(technique or setup.technique)
    input = input if input is not None else setup.input
    if input is None and fx.is_post:
        input = default_input(setup.effect, size)
    sc = setup.scene
    mesh = rt.mesh(setup.mesh, sc.base_dir) if setup.mesh else None
    clear: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    if sc is not None and setup.mesh:
        clear = (float(sc.clear[0]), float(sc.clear[1]), float(sc.clear[2]), float(sc.clear[3]))
    return Prepared(rt, fx, tech.name, size, input, mesh, clear, setup)


def report(pr: Prepared, image: np.ndarray, gpu_passes: list[tuple[str, np.ndarray]],
           ideal: Any, emu: Any, threshold: float) -> WholeReport:
    """The three comparisons and the per-pass table of one GPU image and its two references
    (ideal targets, emulated formats)."""
    total = compare(image, ideal, threshold, gpu_passes=gpu_passes)
    arith = compare(image, emu, threshold, gpu_passes=gpu_passes)
    formats = compare(emu.image, ideal, threshold, gpu_passes=emu.passes)
    passes = []
    for i, (name, _img) in enumerate(ideal.passes):
        row: dict[str, Any] = {"index": i + 1, "pass": name,
                               "target": ideal.pass_targets[i] if i < len(ideal.pass_targets)
                               else ""}
        for key, cmp in (("total", total), ("formats", formats), ("arithmetic", arith)):
            if i < len(cmp.passes):
                p = cmp.passes[i]
                row[key] = {"max_abs": p["max_abs"], "psnr": p["psnr"]}
        passes.append(row)
    notes = list(dict.fromkeys(pr.setup.notes + ideal.notes + ideal.warnings))
    if len(gpu_passes) != len(ideal.passes):
        notes.append(f"the GPU ran {len(gpu_passes)} passes, the reference {len(ideal.passes)}")
    return WholeReport(pr.setup.effect, pr.technique, pr.rt.renderer, pr.size, threshold, total,
                       formats, arith, passes, total.first_pass_over, arith.first_pass_over,
                       notes)


def whole_accuracy(path: str, technique: str | None, *, size: tuple[int, int] | None = None,
                   params: dict[str, Any] | None = None, input: np.ndarray | None = None,
                   threshold: float = 2.0 / 255.0, gpu: bool | None = None,
                   defines: dict[str, str] | None = None, include_dirs: tuple[str, ...] = (),
                   frames: int = 1) -> WholeReport:
    """``path``: an effect, or a TOML scene (its first object or post effect, as the scene
    sets it up: technique, parameters, mesh, camera, clear colour, input image)."""
    pr = prepare(path, technique, size=size, params=params, input=input, gpu=gpu,
                 defines=defines, include_dirs=include_dirs)
    run = pr.fx.technique(pr.technique)
    gpu_passes: list[tuple[str, np.ndarray]] = []
    f_gpu = pr.frame()
    for _ in range(max(1, frames)):
        gpu_passes.clear()
        image = run.render(size=pr.size, input=pr.input, passes=gpu_passes, mesh=pr.mesh,
                           frame=f_gpu, clear=pr.clear)
    kw = {**pr.ref_kw(), "frames": frames}
    ideal = reference_technique(pr.fx, pr.technique, frame=pr.frame(), **kw)
    emu = reference_technique(pr.fx, pr.technique, frame=pr.frame(), emulate_formats=True, **kw)
    return report(pr, image, gpu_passes, ideal, emu, threshold)
