"""The results of a whole-technique reference and their comparison with a GPU image.

Input:  ``TechniqueReference`` (built by ``fxc.analysis.reference.reference_technique``) and
        GPU images (H, W, 4), top row first, optionally one per pass.
Output: ``Comparison``: max absolute error and PSNR (peak 1.0) over every channel, RMSE, the
        worst pixel with both values, the pixels over a threshold, and per pass the same with
        the first pass whose max error exceeds the threshold.
Invariants: a pixel where exactly one side is NaN/Inf counts as an infinite error (and in
``nonfinite``); pixels whose coverage the reference marks uncertain are left out by default and
counted in ``excluded``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np


@dataclass(slots=True)
class TechniqueReference:
    image: np.ndarray                                  # (H, W, 4) float64, the back buffer
    passes: list[tuple[str, np.ndarray]]               # (pass name, its colour target 0)
    technique: str = ""
    size: tuple[int, int] = (0, 0)
    emulate_formats: bool = False
    uncertain: np.ndarray | None = None                # (H, W) bool
    pass_uncertain: list[np.ndarray] = field(default_factory=list)
    pass_targets: list[str] = field(default_factory=list)   # the target each pass wrote
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)



@dataclass(slots=True)
class Comparison:
    max_abs: float
    psnr: float                      # dB, peak 1.0, over every channel; inf when identical
    rmse: float
    worst: dict[str, Any]            # {'x', 'y', 'gpu': [4], 'reference': [4]}
    over: int                        # pixels with an error above the threshold
    threshold: float
    pixels: int                      # pixels compared
    excluded: int = 0                # uncertain-coverage pixels left out
    nonfinite: int = 0               # pixels where exactly one side is NaN/Inf
    first_pass_over: str | None = None
    passes: list[dict[str, Any]] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        def num(v: float) -> float | str:
            return v if math.isfinite(v) else ("inf" if v > 0 else "-inf") if not math.isnan(v) \
                else "nan"
        return {"max_abs": num(self.max_abs), "psnr": num(self.psnr), "rmse": num(self.rmse),
                "worst": self.worst, "over": self.over, "threshold": self.threshold,
                "pixels": self.pixels, "excluded": self.excluded, "nonfinite": self.nonfinite,
                "first_pass_over": self.first_pass_over,
                "passes": [{k: (num(v) if isinstance(v, float) else v) for k, v in p.items()}
                           for p in self.passes]}


def _stats(gpu: np.ndarray, ref: np.ndarray, mask: np.ndarray | None, threshold: float
           ) -> dict[str, Any]:
    g = np.asarray(gpu, np.float64)[..., :4]
    r = np.asarray(ref, np.float64)[..., :4]
    if g.shape != r.shape:
        raise ValueError(f"image shapes differ: GPU {g.shape}, reference {r.shape}")
    keep = np.ones(g.shape[:2], bool) if mask is None else ~mask
    fin_g, fin_r = np.isfinite(g).all(-1), np.isfinite(r).all(-1)
    nonfinite = keep & (fin_g != fin_r)
    with np.errstate(all="ignore"):
        err = np.abs(g - r)
    err = np.where(np.isnan(err), np.where(np.isnan(g) & np.isnan(r), 0.0, np.inf), err)
    err = np.where((np.isinf(g) & np.isinf(r) & (g == r)), 0.0, err)
    px = err.max(-1)
    px = np.where(keep, px, 0.0)
    n = int(keep.sum())
    if n == 0:
        return {"max_abs": 0.0, "psnr": math.inf, "rmse": 0.0, "worst": {}, "over": 0,
                "pixels": 0, "nonfinite": 0}
    y, x = np.unravel_index(int(np.argmax(px)), px.shape)
    sq = np.where(keep[..., None], np.minimum(err, 1e150) ** 2, 0.0)
    mse = float(sq.sum() / (n * g.shape[2]))
    psnr = math.inf if mse == 0 else 10.0 * math.log10(1.0 / mse)
    return {"max_abs": float(px.max()), "psnr": psnr, "rmse": math.sqrt(mse),
            "worst": {"x": int(x), "y": int(y), "gpu": [float(v) for v in g[y, x]],
                      "reference": [float(v) for v in r[y, x]]},
            "over": int((px > threshold).sum()), "pixels": n,
            "nonfinite": int(nonfinite.sum())}


def compare(gpu_image: np.ndarray, ref: TechniqueReference, threshold: float = 2.0 / 255.0, *,
            gpu_passes: Sequence[tuple[str, np.ndarray]] | None = None,
            exclude_uncertain: bool = True) -> Comparison:
    """Error of ``gpu_image`` (H, W, 4) against ``ref.image``: max absolute error and PSNR
    over every channel, the worst pixel, the pixels over ``threshold``; with ``gpu_passes``
    (the GPU's per-pass images, in ``ref.passes`` order) each pass's error and the first pass
    whose max error exceeds ``threshold``. Pixels whose coverage is uncertain (an edge within
    rounding of the sample point) are left out unless ``exclude_uncertain=False``."""
    unc = ref.uncertain if exclude_uncertain else None
    s = _stats(gpu_image, ref.image, unc, threshold)
    out = Comparison(s["max_abs"], s["psnr"], s["rmse"], s["worst"], s["over"], threshold,
                     s["pixels"], int(unc.sum()) if unc is not None else 0, s["nonfinite"])
    if gpu_passes is not None:
        for i, ((name, ref_img), (gname, gimg)) in enumerate(zip(ref.passes, gpu_passes)):
            pu = ref.pass_uncertain[i] if (exclude_uncertain and i < len(ref.pass_uncertain)) \
                else None
            ps = _stats(gimg, ref_img, pu, threshold)
            target = ref.pass_targets[i] if i < len(ref.pass_targets) else ""
            out.passes.append({"index": i, "pass": name, "target": target,
                               "max_abs": ps["max_abs"], "psnr": ps["psnr"],
                               "worst": ps["worst"], "over": ps["over"]})
            if out.first_pass_over is None and ps["max_abs"] > threshold:
                out.first_pass_over = f"{name} (#{i + 1})"
    return out
