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
            options = ["-W", "/Zpr"]             # more of fxc compile's options

Output: after setuptools' ``build_py``, ``<build_lib>/<output>/<target>/<effect name>/`` holds
        each effect's shader files and manifest.json (``fxc compile --all -T target -o ...``);
        setuptools packs build_lib, so they are in the wheel. An editable install (``pip
        install -e``, PEP 660) compiles them in place instead, into ``<output>`` in the
        project's source tree (below the package's own folder where ``package-dir`` moves
        it), as setuptools' contract for build steps asks (setuptools/command/build.py
        ``SubCommand``: files that sit beside the modules are made "in place", and
        ``get_output_mapping`` maps their build_lib names to them): a lenient install
        imports the package from the source tree, a strict one links each mapped file
        (setuptools 84, both modes). There build_lib is a folder setuptools drops, which is
        why an editable install used to get no shaders. Run the install again after editing
        an effect (as for an extension module); the compiled folder is the user's to
        ignore in version control.

Invariants:
- Installed fxc registers ``finalize`` under ``setuptools.finalize_distribution_options``:
  every setuptools build in an environment with fxc calls it, and it does nothing for a
  project without ``[tool.fxc]``.
- A key ``[tool.fxc]`` does not have (``include_dirs`` for ``include-dirs``) is an error, and
  so is a ``targets`` entry that is not one of fxc's targets (``"spriv"``), naming the
  choices, before anything is compiled (it failed only at that target's compile, after
  the others had run).
- ``sources`` and ``include-dirs`` are the project's paths, ``output`` the folder in the wheel:
  in a src layout ``output = "src/mypkg/compiled"`` (the project's folder of a package that
  ``package-dir`` moves) is an error giving ``"mypkg/compiled"``; it shipped the shaders in
  a top-level ``src/`` folder of the wheel, outside the package (``misplaced_output``).
- A failed compile fails the build (``SetupError`` with fxc's diagnostics printed above it;
  in an editable install ``SystemExit``, as setup() ends on an error: setuptools runs a
  customised build_py there inside ``except Exception`` and only warns); a glob that
  matches no file is an error too (a typo must not ship a wheel without shaders).
- Two sources of one file name (``a/glow.fx``, ``b/glow.fx``) are an error: outputs are named
  by the file name, so the second compile replaced the first's (CMake's module refuses them
  too); a file that two patterns match is compiled once.
- The compile cache is used as for any ``fxc compile``.
- The sdist carries every file the compile reads (``read_files``: the sources and the includes
  the preprocessor reaches from them, not the rest of an include folder), through
  ``build_py.get_source_files``, so a wheel built from the sdist compiles them too.
- The wheel ships the files the compile reads too, as package data of the package whose
  folder holds each (``build_py.package_data``), so the installed manifests' ``source``
  (rewritten from the build tree's path to the installed one, ``wheel_path``:
  ``../../../shaders/water.fx``) names a file that is there; they are taken out of what
  include_package_data reads from SOURCES.txt, which warned "Package 'mypkg.shaders' is
  absent from the `packages` configuration" for every folder of them. A file of no package
  is not shipped; its manifests' ``source`` is its project path from the wheel's root.
