"""Numerical analyses of an effect's shaders, by name: stability on extreme inputs, accuracy
against run time.

Input:  an effect path (or text), a technique and pass (all of them for ``stability``).
Output: ``StabilityReport`` and ``AccuracyReport`` (``fxc.analysis.report``, plain data with
        ``to_json()``).
Invariants: no analysis is computed here: each is its own module, named below, and the commands
        reach them through these names only.

The analyses, one module each: ``fxc.analysis.stability`` (NaN/Inf from finite inputs, float32
precision loss), ``fxc.analysis.accuracy`` (the compiled pixel shader on the GPU against the
float64 interpreter, timed), ``fxc.analysis.iterations`` (error per loop iteration),
``fxc.analysis.halfprec`` (fp16 evaluation of half code); what they run on is
``fxc.analysis.inputs`` (the entries of a pass, ordinary and extreme lane values).
This module is the name the ``fxc stability`` / ``fxc accuracy`` commands use.
"""
from __future__ import annotations

from fxc.analysis.accuracy import accuracy, ulp_distance
from fxc.analysis.report import AccuracyReport, Issue, Loss, StabilityReport, Trigger
from fxc.analysis.stability import stability

__all__ = ["AccuracyReport", "Issue", "Loss", "StabilityReport", "Trigger", "accuracy",
           "stability", "ulp_distance"]
