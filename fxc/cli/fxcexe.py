"""fxc.exe spellings of ``fxc compile`` options, rewritten to ours before argparse sees them.

Input:  the arguments after ``compile``.
Output: the same arguments in our spelling, and the notes to print (options ignored).

``/T ps_3_0`` -> ``-T`` (without ``/E`` the entry point is ``main``, as fxc.exe's: that
default is fxc/cli/compile.py's, for ``-T ps_3_0`` too), ``/E main`` -> ``-E``, ``/Fo out``
-> ``--Fo`` (with ``-E`` always the one output file, never a folder, as fxc.exe; without
``-E`` the effect's folder, as ``-o``), ``/Fh out.h`` -> ``--Fh`` (a C header with the
output as a byte array; ``/Vn name`` names its variable), ``/Fe log`` -> ``--Fe`` (the
warnings and errors the compile prints on stderr, written to that file too: fxc/cli/said.py),
``/D NAME[=V]`` -> ``-D``, ``/I DIR`` -> ``-I``; the value may be attached (``/Tps_3_0``,
``/DFOO=1``) or the next argument. ``/WX`` -> ``-W`` (warnings as errors: an input with
warnings fails and writes nothing, as fxc.exe's). ``/P x.i`` -> ``--preprocess`` (the preprocessed effect, nothing compiled). ``/Fc x.asm`` ->
``--listing`` (each stage's code or SPIR-V disassembly in one file, beside the outputs). ``/Zpr`` and
``/Zpc`` -> ``--pack-matrix
row_major|column_major`` (the default matrix packing, as a ``#pragma pack_matrix`` on the
effect's first line). ``/nologo`` and ``/O0``-``/O3``/``/Od`` are accepted and change nothing
(fxc's output does not depend on an optimisation level); the options of ``NOTED`` (``/Zi``,
``/Vd``, ``/Gpp``, ...) are accepted with a note saying what fxc does instead. The same
options with ``-`` (``-Fo``, ``-Zi``, ``-nologo``) are accepted too, as fxc.exe does; ``/?``
is ``-h``. A command line that starts with an option is ``fxc compile``'s (``fxc /T ps_3_0
/E main x.fx``: fxc/cli/__init__.py). ``@FILE`` (a response file, as fxc.exe's and gcc's)
is replaced by the arguments its lines hold, before anything else reads the command line
(``response_files``).

Any other ``/Name`` (letters and digits only, no file of that name) is an fxc.exe option fxc
does not take (``/Fx``, ``/Fd``): it is returned as unknown, for a usage error that
names it. Left as it was, argparse took it for an input and blamed the effect path instead
("unrecognized arguments: x.fx").

An option whose value is left out (``/T /E main x.fx``, ``/E main /T x.fx``, a last ``/E``) is
a usage error that names it as typed and what its value is; the next option or the input is
never taken for the value.

The value of one of our own options (``-o /out``, ``-I /include``, ``--cache-dir /cache``) is
passed on as it is, never read as an fxc.exe option (``/out`` has the shape of one, and a
container's top-level folder that is not made yet does not exist), unless it is exactly an
fxc.exe option's name (``-T /E main``: ``-T`` was left without its value, argparse says so).

Invariants: an argument that names an existing file or folder is always a path (``/Data/x.fx``
is not ``/D ata/x.fx``); only the exact option names above are rewritten.
"""
from __future__ import annotations

import os

from fxc.cli.quick import OPTIONS

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing
if TYPE_CHECKING:
    import re

# option -> (our spelling, how an attached value must look to count as this option, what its
# value is for the message when it is missing). The patterns are compiled when an attached
# value is first tried (``_shape``): a command line in our own spelling, a cache hit's, then
# imports no ``re``.
VALUED: dict[str, tuple[str, str, str]] = {
    "T": ("-T", r"^[A-Za-z]{2}_\d_\d(?:_level_\d_\d)?$|^[a-z0-9]+$",
          "a profile or target (/T ps_3_0)"),
    "E": ("-E", r"^[A-Za-z_]\w*$", "an entry point (/E main)"),
    "Fo": ("--Fo", r"^.+$", "an output file (/Fo ps.bin)"),
    "Fh": ("--Fh", r"^.+$", "a header file (/Fh ps.h)"),
    "Fe": ("--Fe", r"^.+$", "a file for the warnings and errors (/Fe ps.log)"),
    "Vn": ("--Vn", r"^[A-Za-z_]\w*$", "a variable name (/Vn g_ps)"),
    "P": ("--preprocess", r"^.+$", "the file to write the preprocessed effect to (/P x.i)"),
    "Fc": ("--listing", r"^.+$", "a listing file (/Fc ps.asm)"),
    "D": ("-D", r"^[A-Za-z_]\w*(?:=.*)?$", "a macro (/D NAME=1)"),
    "I": ("-I", r"^[^/].*$", "an include folder (/I include)"),
}
_SHAPES: dict[str, re.Pattern[str]] = {}
# fxc.exe options fxc takes and cannot honour or need not: each is said in a note, so a build
# line written for fxc.exe runs and its log says what the option did not do (refusing one
# failed the build for an option that asks for a listing, a strictness or a code-generation
# choice fxc's GLSL and SPIR-V leave to the driver)
NOTED = {"Zi": "/Zi (debug information) is ignored: fxc writes no debug information",
         "Gec": "/Gec (backwards compatibility) changes nothing: fxc always accepts the D3D9 "
                "syntax",
         "Vd": "/Vd (no validation) is ignored: fxc always validates what it writes "
               "(glslang; spirv-val for SPIR-V)",
         "Ges": "/Ges (strict mode) is ignored: fxc accepts the deprecated syntax and warns",
         "Gis": "/Gis (IEEE strictness) is ignored: the driver compiles fxc's GLSL or SPIR-V "
                "by its own rules",
         "Gpp": "/Gpp (partial precision) is ignored: fxc computes at the precision the "
                "effect declares",
         "Gfa": "/Gfa (avoid flow control) is ignored: the driver chooses how to run branches",
         "Gfp": "/Gfp (prefer flow control) is ignored: the driver chooses how to run branches",
         "Op": "/Op (no preshaders) changes nothing: fxc makes no preshaders",
         "Gdp": "/Gdp (no effect performance mode) changes nothing",
         "Cc": "/Cc (colour-coded listing) is ignored: fxc writes no assembly listing",
         "Vi": "/Vi (include details) is ignored: -MD writes the includes a compile read",
         "Qstrip_reflect": "/Qstrip_reflect changes nothing: fxc's shaders carry no D3D "
                           "reflection (the manifest is beside them)",
         "Qstrip_debug": "/Qstrip_debug changes nothing: fxc writes no debug information"}
