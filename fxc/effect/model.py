"""The Effect: the compiled module, the only contract between compiler and runtime.

Input:  built by ``fxc.effect.build`` from a checked ``ast.Module``.
Output: plain data (dataclasses of str/int/float/bool/list/dict), JSON-serialisable with
        ``Effect.to_json()``; ``fxc info --json`` prints exactly that.

Invariants:
- Names are as declared in the .fx file. State names are canonical D3D9 spellings
  (``ZEnable``, ``AlphaBlendEnable``, ``MinFilter``, ...) whatever case the file used; enum
  values are canonical upper-case D3D names without prefix (``LINEAR``, ``WRAP``, ``CCW``,
  ``SRCALPHA``, ``LESSEQUAL``); booleans are ``bool``; numbers are ``int``/``float``.
- Only states the file wrote are listed; the runtime supplies D3D's defaults for the rest.
- Every SAS ``Script`` string is parsed here (``ScriptCommand`` list), so a malformed script is
  a compile-time error with a location; the runtime only interprets commands.
- ``Location`` values point into the user's files (includes and macros resolved).
- Shader programs are not part of the Effect: they are compiled lazily, per pass, by
  ``Effect.compile(technique, pass_name, target)`` (lowering keeps only what that pass reaches).
  The runtime calls that method and never sees an AST.
- ``Pass._binding`` (private: not serialised, not compared) is the compiler's resolution of
  the pass (``fxc.effect.binding``: shader per stage, entry, bound arguments, reached
  globals), made once by the builder; lowering and the analyses read it, the runtime never.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from fxc.plain import to_plain
from fxc.source import slot_setters

if TYPE_CHECKING:   # the binding refers to the checked module: not part of the plain data
    from fxc.effect.binding import PassBinding

Value = Any  # bool | int | float | str | list[Value] | None


@dataclass(frozen=True, slots=True)
class Location:
    """A position in a source file (1-based line and column)."""
    file: str
    line: int
    col: int

    def __init__(self, file: str, line: int, col: int) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per parameter, state and
        # annotation of an effect
        _l_file(self, file)
        _l_line(self, line)
        _l_col(self, col)

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


_l_file, _l_line, _l_col = slot_setters(Location)


@dataclass(slots=True)
class Annotation:
    """One ``< type name = value; >`` annotation of a parameter, technique or pass."""
    name: str
    type: str                  # 'string', 'float', 'float2', 'int', 'bool', ...
    value: Value               # str, number, bool or list of numbers


@dataclass(slots=True)
class Member:
    """One member of a struct parameter's type, in declaration order (a base struct's first):
    what the host API checks a struct value against (runtime/values.py)."""
    name: str
    type: str                  # as resolved through typedefs: 'float3', 'float4x4', 'Light'
    array_size: int = 0        # 0 = not an array
    members: tuple["Member", ...] | None = None    # the members of a struct type, else None


@dataclass(slots=True)
class Parameter:
    """A uniform the application can set (a non-static, non-object global).

    ``initial``: a scalar's initialiser is a number (``bool`` for bool types); vectors,
    matrices (row by row as written, whatever the majority), arrays and structs give a flat
    list; strings a ``str``; no (or a non-constant) initialiser gives None."""
    name: str
    type: str                  # HLSL type as resolved: 'float', 'float3', 'float4x4', 'MyStruct', 'string'
    semantic: str | None = None
    annotations: list[Annotation] = field(default_factory=list)
    initial: Value = None      # flat list of numbers (matrices row by row), str, bool, or None
    array_size: int = 0        # 0 = not an array
    row_major: bool = False    # majority as declared / by #pragma pack_matrix (default column_major)
    storage: list[str] = field(default_factory=list)
    used_by: list[str] = field(default_factory=list)   # 'Technique/Pass' names whose programs use it
    location: Location | None = None
    # A struct type's members (None: not a struct); private, so not in the manifest or
    # ``fxc info --json`` (fxc/plain.py), whose bytes it would change.
    _members: tuple[Member, ...] | None = None

    def annotation(self, name: str, default: Value = None) -> Value:
        return _annotation(self.annotations, name, default)


@dataclass(slots=True)
class Texture:
    """A texture parameter of the effect, with what its annotations and SAS semantics say about
    it."""
    name: str
    type: str                  # 'texture', 'texture2D', 'textureCUBE', 'texture3D', 'Texture2D', ...
    semantic: str | None = None
    annotations: list[Annotation] = field(default_factory=list)
    resource_name: str | None = None       # ResourceName / ResourceFile annotation
    resource_location: Location | None = None   # where that annotation's value is written
    resource_type: str = "2D"              # '1D', '2D', '3D', 'CUBE'
    render_target: bool = False            # semantic RenderColorTarget (or RENDERCOLORTARGET)
    depth_target: bool = False             # semantic RenderDepthStencilTarget
    dimensions: tuple[int, int] | None = None      # Dimensions={w,h} or Width/Height
    viewport_ratio: tuple[float, float] | None = None
    format: str | None = None              # D3DFMT name without prefix: 'A8R8G8B8', 'A16B16G16R16F', 'D24S8'
    mip_levels: int | None = None
    location: Location | None = None
    used_by: list[str] = field(default_factory=list)   # 'Technique/Pass' names that sample it

    def annotation(self, name: str, default: Value = None) -> Value:
        return _annotation(self.annotations, name, default)


@dataclass(slots=True)
class Sampler:
    """A sampler of the effect: its texture and sampler states."""
    name: str
    type: str                  # 'sampler', 'sampler2D', 'samplerCUBE', 'SamplerState', ...
    texture: str | None = None             # bound texture (Texture = <tex>)
    states: dict[str, Value] = field(default_factory=dict)   # canonical names: MinFilter, AddressU...
    annotations: list[Annotation] = field(default_factory=list)
    location: Location | None = None
    used_by: list[str] = field(default_factory=list)   # 'Technique/Pass' names that sample it


@dataclass(slots=True)
class ScriptCommand:
    """One ``Cmd=Value;`` of a SAS Script. ``command`` canonical (``RenderColorTarget``,
    ``ClearSetColor``, ``Clear``, ``Pass``, ``Draw``, ``LoopByCount``, ``LoopEnd``,
    ``LoopGetIndex``, ``ScriptExternal``, ``Technique``, ``RenderDepthStencilTarget``, ...);
    ``index`` is the n of RenderColorTarget0..3 / Clear=Color0..3 (0 when absent)."""
    command: str
    value: str
    index: int = 0
    location: Location | None = None


@dataclass(slots=True)
class State:
    """A render/sampler state assignment of a pass (canonical name, value as in module doc)."""
    name: str
    value: Value
    index: int | None = None               # BlendEnable[0]
    location: Location | None = None
    # A fixed-function state whose value names a parameter (``WorldTransform[0] = <World>;``,
    # ``LightDirection[0] = (gDir);``): its name. The generated fixed-function shader reads the
    # parameter's current value (D3DX reads it at every BeginPass); ``value`` is its initial one.
    parameter: str | None = None


@dataclass(slots=True)
class ShaderRef:
    """``VertexShader = compile vs_2_0 VS(1.0, true);`` -> stage 'vertex', profile 'vs_2_0',
    entry 'VS', args ['1.0', 'true'] (source text; bound when the pass is compiled)."""
    stage: str                 # 'vertex', 'pixel', 'geometry', 'hull', 'domain', 'compute'
    profile: str
    entry: str | None          # None for NULL or an asm block
    args: list[str] = field(default_factory=list)
    asm: bool = False
    location: Location | None = None
    # Indices into ``args`` of derived values (D3DX preshaders: expressions of parameters,
    # computed from their current values at each draw, fxc/sema/preshader.py).
    derived: list[int] = field(default_factory=list)


@dataclass(slots=True)
class Pass:
    """A pass of a technique: its render states, shaders and script."""
    name: str
    annotations: list[Annotation] = field(default_factory=list)
    script: list[ScriptCommand] | None = None      # None: the default pass script (Draw=Geometry)
    states: list[State] = field(default_factory=list)
    shaders: dict[str, ShaderRef] = field(default_factory=dict)   # by stage
    location: Location | None = None
    # Set by the builder: what the pass compiles, resolved once (fxc.effect.binding). Not
    # part of the data (not serialised); lowering and the analyses read it.
    _binding: PassBinding | None = field(default=None, repr=False, compare=False)

    def state(self, name: str, default: Value = None) -> Value:
        for s in self.states:
            if s.name.lower() == name.lower():
                return s.value
        return default

    @property
    def has_asm(self) -> bool:
        """A stage is an asm block: W0580 said the pass cannot be compiled."""
        return any(r.asm for r in self.shaders.values())


@dataclass(slots=True)
class Technique:
    """A technique of the effect: its passes, annotations and script."""
    name: str
    kind: str = "technique"    # 'technique', 'technique10', 'technique11'
    group: str | None = None   # fxgroup name
    annotations: list[Annotation] = field(default_factory=list)
    script: list[ScriptCommand] | None = None      # None: run the passes in order
    passes: list[Pass] = field(default_factory=list)
    location: Location | None = None

    def pass_(self, name: str) -> Pass:
        for p in self.passes:
            if p.name == name:
                return p
        raise KeyError(name)


@dataclass(slots=True)
class StandardsGlobal:
    """``float Script : STANDARDSGLOBAL < ScriptClass, ScriptOrder, ScriptOutput, Script > = 0.8;``"""
    version: float | None = None
    script_class: str = "object"       # 'object', 'scene', 'sceneorobject'
    script_order: str = "standard"     # 'standard', 'preprocess', 'postprocess'
    script_output: str = "color"
    script: list[ScriptCommand] = field(default_factory=list)   # e.g. Technique=Main?Main10


@dataclass(slots=True)
class Effect:
    """A whole effect file: parameters, textures, samplers and techniques."""
    path: str
    parameters: list[Parameter] = field(default_factory=list)
    textures: list[Texture] = field(default_factory=list)
    samplers: list[Sampler] = field(default_factory=list)
    techniques: list[Technique] = field(default_factory=list)
    standards_global: StandardsGlobal | None = None
    pack_matrix: str = "column_major"
    # Set by the compiler: compiles one pass lazily. Not part of the data (not serialised).
    _compile: Callable[..., Any] | None = field(default=None, repr=False, compare=False)
    _compilation: Any = field(default=None, repr=False, compare=False)

    # --- look-ups ----------------------------------------------------------------------------
    def technique(self, name: str) -> Technique:
        for t in self.techniques:
            if t.name == name:
                return t
        raise KeyError(name)

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(name)

    def texture(self, name: str) -> Texture:
        for t in self.textures:
            if t.name == name:
                return t
        raise KeyError(name)

    def sampler(self, name: str) -> Sampler:
        for s in self.samplers:
            if s.name == name:
                return s
        raise KeyError(name)

    def by_semantic(self, semantic: str) -> list[Parameter]:
        return [p for p in self.parameters if (p.semantic or "").lower() == semantic.lower()]

    # --- compilation ------------------------------------------------------------------------
    def compile(self, technique: str, pass_name: str, target: str = "glsl330"):
        """Compile one pass to a ``fxc.program.Program`` (cached by the compiler)."""
        if self._compile is None:
            raise RuntimeError("this Effect was not built by the compiler")
        return self._compile(technique, pass_name, target)

    def to_json(self) -> dict:
        return to_plain(self)


def _annotation(annotations: list[Annotation], name: str, default: Value) -> Value:
    for a in annotations:
        if a.name.lower() == name.lower():
            return a.value
    return default
