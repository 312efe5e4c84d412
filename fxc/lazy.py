"""Modules imported on first use, so that a compile that never needs one does not pay for it.

Input:  a module name (``lazy("numpy")``).
Output: a stand-in module object; the first attribute read imports the real module and copies
        its namespace into the stand-in, so later reads cost what a plain module's do.

Invariants:
- Nothing is imported until an attribute is read; ``import fxc.sema.consteval`` and the other
  compile-path modules that bind ``np = lazy("numpy")`` therefore do not import numpy
  (numpy's import is about a third of a small compile's start-up; a cache hit, a parse or
  an effect whose constants fold without an intrinsic never touches it).
- Type checkers see the real module: write
  ``if TYPE_CHECKING: import numpy as np`` / ``else: np = lazy("numpy")``.
- Module-level code must not read the stand-in's attributes (``ref = np.sin`` in a table),
  or the import happens at once; tests/test_startup.py checks the compile path stays free of
  numpy.
"""
from __future__ import annotations

import importlib
import types
from typing import Any


class _LazyModule(types.ModuleType):
    def __getattr__(self, attr: str) -> Any:
        # Only called for names not (yet) in the stand-in's namespace.
        real = importlib.import_module(self.__name__)
        self.__dict__.update({k: v for k, v in vars(real).items() if k not in
                              ("__name__", "__spec__", "__loader__")})
        return getattr(real, attr)


def lazy(name: str) -> Any:
    """A stand-in for module ``name`` that imports it on first attribute access."""
    return _LazyModule(name)
