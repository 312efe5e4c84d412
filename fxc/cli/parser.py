"""The ``fxc`` command line as argparse parses it: every command's options, help and usage errors.

Input:  ``build_parser(only)``: the whole command line, or one command's parser only.
Output: an ``argparse.ArgumentParser`` (fxc/cli/__init__.py parses with it and dispatches).

Invariants: imported only when argparse parses (the common ``fxc compile`` lines are read
without it, fxc/cli/quick.py, so a cache hit imports neither argparse nor gettext nor
locale); compile's options, and the -D/-I/--diagnostics-format/--limit/--allow-path
options every effect command takes, come from quick.py's one table (``Option``), so the two
readers cannot disagree on a spelling, a destination or a default
(tests/cli/test_quick_parse.py).
"""
from __future__ import annotations

import argparse
import os
import sys

from fxc import __version__
from fxc.cli.fxcexe import taken
from fxc.cli.quick import (COMMON_OPTIONS, COMPILE_OPTIONS, DEPFILE_OPTIONS, POLICY_OPTIONS,
                           Option)

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    from typing import Any

EPILOG = """examples:
  fxc check effect.fx                      parse and type-check, report diagnostics
  fxc info effect.fx --json                the effect model (parameters, techniques, ...)
  fxc compile effect.fx -t Main -T glsl330 -o build/   one file per pass and stage + manifest
  fxc compile effect.fx -E PS -T ps_3_0    compile a single function, like fxc.exe
  fxc /T ps_3_0 /E PS /Fo ps.glsl effect.fx   the same, as fxc.exe (compile implied)
  fxc compile shaders/ -T spirv -o build/ -j 4        a folder of effects, 4 at a time
  fxc compile e.fx --all -o build/e -MD     ... and build/e/manifest.d for Make/Ninja
  fxc render samples/phong.toml -o out/phong.png       render a scene headless
  fxc render blur.fx --input photo.png -o blurred.png  run a post-process effect on an image
  fxc conformance tests/conformance        run shader_test conformance files
  fxc stability samples/phong.fx           source lines that give NaN/Inf on extreme inputs
  fxc accuracy samples/phong.fx -t Lighting   GPU time next to the error against float64
  fxc accuracy samples/bloom.fx -t Bloom --whole   the whole technique against float64
  fxc tradeoff samples/blur.fx -t Repeat --vary Passes=1,2,4,8 --plot blur.png
                                           error against GPU time over variants
"""


def _seconds(text: str) -> float:
    """A duration: a finite number of seconds above 0 (``nan``, ``inf``, 0 and negatives are
    argparse's usage error, exit 2)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of seconds: {text!r}") from None
    if not (0 < v < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds above 0, "
                                         f"not {text!r}")
    return v


def add_option(p: argparse.ArgumentParser, o: Option) -> None:
    """Add one option of fxc/cli/quick.py's table to ``p``, as argparse spells its kind."""
    kw: dict[str, Any] = {"dest": o.dest, "help": o.help}
    if o.kind == "flag":
        kw["action"] = "store_true"
    elif o.kind == "append":
        kw.update(action="append", default=o.default)
    else:
        kw["default"] = o.default
    if o.kind == "int":
        kw["type"] = int
    if o.check == "limit":
        from fxc.cli.options import limit_item
        kw["type"] = limit_item
    if o.metavar is not None:
        kw["metavar"] = o.metavar
    if o.choices is not None:
        kw["choices"] = list(o.choices)
    p.add_argument(*o.spellings, **kw)


def _common(p: argparse.ArgumentParser) -> None:
    for o in COMMON_OPTIONS:
        add_option(p, o)
    _policy(p)


def _policy(p: argparse.ArgumentParser) -> None:
    """Work limits and the path policy (fxc/limits.py, README "Untrusted effects")."""
    for o in POLICY_OPTIONS:
        add_option(p, o)


