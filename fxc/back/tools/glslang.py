"""glslangValidator: validate emitted GLSL (330 core, ES 300, Vulkan 450) and make SPIR-V.

Input:  one ``StageSource`` (emitted GLSL of one stage), the target, and the effect's path.
Output: True/False (validation) or the SPIR-V binary; glslang's messages become Diagnostics.

Invariants:
- Errors point at the .fx source, not at the emitted code. The emitted line of a message is
  mapped through ``StageSource.line_map`` (emitted line -> (file, line)) first, then through the
  code's own ``#line N``, ``#line N S`` and ``#line N "file"`` directives (GLSL 4.50 spec 3.4;
  the quoted form is GL_GOOGLE_cpp_style_line_directive). The directives are blanked in the copy
  glslang sees, so the line numbers it reports are physical lines of the emitted code and one
  table resolves them, whichever way the writer recorded positions.
- Every glslang error is a back-end error (E0703): the checker accepted the effect, so the note
  says it means an fxc bug or an unsupported feature, and quotes the emitted line.
- The tool runs in a private temp dir (``process.run_tool``); a missing binary is E0701.
- Vulkan SPIR-V (``-V``, with or without ``--spirv-val``/``--spirv-dis``) and the OpenGL /
  ES checks (GLSL 330, ES 300: no flag, or ``-l``) run in process in glslang's own library
  where ``make setup`` built it (fxc/back/tools/glslang_lib.py: the same modules, texts and
  messages, without a process per pass), unless ``$FXC_GLSLANGVALIDATOR`` names a glslang to
  run; without the library, glslangValidator runs (and for a GL check whose preprocessing
  said anything: ``glslang_lib.Library.check_gl``). ``backend()`` says which.
"""
from __future__ import annotations

import dataclasses
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from fxc.codecache import regex
from fxc.diagnostics import Diagnostics
from fxc.program import StageSource
from fxc.source import Origin
from fxc.back.tools.locate import env_var, find_tool, require_tool
from fxc.back.tools.process import DEFAULT_TIMEOUT_S, ToolRun, remember, run_tool

if TYPE_CHECKING:
    from fxc.back.tools import glslang_lib

STAGE_EXT = {"vertex": "vert", "fragment": "frag"}
TOOL = "glslangValidator"

# `ERROR: 0:12: 'foo' : undeclared identifier` (without -V) or `ERROR: fragment.frag:12: ...`
# (with -V); linker messages have no position: `ERROR: Linking fragment stage: ...`.
_MESSAGE = regex(r"^(ERROR|WARNING): (?:(\S*?):(\d+): )?(.*?)\s*$")
_NOISE = regex(r"^(\d+ compilation errors\.|'' : compilation terminated"
               r"|Linking \w+ stage: Missing entry point)")
_LINE_DIRECTIVE = regex(r'^\s*#\s*line\s+(\d+)(?:\s+(\d+|"[^"]*"))?\s*(?://.*)?$')
_QUOTED = regex(r"^'([A-Za-z_]\w*)'")
# What every ``_LINE_DIRECTIVE`` line holds: text without it has none.
_ANY_LINE = regex(r"#\s*line")


@dataclass(frozen=True, slots=True)
class ToolMessage:
    """One glslang error or warning, its position mapped back to the input file and line it is
    about."""
    severity: str          # 'ERROR' | 'WARNING'
    file: str | None       # input file it is about (None: the link step)
    line: int | None       # physical line of that file, 1-based
    text: str              # glslang's message without the position


@dataclass(frozen=True, slots=True)
class _Input:
    """One stage as handed to glslang: the code it saw and its line table back to the .fx."""
    stage: StageSource
    code: str                                  # what glslang saw (``#line`` blanked)
    table: dict[int, tuple[str, int]]          # its physical line -> .fx (file, line)


