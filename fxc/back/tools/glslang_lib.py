"""glslang in process: GLSL -> SPIR-V through glslang's own C interface, loaded with ctypes.

Input:  the stages of one pass as (file name, code) pairs (``vertex.vert``, ``fragment.frag``:
        glslangValidator's names, the extension gives the stage) and whether to validate and
        disassemble the modules.
Output: a ``process.ToolRun`` shaped like the one glslangValidator's
        ``-V --target-env vulkan1.0 [--spirv-val] [--spirv-dis] FILES`` run gives: the
        messages in its stdout (each file's name on a line of its own, then that shader's info
        log; the program's link log; the SPIR-V builder's and validator's messages), the
        disassemblies after them, exit status 0, 2 (a compile failed) or 3 (the link failed:
        glslangValidator's EFailCompile and EFailLink), and the
        modules as the output files ``vert.spv`` / ``frag.spv``. So fxc/back/tools/glslang.py
        reads both the same way and reports the same located diagnostics.

The library: ``libfxcglslang.so``, which ``make setup`` links from the static archives of
Debian's glslang-dev and spirv-tools packages (glslang 12's C API, glslang_c_interface.h, and
SPIRV-Tools' validator and disassembler). Search order (``locate.find_glslang_lib``):
``$FXC_GLSLANG_LIB`` (a path; a path that is not a file, e.g. ``FXC_GLSLANG_LIB=none``, turns
the in-process compiler off), then ``<sys.prefix>/lib/fxc/libfxcglslang.so`` (the virtual
environment ``make setup`` made). Without it (a pip install), glslang.py runs
glslangValidator instead.

Invariants:
- Exactly what glslangValidator does for those options (glslang 12 StandAlone.cpp
  ``CompileAndLinkShaderUnits``, ``-V`` implies ``-l``): every stage into ONE program, client
  Vulkan 1.0 with input semantics version 100, SPIR-V 1.0, messages SpvRules|VulkanRules,
  the default resource limits, ``link`` then ``mapIO``, then per stage ``GlslangToSpv`` with
  the optimizer off (``-Os`` is not passed) and SPIRV-Tools' validator when asked; the
  disassembly is ``spvBinaryToText`` with friendly names and indentation in the universal
  1.2 environment, as glslang's ``SpirvToolsDisassemble`` prints it. So the modules and the
  texts are byte-identical to the subprocess's (tests/back/test_glslang_lib.py checks every
  sample pass). Each shader is parsed from its source in one call, as glslangValidator does,
  by ``fxc_glslang_shader_parse`` (fxc/back/tools/glslang_shim.cpp, linked into the library
  by ``make setup``). A library without it (one linked before the shim) is driven through
  the C API alone, which can only parse glslang's own preprocessed text
  (``glslang_shader_parse`` compiles what ``glslang_shader_preprocess`` kept: twice the
  per-shader set-up, and the preprocessor run twice); that text keeps every line where it
  was, so the line numbers of messages are the same.
- Loaded lazily, once per process (``load``); ``glslang_initialize_process`` is called once
  and never finalized. glslang keeps per-process state (the built-in symbol tables, made once
  per version/profile/stage: the cost a glslangValidator process pays every time), so calls
  are serialised by one lock; ctypes releases the GIL while glslang runs.
- A library that cannot be loaded or lacks a symbol is "absent" (``load`` gives None and
  ``why_not`` says why); nothing here raises into the compiler.
"""
from __future__ import annotations

import ctypes
import os
import threading
from typing import Any

from fxc.back.tools.locate import (GLSLANG_LIB_ENV, GLSLANG_LIB_NAME, find_glslang_lib,
                                   glslang_lib_candidates)
from fxc.back.tools.process import ToolRun