- Nothing stale ships: pip builds in the project and setuptools keeps ``build_lib`` between
  builds, so the effect folders under ``<output>/`` that an earlier build wrote and this one
  does not (an effect renamed or removed, a target dropped) are removed: the files their
  fxc manifest lists, the manifest, then the folders left empty. Anything else there (a
  folder without fxc's manifest, a file the manifest does not list) is left alone.
"""
from __future__ import annotations

import glob
import os
import posixpath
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


KEYS = ("sources", "targets", "output", "include-dirs", "defines", "techniques", "options")
# what fxc compile's options that say what is written where set (the table's other keys
# say that, and a wheel's layout is <output>/<target>/<effect>/): an `options` entry that
# sets one is an error
LAYOUT_DESTS = ("output", "Fo", "Fh", "entry", "target", "technique", "all", "lang", "MD",
                "MF", "depfile", "listing", "preprocess", "jobs", "quiet")


def _project_sources(project: str, cfg: dict[str, Any]) -> tuple[str, list[str], str]:
    """(the project as paths are spelled from it, the sources, the output folder), the table
    checked; raises ``RuntimeError`` naming what is wrong."""
    from fxc.diagnostics import suggest
    for key in cfg:
        if key not in KEYS:     # 'include_dirs' was ignored: the includes then went missing
            raise RuntimeError(f"[tool.fxc] has no key '{key}' (keys: {', '.join(KEYS)})"
                               + suggest(key, KEYS))
    _targets(cfg)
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
        sources += [f for f in found if f not in sources]    # two patterns, one file: once
    output = cfg.get("output")
    if not isinstance(output, str) or not output or os.path.isabs(output) or ".." in output:
        raise RuntimeError("[tool.fxc] output must be a relative folder inside the package, "
                           "e.g. 'mypkg/compiled'")
    by_name: dict[str, str] = {}
    for src in sources:
        name = os.path.splitext(os.path.basename(src))[0]
        first = by_name.setdefault(name, src)
        if first != src:    # outputs are named by the file name: the second replaced the first
            raise RuntimeError(f"[tool.fxc] sources: {first} and {src} would both write "
                               f"{output}/<target>/{name}: rename one")
    return project, sources, output


def _targets(cfg: dict[str, Any]) -> list[str]:
    """The table's ``targets`` (default glsl330), each one of fxc's targets (a profile such as
    ``ps_3_0`` is not: a package's compiles are whole effects, never ``-E``)."""
    from fxc.back.targets import not_a_target
    targets = _strings(cfg, "targets") or ["glsl330"]
    for t in targets:
        why = not_a_target("[tool.fxc] targets", t)
        if why:
            raise RuntimeError(why)
    return targets


def _include_dirs(project: str, cfg: dict[str, Any]) -> list[str]:
    return [os.path.normpath(os.path.join(project, d)) for d in _strings(cfg, "include-dirs")]


def read_files(project: str, cfg: dict[str, Any]) -> list[str]:
    """Every file the compile reads, relative to the project: each source and every include
    it reaches with the table's include folders and defines (the preprocessor's own list).
    The sdist carries them, so a wheel built from it (``python -m build``, pip installing
    an sdist) finds its sources. Raises ``RuntimeError`` as ``compile_sources``."""
    from fxc.cli.options import parse_defines
    from fxc.diagnostics import Diagnostics
    from fxc.front import preprocess
    project, sources, _ = _project_sources(project, cfg)
    defines = parse_defines(_strings(cfg, "defines"))
    files: dict[str, None] = {}
    for src in sources:
        with open(src, encoding="utf-8", errors="replace") as f:
            text = f.read()
        pp = preprocess.preprocess(text, src, defines=defines,
                                   include_dirs=_include_dirs(project, cfg), diags=Diagnostics())
        for path in pp.includes or [src]:  # an include that is missing: the build says so
            files[os.path.relpath(path, project)] = None
    return list(files)


def compile_sources(project: str, cfg: dict[str, Any], build_lib: str,
                    output_dir: str | None = None, package_dir: Any = None,
                    packages: list[str] | None = None) -> list[str]:
    """Compile every source for every target into ``output_dir`` (default: the table's
    ``output`` below build_lib); returns the manifests written. Raises ``RuntimeError``
    naming what failed. For a wheel (no ``output_dir``) with ``package_dir`` (build_py's
    ``get_package_dir``), each manifest's ``source`` is the source's path as installed
    (``wheel_path``), relative to the manifest as installed, not to the build tree."""
    from fxc.cli import main
    project, sources, output = _project_sources(project, cfg)
    root = os.path.join(build_lib, output) if output_dir is None else output_dir
    common: list[str] = []
    for d in _include_dirs(project, cfg):
        common += ["-I", d]
    for d in _strings(cfg, "defines"):
        common += ["-D", d]
    techniques = _strings(cfg, "techniques")
    common += [x for t in techniques for x in ("-t", t)] if techniques else ["--all"]
    common += _options(cfg)
    manifests: list[str] = []
    for target in _targets(cfg):
        for src in sources:
            name = os.path.splitext(os.path.basename(src))[0]
            out = os.path.join(root, target, name)
            if main(["compile", src, "-T", target, "-o", out, "-q", *common]) != 0:
                raise RuntimeError(f"fxc could not compile {os.path.relpath(src, project)} "
                                   f"for {target} (diagnostics above)")
            manifests.append(os.path.join(out, "manifest.json"))
            if output_dir is None and package_dir is not None:
                installed = wheel_path(package_dir, packages or [],
                                       os.path.relpath(src, project))
                _set_source(manifests[-1], posixpath.relpath(
                    installed, posixpath.join(output.replace(os.sep, "/"), target, name)))
    remove_stale_effects(root, {os.path.dirname(m) for m in manifests})
    return manifests


def written_files(project: str, cfg: dict[str, Any], output_dir: str) -> dict[str, str]:
    """``<target>/<effect>/<file>`` -> its path, for every file a compile of the table wrote
    into ``output_dir`` (each effect's manifest and the files it lists; none for an effect
    not compiled there yet)."""
    from fxc.build import outputs
    _, sources, _ = _project_sources(project, cfg)
    found: dict[str, str] = {}
    for target in _targets(cfg):
        for src in sources:
            rel = f"{target}/{os.path.splitext(os.path.basename(src))[0]}"
            mpath = os.path.join(output_dir, rel, outputs.MANIFEST)
            listed = outputs.listed_outputs(outputs.read_bytes(mpath))
            for name in [*listed, outputs.MANIFEST] if listed else []:
                found[f"{rel}/{name}"] = os.path.join(output_dir, rel, name)
    return found


def wheel_path(package_dir: Any, packages: list[str], path: str) -> str:
    """A project file's path in the wheel (``/``-separated): below the deepest package whose
    folder (``package_dir``: build_py's ``get_package_dir``) holds it, at the package's place
    (``src/mypkg/shaders/a.fx`` -> ``mypkg/shaders/a.fx``); a file of no package keeps its
    project path."""
    path = os.path.normpath(path).replace(os.sep, "/")
    best: tuple[str, str] | None = None
    for pkg in packages:
        folder = os.path.normpath(package_dir(pkg)).replace(os.sep, "/")
        if folder == ".":
            rest = path
        elif path.startswith(folder + "/"):
            rest = path[len(folder) + 1:]
        else:
            continue
        if best is None or len(pkg) > len(best[0]):
            best = (pkg, posixpath.join(pkg.replace(".", "/"), rest))
    return best[1] if best is not None else path


def _set_source(manifest: str, source: str) -> None:
    """Rewrite a manifest's ``"source"`` (the line fxc/build/manifest.py writes) to
    ``source``; the rest of its bytes stay."""
    import re
    from fxc.build.manifest import _json_str
    with open(manifest, encoding="utf-8") as f:
        text = f.read()
    new = re.sub(r'^  "source": .*,$', lambda _: f'  "source": {_json_str(source)},', text,
                 count=1, flags=re.M)
    if new != text:
        with open(manifest, "w", encoding="utf-8", newline="") as f:
            f.write(new)


def in_place(package_dir: Any, packages: list[str], output: str) -> str:
    """Where ``output`` (a folder below build_lib: ``mypkg/compiled``) is in the source tree:
    below the folder of the deepest package that holds it (``package_dir`` is build_py's
    ``get_package_dir``), else below the root package's folder."""
    parts = output.replace(os.sep, "/").split("/")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in packages:
            return os.path.join(package_dir(".".join(parts[:n])), *parts[n:])
    return os.path.join(package_dir(""), *parts)


def misplaced_output(package_dir: Any, packages: list[str], output: str
                     ) -> tuple[str, str] | None:
    """(the package, ``output`` spelled as the folder in the wheel) where ``output``, read as
    a folder of the project, is (or is below) the folder of a package that ``package-dir``
    moves (a src layout: ``src/demo/compiled`` for ``demo/compiled``); else None. Such an
    output put the shaders at ``src/demo/compiled/`` in the wheel, beside the package: the
    sources and include folders are the project's paths, but ``output`` is the wheel's."""
    path = os.path.normpath(output).replace(os.sep, "/")
    best: tuple[str, str] | None = None
    for pkg in packages:
        folder = os.path.normpath(package_dir(pkg)).replace(os.sep, "/")
        in_wheel = pkg.replace(".", "/")
        if folder == in_wheel or not (path == folder or path.startswith(folder + "/")):
            continue
        if best is None or len(pkg) > len(best[0]):          # the deepest package holds it
            best = (pkg, in_wheel + path[len(folder):])
    return best


def remove_stale_effects(root: str, kept: set[str]) -> list[str]:
    """Remove the fxc effect folders ``root/<target>/<effect>/`` not in ``kept`` (see the
    module's invariants); returns the folders removed from."""
    from fxc.build import outputs
    removed: list[str] = []
    for target in sorted(_folders(root)):
        tdir = os.path.join(root, target)
        for name in sorted(_folders(tdir)):
            folder = os.path.join(tdir, name)
            if folder in kept:
                continue
            mpath = os.path.join(folder, outputs.MANIFEST)
            listed = outputs.listed_outputs(outputs.read_bytes(mpath))
            if not listed:                       # not fxc's folder
                continue
            outputs.remove_stale(folder, listed, set())
            os.unlink(mpath)
            removed.append(folder)
            _rmdir_if_empty(folder)
        _rmdir_if_empty(tdir)
    return removed


def _folders(path: str) -> list[str]:
    try:
        return [e.name for e in os.scandir(path) if e.is_dir(follow_symlinks=False)]
    except OSError:
        return []


def _rmdir_if_empty(path: str) -> None:
    try:
        os.rmdir(path)
    except OSError:                              # not empty (or gone): kept
        pass


def _options(cfg: dict[str, Any]) -> list[str]:
    """The table's ``options``: more of ``fxc compile``'s (``-W``, ``/Zpr``, ``--limit ...``),
    each a word (``["--pack-matrix", "row_major"]``). They are read as ``fxc compile`` reads
    them (response files, fxc.exe spellings, attached values and shortened names: the
    compile parser itself), and one that sets what is written where (``LAYOUT_DESTS``), an
    input, or a word the parser does not take is an error naming them."""
    options = _strings(cfg, "options")
    if not options:
        return []
    import contextlib
    import io
    from fxc.cli.fxcexe import response_files, translate, unknown_message
    from fxc.cli.parser import build_parser, command_parser
    try:
        words, _, unknown, missing = translate(response_files(options))
    except ValueError as e:
        raise RuntimeError(f"[tool.fxc] options: {e}") from None
    if unknown or missing:
        raise RuntimeError("[tool.fxc] options: "
                           + "; ".join(missing + ([unknown_message(unknown)] if unknown else [])))
    parser = command_parser(build_parser("compile"), "compile")
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said):
            base, _ = parser.parse_known_args(["x.fx"])
            got, extra = parser.parse_known_args(["x.fx", *words])
    except SystemExit:
        why = (said.getvalue().strip().splitlines() or ["not fxc compile's options"])[-1]
        raise RuntimeError(f"[tool.fxc] options: {why}") from None
    layout = [d for d in LAYOUT_DESTS if getattr(got, d, None) != getattr(base, d, None)]
    if extra or got.inputs != ["x.fx"] or layout:
        what = ", ".join([*extra, *(i for i in got.inputs if i != "x.fx"), *layout])
        raise RuntimeError(f"[tool.fxc] options {options}: {what}: not an option a package's "
                           "compiles take (what is written where is the table's sources, "
                           "targets, output and techniques)")
    return options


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
                self._check_output()
                for m in compile_sources(project, cfg, self.build_lib, self._effects_dir(),
                                         self.get_package_dir, list(self.packages or [])):
                    self.announce(f"fxc: wrote {os.path.dirname(m)}", level=2)
            except RuntimeError as e:
                if getattr(self, "editable_mode", False):
                    # editable_wheel runs a customised build_py inside `except Exception`
                    # and installs anyway; setup() itself ends an error this way
                    raise SystemExit(f"error: {e}") from None
                raise SetupError(str(e)) from None

        def finalize_options(self) -> None:
            """The files the compile reads ship as package data of the package holding them
            (``shaders/water.fx`` of mypkg), listed here: include_package_data would also
            pick them from SOURCES.txt, but warns "Package 'mypkg.shaders' is absent from the
            `packages` configuration" for each folder of them (_filter_build_files)."""
            super().finalize_options()
            self.package_data: dict[str, list[str]] = dict(self.package_data or {})
            for pkg, rel in self._fxc_data():
                self.package_data[pkg] = [*self.package_data.get(pkg, []), rel]

        def _fxc_data(self) -> list[tuple[str, str]]:
            found = []
            for f in self._fxc_read():
                installed = wheel_path(self.get_package_dir, list(self.packages or []), f)
                for pkg in sorted(self.packages or [], key=len, reverse=True):
                    top = pkg.replace(".", "/") + "/"
                    if installed.startswith(top):
                        found.append((pkg, installed[len(top):]))
                        break
            return found

        def _filter_build_files(self, files: Any, egg_info: Any) -> Any:
            mine = {os.path.normpath(f) for f in self._fxc_read()}
            return [f for f in super()._filter_build_files(files, egg_info)
                    if os.path.normpath(f) not in mine]

        def _fxc_read(self) -> list[str]:
            try:
                return read_files(project, cfg)
            except RuntimeError:
                return []                                  # run() reports it

        def _check_output(self) -> None:
            _, _, output = _project_sources(project, cfg)
            found = misplaced_output(self.get_package_dir, list(self.packages or []), output)
            if found is not None:
                pkg, in_wheel = found
                raise RuntimeError(
                    f"[tool.fxc] output '{output}' is the project's folder of package "
                    f"'{pkg}', but output names the folder in the wheel: write output = "
                    f"\"{in_wheel}\" (sources and include-dirs stay the project's paths)")

        def _effects_dir(self) -> str | None:
            """Where the shaders go: build_lib (None), or in an editable install the
            source tree (the module docstring)."""
            if not getattr(self, "editable_mode", False):
                return None
            _, _, output = _project_sources(project, cfg)
            return os.path.join(project, in_place(self.get_package_dir,
                                                  list(self.packages or []), output))

        def get_output_mapping(self) -> dict[str, str]:
            """build_py's, and in an editable install each compiled file's build_lib path
            -> its place in the source tree, so a strict install links it."""
            mapping: dict[str, str] = super().get_output_mapping()
            where = self._effects_dir()
            if where is None:
                return mapping
            try:
                _, _, output = _project_sources(project, cfg)
                files = written_files(project, cfg, where)
            except RuntimeError as e:
                raise SetupError(str(e)) from None
            for rel, path in files.items():
                mapping[os.path.join(self.build_lib, output, rel)] = \
                    os.path.relpath(path, project)
            return dict(sorted(mapping.items()))

        def get_source_files(self) -> list[str]:
            """What sdist packs: the package's files, and every file the compile reads."""
            try:
                return [*super().get_source_files(), *read_files(project, cfg)]
            except RuntimeError as e:
                raise SetupError(str(e)) from None

    dist.cmdclass["build_py"] = build_py_with_effects