def line_table(code: str, line_map: dict[int, tuple[str, int]], default_file: str,
               files: Sequence[str] = ()) -> tuple[str, dict[int, tuple[str, int]]]:
    """The code with ``#line`` directives blanked, and physical line -> (file, line).

    ``line_map`` wins where it has an entry; ``#line N S`` names file ``files[S]`` (the
    effect's main file ``default_file`` when S is absent or out of range).
    """
    table: dict[int, tuple[str, int]] = {}
    if _ANY_LINE.search(code) is None and _OTHER_BREAKS.search(code) is None:
        # No directive (the writer's code has none: its positions are in ``line_map``) and
        # only newlines: the code is its own copy, line for line.
        for n, where in line_map.items():
            table[int(n)] = (where[0], int(where[1]))
        return (code if code.endswith("\n") else code + "\n"), table
    out_lines: list[str] = []
    current: tuple[str, int] | None = None   # (file, line) of the next physical line
    for n, text in enumerate(code.splitlines(), start=1):
        m = _LINE_DIRECTIVE.match(text)
        if m:
            current = (_directive_file(m.group(2), default_file, files), int(m.group(1)))
            out_lines.append("")
            continue
        out_lines.append(text)
        if current is not None:
            table[n] = current
            current = (current[0], current[1] + 1)
    for n, where in line_map.items():
        table[int(n)] = (where[0], int(where[1]))
    return "\n".join(out_lines) + "\n", table


def _directive_file(arg: str | None, default_file: str, files: Sequence[str]) -> str:
    if arg is None:
        return default_file
    if arg.startswith('"'):
        return arg[1:-1]
    i = int(arg)
    return files[i] if 0 <= i < len(files) else default_file


def parse_messages(output: str, names: Sequence[str] = ()) -> list[ToolMessage]:
    """glslang's ERROR/WARNING lines, without the summary and follow-on lines.

    With several input files glslang prints each file's name on a line of its own before that
    file's messages, and ``0:N`` positions (``name:N`` with -V or -l); link messages come last,
    without a position, and may continue on indented lines.
    """
    found: list[ToolMessage] = []
    if "ERROR: " not in output and "WARNING: " not in output:
        # Every message starts so (``_MESSAGE``), and a continuation needs a message before
        # it: nothing to find. The common case, and a SPIR-V run's output is mostly its
        # disassembly, hundreds of lines no message is in.
        return found
    current: str | None = names[0] if len(names) == 1 else None
    for raw in output.splitlines():
        line = raw.strip()
        if line in names:
            current = line
            continue
        if raw[:1].isspace() and line and found and found[-1].line is None:
            last = found.pop()    # a continuation of a link message
            found.append(ToolMessage(last.severity, last.file, None, f"{last.text} {line}"))
            continue
        m = _MESSAGE.match(line)
        if not m or _NOISE.match(m.group(4)):
            continue
        where, num, text = m.group(2), m.group(3), m.group(4)
        if num is None:
            found.append(ToolMessage(m.group(1), None, None, text))
            continue
        file = where if where in names else current
        found.append(ToolMessage(m.group(1), file, int(num), text))
    return found


def report(messages: list[ToolMessage], inputs: dict[str, _Input], diags: Diagnostics, *,
           target: str, warnings: bool = False) -> None:
    """Turn glslang messages into E0703 errors (and W0703 warnings) at .fx positions."""
    for msg in messages:
        if msg.severity == "WARNING" and not warnings:
            continue
        inp = inputs.get(msg.file) if msg.file is not None else None
        origin, emitted, what = None, "", "vertex and fragment shaders"
        if inp is not None:
            what = f"{inp.stage.stage} shader"
            where = inp.table.get(msg.line) if msg.line is not None else None
            origin = _origin(where, msg.text, diags) if where else None
            lines = inp.code.splitlines()
            if msg.line is not None and 0 < msg.line <= len(lines):
                emitted = f" at line {msg.line} (`{lines[msg.line - 1].strip()}`)"
        note = (f"back-end error: {TOOL} rejected the emitted {what} ({target}){emitted}; "
                f"this is an fxc bug or a feature fxc does not support", None)
        if msg.severity == "ERROR":
            diags.error("E0703", f"glslang: {msg.text}", origin, notes=(note,))
        else:
            diags.warning("W0703", f"glslang: {msg.text}", origin, notes=(note,))


