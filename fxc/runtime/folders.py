"""A folder files are found from later (an effect's ResourceName textures, a scene's meshes),
kept as the user spelled it.

Input:  a folder as given (relative or absolute) when an effect or a scene is loaded.
Output: ``LoadedFolder.path``: that folder as given while the current folder is the one it
        was loaded in, else made absolute from that one.
Invariants: the files found from it are opened, and named in diagnostics and in ``fxc render``'s
        depfile, as the command line spelled what they were found from (as ``fxc compile``
        names includes), and a host that changes its current folder between loading and the
        first use (a texture's, a mesh's) still finds them.
"""
from __future__ import annotations

import os


class LoadedFolder:
    __slots__ = ("given", "cwd")

    def __init__(self, given: str) -> None:
        self.given = given or os.curdir
        self.cwd = _cwd()

    @property
    def path(self) -> str:
        if os.path.isabs(self.given) or _cwd() == self.cwd:
            return self.given
        return os.path.join(self.cwd, self.given)


def _cwd() -> str:
    """The current folder; "" where it is gone (removed under the process)."""
    try:
        return os.getcwd()
    except OSError:
        return ""