# glslang_c_shader_types.h (glslang 12.0.0)
_STAGE = {"vert": 0, "frag": 4}                      # GLSLANG_STAGE_VERTEX / _FRAGMENT
_SOURCE_GLSL = 1                                     # GLSLANG_SOURCE_GLSL
_CLIENT_NONE = 0                                     # GLSLANG_CLIENT_NONE
_CLIENT_VULKAN = 1                                   # GLSLANG_CLIENT_VULKAN
_TARGET_NONE = 0                                     # GLSLANG_TARGET_NONE
_TARGET_VULKAN_1_0 = 1 << 22                         # GLSLANG_TARGET_VULKAN_1_0
_TARGET_SPV = 1                                      # GLSLANG_TARGET_SPV
_TARGET_SPV_1_0 = 1 << 16                            # GLSLANG_TARGET_SPV_1_0
_NO_PROFILE = 1 << 0                                 # GLSLANG_NO_PROFILE
_MSG_SPV_RULES = 1 << 3                              # GLSLANG_MSG_SPV_RULES_BIT
_MSG_VULKAN_RULES = 1 << 4                           # GLSLANG_MSG_VULKAN_RULES_BIT
_MSG_DEFAULT = 0                                     # GLSLANG_MSG_DEFAULT_BIT
# glslangValidator's ClientInputSemanticsVersion and its default #version (both 100).
_SEMANTICS_VERSION = 100
_DEFAULT_VERSION = 100
# libspirv.h
_SPV_ENV_VULKAN_1_0 = 1
_SPV_ENV_UNIVERSAL_1_2 = 10
_TO_TEXT_INDENT = 1 << 3
_TO_TEXT_FRIENDLY_NAMES = 1 << 6


class _Input(ctypes.Structure):
    """glslang_input_t of glslang 12.0.0, then what later versions append (13: the include
    callbacks and their context), always NULL: a newer library reads no garbage, and NULL
    callbacks mean its default includer, which fxc's code (no #include) never calls."""
    _fields_ = [("language", ctypes.c_int), ("stage", ctypes.c_int), ("client", ctypes.c_int),
                ("client_version", ctypes.c_int), ("target_language", ctypes.c_int),
                ("target_language_version", ctypes.c_int), ("code", ctypes.c_char_p),
                ("default_version", ctypes.c_int), ("default_profile", ctypes.c_int),
                ("force_default_version_and_profile", ctypes.c_int),
                ("forward_compatible", ctypes.c_int), ("messages", ctypes.c_int),
                ("resource", ctypes.c_void_p),
                ("include_system", ctypes.c_void_p), ("include_local", ctypes.c_void_p),
                ("free_include_result", ctypes.c_void_p), ("callbacks_ctx", ctypes.c_void_p)]


class _SpvOptions(ctypes.Structure):
    """glslang_spv_options_t (= glslang::SpvOptions, bools in this order), then zeroed room
    for the options later versions append (compile_only, ...): all off, as here."""
    _fields_ = [("generate_debug_info", ctypes.c_bool), ("strip_debug_info", ctypes.c_bool),
                ("disable_optimizer", ctypes.c_bool), ("optimize_size", ctypes.c_bool),
                ("disassemble", ctypes.c_bool), ("validate", ctypes.c_bool),
                ("emit_nonsemantic_shader_debug_info", ctypes.c_bool),
                ("emit_nonsemantic_shader_debug_source", ctypes.c_bool),
                ("later", ctypes.c_bool * 24)]


class _SpvText(ctypes.Structure):
    _fields_ = [("str", ctypes.c_char_p), ("length", ctypes.c_size_t)]


class _SpvBinary(ctypes.Structure):
    """spv_const_binary_t"""
    _fields_ = [("code", ctypes.POINTER(ctypes.c_uint32)), ("wordCount", ctypes.c_size_t)]


class _SpvDiagnostic(ctypes.Structure):
    """spv_diagnostic_t: spv_position_t (line, column, index), error, isTextSource."""
    _fields_ = [("line", ctypes.c_size_t), ("column", ctypes.c_size_t),
                ("index", ctypes.c_size_t), ("error", ctypes.c_char_p),
                ("isTextSource", ctypes.c_bool)]