def _origin(where: tuple[str, int], text: str, diags: Diagnostics) -> Origin:
    """Column 1 of the mapped line, or the column of the quoted identifier if that line has it."""
    file, line = where
    col = 1
    m = _QUOTED.match(text)
    source = diags.files.get(file) or (diags.source_map.files.get(file)
                                       if diags.source_map is not None else None)
    if m and source is not None:
        src_lines = source.splitlines()
        if 0 < line <= len(src_lines):
            hit = re.search(rf"\b{re.escape(m.group(1))}\b", src_lines[line - 1])
            if hit:
                col = hit.start() + 1
    return Origin(file, line, col)


def _inputs(stages: Sequence[StageSource], file: str, files: Sequence[str]
            ) -> dict[str, _Input]:
    """glslang's input files of one run: ``vertex.vert`` / ``fragment.frag`` -> code + table."""
    inputs: dict[str, _Input] = {}
    for st in stages:
        code, table = line_table(st.code, st.line_map, file, files)
        inputs[f"{st.stage}.{STAGE_EXT[st.stage]}"] = _Input(st, code, table)
    return inputs


# The glslangValidator arguments the in-process glslang (glslang_lib) stands in for: Vulkan
# SPIR-V, with the validator and the disassembler or without. The SPIR-V compiles below spell
# their arguments with _VULKAN, so that they and _tool_run's test cannot drift apart.
_VULKAN = ["-V", "--target-env", "vulkan1.0"]
_LIB_FLAGS = ("--spirv-val", "--spirv-dis")
# ... and the GLSL (OpenGL / ES) checks: one stage alone, or the stages linked (-l).
_GL_ARGS: tuple[list[str], ...] = ([], ["-l"])


def in_process() -> "glslang_lib.Library | None":
    """The in-process glslang, unless ``$FXC_GLSLANGVALIDATOR`` names a binary: a glslang the
    user chose is the one that runs. Imported late: ctypes is not needed for GLSL targets."""
    if os.environ.get(env_var(TOOL)):
        return None
    from fxc.back.tools import glslang_lib
    return glslang_lib.load()


def warm_up(glsl: str = "glsl450", *, background: bool = True) -> None:
    """Start glslang in process on its built-in tables for ``glsl`` now
    (``glslang_lib.warm_up``), when it is what will check that GLSL or make SPIR-V from it:
    for a compile that will need it, before the front end."""
    if not os.environ.get(env_var(TOOL)):
        from fxc.back.tools import glslang_lib
        glslang_lib.warm_up(glsl, background=background)


def backend() -> str:
    """Which glslang makes SPIR-V in this process, in words (``fxc --version``)."""
    lib = in_process()
    if lib is not None:
        return f"glslang in process ({lib.path})"
    binary = find_tool(TOOL)
    if os.environ.get(env_var(TOOL)):
        why = f"{env_var(TOOL)} is set"
    else:
        from fxc.back.tools import glslang_lib
        why = glslang_lib.why_not() or "?"
    return f"{binary or TOOL + ' (not found)'} processes ({why})"


def _tool_run(args: list[str], inputs: dict[str, _Input], outputs: tuple[str, ...],
              diags: Diagnostics, timeout: float) -> ToolRun | None:
    """glslangValidator ``args`` on ``inputs``: in process where glslang_lib can do exactly
    that (Vulkan SPIR-V, the GL / ES checks), else in a process; successful runs are
    remembered either way."""
    codes: dict[str, bytes | str] = {name: i.code for name, i in inputs.items()}
    texts = {name: i.code for name, i in inputs.items()}
    flags = args[len(_VULKAN):]
    vulkan = args[:len(_VULKAN)] == _VULKAN and all(f in _LIB_FLAGS for f in flags)
    gl = args in _GL_ARGS and not outputs
    lib = in_process() if vulkan or gl else None
    if lib is not None:
        make: Callable[[], ToolRun | None] = (
            (lambda: lib.compile_vulkan(texts, validate="--spirv-val" in flags,
                                        disassemble="--spirv-dis" in flags)) if vulkan else
            (lambda: lib.check_gl(texts, link=args == ["-l"])))
        run = remember(lib.path, [*args, *inputs], codes, outputs, make)
        if run is not None or vulkan:
            return run      # None from check_gl: the process must say it (_check_gl)
    binary = require_tool(TOOL, diags)
    if binary is None:
        return None
    return run_tool(binary, [*args, *inputs], diags, inputs=codes, outputs=outputs,
                    timeout=timeout)


