"""The common ``fxc compile`` command lines read without argparse (a cache hit's start-up).

Input:  the arguments after ``compile``, already in our spelling (fxc/cli/fxcexe.py).
Output: ``parse_compile``: the namespace ``build_parser("compile").parse_args`` gives for
        them (the same attributes and values, as an ``Args``), or None for any line that uses
        something else, which argparse then parses as before (help, usage errors, messages).

Why: importing argparse (with gettext, locale) and building the compile parser was about
20 M of a ~125 M-instruction cache hit (issue 12: a hit <= 80 ms), for a line like
``compile x.fx --all -T spirv -o build/x``.

Invariants:
- Taken: the options of ``fxc compile`` spelled exactly (no abbreviation, no combined short
  flags), a value as the next argument, or attached to a long option by ``=``; every input in
  one run, as argparse needs them (``a.fx -q b.fx`` is its usage error, so None here).
- None (argparse decides) for anything else: an unknown option or one spelled otherwise, a
  value that starts with ``-`` or is missing, ``--``, ``-``, an empty argument, an ``-j``
  that is not a number, a ``--limit`` item or ``--diagnostics-format`` argparse would refuse,
  no input at all.
- One table of options, ``COMPILE_LINE`` (``Option``): parser.py builds compile's argparse
  options from it, so a spelling, destination or default is written once.
- tests/cli/test_quick_parse.py checks the two agree on every line it tries and on every
  spelling of the table, and that argparse's compile parser has no option beside it.
"""
from __future__ import annotations

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any


class Args:
    """An ``argparse.Namespace`` stand-in: attributes from keywords; equal by attributes."""

    def __init__(self, **kwargs: Any) -> None:
        self.__dict__.update(kwargs)

    def __eq__(self, other: object) -> bool:
        try:
            return vars(self) == vars(other)
        except TypeError:
            return NotImplemented

    def __repr__(self) -> str:
        return "Args(" + ", ".join(f"{k}={v!r}" for k, v in sorted(vars(self).items())) + ")"

    def __getattr__(self, name: str) -> Any:    # mypy: attributes are dynamic
        raise AttributeError(name)


class Option:
    """One option of ``fxc compile``: the one description both readers take. parser.py adds
    it to argparse (``add_option``); parse_compile reads it here without argparse.

    kind: 'flag' (store_true, default False), 'value' (store, one argument), 'append'
    (repeatable, default []) or 'int' (store, an int). ``choices`` and ``check='limit'`` (a
    ``--limit`` item, fxc/limits.py) say which values are taken; argparse refuses the others
    (a usage error), and parse_compile leaves such a line to it."""

    __slots__ = ("spellings", "dest", "kind", "default", "help", "metavar", "choices", "check")

    def __init__(self, spellings: tuple[str, ...], dest: str, kind: str, help: str,
                 default: Any = None, metavar: str | None = None,
                 choices: tuple[str, ...] | None = None, check: str | None = None) -> None:
        self.spellings, self.dest, self.kind, self.help = spellings, dest, kind, help
        self.default = {"flag": False, "append": []}.get(kind, default)
        self.metavar, self.choices, self.check = metavar, choices, check


# the --diagnostics-format choices (fxc.diagnostics renders each)
DIAGNOSTICS_FORMATS = ("caret", "msvc", "json")