# options without a value that have a spelling of ours (the arguments they become)
FLAGS = {"WX": ("-W",),
         # the default matrix packing, as fxc.exe's: a '#pragma pack_matrix' in the effect
         # still changes it from where it stands
         "Zpr": ("--pack-matrix", "row_major"), "Zpc": ("--pack-matrix", "column_major")}
_ORDER = sorted(VALUED, key=len, reverse=True)     # Fo/Fh/Fe/Vn before a one-letter option
# what to do instead, for the fxc.exe options users reach for most
HINTS = {
    "fx": "fxc writes no hex listing; /Fc writes the listing (the SPIR-V disassembly)",
}


# translate's answer: (our spelling of the arguments, the notes to print (options ignored),
# the fxc.exe options fxc does not take, as typed, the usage errors for options given without
# their value). A plain tuple: typing.NamedTuple would import typing, which a cache hit does
# not otherwise need.
Translated = tuple[list[str], list[str], list[str], list[str]]


def _shape(name: str) -> re.Pattern[str]:
    pattern = _SHAPES.get(name)
    if pattern is None:
        import re
        pattern = _SHAPES[name] = re.compile(VALUED[name][1])
    return pattern


def _quiet(body: str) -> bool:
    """``nologo``, ``O0``-``O3``, ``Od``: accepted, changing nothing."""
    return body == "nologo" or (len(body) == 2 and body[0] == "O" and body[1] in "0123d")


def _option_shape(arg: str) -> bool:
    """``/Name`` of ASCII letters, digits and ``_`` (a path has a '.' or a second '/')."""
    return len(arg) > 1 and arg[0] == "/" and arg[1].isascii() and arg[1].isalpha() \
        and all(c.isascii() and (c.isalnum() or c == "_") for c in arg[2:])


def unknown_message(unknown: list[str]) -> str:
    """The usage error for fxc.exe options fxc does not take (argparse's error() prints it)."""
    parts = []
    for a in unknown:
        hint = HINTS.get(a[1:].lower())
        parts.append(f"'{a}'" + (f" ({hint})" if hint else ""))
    return "unrecognized fxc.exe option " + ", ".join(parts) + "; fxc takes " + taken()


def taken() -> str:
    """The fxc.exe options fxc takes, as the compile command's help and the unknown-option
    error list them (the help listed fewer: /P, /Zpr, @FILE and most noted ones taken but
    not named)."""
    return ("/T /E /Fo /Fh /Fe /Vn /Fc /D /I /P /WX /Zpr /Zpc /nologo /O0-/O3 /Od, @FILE response "
            "files, and with a note " + " ".join("/" + n for n in NOTED))


def _an_option(arg: str) -> bool:
    """Whether ``arg`` is an option as it stands: ours (``-x``), or an fxc.exe option's exact
    name (``/E``, ``/nologo``; not ``/out``, nor an attached value's ``/Tps_3_0``)."""
    if arg[:1] == "-":
        return True
    body = arg[1:]
    return arg[:1] == "/" and (body in VALUED or body in FLAGS or body in NOTED or body == "?"
                               or _quiet(body))