def _device(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gpu", action="store_true", help="require a GPU context (fail on llvmpipe)")
    p.add_argument("--cpu", action="store_true", help="force the CPU (Mesa llvmpipe)")


class _Version(argparse.Action):
    """``--version``: fxc's version, then which glslang makes SPIR-V here (in process, or
    glslangValidator processes and why), looked up only when asked."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        from fxc.back.tools.glslang import backend
        print(f"fxc {__version__}\nSPIR-V: {backend()}")
        parser.exit()


class _Unused:
    """Stands in for a command's parser that this run does not need (``build_parser(only=)``)."""

    def add_argument(self, *args: Any, **kwargs: Any) -> None:
        pass


class _Formatter(argparse.HelpFormatter):
    """argparse's formatter, with the terminal width looked up as ``shutil.get_terminal_size``
    does (``$COLUMNS``, else the terminal, else 80) but without importing shutil: its bz2 and
    lzma imports cost a cache hit (argparse makes a formatter for every option it adds)."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24,
                 width: int | None = None) -> None:
        super().__init__(prog, indent_increment, max_help_position,
                         _columns() - 2 if width is None else width)


class _RawFormatter(_Formatter, argparse.RawDescriptionHelpFormatter):
    """The same for the top-level parser, whose epilog is laid out by hand."""


def _columns() -> int:
    try:
        cols = int(os.environ.get("COLUMNS", "0"))
    except ValueError:
        cols = 0
    if cols <= 0:
        try:
            cols = os.get_terminal_size(sys.__stdout__.fileno()).columns \
                if sys.__stdout__ is not None else 0
        except (AttributeError, ValueError, OSError):
            cols = 0
    return cols if cols > 0 else 80


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or with ``only`` just that command's parser: argparse makes a
    help formatter (and asks the terminal its size) for every option it adds, which cost a
    cache hit more than reading its entry."""
    ap = argparse.ArgumentParser(prog="fxc", description="Effect-file (.fx) compiler and runtime.",
                                 epilog=EPILOG, formatter_class=_RawFormatter)
    ap.add_argument("--version", action=_Version, nargs=0,
                    help="show fxc's version and which glslang makes SPIR-V, and exit")
    ap.add_argument("--cmake-dir", action="store_true",
                    help="print the folder of the CMake module (FxcEffects.cmake) and exit")
    ap.add_argument("--targets", nargs="*", metavar="NAME", default=None,
                    help="print the compile targets (-T), one a line, and exit; with NAMEs, "
                         "exit 1 naming each that is not a target (FxcEffects.cmake asks)")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND")

    def add(name: str, **kwargs: Any) -> Any:
        return sub.add_parser(name, formatter_class=_Formatter, **kwargs) \
            if only in (None, name) else _Unused()

    p = add("check", help="parse and check effects; exit 1 on errors")
    p.add_argument("files", nargs="+", metavar="FILE_OR_DIR",
                   help="effects; a folder is every .fx below it")
    p.add_argument("-W", dest="werror", action="store_true", help="treat warnings as errors")
    _common(p)

    p = add("info", help="print the effect model (rich table or --json)")
    p.add_argument("file")
    p.add_argument("--json", action="store_true", help="print the Effect as JSON")
    p.add_argument("--registers", action="store_true", help="show the D3D constant register map")
    _common(p)

    p = add("compile", help="compile effects to GLSL, SPIR-V, WGSL, MSL (+ manifest)",
                       description="Compile effects (files, or folders of *.fx) to shader files "
                       "and a manifest. fxc.exe spellings are accepted too: " + taken() + ".")
    p.add_argument("inputs", nargs="+", metavar="FILE_OR_DIR", help="effects or folders of them")
    for o in COMPILE_OPTIONS:
        add_option(p, o)
    _common(p)

    p = add("server", help="start, stop or show a warm compile server that fxc compile uses",
            description="A warm compile server: `fxc compile` hands its command line over "
            "to it (same output, same exit status) while one runs for this exact build and "
            "environment; nothing uses it until it is started. Same user only.")
    p.add_argument("action", choices=["start", "stop", "status"])
    p.add_argument("--idle-timeout", type=_seconds, default=900.0, metavar="SECONDS",
                   help="start: exit after this long without a request (default 900)")
    p.add_argument("--all", action="store_true",
                   help="stop: every server of this user, not only this build's")
    p.add_argument("-q", "--quiet", action="store_true", help="start, stop: print nothing")

    p = add("cache", help="show or empty the compile cache")
    p.add_argument("action", choices=["stats", "clean"])
    p.add_argument("--cache-dir", help="cache folder (default: $FXC_CACHE_DIR or the user "
                   "cache folder)")

    p = add("render", help="render a scene (.toml) or an effect (.fx) headless")
    p.add_argument("input", help="scene .toml or effect .fx")
    p.add_argument("-o", "--output", required=True, help="output image (.png, .exr, ...)")
    p.add_argument("--size", help="output size WxH (default: the scene's, or the input image's)")
    # -t as compile, stability, accuracy and tradeoff spell it
    p.add_argument("-t", "--technique",
                   help="technique to run (default: the effect's Script, else the first)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter by name or semantic (repeatable), e.g. --set freq=5")
    p.add_argument("--input", dest="input_image",
                   help="input image for post-process effects (what ScriptExternal=color provides)")
    p.add_argument("--texture", action="append", default=[], metavar="NAME=FILE",
                   help="load FILE for texture NAME instead of its ResourceName (repeatable)")
    p.add_argument("--mesh", help="the object an object effect (.fx) is drawn on: sphere "
                   "(default), teapot, torus, plane, cube, quad or an .obj file")
    p.add_argument("--frames", type=int, default=1, help="frames to render (Time advances)")
    p.add_argument("--time", type=float, default=0.0, help="value of the Time semantic, seconds")
    p.add_argument("--missing-textures", choices=["error", "checker"], default=None,
                   help="a texture file that cannot be found: an error (default, or "
                        "FXC_TEXTURE_FALLBACK=1 for checker) or a magenta/black checker")
    for o in DEPFILE_OPTIONS:    # the depfile names every file the render read
        add_option(p, o)
    _device(p)
    _common(p)

    p = add("demo", help="compile and render every sample to an output folder")
    p.add_argument("samples", nargs="?", default="samples", help="folder of *.toml scenes")
    p.add_argument("-o", "--output", default="out", help="folder for the images (default: out)")
    p.add_argument("--isolate", action=argparse.BooleanOptionalAction, default=True,
                   help="render each scene in a worker process, so a driver crash (SIGFPE, "
                        "SIGSEGV) fails that scene only (default: on)")
    p.add_argument("--tradeoffs", action=argparse.BooleanOptionalAction, default=True,
                   help="also write the seed's trade-off plots (bloom, blur, parallax: "
                        "tradeoff_*.png and .json; default: on)")
    p.add_argument("--tradeoff-reps", type=int, default=5, metavar="N",
                   help="timed renders per trade-off variant (default 5)")
    _device(p)
    _policy(p)

    p = add("stability", help="find source lines that make NaN/Inf on extreme inputs")
    p.add_argument("file")
    p.add_argument("-t", "--technique", help="only this technique (default: all)")
    p.add_argument("-p", "--pass", dest="pass_name", help="only this pass")
    p.add_argument("--json", action="store_true")
    p.add_argument("--strict", action="store_true", help="exit 1 when issues are found")
    p.add_argument("--precision", choices=["float32", "float64", "both"], default="float32",
                   help="interpreter precision (float32: as the GPU computes)")
    p.add_argument("--bits", type=float, default=12.0, metavar="N",
                   help="also report where float32 loses more than N bits against float64 "
                        "(default 12; 0: do not check)")
    p.add_argument("--iterations", action="store_true",
                   help="report each loop's float32 error against float64 per iteration")
    p.add_argument("--set", dest="set_uniforms", action="append", default=[],
                   metavar="NAME=V[,V...]", help="a uniform's value for --iterations "
                   "(a loop with a uniform trip count: --set NumSteps=64)")
    p.add_argument("--half-tol", type=float, default=0.01, metavar="T",
                   help="report where fp16 evaluation of half code moves a value more than T "
                        "(relative) from float32 (default 0.01; 0: do not check)")
    _common(p)

    p = add("accuracy", help="time a pass's pixel shader and compare with float64")
    p.add_argument("file")
    p.add_argument("-t", "--technique", required=True)
    p.add_argument("-p", "--pass", dest="pass_name", help="pass (default: the first)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--size", help="WxH probe pixels (default 128x128)")
    p.add_argument("--reps", type=int, default=20, help="timed draws (median reported)")
    p.add_argument("--whole", action="store_true",
                   help="the whole technique (every pass, its targets and formats) on the GPU "
                        "path against the float64 reference, split into target-format and "
                        "arithmetic error (size default 256x256)")
    p.add_argument("--threshold", type=float, default=2.0 / 255.0,
                   help="--whole: error above which a pass is reported (default 2/255)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="--whole: a parameter value (repeatable)")
    p.add_argument("--input", dest="input_image", help="--whole: the input image of a post "
                   "effect (default: the samples' test image, else a gradient)")
    p.add_argument("--frames", type=int, default=1, help="--whole: frames rendered first")
    p.add_argument("--rounds", type=int, metavar="N",
                   help="--whole per round count 1..N: the script's LoopByCount parameter set "
                        "to 1..N, or frames 1..N of one run (feedback targets); implies --whole")
    p.add_argument("--rounds-of", dest="rounds_of", metavar="frames|PARAM",
                   help="--rounds: what a round is (default: the script's one LoopByCount "
                        "parameter, else frames)")
    _device(p)
    _common(p)

    p = add("tradeoff", help="error against GPU time over variants of a technique",
                       description="Render every combination of the --vary values, time each "
                       "on the GPU (median of --reps timer queries) and compare it with the "
                       "float64 image of the most accurate variant.")
    p.add_argument("file", help="effect .fx (post-process on --input, or an object effect) or "
                                "scene .toml")
    p.add_argument("-t", "--technique", help="technique (default: the effect's Script choice)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=v1,v2,...",
                   help="a parameter, a -D macro, TARGET.ViewportRatio, TARGET.Format or "
                        "precision=float|half, with its values (repeatable: every combination)")
    p.add_argument("--best", action="append", default=[], metavar="NAME=VALUE",
                   help="the most accurate value of a varied name (default: float, the "
                        "largest number, the widest format)")
    p.add_argument("--reps", type=int, default=7, help="timed renders per variant (median)")
    p.add_argument("--size", help="output size WxH (default: the input's, or the scene's)")
    p.add_argument("--input", dest="input_image", help="input image for a post-process effect")
    p.add_argument("--metric", choices=["rms", "max"], default="rms",
                   help="error for the sort's ties, the Pareto front and the plot (default rms)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", metavar="FILE.png", help="write error against time as a PNG")
    _device(p)
    _common(p)

    p = add("conformance", help="run .shader_test conformance files")
    p.add_argument("paths", nargs="+")
    p.add_argument("--json", action="store_true")
    p.add_argument("--report-only", action="store_true", help="exit 0 even when tests fail")
    p.add_argument("--sm", action="append", default=[], help="shader models to run (2.0, 3.0, 4.0)")
    p.add_argument("-j", "--jobs", type=int, default=1, metavar="N",
                   help="worker processes running files side by side (default 1)")
    p.add_argument("--in-process", action="store_true",
                   help="run every case in this process (faster start; a case that crashes "
                        "the GL driver then ends the run)")
    _device(p)
    return ap


def command_parser(ap: argparse.ArgumentParser, command: str | None) -> argparse.ArgumentParser:
    """The parser of ``command`` (the top level's when there is none), for its usage error."""
    for action in ap._actions:
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            parser: argparse.ArgumentParser = action.choices[command]
            return parser
    return ap


# glslangValidator's spellings a user of it reaches for, and fxc's for the same thing.
GLSLANG_HINTS = {
    "-e": "-E ENTRY (the entry point)", "-S": "-T vs_3_0|ps_3_0 (the stage, as a profile)",
    "-V": "--lang spirv (SPIR-V output, with -E)", "-G": "--lang spirv",
    "--target-env": "-T spirv or --lang spirv (Vulkan 1.0 SPIR-V)",
    "--entry-point": "-E ENTRY",
}


def not_a_command(arg: str, commands: list[str]) -> str:
    """The usage error for ``fxc ARG ...`` where ARG is no command: a file (glslangValidator
    validates ``glslangValidator x.frag``) says which command takes it; a misspelt command
    gets a 'did you mean' (argparse listed the choices only)."""
    import os

    from fxc.diagnostics import suggest
    if os.path.exists(arg) or arg.lower().endswith((".fx", ".fxh", ".toml")):
        if arg.lower().endswith(".toml"):
            return (f"'{arg}' is a scene file, not a command: render it with "
                    f"'fxc render {arg} -o out.png'")
        # "is a file" of a name that is no file sent the user looking for a typo in the
        # command rather than in the path
        what = ("is a file, not a command" if os.path.exists(arg)
                else "is not a command (and there is no such file)")
        return (f"'{arg}' {what}: 'fxc check {arg}' checks it, "
                f"'fxc compile {arg} -o DIR' compiles it (fxc.exe's options, as "
                f"'fxc /T ps_3_0 /E main {arg}', imply compile)")
    return (f"unknown command '{arg}'{suggest(arg, commands)} (commands: "
            f"{', '.join(commands)})")


def glslang_hint(extra: list[str]) -> str:
    """What to add to 'unrecognized arguments' when some of them are glslangValidator's."""
    said = [f"{a} -> {GLSLANG_HINTS[a]}" for a in dict.fromkeys(extra) if a in GLSLANG_HINTS]
    return ("; glslangValidator's options are spelt as fxc.exe's here: " + ", ".join(said)
            if said else "")
