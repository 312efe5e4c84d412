"""The files a command read, for its depfile (``fxc render -MD``).

Input:  ``note(path)`` from each place that opens one of the user's files: the effect
        (api.read_source), an include (front/pp_includes.py), an image (runtime/textures.py
        read_image: textures, cube maps, input images), a mesh (runtime/geometry.py load_obj)
        and a scene (runtime/scene.py load_scene).
Output: ``recorded().files``: the paths noted inside its ``with`` block, once each, in the
        order they were first read, as they were opened (relative stays relative).

Why one module-level log: a render reads its files from a dozen places (a scene's effects,
their includes, each texture a sampler names, the mesh of each object), none of which knows
that a depfile is wanted; threading a list through all of them would put a build concern into
every loader's signature. Outside ``recorded()`` a note costs one test and records nothing, so
a host program that renders every frame keeps no list growing. The commands that record are
single-threaded (a batch's workers are processes), and blocks nest (the outer one gets the
inner one's files too). No import beyond ``os``: the front end notes its includes, and a cold
compile's start-up pays for every module it imports.

Invariants:
- A path is noted only after its file was opened and read, once, at its first read; notes
  outside every ``recorded()`` block are dropped.

Only files that were opened are noted: a texture that was not found (the checker fallback)
or an include looked for in a folder where it was not are not dependencies (a depfile names
what exists; GCC's does the same).
"""
from __future__ import annotations

import os

# the logs of the open recorded() blocks, innermost last
_LOGS: list[dict[str, None]] = []


def note(path: str | os.PathLike) -> None:
    """``path`` was opened and read (a no-op outside ``recorded()``)."""
    for log in _LOGS:
        log.setdefault(os.fspath(path))


class recorded:
    """``with recorded() as rec:``: the files read inside the block are ``rec.files``."""

    def __init__(self) -> None:
        self._log: dict[str, None] = {}

    @property
    def files(self) -> list[str]:
        return list(self._log)

    def __enter__(self) -> "recorded":
        _LOGS.append(self._log)
        return self

    def __exit__(self, *exc: object) -> None:
        _LOGS.remove(self._log)