def _run(stages: Sequence[StageSource], args: list[str], diags: Diagnostics, *, target: str,
         file: str, files: Sequence[str], outputs: tuple[str, ...], timeout: float,
         warnings: bool = False) -> tuple[bool, dict[str, bytes]]:
    """One glslang run over every stage (one process per pass, not per stage)."""
    inputs = _inputs(stages, file, files)
    run = _tool_run(args, inputs, outputs, diags, timeout)
    if run is None:
        return False, {}
    n_errors = len(diags.errors)
    report(parse_messages(run.text, list(inputs)), inputs, diags, target=target,
           warnings=warnings)
    if run.returncode != 0 and len(diags.errors) == n_errors:
        diags.error("E0703", f"glslang failed (exit {run.returncode}) on the emitted "
                    f"{' and '.join(s.stage for s in stages)} shader ({target}): "
                    f"{run.text.strip()[-500:]}")
    return run.returncode == 0 and len(diags.errors) == n_errors, run.outputs


def validate_stages(stages: Sequence[StageSource], diags: Diagnostics, *,
                    target: str = "glsl330", file: str = "<input>", files: Sequence[str] = (),
                    timeout: float = DEFAULT_TIMEOUT_S, warnings: bool = False) -> bool:
    """Check GLSL as an OpenGL / OpenGL ES compiler would (the ``#version`` line decides);
    with both stages, also link them (``-l``: varyings must match by name and type, GL rules).
    ``warnings=True`` reports glslang's warnings too (W0703; off by default: they are about
    code the user did not write).
    """
    args = ["-l"] if len(stages) > 1 else []
    ok, _ = _run(stages, args, diags, target=target, file=file, files=files, outputs=(),
                 timeout=timeout, warnings=warnings)
    return ok


def validate(stage: StageSource, diags: Diagnostics, *, target: str = "glsl330",
             file: str = "<input>", files: Sequence[str] = (),
             timeout: float = DEFAULT_TIMEOUT_S) -> bool:
    """``validate_stages`` for one stage."""
    return validate_stages([stage], diags, target=target, file=file, files=files,
                           timeout=timeout)


def compile_spirv_stages(stages: Sequence[StageSource], diags: Diagnostics, *,
                         file: str = "<input>", files: Sequence[str] = (),
                         timeout: float = DEFAULT_TIMEOUT_S) -> dict[str, bytes] | None:
    """Vulkan GLSL (450, explicit layouts) -> one SPIR-V 1.0 module per stage (``-V``).

    No ``-l``: glslang's linker matches varyings by name, Vulkan by location, which
    ``spirv.check_link`` checks on the modules.
    """
    outs = {st.stage: f"{STAGE_EXT[st.stage]}.spv" for st in stages}   # glslang's own names
    ok, got = _run(stages, list(_VULKAN), diags, target="spirv",
                   file=file, files=files, outputs=tuple(outs.values()), timeout=timeout)
    if not ok:
        return None
    if any(o not in got for o in outs.values()):
        diags.error("E0703", "glslang reported success but wrote no SPIR-V")
        return None
    return {stage: got[o] for stage, o in outs.items()}


def compile_spirv(stage: StageSource, diags: Diagnostics, *, file: str = "<input>",
                  files: Sequence[str] = (), timeout: float = DEFAULT_TIMEOUT_S) -> bytes | None:
    """``compile_spirv_stages`` for one stage."""
    got = compile_spirv_stages([stage], diags, file=file, files=files, timeout=timeout)
    return None if got is None else got[stage.stage]


def compile_hlsl(source: str, entry: str, stage: str, diags: Diagnostics, *,
                 timeout: float = DEFAULT_TIMEOUT_S) -> bytes | None:
    """glslang's own HLSL front end (``-D -e ENTRY -S stage -V``): the reference in benches."""
    binary = require_tool(TOOL, diags)
    if binary is None:
        return None
    ext = STAGE_EXT[stage]
    run = run_tool(binary, ["-D", "-e", entry, "-S", ext, "-V", "-o", "out.spv", "in.hlsl"],
                   diags, inputs={"in.hlsl": source}, outputs=("out.spv",), timeout=timeout)
    if run is None:
        return None
    if run.returncode != 0 or "out.spv" not in run.outputs:
        diags.error("E0703", f"glslang (HLSL) failed on '{entry}': {run.text.strip()[-500:]}")
        return None
    return run.outputs["out.spv"]