def _not_a_value(name: str, value: str) -> str | None:
    """Why ``value``, the argument after a detached ``/name``, is not its value (the value
    was left out and the next option or the input was taken for it), else None: without
    this ``/T /E main x.fx`` read '/E' as the target and blamed it, ``/E main /T x.fx``
    took the effect for the profile and then said the input was missing, and ``/Fo x.fx``
    took the effect for the output file (with a second input, it was overwritten)."""
    if os.path.exists(value):
        if name in ("T", "E", "Vn") and not _shape(name).match(value):
            return f"'{value}' is a file"
        if name in ("Fo", "Fh", "Fe") and value.lower().endswith(".fx") \
                and os.path.isfile(value):
            return f"'{value}' is an effect"     # the output never replaces a source
        return None
    if value == "/?" or (len(value) > 1 and value[0] == "-") or _option_shape(value):
        return f"'{value}' is the next option"
    return None


def translate(args: list[str]) -> Translated:
    out: list[str] = []
    notes: list[str] = []
    unknown: list[str] = []
    missing: list[str] = []
    i = 0
    while i < len(args):
        a = args[i]
        i += 1
        spec = OPTIONS.get(a)
        if spec is not None and spec.kind != "flag" and i < len(args) and args[i] \
                and not _an_option(args[i]):
            out += [a, args[i]]             # our option and its value, as typed
            i += 1
            continue
        if len(a) < 2 or a[0] not in "/-" or a.startswith("--") or os.path.exists(a):
            out.append(a)
            continue
        body = a[1:]
        if body == "?":                  # fxc.exe's help
            out.append("-h")
            continue
        if _quiet(body):
            continue
        if body in NOTED:
            notes.append(NOTED[body])
            continue
        if body in FLAGS:
            out += FLAGS[body]
            continue
        if a[0] == "-" and body in ("T", "E", "D", "I"):      # already ours
            out.append(a)
            continue
        for name in _ORDER:
            ours, _, what = VALUED[name]
            if body == name:
                why = "it is the last argument" if i == len(args) else _not_a_value(name, args[i])
                if why is None:
                    out += [ours, args[i]]
                    i += 1
                else:                           # the next argument is read on its own
                    missing.append(f"{a} needs {what}: {why}")
                break
            if a[0] == "/" and body.startswith(name) and _shape(name).match(body[len(name):]):
                out += [ours, body[len(name):]]
                break
            if body.startswith(name) and name in ("Fo", "Fh", "Fe", "Vn") and a[0] == "-":
                out += [ours, body[len(name):]]
                break
        else:
            if _option_shape(a):
                unknown.append(a)
            else:
                out.append(a)
    return out, notes, unknown, missing


# how deep response files may name response files (gcc has no bound; a cycle is said as one)
RESPONSE_DEPTH = 8


def response_files(args: list[str]) -> list[str]:
    """``args`` with each ``@FILE`` replaced by the arguments of its lines (each line split as
    a POSIX shell does: fxc.exe's one option per line, and gcc's, CMake's and MSBuild's
    quoted words, read alike; UTF-8, or UTF-16 with a BOM: ``_response_text``); ``@FILE``
    inside one is read too. Raises ``ValueError`` with
    the message of a usage error: a file that cannot be read, a line whose quotes do not
    close (FILE:LINE), a file that names itself."""
    return _expand(args, ())


def _expand(args: list[str], within: tuple[str, ...]) -> list[str]:
    out: list[str] = []
    for a in args:
        if len(a) < 2 or a[0] != "@":
            out.append(a)
            continue
        path = a[1:]
        real = os.path.realpath(path)
        if real in within or len(within) >= RESPONSE_DEPTH:
            raise ValueError(f"response file '{path}' names itself (through "
                             f"{' -> '.join(within) or path})" if real in within else
                             f"response files nested deeper than {RESPONSE_DEPTH} at '{path}'")
        try:
            with open(path, "rb") as f:
                lines = _response_text(path, f.read()).splitlines()
        except OSError as e:
            raise ValueError(f"cannot read response file '{path}': {e.strerror}") from None
        import shlex
        words: list[str] = []
        for n, line in enumerate(lines, 1):
            try:
                words += shlex.split(line)
            except ValueError as e:
                raise ValueError(f"{path}:{n}: {e} (response file)") from None
        out += _expand(words, (*within, real))
    return out


def _response_text(path: str, data: bytes) -> str:
    """A response file's text: UTF-16 (LE or BE) or UTF-8 after a byte-order mark, else
    UTF-8 (bytes that are not, as surrogate escapes: a path is bytes on POSIX). Read, not
    refused as a UTF-16 effect is: MSVC's cl and link read UTF-16 response files with a BOM,
    and Windows build tools write them so (fxc.exe itself refuses a UTF-16 effect, which
    fxc does too); the BOM says which it is, so nothing is guessed. UTF-16 without one (NUL
    bytes) is a usage error, never words of its bytes."""
    import codecs
    if data[:2] in (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE):
        try:
            return data.decode("utf-16")
        except UnicodeDecodeError as e:
            raise ValueError(f"response file '{path}': not UTF-16 past its byte-order mark "
                             f"(byte {e.start})") from None
    if data[:3] == codecs.BOM_UTF8:
        data = data[3:]
    if b"\0" in data:
        raise ValueError(f"response file '{path}' is not text (UTF-16 without a byte-order "
                         "mark, or binary): write it as UTF-8, or UTF-16 with a BOM")
    return data.decode("utf-8", errors="surrogateescape")
