"""What the host-program tests share: a host's own moderngl context and reading a float texture.

Used by tests/runtime/test_runtime_host.py and test_runtime_plan.py (the ``host`` fixture is
re-exported by tests/runtime/conftest.py).
"""
from __future__ import annotations

import moderngl
import numpy as np
import pytest


@pytest.fixture()
def host():
    """A host's own context, current for the test (as a game's would be)."""
    ctx = moderngl.create_standalone_context(backend="egl", require=330)
    with ctx:
        yield ctx
    ctx.release()


def read(tex: moderngl.Texture) -> np.ndarray:
    """An RGBA32F texture as an (h, w, 4) array; row 0 = D3D's top row."""
    w, h = tex.size
    return np.frombuffer(tex.read(), np.float32).reshape(h, w, 4)
