"""spirv-cross: SPIR-V -> MSL (`spirv-cross in.spv --msl ... --output out.metal`).

Input:  a SPIR-V binary (from ``glslang.compile_spirv``, already through spirv-val).
Output: ``Msl`` (the Metal source and the name of its entry function), or None with an E0705
        diagnostic carrying spirv-cross's message.

Invariants:
- ``--msl-decoration-binding``: each resource's SPIR-V binding is its Metal argument index,
  in Metal's own index space for its kind. The module spirv-cross reads is the SPIR-V with
  its bindings renumbered (``metal_indices``, through spirv.rebind): each index space of each
  stage function from 0, so the uniform block is ``[[buffer(0)]]``, the textures
  ``[[texture(0..)]]``, the samplers ``[[sampler(0..)]]`` in binding order; the descriptor set is dropped (fxc puts everything
  in set 0). Vertex inputs are ``[[attribute(location)]]``. The program's resources (the
  manifest's bindings) are renumbered the same way, so the manifest gives the Metal indices,
  with no binding map to pass (naga-cli, which made MSL before, has no option for one: its
  resources were ``[[user(fakeN)]]``, which a Metal engine cannot bind).
- A pass with more resources of a kind than a Metal function's argument table holds
  (``METAL_SLOTS``) is an E0708 error naming the stage and the slots, never Metal source with
  an index Metal does not have.
- ``--flip-vert-y``: the vertex position's y is negated at the end of the vertex function, as
  naga's SPIR-V front end did (its adjust_coordinate_space), so the Metal code means what it
  meant; z is left as the SPIR-V writes it (no ``--fixup-clipspace``: naga did not touch it).
- ``--msl-version 20000``: MSL 2.0 (macOS 10.13, iOS 11).
- The entry point ``main`` is renamed by spirv-cross (``main`` is reserved in Metal; it
  writes ``main0``): ``function`` is read from the ``vertex``/``fragment`` declaration it
  wrote, so it is the name in the file whatever spirv-cross's version calls it.
- spirv-cross's messages point into SPIR-V, not GLSL, so they carry no .fx position; the
  message says which pass and stage.
- ``block_member_types``: the uniform block's member types as the Metal source declares
  them (``float4x4``, ``packed_float3``, ``float4[4]`` for a std140 ``float[4]``, whose
  elements are 16 bytes apart), in the block's order, spirv-cross's padding members
  (``char _m11_pad[12]``) left out, for the manifest.
"""
from __future__ import annotations

from dataclasses import dataclass

from fxc.diagnostics import Diagnostics
from fxc.back.tools.locate import require_tool
from fxc.back.tools.process import DEFAULT_TIMEOUT_S, run_tool

TYPE_CHECKING = False
if TYPE_CHECKING:
    from fxc.program import ResourceInfo

MSL_VERSION = "20000"
ARGS = ("--msl", "--msl-decoration-binding", "--flip-vert-y", "--msl-version", MSL_VERSION)
NOTE = ("back-end error: spirv-cross refused the SPIR-V fxc made; this is an fxc bug or a "
        "feature fxc does not support", None)


@dataclass(frozen=True, slots=True)
class Msl:
    """One stage's Metal source and the name of the function a pipeline asks Metal for."""
    text: str
    function: str


# Metal's argument table sizes per stage function (Metal Feature Set Tables: 31 buffers, 128
# textures, 16 samplers on every GPU family fxc's MSL 2.0 runs on)
METAL_SLOTS = {"buffer": 31, "texture": 128, "sampler": 16}
# the Metal index spaces each kind of resource takes an index in
_SPACES = {"uniform_block": ("buffer",), "texture": ("texture",), "sampler": ("sampler",),
           "combined": ("texture", "sampler")}


def metal_indices(resources: "list[ResourceInfo]") -> dict[tuple[int, int], int]:
    """(set, binding) -> the resource's Metal index. Metal's argument tables are per stage
    function, so each stage's indices count from 0 in every index space: the resources both
    stages use first (in binding order), then each stage's own from where those end (a
    texture only the vertex function reads and one only the fragment function reads may
    share an index), so a resource has one index (the manifest's one binding) and a pass
    with ps_3_0's 16 samplers and vs_3_0's 4 fits Metal's 16 sampler slots a function. A
    combined image-sampler takes one index free in both the texture and the sampler space,
    as spirv-cross binds it. The SPIR-V's own bindings (block 0, then a texture and sampler
    pair each) interleave: as Metal indices, only 7 textures fit."""
    order = sorted(resources, key=lambda r: (r.set, r.binding))
    out: dict[tuple[int, int], int] = {}

    def place(rs: "list[ResourceInfo]", nxt: dict[str, int]) -> None:
        for r in rs:
            spaces = _SPACES.get(r.kind, ())
            if spaces:
                index = max(nxt[s] for s in spaces)
                for s in spaces:
                    nxt[s] = index + 1
                out[(r.set, r.binding)] = index

    shared = {"buffer": 0, "texture": 0, "sampler": 0}
    # a resource with no stages listed (spirv.reflect's of one module) counts as both's
    place([r for r in order if len(set(getattr(r, "stages", ()))) != 1], shared)
    for stage in ("vertex", "fragment"):
        place([r for r in order if set(getattr(r, "stages", ())) == {stage}], dict(shared))
    return out


