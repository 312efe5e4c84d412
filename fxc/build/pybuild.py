"""A setuptools build step: a Python package lists .fx sources in pyproject.toml and its wheel
gets the compiled shaders.

Input:  the ``[tool.fxc]`` table of the project's pyproject.toml::

            [build-system]
            requires = ["setuptools>=70.1", "fxc"]
            build-backend = "setuptools.build_meta"

            [tool.fxc]
            sources = ["mypkg/shaders/*.fx"]     # globs, relative to the project
            targets = ["glsl330", "spirv"]       # default ["glsl330"]
            output = "mypkg/compiled"            # where they go inside the wheel
            include-dirs = ["mypkg/shaders/include"]
            defines = ["QUALITY=2"]
            techniques = []                      # default: every technique

Output: after setuptools' ``build_py``, ``<build_lib>/<output>/<target>/<effect name>/`` holds
        each effect's shader files and manifest.json (``fxc compile --all -T target -o ...``);
        setuptools packs build_lib, so they are in the wheel (and in an editable install's
        build folder).

Invariants:
- Installed fxc registers ``finalize`` under ``setuptools.finalize_distribution_options``:
  every setuptools build in an environment with fxc calls it, and it does nothing for a
  project without ``[tool.fxc]``.
- A key ``[tool.fxc]`` does not have (``include_dirs`` for ``include-dirs``) is an error.
- A failed compile fails the build (``SetupError`` with fxc's diagnostics printed above it);
  a glob that matches no file is an error too (a typo must not ship a wheel without shaders).
- The compile cache is used as for any ``fxc compile``.
"""
from __future__ import annotations

import glob
import os
import tomllib
from typing import Any

TABLE = "fxc"


def read_config(project: str) -> dict[str, Any] | None:
    path = os.path.join(project, "pyproject.toml")
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return None
    cfg = data.get("tool", {}).get(TABLE)
    return cfg if isinstance(cfg, dict) else None


KEYS = ("sources", "targets", "output", "include-dirs", "defines", "techniques")


def compile_sources(project: str, cfg: dict[str, Any], build_lib: str) -> list[str]:
    """Compile every source for every target into build_lib; returns the manifests written.
    Raises ``RuntimeError`` naming what failed."""
    from fxc.cli import main
    from fxc.diagnostics import suggest
    for key in cfg:
        if key not in KEYS:     # 'include_dirs' was ignored: the includes then went missing
            raise RuntimeError(f"[tool.fxc] has no key '{key}' (keys: {', '.join(KEYS)})"
                               + suggest(key, KEYS))
    if os.path.abspath(project) == os.getcwd():
        # pip and setuptools run the build in the project: paths from it, so diagnostics
        # read 'mypkg/shaders/x.fx:3:5' as the project spells them (outputs do not depend
        # on how paths are typed)
        project = os.curdir
    sources: list[str] = []
    for pattern in _strings(cfg, "sources"):
        found = sorted(os.path.normpath(f) for f in
                       glob.glob(os.path.join(project, pattern), recursive=True))
        if not found:
            raise RuntimeError(f"[tool.fxc] sources: '{pattern}' matches no file")
        sources += found
    output = cfg.get("output")
    if not isinstance(output, str) or not output or os.path.isabs(output) or ".." in output:
        raise RuntimeError("[tool.fxc] output must be a relative folder inside the package, "
                           "e.g. 'mypkg/compiled'")
    common: list[str] = []
    for d in _strings(cfg, "include-dirs"):
        common += ["-I", os.path.normpath(os.path.join(project, d))]
    for d in _strings(cfg, "defines"):
        common += ["-D", d]
    techniques = _strings(cfg, "techniques")
    common += [x for t in techniques for x in ("-t", t)] if techniques else ["--all"]
    manifests: list[str] = []
    for target in _strings(cfg, "targets") or ["glsl330"]:
        for src in sources:
            name = os.path.splitext(os.path.basename(src))[0]
            out = os.path.join(build_lib, output, target, name)
            if main(["compile", src, "-T", target, "-o", out, "-q", *common]) != 0:
                raise RuntimeError(f"fxc could not compile {os.path.relpath(src, project)} "
                                   f"for {target} (diagnostics above)")
            manifests.append(os.path.join(out, "manifest.json"))
    return manifests


def _strings(cfg: dict[str, Any], key: str) -> list[str]:
    value = cfg.get(key, [])
    if isinstance(value, str):
        return [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise RuntimeError(f"[tool.fxc] {key} must be a list of strings")
    return list(value)


def finalize(dist: Any) -> None:
    """setuptools hook: wrap ``build_py`` so it compiles the project's effects after it."""
    project = os.getcwd()
    found = read_config(project)
    if found is None:
        return
    cfg: dict[str, Any] = found
    from setuptools.command.build_py import build_py
    from setuptools.errors import SetupError
    base = dist.cmdclass.get("build_py", build_py)

    class build_py_with_effects(base):  # type: ignore[misc, valid-type]
        def run(self) -> None:
            super().run()
            try:
                for m in compile_sources(project, cfg, self.build_lib):
                    self.announce(f"fxc: wrote {os.path.dirname(m)}", level=2)
            except RuntimeError as e:
                raise SetupError(str(e)) from None

    dist.cmdclass["build_py"] = build_py_with_effects