_SPIRV_VAL_ERROR = regex(r"^error: (.*)$")
_VAL_HEADER = "SPIRV-Tools Validation Errors"     # glslang's line before the validator's own


def compile_spirv_checked(stages: Sequence[StageSource], diags: Diagnostics, *,
                          file: str = "<input>", files: Sequence[str] = (),
                          disassemble: bool = True, what: str = "pass",
                          timeout: float = DEFAULT_TIMEOUT_S
                          ) -> dict[str, tuple[bytes, str]] | None:
    """Vulkan GLSL -> SPIR-V, validated and (optionally) disassembled, in ONE glslang process:
    ``-V --spirv-val [--spirv-dis]`` runs SPIRV-Tools' validator and disassembler inside
    glslang, where ``compile_spirv_stages`` + ``spirv.validate`` + ``spirv.disassemble`` took
    five processes per pass. Returns stage -> (module, disassembly ('' without it)).

    glslang prints one ``; SPIR-V`` disassembly per stage, in the stage order of the pipeline
    (vertex before fragment), which is the order ``stages`` lists them in. A validator message
    (``error: line N: ...``) is E0704, as from spirv-val itself.
    """
    outs = {st.stage: f"{STAGE_EXT[st.stage]}.spv" for st in stages}
    args = [*_VULKAN, "--spirv-val"] + (["--spirv-dis"] if disassemble else [])
    n_errors = len(diags.errors)
    ok = False
    got: tuple[str, dict[str, bytes]] = ("", {})
    fast = _as_440(stages)
    if fast is not None:
        # The same code as GLSL 4.40 first (see _as_440); any trouble and it is compiled as
        # written, whose messages are the ones reported.
        trial = Diagnostics(source_map=diags.source_map)
        ok, got = _run_spirv(fast, args, trial, file=file, files=files,
                             outputs=tuple(outs.values()), timeout=timeout, what=what)
        ok = ok and not trial.items and all(o in got[1] for o in outs.values())
    if not ok:
        ok, got = _run_spirv(stages, args, diags, file=file, files=files,
                             outputs=tuple(outs.values()), timeout=timeout, what=what)
    if not ok:
        return None
    if any(o not in got[1] for o in outs.values()):
        if len(diags.errors) == n_errors:
            diags.error("E0703", "glslang reported success but wrote no SPIR-V")
        return None
    texts = _split_disassembly(got[0]) if disassemble else []
    if disassemble and len(texts) != len(stages):
        diags.error("E0703", f"glslang printed {len(texts)} disassemblies for {len(stages)} "
                    "stages")
        return None
    return {st.stage: (got[1][outs[st.stage]], texts[i] if disassemble else "")
            for i, st in enumerate(stages)}


# What GLSL 4.50 has that 4.40 lacks (GLSL 4.50 spec, "changes from 4.40"): with one of these
# names in the code, 4.40 is not tried.
_ONLY_450 = regex(r"\b(?:textureSamples|imageSamples|gl_CullDistance\w*|gl_HelperInvocation"
                  r"|memoryBarrierByRegion)\b")
# The derivative-control functions (fxc's ddx/ddy/fwidth, fxc.sema.intrinsic_glsl) are 4.50's
# and GL_ARB_derivative_control's: 4.40 has them with the extension (the module says
# OpSourceExtension "GL_ARB_derivative_control"; the instructions and capability are the same).
_DERIV_CONTROL = regex(r"\b(?:dFd[xy](?:Fine|Coarse)|fwidth(?:Fine|Coarse))\b")
_V450 = "#version 450\n"


