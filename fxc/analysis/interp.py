"""A float64 reference interpreter of lowered HLSL stages, vectorised over N lanes ("pixels").

Input:  a lowered stage, ``fxc.ir.stage.StageIR`` (``fxc.analysis.stages``: the records the
        GLSL writer reads), the values of its interface registers by canonical semantic
        (``'TEXCOORD0'``, ``'NORMAL0'``, ``'POSITION0'``: arrays of shape (N, k)), uniform
        values by parameter name, and a texture sampler.
Output: ``Result``: the stage's output registers by canonical semantic (arrays (N, k); the
        entry's own values in ``views``), the lanes that executed ``discard``/``clip``, and
        ``BadValue`` events: the source location where a lane FIRST became NaN or Inf from
        finite operands.

What the stage IR decides, the interpreter reads and never derives again: the entry and the
functions it reaches (a call outside them is an ``InterpError``), the copy of each function per
binding of its SM4 object parameters (``Spec``: a bound parameter is the global it names), the
entry's arguments (``EntryArg``: folded compile arguments, globals named by a compile argument
with the checker's 'compile' conversion, unbound uniform parameters, preshader expressions),
the interface (``IOVar``: by semantic and path, the conversion between register and the entry's
view in ``IOVar.conv``, a pixel input no vertex output writes ``missing``, a vs_1_x/vs_2_x
colour register that saturates ``saturate``), the globals it holds (uniforms, statics and
static locals: the latter initialised once per run, as main() does) and the texture each
sampler samples (``SamplerBinding``).

The interpreter is one class built in layers, one module a concern:
- ``fxc.analysis.interp_values``: the value model (every value holds all N lanes; float types at
  the working precision, float64 or float32 to emulate GPU rounding), construction,
  conversions, lane-mask merging;
- ``fxc.analysis.interp_track``: NaN/Inf provenance and the per-expression record;
- ``fxc.analysis.interp_exprs``: expressions and stores, with the conversions the checker
  recorded (``cm.implicit``, ``cm.op_types``: the same record the GLSL writer reads);
- ``fxc.analysis.interp_stmts``: statements, SIMT control flow with lane masks, calls;
- ``fxc.analysis.interp_intrinsics``: intrinsics and texture methods (each intrinsic's
  ``ref`` of ``fxc.sema.intrinsics.TABLE``);
- ``fxc.analysis.interp_sampler``: texture sampling (``Sampler``, ``ImageSampler``);
- this module: ``run``: the stage's arguments and interface as its IR records them.

HLSL definitions followed (D3D docs "HLSL intrinsic functions"): ``fmod`` truncates
(``x - y*trunc(x/y)``), ``pow(x, y) = exp2(y*log2(x))`` (so pow(0, 0) and pow(-1, 2) are NaN,
as on GPUs), ``lerp(a, b, s) = a + s*(b - a)``, ``saturate`` maps NaN to 0, ``step(a, x) = x >= a``,
``smoothstep`` clamps then ``t*t*(3-2t)``, ``lit`` as documented, ``round`` ties to even
(SM4) or up (SM2/SM3, ``floor(x+0.5)``), ``reflect``/``refract``/``faceforward`` as documented,
``rsqrt(x) = 1/sqrt(x)``, ``rcp(x) = 1/x``, ``normalize(v) = v / length(v)``.
Derivatives: with ``run(..., quads=True)`` the lanes are 2x2 pixel quads (top-left, top-right,
bottom-left, bottom-right: ``fxc.analysis.quad``) and ``ddx``/``ddy``/``fwidth`` are their
differences (coarse for the plain and ``_coarse`` forms, per row/column for ``_fine``), and the
implicit-level sampling forms pass the coordinate's quad derivatives to the sampler; the
whole-technique reference runs pixel shaders so. Otherwise (the default: lanes are unrelated
inputs) derivatives are 0 and the implicit level is 0. A lane that executes ``discard``/``clip``
is marked ``discarded`` (its outputs are dropped); with quads it goes on running as a helper
lane, as on a GPU (``Statements.discard``), so its neighbours' derivatives after the discard
read the values it computes; otherwise it stops there. ``noise`` is fxc's GLSL noise (``fxc.sema.intrinsic_refs.noise``).
Invariants: a missing input (``IOVar.missing``) and a register's components the caller does not
give read (0, 0, 0, 1); an output register's components its view does not write are
(0, 0, 0, 1), as the GLSL writer writes them; a uniform without a value is 0 (identity for
square matrices). No interface, argument or reachability fact is decided here
(tests/test_architecture.py checks the imports; tests/analysis/test_stage_ir.py plants IR
records and sees both the writer and the interpreter follow them).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from fxc.analysis.interp_intrinsics import InterpError
from fxc.analysis.interp_sampler import ImageSampler, Sampler
from fxc.analysis.interp_stmts import Statements
from fxc.analysis.interp_track import BadValue
from fxc.analysis.interp_values import ObjectRef
from fxc.front import ast
from fxc.ir.stage import EntryArg, IOVar, Spec, StageIR
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, VarSym
from fxc.sema.types import Numeric, ObjectType, Type

# What callers of the interpreter use, wherever it is defined.
__all__ = ["BadValue", "ImageSampler", "InterpError", "Interpreter", "Result", "Sampler"]


@dataclass(slots=True)
class Result:
    # canonical semantic -> (N, k): each output's register (COLOR0, POSITION0, ...: the
    # entry's value converted as its IOVar.conv says, as the GLSL writer writes it)
    outputs: dict[str, np.ndarray]
    ret: Any                                # the entry's raw return value
    discarded: np.ndarray                   # (N,) lanes that executed discard / clip
    events: list[BadValue]
    notes: list[str] = field(default_factory=list)
    # canonical semantic -> (N, k): each output as the entry computed it, before the IR's
    # conversion to its register (``outputs``); a D3DX texture fill reads its colour so
    views: dict[str, np.ndarray] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# The interpreter


class Interpreter(Statements):
    """Evaluates functions of one checked module; see the module docstring."""

    def __init__(self, checked: CheckedModule, *, precision: str = "float64",
                 uniforms: dict[str, Any] | None = None, sampler: Sampler | None = None,
                 iteration_cap: int = 1024, track: bool = True, half: bool = False) -> None:
        if precision not in ("float64", "float32"):
            raise ValueError("precision must be 'float64' or 'float32'")
        self.cm = checked
        self.f = np.float64 if precision == "float64" else np.float32
        # ``half=True``: values of half types (half, min16float, min10float) are fp16, rounded
        # after every operation (D3D9's _pp, ESSL mediump at 16 bits); else they are ``self.f``
        self.h = np.float16 if half else self.f
        self.uniform_values = dict(uniforms or {})
        # the default sampler takes each stage's sampler states as the stage is entered (not
        # a caller's, nor one put in its place: stability's and inputs' RandomTextures)
        self._default_sampler = ImageSampler()
        self.sampler = sampler if sampler is not None else self._default_sampler
        self.cap = iteration_cap
        self.profile = "ps_3_0"       # the running stage's (StageIR.profile)
        self.stage: StageIR | None = None
        self.spec: Spec | None = None   # the function copy being run (StageIR.specs)
        self.reached: set[int] = set()
        self.held: set[int] = set()
        self.textures: dict[str, str | None] = {}
        self.track = track
        self.sm = checked.module.source_map
        self.n = 0
        self.quads = False            # run(..., quads=True): lanes are 2x2 pixel quads
        self.record = None            # Tracking.record
        self.loop_hook = None         # Statements.loop_hook

    # --- public -------------------------------------------------------------------------
    @classmethod
    def for_effect(cls, effect: Any, **kw: Any) -> "Interpreter":
        """An interpreter over an ``Effect`` from ``fxc.load``: uniforms default to the effect's
        parameter initial values (``uniforms=`` entries override them)."""
        values = {p.name: p.initial for p in effect.parameters
                  if p.initial is not None and not isinstance(p.initial, str)}
        values.update(kw.pop("uniforms", None) or {})
        return cls(effect._compilation.checked, uniforms=values, **kw)

    def texture_of(self, sampler: str) -> str | None:
        """The texture a sampler samples (``Texture = <t>`` in its state block), as the
        running stage's ``SamplerBinding`` says (None outside a stage or for no texture)."""
        return self.textures.get(sampler)

    @staticmethod
    def sampler_states(stage: StageIR) -> dict[str, dict[str, str]]:
        """The states ``ImageSampler`` samples ``stage``'s samplers with, from the IR
        (``SamplerBinding.states``), keyed by the name a sampling call passes (the binding's
        ``sampler``), lower-case names and upper-case values: ``minfilter: LINEAR``,
        ``addressu: CLAMP``."""
        return {b.sampler: {k.lower(): str(v).upper() for k, v in b.states.items()}
                for b in stage.samplers}

    def run(self, stage: StageIR, inputs: dict[str, Any], n: int, *,
            quads: bool = False) -> Result:
        """Evaluate ``stage`` (a lowered ``StageIR``: ``fxc.analysis.stages``) over ``n``
        lanes. ``inputs``: canonical semantic -> (N, k), the values of the stage's interface
        registers (fewer components than the register read as (0, 0, 0, 1)); ``quads``: the
        lanes are 2x2 pixel quads, four consecutive lanes each (module docstring), so
        derivatives have values. Everything else comes from the IR: the entry, its
        arguments (``EntryArg``), the interface (``IOVar`` with its ``conv``), the
        functions and their copies per object binding (``Spec``), the globals it holds and
        the samplers it samples (``SamplerBinding``)."""
        if quads and n % 4:
            raise InterpError(f"quads: {n} lanes are not a whole number of 2x2 quads")
        self._enter_stage(stage)
        self.quads = quads
        self._begin(n)
        f = stage.entry
        args: list[Any] = []
        for arg in stage.args:
            args.append(self._arg_value(arg))
        for v in stage.inputs:
            i = v.path[0]
            args[i] = self._put(args[i], v.path[1:], self._register_in(v, inputs))
        # the entry's own copy (unbound: the root of the stage's walk)
        ret, outs = self.call_values(f, args, next((sp for sp in stage.specs if sp.func is f),
                                                   None))
        outputs: dict[str, np.ndarray] = {}
        views: dict[str, np.ndarray] = {}
        for v in stage.outputs:
            val = ret if v.path[0] == "ret" else outs[v.path[0]]
            for k in v.path[1:]:
                if not isinstance(k, int) or isinstance(val, list):
                    val = val[k]
                else:      # a matrix row, or a 1xN matrix's column (semantics.flatten)
                    a = np.asarray(val)
                    val = a[:, 0, k] if a.ndim == 3 and a.shape[1] == 1 else a[:, k]
            views[v.semantic] = np.asarray(val).reshape(n, -1)
            outputs[v.semantic] = self._register_out(v, val)
        return Result(outputs, ret, self.discarded.copy(), list(self.events.values()),
                      self.notes, views)

    # --- the stage --------------------------------------------------------------------------
    def _enter_stage(self, stage: StageIR) -> None:
        """Read what the IR decides once per run: the functions it reaches (a call outside
        them is an interpreter error, never a silent guess), the function copies per object
        binding, the globals it holds, the texture each sampler samples and its states."""
        self.stage = stage
        self.cm = stage.cm
        self.profile = stage.profile
        self.sm = stage.cm.module.source_map
        self.reached = {id(f) for f in stage.functions}
        self.held = {id(g) for g in stage.uniforms + stage.param_uniforms + stage.statics}
        self.textures = {b.sampler: b.texture for b in stage.samplers if not b.pair}
        if self.sampler is self._default_sampler:
            self.sampler.states = self.sampler_states(stage)

    def _arg_value(self, arg: EntryArg) -> Any:
        """An entry argument as the IR binds it (``EntryArg``): a folded compile argument, the
        global one names (converted by the checker's 'compile' record, ``EntryArg.conv``), a
        uniform parameter, a preshader expression of uniforms, or a varying parameter
        (zero here: its interface variables are filled in by ``run``)."""
        p = arg.param
        if arg.kind == "const":
            if arg.source is not None:
                g = arg.source
                if isinstance(p.type, ObjectType):
                    return ObjectRef(g.name, p.type)
                v = self.statics[g] if g in self.statics else self._uniform_value(g)
                c = arg.conv
                return self.convert(v, c.src, c.dst) if c is not None else v
            if arg.value is None:
                raise InterpError(f"compile argument for '{p.name}' has no value")
            return self.constant(arg.value, p.type)
        if arg.kind == "uniform":
            return self._uniform_value(p)
        if arg.kind == "derived":
            assert arg.expr is not None
            return self.value(arg.expr)
        return self.zero(p.type)

    def _register_in(self, v: IOVar, inputs: dict[str, Any]) -> Any:
        """Input ``v``'s register (``IOVar.conv.src``: given by ``inputs``; a ``missing`` one
        reads (0, 0, 0, 1), as the IR says) converted to the entry's view (``conv.dst``)."""
        c = v.conv
        assert c is not None and isinstance(c.src, Numeric), v
        reg: Numeric = c.src
        k = reg.size
        raw = None if v.missing else inputs.get(v.semantic)
        if raw is None:
            arr = np.broadcast_to(_DEFAULT[:k], (self.n, k))
        else:
            a = np.asarray(raw, dtype=np.float64)
            if a.ndim == 1:
                a = a[:, None] if a.shape[0] == self.n else np.broadcast_to(a, (self.n, a.size))
            if a.shape[1] < k:     # components the caller gives not: (0, 0, 0, 1)
                fill = _DEFAULT[a.shape[1]:k]
                a = np.concatenate([a, np.broadcast_to(fill, (self.n, fill.size))], axis=1)
            arr = a[:, :k]
        value = self._cast_base(np.array(arr), reg.base)
        dst = c.dst
        if isinstance(dst, Numeric) and dst.is_vector and not dst.is_matrix and k < dst.size:
            # a register narrower than the view (a built-in): padded as D3D reads it
            wide = T.vec(reg.base, dst.size)
            value = self._cast_base(np.concatenate(
                [value, np.broadcast_to(_DEFAULT[k:dst.size], (self.n, dst.size - k))], 1),
                reg.base)
            return self.convert(value, wide, dst)
        return self.convert(value, reg, dst)

    def _register_out(self, v: IOVar, val: Any) -> np.ndarray:
        """Output ``v``'s view converted to its register (``IOVar.conv``, view -> register):
        a 4-component register the view fills part of gets (0, 0, 0, 1) in the rest, as a
        D3D register the shader writes part of (the GLSL writer's rule); a scalar register
        (depth, point size) is the record's conversion; a saturating register
        (``IOVar.saturate``) is clamped to [0, 1]."""
        c = v.conv
        assert c is not None, v
        src, dst = c.src, c.dst
        if isinstance(src, Numeric) and isinstance(dst, Numeric) and dst.is_vector \
                and dst.size == 4 and src.size <= 4:
            flat = np.asarray(val).reshape(self.n, -1).astype(np.float64)
            k = flat.shape[1]
            flat = np.concatenate([flat, np.broadcast_to(_DEFAULT[k:], (self.n, 4 - k))], 1)
            reg = np.asarray(self._cast_base(flat, dst.base))
        else:
            reg = np.asarray(self.convert(val, src, dst)).reshape(self.n, -1)
        return np.clip(reg, 0, 1) if v.saturate else reg     # IOVar.saturate: oD0/oD1

    # --- setup --------------------------------------------------------------------------
    def _begin(self, n: int) -> None:
        self.n = n
        self.mask = np.ones(n, bool)
        self.discarded = np.zeros(n, bool)
        self.stopped = np.zeros(n, bool)
        self.first_bad = np.zeros(n, bool)
        self.events = {}
        self.notes = []
        self.frames = []
        self.jumps = []
        self.statics = {}
        self.uniforms = {}
        stage = self.stage
        if stage is None:
            return
        # The statics the stage holds (static globals and static locals, kept as globals
        # and initialised once, as the stage's main() does), const uniforms at their
        # initialisers, and the object globals the code names by value.
        for g in stage.statics + [u for u in stage.uniforms if u.const]:
            init = getattr(g.decl, "init", None)
            if init is not None and not isinstance(init, (ast.StateBlock, ast.CompileExpr)):
                self.statics[g] = self.init_value(init, g.type)
            else:
                self.statics[g] = self.zero(g.type)

    def _uniform_value(self, g: VarSym) -> Any:
        if isinstance(g.type, ObjectType):
            return ObjectRef(g.name, g.type)
        if g.name in self.uniform_values and self.uniform_values[g.name] is not None:
            return self.constant(self.uniform_values[g.name], g.type)
        init = getattr(g.decl, "init", None)
        if init is not None and not isinstance(init, (ast.StateBlock, ast.CompileExpr)):
            return self.init_value(init, g.type)
        return self.default_uniform(g.type)

    def default_uniform(self, t: Type) -> Any:
        """A uniform without a value: 0, except square float matrices, which are identity (so
        World/View/Projection-like parameters transform as no-ops)."""
        if isinstance(t, Numeric) and t.is_matrix and t.rows == t.cols:
            return np.broadcast_to(np.eye(t.rows, dtype=self.f), (self.n, t.rows, t.rows)).copy()
        return self.zero(t)


_DEFAULT = np.array([0.0, 0.0, 0.0, 1.0])     # what D3D reads for a register's unwritten part