# the depfile options of the commands that write one (compile; render, whose depfile names
# every file the render read: fxc/reads.py)
DEPFILE_OPTIONS = (
    Option(("-MD",), "MD", "flag",
           "write a Make/Ninja depfile (to -MF, else named after the output)"),
    Option(("-MF",), "MF", "value", "depfile path for -MD", metavar="FILE"),
    Option(("--depfile",), "depfile", "value",
           "write a Make/Ninja depfile (= -MD -MF FILE)", metavar="FILE"),
)
# compile's own options, in the order its --help lists them
COMPILE_OPTIONS = (
    Option(("-t", "--technique"), "technique", "append", "technique to compile"),
    Option(("--all",), "all", "flag", "compile every technique"),
    Option(("-T", "--target"), "target", "value",
           "glsl330|glsl450|essl300|spirv|wgsl|msl (default glsl330; glsl450: Vulkan GLSL, "
           "for glslangValidator -V, not an OpenGL driver), or a profile (ps_3_0) with -E"),
    Option(("-E", "--entry"), "entry", "value",
           "compile a single function (needs a profile with -T)"),
    Option(("--lang",), "lang", "value", "with -E: the output language (default glsl330)"),
    Option(("-o", "--output"), "output", "value",
           "output folder; with -E, the output file (default: print)"),
    Option(("--Fo",), "Fo", "value",
           "fxc.exe's /Fo: with -E the output file (an existing folder is refused: -o DIR/ "
           "writes into a folder); without -E the same as -o"),
    Option(("--Fh",), "Fh", "value",
           "with -E: write a C header with the output as a byte array"),
    Option(("--Fe",), "Fe", "value",
           "also write the warnings and errors the compile prints to FILE (fxc.exe's /Fe; "
           "empty when there are none)", metavar="FILE"),
    Option(("--Vn", "--vn"), "Vn", "value",
           "variable name in the --Fh header (default g_<entry>; --vn as glslangValidator "
           "spells it)"),
    *DEPFILE_OPTIONS,
    Option(("-j", "--jobs"), "jobs", "int",
           "compile N inputs at once, each in a worker process", default=1, metavar="N"),
    Option(("--isolate",), "isolate", "flag",
           "compile each input in a worker process (a crash fails only that input)"),
    Option(("-q", "--quiet"), "quiet", "flag",
           "no output listing, progress bar or summary (diagnostics still shown)"),
    Option(("--cache-dir",), "cache_dir", "value",
           "compile cache folder (default: $FXC_CACHE_DIR or the user cache folder)"),
    Option(("--no-cache",), "no_cache", "flag", "do not read or write the cache"),
    Option(("--no-server",), "no_server", "flag",
           "compile in this process even when `fxc server` runs for this build"),
    Option(("--listing",), "listing", "value",
           "also write a listing of what the compile made to FILE: each stage's code (GLSL, "
           "WGSL, MSL) or its SPIR-V disassembly, under the name of its file (fxc.exe's /Fc)",
           metavar="FILE"),
    Option(("--preprocess",), "preprocess", "value",
           "write the effect as the preprocessor made it, with #line markers, to FILE and "
           "compile nothing (fxc.exe's /P)", metavar="FILE"),
    Option(("--pack-matrix",), "pack_matrix", "value",
           "the matrix packing from each effect's first line, as a '#pragma pack_matrix' "
           "there (fxc.exe's /Zpr row_major, /Zpc column_major; the effect's own pragmas "
           "still change it)", choices=("row_major", "column_major")),
    Option(("-W",), "werror", "flag",
           "treat warnings as errors: an input with warnings fails and writes nothing "
           "(fxc.exe's /WX; as fxc check -W)"),
)
# the preprocessor and diagnostics options of every command that reads effects
COMMON_OPTIONS = (
    Option(("-D",), "defines", "append", "define a preprocessor macro", metavar="NAME[=VALUE]"),
    Option(("-I",), "include_dirs", "append", "add an include search directory", metavar="DIR"),
    Option(("--diagnostics-format",), "diagnostics_format", "value",
           "how to print errors and warnings (default: caret)", default="caret",
           choices=DIAGNOSTICS_FORMATS),
)
# work limits and the path policy (fxc/limits.py, README "Untrusted effects")
POLICY_OPTIONS = (
    Option(("--limit",), "limits", "append",
           "raise or lower a work limit, e.g. --limit script-passes=10000 (names: source-size, "
           "expansion-steps, expansion-tokens, nesting-depth, loop-trips, script-passes, "
           "script-commands, target-pixels, target-memory)", metavar="NAME=N", check="limit"),
    Option(("--allow-path",), "allow_paths", "append", "also read includes and textures from DIR",
           metavar="DIR"),
    Option(("--allow-any-path",), "allow_any_path", "flag",
           "read includes and textures from anywhere (trusted effects only)"),
)
# every option of ``fxc compile``: parser.py adds exactly these to its compile parser
COMPILE_LINE = COMPILE_OPTIONS + COMMON_OPTIONS + POLICY_OPTIONS
# option spelling -> its Option
OPTIONS: dict[str, Option] = {s: o for o in COMPILE_LINE for s in o.spellings}


def _defaults() -> dict[str, Any]:
    """What argparse sets before it reads a compile line (the top level's too)."""
    out: dict[str, Any] = {"version": None, "cmake_dir": False, "targets": None,
                           "command": "compile"}
    for o in COMPILE_LINE:
        out[o.dest] = list(o.default) if isinstance(o.default, list) else o.default
    return out


def _valid(spec: Option, value: str) -> bool:
    if spec.choices is not None:
        return value in spec.choices
    if spec.check == "limit":
        from fxc.limits import parse_limit
        try:
            parse_limit(value)
        except ValueError:
            return False
    return True


def parse_compile(argv: list[str]) -> Args | None:
    """``fxc compile``'s namespace for ``argv`` (the arguments after ``compile``), or None when
    argparse must read the line (see the module docstring)."""
    out = _defaults()
    inputs: list[str] = []
    ended = False                    # the run of inputs is over (an option came after it)
    i = 0
    while i < len(argv):
        a = argv[i]
        i += 1
        if not a or a == "-" or a == "--":
            return None
        if a[0] != "-":
            if ended:
                return None          # argparse: "unrecognized arguments"
            inputs.append(a)
            continue
        if inputs:
            ended = True
        name, eq, attached = a.partition("=")
        spec = OPTIONS.get(name if eq and name.startswith("--") else a)
        if spec is None:
            return None
        dest, kind = spec.dest, spec.kind
        if kind == "flag":
            if eq and name.startswith("--"):
                return None          # argparse: "ignored explicit argument"
            out[dest] = True
            continue
        if eq and name.startswith("--"):
            value = attached
        else:
            if i >= len(argv) or argv[i].startswith("-"):
                return None          # argparse: "expected one argument" (or a negative number)
            value = argv[i]
            i += 1
        if not _valid(spec, value):
            return None
        if kind == "append":
            out[dest] = [*out[dest], value]
        elif kind == "int":
            try:
                out[dest] = int(value)
            except ValueError:
                return None
        else:
            out[dest] = value
    if not inputs:
        return None
    out["inputs"] = inputs
    return Args(**out)