_P = ctypes.c_void_p
_SIGNATURES: dict[str, tuple[Any, list[Any]]] = {
    "glslang_initialize_process": (ctypes.c_int, []),
    "glslang_default_resource": (_P, []),
    "glslang_shader_create": (_P, [ctypes.POINTER(_Input)]),
    "glslang_shader_delete": (None, [_P]),
    "glslang_shader_preprocess": (ctypes.c_int, [_P, ctypes.POINTER(_Input)]),
    "glslang_shader_parse": (ctypes.c_int, [_P, ctypes.POINTER(_Input)]),
    "glslang_shader_get_info_log": (ctypes.c_char_p, [_P]),
    "glslang_shader_get_info_debug_log": (ctypes.c_char_p, [_P]),
    "glslang_program_create": (_P, []),
    "glslang_program_delete": (None, [_P]),
    "glslang_program_add_shader": (None, [_P, _P]),
    "glslang_program_link": (ctypes.c_int, [_P, ctypes.c_int]),
    "glslang_program_map_io": (ctypes.c_int, [_P]),
    "glslang_program_get_info_log": (ctypes.c_char_p, [_P]),
    "glslang_program_get_info_debug_log": (ctypes.c_char_p, [_P]),
    "glslang_program_SPIRV_generate_with_options": (None, [_P, ctypes.c_int,
                                                           ctypes.POINTER(_SpvOptions)]),
    "glslang_program_SPIRV_get_size": (ctypes.c_size_t, [_P]),
    "glslang_program_SPIRV_get_ptr": (ctypes.POINTER(ctypes.c_uint32), [_P]),
    "glslang_program_SPIRV_get_messages": (ctypes.c_char_p, [_P]),
    "spvContextCreate": (_P, [ctypes.c_int]),
    "spvContextDestroy": (None, [_P]),
    "spvBinaryToText": (ctypes.c_int, [_P, ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t,
                                       ctypes.c_uint32, ctypes.POINTER(ctypes.POINTER(_SpvText)),
                                       ctypes.POINTER(ctypes.POINTER(_SpvDiagnostic))]),
    "spvTextDestroy": (None, [ctypes.POINTER(_SpvText)]),
    "spvValidatorOptionsCreate": (_P, []),
    "spvValidatorOptionsDestroy": (None, [_P]),
    "spvValidateWithOptions": (ctypes.c_int, [_P, _P, ctypes.POINTER(_SpvBinary),
                                              ctypes.POINTER(ctypes.POINTER(_SpvDiagnostic))]),
    "spvDiagnosticDestroy": (None, [ctypes.POINTER(_SpvDiagnostic)]),
}

_LOCK = threading.Lock()
_LOADED: dict[str, "Library | None"] = {}
_WHY: dict[str, str] = {}
# The library loaded for each value of $FXC_GLSLANG_LIB (None: unset, the default
# candidate), so that asking again does not look for the file again: every tool step asks
# (a compile two or three times a pass), and the look (the candidates, a stat, abspath) was
# ~15 us of each ask. A library once loaded is in memory: its file is not needed again. A
# relative path is looked for again each time (the current folder may have changed).
_BY_VARIABLE: dict[str | None, "Library"] = {}


def load() -> "Library | None":
    """The library ``locate.find_glslang_lib`` finds, loaded once (None when there is none or it
    does not load: ``why_not`` tells why)."""
    variable = os.environ.get(GLSLANG_LIB_ENV)
    lib = _BY_VARIABLE.get(variable)
    if lib is not None:
        return lib
    path = find_glslang_lib()
    if path is None:
        return None
    if path not in _LOADED:
        with _LOCK:
            if path not in _LOADED:
                try:
                    _LOADED[path] = Library(path)
                except (OSError, AttributeError) as e:
                    _LOADED[path] = None
                    _WHY[path] = f"{path} does not load: {e}"
    got = _LOADED[path]
    if got is not None and (variable is None or os.path.isabs(variable)):
        _BY_VARIABLE[variable] = got
    return got


