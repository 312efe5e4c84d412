"""fxc.runtime: run compiled effects headless on moderngl (GPU or Mesa llvmpipe).

Input:  ``fxc.effect.Effect`` objects (and the ``fxc.program.Program`` each pass compiles to),
        TOML scenes (samples/SCENE.md), images.
Output: float32 HxWx4 images, top row first (D3D order), and PNG/EXR files; or, inside a host
        program (``Runtime(ctx=its_moderngl_context)``), draws into the host's framebuffers
        and textures frame after frame (``TechniqueRun.render_to``), the host's GL state put
        back as found (glstate.py). ``fxc.runtime.host``: the same states and uniform
        conventions for hosts that only use ``fxc compile`` output.

The runtime imports from the compiler only ``fxc.effect``, ``fxc.program``,
``fxc.diagnostics``, ``fxc.source`` and ``fxc.api`` (see tests/test_architecture.py).
Invariants: ``__all__`` is the public API: ``Runtime``, ``LoadedEffect``, ``load_scene`` and,
for a harness that draws by itself on the same context (``fxc conformance``),
``shared_context`` and ``gl`` (the raw GL entry points moderngl does not expose); the
conformance runner imports nothing else of the runtime (tests/test_architecture.py).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the real types for mypy; at run time the lazy __getattr__ below
    from fxc.runtime.context import shared_context
    from fxc.runtime.loaded_effect import LoadedEffect
    from fxc.runtime.render import Runtime
    from fxc.runtime.scene import load_scene

__all__ = ["Runtime", "LoadedEffect", "load_scene", "shared_context", "gl"]


def __getattr__(name: str) -> Any:  # lazy: importing the package must not create a context
    if name in ("Runtime", "LoadedEffect"):
        from fxc.runtime import render
        return getattr(render, name)
    if name == "load_scene":
        from fxc.runtime.scene import load_scene
        return load_scene
    if name == "shared_context":
        from fxc.runtime.context import shared_context
        return shared_context
    if name == "gl":
        import importlib
        return importlib.import_module("fxc.runtime.gl")
    raise AttributeError(name)
