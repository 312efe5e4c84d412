"""The preprocessor run of a cache miss, recording what a direct-mode hit must re-check.

Input:  the same arguments as ``fxc.front.preprocess.Preprocessor``.
Output: the preprocessor's usual result, plus ``lookups``: each include candidate considered,
        in order, as [path, allowed by the path policy, SHA-256 of the text read | None], and
        ``replayable`` (False after a lookup a hit could not re-check). fxc/build/direct.py
        says how a hit uses them.
Invariant: the recorded hash is of the very text the preprocessor read (not a second read).
"""
from __future__ import annotations

import os
from typing import Any

from fxc.build.direct import sha
from fxc.front.preprocess import Preprocessor


class RecordingPreprocessor(Preprocessor):
    """The preprocessor, noting each include candidate it considered (see the module
    docstring); ``replayable`` turns False on a lookup a hit could not re-check."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.lookups: list[list[Any]] = []       # [path, allowed, sha of contents | None]
        self.replayable = self.read_file is None

    def find_include(self, fname: str, dirs: list[str], outside: list[str]
                     ) -> tuple[str, str] | None:
        n = len(outside)
        found = super().find_include(fname, dirs, outside)
        self.lookups += [[p, False, None] for p in outside[n:]]
        if found is not None:
            exact = [fname] if os.path.isabs(fname) else [
                os.path.normpath(os.path.join(d, fname)) if d else os.path.normpath(fname)
                for d in dirs]
            if found[0] not in exact:      # the case-insensitive match: not replayable
                self.replayable = False
        return found

    def read(self, path: str) -> str | None:
        text = super().read(path)
        self.lookups.append([path, True, None if text is None else sha(text)])
        return text