# The smallest shaders that make glslang build the built-in symbol tables the Vulkan GLSL of
# the spirv target is compiled with (4.40 where glslang.py ``_as_440`` holds, core, SPIR-V 1.0
# for Vulkan 1.0: the tables are kept per version, profile, target and stage).
_WARM_INPUTS = {"vertex.vert": "#version 440\nvoid main() {}\n",
                "fragment.frag": "#version 440\nvoid main() {}\n"}
# ... and those of the OpenGL / ES checks (``check_gl``), by the GLSL they check.
_WARM_GL = {"glsl330": "#version 330 core\nvoid main() {}\n",
            "essl300": "#version 300 es\nvoid main() {}\n"}
_WARM_STARTED: set[str] = set()


def warm_up(glsl: str = "glsl450", *, background: bool = True) -> None:
    """Load the library and build glslang's built-in symbol tables for ``glsl`` (the GLSL the
    compile checks or makes SPIR-V from: glsl450, glsl330 or essl300), once per process (a
    forked child inherits them): the first compile otherwise pays for them (~0.2 s of CPU for
    Vulkan 4.40, ~65 ms for 330 core). ``background``: in a thread of its own, so that the
    time overlaps the front end and lowering (Python; ctypes lets go of the GIL while
    glslang works); not a daemon thread, so the interpreter waits for it before it exits and
    glslang is never torn down while it runs. Without ``background`` (before forking
    workers: no thread may be running then) it is done now. Without a library it does
    nothing."""
    if glsl in _WARM_STARTED or find_glslang_lib() is None:
        return
    _WARM_STARTED.add(glsl)
    if background:
        threading.Thread(target=_warm, args=(glsl,), name="fxc-glslang-warm-up").start()
    else:
        _warm(glsl)


def _warm(glsl: str) -> None:
    lib = load()
    if lib is None:
        return
    if glsl in _WARM_GL:
        code = _WARM_GL[glsl]
        lib.check_gl({"vertex.vert": code, "fragment.frag": code}, link=True)
    else:
        lib.compile_vulkan(_WARM_INPUTS, validate=False, disassemble=False)


def why_not() -> str | None:
    """Why the in-process compiler is not used (None when it is)."""
    path = find_glslang_lib()
    if path is None:
        looked = ", ".join(c or repr(c) for c in glslang_lib_candidates())
        return f"no {GLSLANG_LIB_NAME} (looked in {looked}; `make setup` builds it)"
    if load() is None:
        return _WHY.get(path, f"{path} does not load")
    return None