def too_many(resources: "list[ResourceInfo]") -> str | None:
    """What does not fit a Metal function's argument tables (``METAL_SLOTS``) once numbered
    by ``metal_indices``, in words (the stage and the slots it needs); None when all fits."""
    index = metal_indices(resources)
    over: list[str] = []
    for stage in ("vertex", "fragment"):
        need = {"buffer": 0, "texture": 0, "sampler": 0}
        for r in resources:
            if stage in r.stages or not r.stages:
                for s in _SPACES.get(r.kind, ()):
                    need[s] = max(need[s], index[(r.set, r.binding)] + 1)
        over += [f"the {stage} function needs {need[s]} {s} slots (Metal has {n})"
                 for s, n in METAL_SLOTS.items() if need[s] > n]
    return "; ".join(over) or None


def to_msl(spv: bytes, diags: Diagnostics, *, what: str = "module",
           timeout: float = DEFAULT_TIMEOUT_S) -> Msl | None:
    """SPIR-V -> MSL via spirv-cross (see the module docstring for the options)."""
    binary = require_tool("spirv-cross", diags)
    if binary is None:
        return None
    out = "out.metal"
    run = run_tool(binary, ["in.spv", *ARGS, "--output", out], diags,
                   inputs={"in.spv": spv}, outputs=(out,), timeout=timeout)
    if run is None:
        return None
    if run.returncode != 0 or out not in run.outputs:
        diags.error("E0705", f"spirv-cross ({what} -> msl): {run.said}", notes=(NOTE,))
        return None
    text = run.outputs[out].decode("utf-8")
    function = entry_function(text)
    if function is None:
        diags.error("E0705", f"spirv-cross ({what} -> msl): no vertex or fragment function "
                    f"in its output", notes=(NOTE,))
        return None
    return Msl(text, function)


def entry_function(text: str) -> str | None:
    """The name of the stage function in Metal source: the line that starts with ``vertex``
    or ``fragment``, its return type, then the name and ``(``, as spirv-cross writes it
    (last, after the functions it calls: read from the end)."""
    for line in reversed(text.splitlines()):
        head, paren, _ = line.partition("(")
        words = head.split()
        if paren and len(words) >= 3 and words[0] in ("vertex", "fragment"):
            return words[-1]
    return None


def block_member_types(text: str, index: int) -> list[str] | None:
    """The member types of the struct of the uniform block at ``[[buffer(index)]]`` (the
    entry function's ``constant T& v [[buffer(index)]]``), in order, as spirv-cross writes
    them (``TYPE NAME;``, an array ``TYPE NAME[N];`` as ``TYPE[N]``), without the padding
    members it adds (``char _mN_pad[K]``, ``char _m0_final_padding[K]``: HLSL has no
    ``char``); None where the function binds no such buffer (spirv-cross leaves out a
    buffer the function never reads), ValueError where it does but fxc cannot read its
    struct."""
    import re
    arg = re.search(r"constant\s+(\w+)\s*&\s*\w+\s*\[\[buffer\(" + str(index) + r"\)\]\]",
                    text)
    if arg is None:
        return None
    body = re.search(r"\bstruct\s+" + re.escape(arg.group(1)) + r"\s*\{(.*?)\n\};", text,
                     re.S)
    if body is None:
        raise ValueError(f"no struct {arg.group(1)}")
    types = []
    for line in body.group(1).split(";"):
        line = " ".join(line.split())
        if not line:
            continue
        m = re.fullmatch(r"(.+?)\s+(\w+)((?:\s*\[\s*\d+\s*\])*)", line)
        if m is None:
            raise ValueError(f"member {line!r}")
        if m.group(1) == "char" and m.group(2).startswith("_m"):
            continue                    # spirv-cross's padding
        types.append(m.group(1) + re.sub(r"\s+", "", m.group(3)))
    return types
