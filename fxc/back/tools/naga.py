"""naga: SPIR-V -> WGSL (naga-cli, `naga in.spv out.wgsl`); MSL is spirv-cross's
(fxc/back/tools/spirv_cross.py: naga-cli cannot give Metal argument indices).

Input:  a SPIR-V binary (from ``glslang.compile_spirv``, already through spirv-val).
Output: the translated source text, or None with an E0705 diagnostic carrying naga's message.

Invariants:
- naga validates the module before writing; its refusals (e.g. combined image samplers, which
  its SPIR-V front end does not take: fxc's Vulkan GLSL uses separate texture2D + sampler for
  that reason) are back-end errors: an fxc bug or an unsupported feature, never user errors.
- naga's messages point into SPIR-V, not GLSL, so they carry no .fx position; the note says
  which pass and stage.
- ``validate_modules``: the WGSL naga wrote is parsed and validated again by naga's WGSL
  front end (what a WebGPU implementation does) before it is handed out: naga's SPIR-V front
  end keeps layouts its WGSL writer cannot say (std140 strides), so a translation can
  succeed and its WGSL still be refused. One process for a pass's stages.
- ``block_member_types``: the uniform block's member types as the WGSL it wrote declares
  them (``mat4x4<f32>``, ``array<vec4<f32>, 4>``), in the block's order (naga renames
  members, ``v2`` -> ``v2_``, so never by name), for the manifest.
"""
from __future__ import annotations

from fxc.diagnostics import Diagnostics
from fxc.back.tools.locate import require_tool
from fxc.back.tools.process import DEFAULT_TIMEOUT_S, run_tool

EXTENSIONS = {"wgsl": "wgsl", "glsl": "glsl", "hlsl": "hlsl"}


def translate(spv: bytes, language: str, diags: Diagnostics, *, what: str = "module",
              timeout: float = DEFAULT_TIMEOUT_S) -> str | None:
    """SPIR-V -> ``language`` (fxc uses 'wgsl') text via naga."""
    binary = require_tool("naga", diags)
    if binary is None:
        return None
    out = f"out.{EXTENSIONS[language]}"
    run = run_tool(binary, ["--input-kind", "spv", "in.spv", out], diags,
                   inputs={"in.spv": spv}, outputs=(out,), timeout=timeout)
    if run is None:
        return None
    if run.returncode != 0 or out not in run.outputs:
        diags.error("E0705", f"naga ({what} -> {language}): {run.said}",
                    notes=((f"back-end error: naga refused the SPIR-V fxc made; this is an fxc "
                            f"bug or a feature fxc does not support", None),))
        return None
    return run.outputs[out].decode("utf-8")


def validate_wgsl(text: str, diags: Diagnostics, *, what: str = "module",
                  timeout: float = DEFAULT_TIMEOUT_S) -> bool:
    """Parse and validate WGSL with naga's own front end (a round-trip check of ``translate``)."""
    return validate_modules({"module": text}, diags, what=what, timeout=timeout)


def validate_modules(modules: dict[str, str], diags: Diagnostics, *, what: str = "pass",
                     timeout: float = DEFAULT_TIMEOUT_S) -> bool:
    """Parse and validate WGSL modules (name -> text: a pass's stages) with naga's own front
    end, all in one naga process (``--bulk-validate``: a process is most of what a check
    costs). False with E0705 where one does not validate: naga's SPIR-V front end keeps what
    its WGSL writer cannot say (a std140 array stride), so the WGSL it wrote may be refused by
    any WebGPU implementation while the translation succeeded."""
    binary = require_tool("naga", diags)
    if binary is None:
        return False
    inputs: dict[str, bytes | str] = {f"{name}.wgsl": text for name, text in modules.items()}
    run = run_tool(binary, ["--bulk-validate", *inputs], diags, inputs=inputs,
                   timeout=timeout)
    if run is None:
        return False
    if run.returncode != 0:
        said = _ANSI.sub("", run.said)
        diags.error("E0705", f"naga (WGSL of {what}): {said}",
                    notes=(("back-end error: the WGSL naga wrote does not validate; this is "
                            "an fxc bug or a feature fxc does not support", None),))
        return False
    return True


# naga colours its messages where it takes the environment for a terminal's
_ANSI = __import__("re").compile(r"\x1b\[[0-9;]*m")


def entry_function(text: str) -> str:
    """The entry point of a WGSL module as naga writes it (``@vertex`` or ``@fragment``, then
    ``fn NAME(``, maybe on the next line): what WebGPU's ``entryPoint`` takes; "" where there
    is none."""
    import re
    m = re.search(r"@(?:vertex|fragment)\s+fn\s+(\w+)\s*\(", text)
    return m.group(1) if m else ""


def block_member_types(text: str) -> list[str] | None:
    """The member types of the struct of the module's uniform block (``var<uniform> v:
    T;``), in order, as naga writes them (``name: type,``, maybe after ``@align(..)``
    attributes; a type's own commas are inside ``<>``), the gap members the wgsl target
    declares (``fxc_gap0_``: fxc/back/layout.py) left out; None where the module declares
    no uniform block, ValueError where it does but fxc cannot read its struct."""
    import re
    from fxc.back import layout
    var = re.search(r"var<uniform>\s*\w+\s*:\s*(\w+)\s*;", text)
    if var is None:
        return None
    body = re.search(r"\bstruct\s+" + re.escape(var.group(1)) + r"\s*\{(.*?)\n\}", text, re.S)
    if body is None:
        raise ValueError(f"no struct {var.group(1)}")
    members, depth, start = [], 0, 0
    text_ = body.group(1)
    for i, c in enumerate(text_ + ","):
        if c == "<":
            depth += 1
        elif c == ">":
            depth -= 1
        elif c == "," and depth == 0:
            members.append(text_[start:i])
            start = i + 1
    types = []
    for m in members:
        m = re.sub(r"@\w+(\([^)]*\))?", "", m).strip()
        if not m:
            continue                    # the trailing comma
        name, colon, type_ = m.partition(":")
        if not colon or not type_.strip():
            raise ValueError(f"member {m!r}")
        if layout.is_padding(name.strip()):
            continue
        types.append(" ".join(type_.split()))
    return types