def _as_440(stages: Sequence[StageSource]) -> list[StageSource] | None:
    """The stages with ``#version 450`` read as ``#version 440``, or None where that cannot
    hold. Why: glslang declares every built-in of a version before it compiles, and for 4.50
    that includes the built-ins of dozens of extensions, which made -V cost ~190 ms of CPU per
    process against ~90 ms for 4.40 (glslang 12), most of a SPIR-V compile. Why it is safe:
    4.50 only added to 4.40 (the derivative-control functions, which 4.40 has through
    GL_ARB_derivative_control, enabled here where the code calls them; the sample-count
    functions, cull distances, helper invocations, mix of bools, by-region barriers), so code
    that compiles as 4.40 means the same as 4.50; code that does not is compiled again as
    written. What differs in the module: ``OpSource GLSL 440`` (and ``OpSourceExtension
    "GL_ARB_derivative_control"`` with the extension), and a vertex shader's ``gl_PerVertex``
    block has no ``gl_CullDistance`` member (4.50 declares it; nothing here writes it)."""
    out = []
    for st in stages:
        code = st.code
        # (each pattern needs one of these words: a substring test rules it out in C far
        # faster than the pattern's search of every word boundary)
        if not code.startswith(_V450) or (
                ("Samples" in code or "gl_CullDistance" in code or "gl_HelperInvocation" in code
                 or "ByRegion" in code) and _ONLY_450.search(code)):
            return None
        ext = ("#extension GL_ARB_derivative_control : require\n"
               if ("Fine" in code or "Coarse" in code) and _DERIV_CONTROL.search(code) else "")
        out.append(dataclasses.replace(st, code="#version 440\n" + ext + code[len(_V450):]))
    return out


def _run_spirv(stages: Sequence[StageSource], args: list[str], diags: Diagnostics, *,
               file: str, files: Sequence[str], outputs: tuple[str, ...], timeout: float,
               what: str) -> tuple[bool, tuple[str, dict[str, bytes]]]:
    inputs = _inputs(stages, file, files)
    run = _tool_run(args, inputs, outputs, diags, timeout)
    if run is None:
        return False, ("", {})
    n_errors = len(diags.errors)
    report(parse_messages(run.text, list(inputs)), inputs, diags, target="spirv")
    # The validator's messages, whatever the exit status: glslangValidator 12 prints them and
    # still exits 0 (StandAlone.cpp only fails on compile or link errors).
    text = run.text
    val = [m.group(1) for ln in text.splitlines()
           if (m := _SPIRV_VAL_ERROR.match(ln.strip())) and m.group(1) != _VAL_HEADER] \
        if "error: " in text else []       # (a validator line has it; most runs have none)
    if len(diags.errors) == n_errors:
        for msg in val:
            diags.error("E0704", f"spirv-val ({what}): {msg}",
                        notes=(("back-end error: the SPIR-V made from fxc's Vulkan GLSL is "
                                "invalid; this is an fxc bug or a feature fxc does not support",
                                None),))
    if run.returncode != 0 and len(diags.errors) == n_errors:
        if not val:
            diags.error("E0703", f"glslang failed (exit {run.returncode}) on the emitted "
                        f"{' and '.join(s.stage for s in stages)} shader (spirv): "
                        f"{run.text.strip()[-500:]}")
    return run.returncode == 0 and len(diags.errors) == n_errors, (run.stdout, run.outputs)


# The line breaks str.splitlines() knows besides a newline (a disassembly has none of them).
_OTHER_BREAKS = regex("[\r\v\f\x1c\x1d\x1e\x85\u2028\u2029]")


def _split_disassembly(stdout: str) -> list[str]:
    """The ``; SPIR-V`` modules glslang's --spirv-dis printed, one text per stage: from each
    line that starts ``; SPIR-V`` to the next, every line ended by a newline (what
    ``_split_lines`` gives)."""
    if _OTHER_BREAKS.search(stdout) is not None:
        return _split_lines(stdout)
    # Lines are what newlines separate: split the text itself, not its ~300 lines a stage.
    out = [f"; SPIR-V{c}\n" for c in ("\n" + stdout).split("\n; SPIR-V")[1:]]
    if out and stdout.endswith("\n"):
        out[-1] = out[-1][:-1]           # the text's own last newline ended the last line
    return out


def _split_lines(stdout: str) -> list[str]:
    """``_split_disassembly`` line by line."""
    parts: list[list[str]] = []
    for line in stdout.splitlines():
        if line.startswith("; SPIR-V"):
            parts.append([])
        if parts:
            parts[-1].append(line)
    return ["\n".join(p) + "\n" for p in parts]