class Library:
    """The loaded ``libfxcglslang.so``: ctypes prototypes of the functions used."""

    def __init__(self, path: str) -> None:
        self.path = path
        self._dll = ctypes.CDLL(path)
        for name, (restype, argtypes) in _SIGNATURES.items():
            fn = getattr(self._dll, name)     # AttributeError: not our library
            fn.restype = restype
            fn.argtypes = argtypes
        # The shim's one-call parse (see the module docstring), or None: the C API's two
        parse = getattr(self._dll, "fxc_glslang_shader_parse", None)
        if parse is not None:
            parse.restype = ctypes.c_int
            parse.argtypes = [_P, ctypes.POINTER(_Input)]
        self._parse = parse
        # SPIRV-Tools 2021+: validator messages without the friendly names (see _validate),
        # or None (an older library: every validation builds them)
        names = getattr(self._dll, "spvValidatorOptionsSetFriendlyNames", None)
        if names is not None:
            names.restype = None
            names.argtypes = [_P, ctypes.c_bool]
        self._friendly_names = names
        if not self._dll.glslang_initialize_process():
            raise OSError("glslang_initialize_process failed")
        self._resource = self._dll.glslang_default_resource()

    def compile_vulkan(self, inputs: dict[str, str], *, validate: bool, disassemble: bool
                       ) -> ToolRun:
        """``glslangValidator -V --target-env vulkan1.0 [--spirv-val] [--spirv-dis] NAMES``
        on ``inputs`` (name -> code; the extension, vert or frag, gives the stage)."""
        with _LOCK:
            return self._compile(inputs, validate=validate, disassemble=disassemble)

    def _compile(self, inputs: dict[str, str], *, validate: bool, disassemble: bool
                 ) -> ToolRun:
        dll = self._dll
        out: list[str] = []
        failed = link_failed = False
        shaders: list[tuple[int, Any, _Input, bytes]] = []
        program = dll.glslang_program_create()
        try:
            for name, code in inputs.items():
                stage = _STAGE[name.rsplit(".", 1)[1]]
                text = code.encode("utf-8")
                inp = _Input(_SOURCE_GLSL, stage, _CLIENT_VULKAN, _TARGET_VULKAN_1_0,
                             _TARGET_SPV, _TARGET_SPV_1_0, text, _SEMANTICS_VERSION,
                             _NO_PROFILE, 0, 0, _MSG_SPV_RULES | _MSG_VULKAN_RULES,
                             self._resource)
                shader = dll.glslang_shader_create(ctypes.byref(inp))
                shaders.append((stage, shader, inp, text))   # text: kept alive with inp
                if self._parse is not None:
                    ok = bool(self._parse(shader, ctypes.byref(inp)))
                else:
                    ok = bool(dll.glslang_shader_preprocess(shader, ctypes.byref(inp))) and \
                        bool(dll.glslang_shader_parse(shader, ctypes.byref(inp)))
                failed = failed or not ok
                dll.glslang_program_add_shader(program, shader)
                out.append(name)
                out += _logs(dll.glslang_shader_get_info_log(shader),
                             dll.glslang_shader_get_info_debug_log(shader))
            messages = _MSG_SPV_RULES | _MSG_VULKAN_RULES
            if not dll.glslang_program_link(program, messages):
                link_failed = True
            if not dll.glslang_program_map_io(program):
                link_failed = True
            out += _logs(dll.glslang_program_get_info_log(program),
                         dll.glslang_program_get_info_debug_log(program))
            outputs: dict[str, bytes] = {}
            texts: list[str] = []
            if failed or link_failed:
                out.append("SPIR-V is not generated for failed compile or link")
            else:
                for stage in sorted(s[0] for s in shaders):
                    words = self._generate(program, stage, out)
                    if validate:
                        out += self._validate(words)
                    ext = "vert" if stage == _STAGE["vert"] else "frag"
                    outputs[f"{ext}.spv"] = bytes(words)
                    if disassemble:
                        texts.append(self._disassemble(words))
        finally:
            dll.glslang_program_delete(program)      # the program before its shaders
            for _, shader, _, _ in shaders:
                dll.glslang_shader_delete(shader)
        stdout = "\n".join(out) + ("\n" if out else "") + "".join(texts)
        return ToolRun(_status(failed, link_failed), stdout, "", outputs)

    def check_gl(self, inputs: dict[str, str], *, link: bool) -> ToolRun | None:
        """``glslangValidator [-l] NAMES`` (no ``-V``) on ``inputs``: GLSL for OpenGL or
        OpenGL ES (the ``#version`` line says which), compiled and, with ``link``, linked into
        one program; no SPIR-V. None where this could differ from the process (see
        ``_check_gl``): the caller runs glslangValidator then."""
        with _LOCK:
            return self._check_gl(inputs, link=link)

    def _check_gl(self, inputs: dict[str, str], *, link: bool) -> ToolRun | None:
        """What glslangValidator does without ``-V`` (glslang 12 StandAlone.cpp): no client
        and no target (``setEnvInput`` etc. are only called for SPIR-V, and an environment of
        GLSL with client and target "none" is glslang's default one), messages
        EShMsgDefault, default #version 100, no profile, the default resources. Without
        ``-l`` each file is compiled on its own (``ShCompile``: the same compiler, no link);
        with ``-l`` every file goes into ONE program, which is linked; ``mapIO`` is only run
        for SPIR-V.

        With the shim (``fxc_glslang_shader_parse``) each file is parsed from its source, as
        the process does, and the answer is never None. Without it, the C API parses
        glslang's own preprocessed text (see the module docstring), so the preprocessor runs
        twice: anything it says would be said twice, and the second time
        about the preprocessed text. So where ``glslang_shader_preprocess`` fails or leaves
        any message, the answer is None (the process is the one to say it); otherwise the
        preprocessed text has the same lines and tokens (fxc's GLSL has no macros; its
        ``#line`` directives were blanked, glslang.py ``line_table``) and the parse reports
        what a parse of the original reports. The message positions read ``0:N`` where the
        process, given file names with ``-l``, prints ``vertex.vert:N``: each shader's log
        follows its file's name, which is how glslang.py ``parse_messages`` reads both."""
        dll = self._dll
        out: list[str] = []
        failed = link_failed = False
        shaders: list[tuple[Any, _Input, bytes]] = []
        program = dll.glslang_program_create() if link else None
        try:
            for name, code in inputs.items():
                stage = _STAGE[name.rsplit(".", 1)[1]]
                text = code.encode("utf-8")
                inp = _Input(_SOURCE_GLSL, stage, _CLIENT_NONE, 0, _TARGET_NONE, 0, text,
                             _DEFAULT_VERSION, _NO_PROFILE, 0, 0, _MSG_DEFAULT,
                             self._resource)
                shader = dll.glslang_shader_create(ctypes.byref(inp))
                shaders.append((shader, inp, text))     # text: kept alive with inp
                if self._parse is not None:
                    failed = not self._parse(shader, ctypes.byref(inp)) or failed
                elif not dll.glslang_shader_preprocess(shader, ctypes.byref(inp)) or \
                        dll.glslang_shader_get_info_log(shader) or \
                        dll.glslang_shader_get_info_debug_log(shader):
                    return None
                elif not dll.glslang_shader_parse(shader, ctypes.byref(inp)):
                    failed = True
                if program is not None:
                    dll.glslang_program_add_shader(program, shader)
                out.append(name)
                out += _logs(dll.glslang_shader_get_info_log(shader),
                             dll.glslang_shader_get_info_debug_log(shader))
            if program is not None:
                if not dll.glslang_program_link(program, _MSG_DEFAULT):
                    link_failed = True
                out += _logs(dll.glslang_program_get_info_log(program),
                             dll.glslang_program_get_info_debug_log(program))
        finally:
            if program is not None:
                dll.glslang_program_delete(program)      # the program before its shaders
            for shader, _, _ in shaders:
                dll.glslang_shader_delete(shader)
        stdout = "\n".join(out) + ("\n" if out else "")
        return ToolRun(_status(failed, link_failed), stdout, "", {})

    def _generate(self, program: Any, stage: int, out: list[str]) -> Any:
        """One stage's module (a uint32 array); the builder's messages go to ``out``.

        The C API appends each stage's module to one vector of the program
        (``glslang_program_s::spirv``), so the module is what the call added; for the same
        reason glslang's own ``validate`` option cannot be used (the second stage would be
        validated together with the first), and ``_validate`` does what it would.
        """
        dll = self._dll
        before = dll.glslang_program_SPIRV_get_size(program)
        dll.glslang_program_SPIRV_generate_with_options(program, stage,
                                                        ctypes.byref(_SpvOptions()))
        n = dll.glslang_program_SPIRV_get_size(program) - before
        ptr = dll.glslang_program_SPIRV_get_ptr(program)
        words = (ctypes.c_uint32 * n).from_buffer_copy(
            ctypes.string_at(ctypes.addressof(ptr.contents) + 4 * before, 4 * n)) \
            if n else (ctypes.c_uint32 * 0)()
        msg = dll.glslang_program_SPIRV_get_messages(program)
        if msg:
            # glslangValidator printf()s logger.getAllMessages() as is
            out.append(msg.decode("utf-8", "replace").rstrip("\n"))
        return words

    def _validate(self, words: Any) -> list[str]:
        """glslang's SpirvToolsValidate for GLSL input: the Vulkan 1.0 environment (what
        SPIR-V 1.0 for Vulkan 1.0 maps to), default validator options (no relaxed, scalar or
        pre-legalization layouts: those are for HLSL and GL_EXT_scalar_block_layout), its two
        ``error:`` lines on failure.

        The validator's default options name ids in its messages by their debug names (its
        FriendlyNameMapper: a second parse of the whole module, about half of what a
        validation costs). Names are only read to word a message, never to decide one, so the
        module is validated without them first; only where that finds something is it
        validated again with them, whose message is the one glslangValidator prints."""
        if self._friendly_names is not None:
            if self._validate_once(words, friendly=False) is None:
                return []
        error = self._validate_once(words, friendly=True)
        if error is None:
            return []
        return ["error: SPIRV-Tools Validation Errors", f"error: {error}"]

    def _validate_once(self, words: Any, *, friendly: bool) -> str | None:
        """The validator's message on ``words`` (None: valid), ids named by their debug
        names with ``friendly`` (SPIRV-Tools' default), by number without."""
        dll = self._dll
        ctx = dll.spvContextCreate(_SPV_ENV_VULKAN_1_0)
        opts = dll.spvValidatorOptionsCreate()
        if not friendly and self._friendly_names is not None:
            self._friendly_names(opts, False)
        diag = ctypes.POINTER(_SpvDiagnostic)()
        binary = _SpvBinary(ctypes.cast(words, ctypes.POINTER(ctypes.c_uint32)), len(words))
        try:
            dll.spvValidateWithOptions(ctx, opts, ctypes.byref(binary), ctypes.byref(diag))
            if not diag:
                return None
            return (diag.contents.error or b"").decode("utf-8", "replace")
        finally:
            if diag:
                dll.spvDiagnosticDestroy(diag)
            dll.spvValidatorOptionsDestroy(opts)
            dll.spvContextDestroy(ctx)

    def _disassemble(self, words: Any) -> str:
        """glslang's SpirvToolsDisassemble: friendly names, indented, universal 1.2."""
        dll = self._dll
        ctx = dll.spvContextCreate(_SPV_ENV_UNIVERSAL_1_2)
        text = ctypes.POINTER(_SpvText)()
        diag = ctypes.POINTER(_SpvDiagnostic)()
        try:
            dll.spvBinaryToText(ctx, ctypes.cast(words, ctypes.POINTER(ctypes.c_uint32)),
                                len(words), _TO_TEXT_FRIENDLY_NAMES | _TO_TEXT_INDENT,
                                ctypes.byref(text), ctypes.byref(diag))
            return ctypes.string_at(text.contents.str, text.contents.length).decode(
                "utf-8", "replace") if text else ""
        finally:
            if text:
                dll.spvTextDestroy(text)
            if diag:
                dll.spvDiagnosticDestroy(diag)
            dll.spvContextDestroy(ctx)


def _status(compile_failed: bool, link_failed: bool) -> int:
    """glslangValidator's exit status: EFailCompile (2) before EFailLink (3), else 0."""
    return 2 if compile_failed else 3 if link_failed else 0


def _logs(*logs: bytes | None) -> list[str]:
    """Non-empty logs, as glslangValidator's PutsIfNonEmpty prints them (one puts each)."""
    return [s.decode("utf-8", "replace").rstrip("\n") for s in logs if s]
