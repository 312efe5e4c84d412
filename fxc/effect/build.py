"""The effect model builder: ``ast.Module`` -> ``effect.Effect``.

Input:  a parsed (and, when the checker has run, checked) ``ast.Module`` and the sink.
Output: the ``Effect`` (see ``fxc.effect`` for its invariants); problems are E03xx/W03xx
        (declarations, states), E06xx/W06xx (SAS scripts) and W0580 (asm shaders).
Invariants: each of D3DX's rules below is applied in one place, here; the ``Effect``'s own
        invariants are ``fxc.effect``'s; an input problem is a located diagnostic, never an
        exception.

What becomes what (D3DX's rules, "Effect Format (Direct3D 9)" / "(Direct3D 10)"):
- Parameters: every global (and cbuffer member) that is not ``static``, not ``groupshared``,
  not ``const`` with an initialiser, and not an object (texture, sampler, state object, shader).
  ``initial`` is a number/bool for scalars and a flat list for vectors, matrices (row by row as
  written), arrays and structs; strings stay ``str``. ``row_major`` is the explicit
  ``row_major``/``column_major`` modifier, else the ``#pragma pack_matrix`` in force at the
  declaration, else False; it is only set for matrix and struct types. The ``STANDARDSGLOBAL``
  variable becomes ``Effect.standards_global``, not a parameter.
- Textures: ``texture*``/``Texture*`` globals (``resource_type`` from the ResourceType
  annotation, else the texture type, else - for a plain ``texture`` - the type of the sampler
  bound to it: samplerCUBE -> CUBE, sampler3D -> 3D; ``resource_name`` and its place from
  the first ResourceName that names a file, else the first such ResourceFile); samplers:
  ``sampler*``/``SamplerState`` globals.
  A D3D9 sampler (``sampler2D s = sampler_state {...}``) lists D3D9 sampler states; D3D10
  fields written there (``Filter = MIN_MAG_MIP_LINEAR``, as NVIDIA's FX Composer shaders do)
  become their D3D9 equivalents (Min/Mag/MipFilter). A ``SamplerState`` keeps D3D10 names.
- Techniques: ``technique``/``technique10``/``technique11`` (fxgroup members get ``group``).
  Unnamed techniques are named ``technique<i>`` (i counts every technique of the file, from
  0) and unnamed passes ``p<i>`` (i counts the passes of its technique) - the names D3DX-era
  tools show for them.
- Pass states are canonical (``fxc.effect.states``). ``SetBlendState(b, factor, mask)``,
  ``SetDepthStencilState(d, ref)`` and ``SetRasterizerState(r)`` expand the object's fields
  into the pass states under their D3D10 names (``BlendEnable`` with index 0..7, ``SrcBlend`` =
  ``SRC_ALPHA``, ``DepthEnable``, ``CullMode`` = ``BACK`` ...), plus ``BlendFactor`` (float4)
  and ``SampleMask`` (int) from SetBlendState's extra arguments and ``StencilRef`` (int) from
  SetDepthStencilState's; so a runtime reads D3D9 or D3D10 spellings by ``Technique.kind``.
- A state value naming a parameter uses the parameter's initial value (warning W0302):
  D3DX would re-evaluate it every time the pass begins; this runtime does not. The same holds
  for a shader-array index (``VertexShader = (vsArray[iIndex]);``): W0302, element picked by
  the parameter's initial value.
- ``Effect.pack_matrix`` is the ``#pragma pack_matrix`` in force at the end of the file
  (``column_major`` without one); each parameter's ``row_major`` uses the one in force where
  it is declared.
- Shader states and ``used_by`` are the pass bindings' (``fxc.effect.binding``: each pass's
  shader per stage, entry, bound arguments and reached globals, resolved once and kept in
  ``Pass._binding``). ``used_by`` lists 'Technique/Pass' for each parameter, texture and
  sampler that the pass's shader entry points (and their compile arguments) reach through the
  call graph, and those a fixed-function pass's states name (``fxc.effect.fixed_function``:
  its generated stages read them).
- Fixed-function states naming a parameter keep its name in ``State.parameter``; what the
  generated fixed-function pipeline does not do is W0301 at the state.
"""
from __future__ import annotations

import math
from typing import Any, Callable

from fxc.front import ast
from fxc.sema import consteval
from fxc.effect import fixed_function, sas, states
from fxc.effect.binding import Binder, is_null
from fxc.effect.members import struct_members
from fxc.sema.consteval import NotConstant
from fxc.diagnostics import CODES, Diagnostics
from fxc.effect.model import (Annotation, Effect, Location, Parameter, Pass, Sampler,
                              ScriptCommand, StandardsGlobal, State, Technique, Texture)
from fxc.source import Origin, Span

TEXTURE_TYPES = {"texture", "texture1d", "texture2d", "texture3d", "texturecube",
                 "texture1darray", "texture2darray", "texture2dms", "texture2dmsarray",
                 "texturecubearray", "rwtexture1d", "rwtexture2d", "rwtexture3d",
                 "rwtexture1darray", "rwtexture2darray"}
SAMPLER_TYPES = {"sampler", "sampler1d", "sampler2d", "sampler3d", "samplercube",
                 "sampler_state", "samplerstate", "samplercomparisonstate"}
STATE_OBJECT_TYPES = {"blendstate", "depthstencilstate", "rasterizerstate"}
SHADER_TYPES = {"vertexshader", "pixelshader", "geometryshader", "hullshader", "domainshader",
                "computeshader"}
OTHER_OBJECT_TYPES = {"buffer", "rwbuffer", "structuredbuffer", "rwstructuredbuffer",
                      "byteaddressbuffer", "rwbyteaddressbuffer", "appendstructuredbuffer",
                      "consumestructuredbuffer", "stateblock"}
RESOURCE_TYPE_OF = {"texture1d": "1D", "texture1darray": "1D", "texture3d": "3D",
                    "texturecube": "CUBE", "texturecubearray": "CUBE", "rwtexture1d": "1D",
                    "rwtexture3d": "3D", "sampler1d": "1D", "sampler3d": "3D",
                    "samplercube": "CUBE"}

CODES.update({
    "E0315": "unknown shader profile",
    "E0316": "texture size is not positive",
    "W0313": "texture ViewportRatio/MipLevels annotation malformed",
})

_UNSET = object()


def build_effect(module: ast.Module, diags: Diagnostics, checked: Any = None) -> Effect:
    """Build the Effect of ``module``; see the module docstring."""
    return _Builder(module, diags, checked).build()


class _Builder:
    def __init__(self, module: ast.Module, diags: Diagnostics, checked: Any = None):
        self.module = module
        self.diags = diags
        self.checked = checked              # the checker's tables (preshader arguments)
        self.sm = module.source_map
        self.typedefs: dict[str, ast.Typedef] = {}
        self.structs: dict[str, ast.Struct] = {}
        self.functions: dict[str, list[ast.Function]] = {}
        self.globals: dict[str, ast.Variable] = {}
        self.global_order: list[ast.Variable] = []
        self.values: dict[str, Any] = {}           # folded initial values of globals
        self._evaluating: set[str] = set()
        self.effect = Effect(path=module.path)
        self.binder = Binder(self)
        self.object_states: dict[str, list[State]] = {}
        self.state_spans: dict[int, Span] = {}     # id(pass State) -> its assignment
        self._sg_script: ast.Annotation | None = None

    # --- helpers -----------------------------------------------------------------------------
    def origin(self, span: Span | None) -> Origin | None:
        if span is None or self.sm is None:
            return None
        return self.sm.origin(span.start)

    def loc(self, span: Span | None) -> Location | None:
        o = self.origin(span)
        return None if o is None else Location(o.file, o.line, o.col)

    def text(self, span: Span) -> str:
        return self.sm.text[span.start:span.end] if self.sm is not None else ""

    def resolve_type(self, t: ast.TypeRef) -> tuple[str, tuple[str, ...]]:
        """The type's name through typedefs, with every modifier met on the way."""
        mods = tuple(t.modifiers)
        name = t.name
        seen: set[str] = set()
        while name in self.typedefs and name not in seen:
            seen.add(name)
            td = self.typedefs[name]
            mods += tuple(td.type.modifiers)
            name = td.type.name
        return name, mods

    def lookup_value(self, name: str) -> Any:
        """consteval's resolver: the folded initial value of a global, or None."""
        if name in self.values:
            return self.values[name]
        var = self.globals.get(name)
        if var is None or var.init is None or name in self._evaluating:
            return None
        self._evaluating.add(name)
        try:
            v = consteval.evaluate(var.init, self.lookup_value)
            tname, _ = self.resolve_type(var.type)
            v = consteval.shape_value(tname, v, self.array_size(var))
        except (NotConstant, ValueError, OverflowError):   # int(inf), int(nan): no value
            v = None
        finally:
            self._evaluating.discard(name)
        self.values[name] = v
        return v

    def array_size(self, var: ast.Variable | ast.Field) -> int:
        if not var.array_dims:
            return 0
        n = 1
        for d in var.array_dims:
            if d is None:
                init = getattr(var, "init", None)
                if isinstance(init, ast.InitList):
                    n *= len(init.items)
                continue
            try:
                n *= int(consteval.evaluate(d, self.lookup_value))
            except (NotConstant, TypeError, ValueError, OverflowError):
                self.diags.error("E0313", "array size is not a constant", d.span)
                return 0
        return n

    # --- the build -----------------------------------------------------------------------------
    def build(self) -> Effect:
        self.collect()
        self.effect.pack_matrix = self.pack_matrix_at(None)
        for var in self.global_order:
            self.global_var(var)
        self.infer_resource_types()
        self.techniques()
        self.scripts()
        self.binder.used_by()
        return self.effect

    def collect(self) -> None:
        for item in self.module.items:
            if isinstance(item, ast.Typedef):
                self.typedefs[item.name] = item
            elif isinstance(item, ast.Struct):
                self.structs[item.name] = item
            elif isinstance(item, ast.Function):
                self.functions.setdefault(item.name, []).append(item)
            elif isinstance(item, ast.Variable):
                self.add_global(item)
            elif isinstance(item, ast.Buffer):
                for m in item.members:
                    self.add_global(m)

    def add_global(self, var: ast.Variable) -> None:
        self.globals.setdefault(var.name, var)
        self.global_order.append(var)

    def pack_matrix_at(self, offset: int | None) -> str:
        mode = "column_major"
        for name, value, span in self.module.pragmas:
            if name.lower() != "pack_matrix":
                continue
            if offset is not None and span.start > offset:
                break
            v = value.strip().strip("()").strip().lower()
            if v in ("row_major", "column_major"):
                mode = v
        return mode

    def kind_of(self, var: ast.Variable) -> str:
        tname, _ = self.resolve_type(var.type)
        low = tname.lower()
        if low in TEXTURE_TYPES:
            return "texture"
        if low in SAMPLER_TYPES:
            return "sampler"
        if low in STATE_OBJECT_TYPES:
            return "state_object"
        if low in SHADER_TYPES:
            return "shader"
        if low in OTHER_OBJECT_TYPES:
            return "object"
        return "value"

    def global_var(self, var: ast.Variable) -> None:
        kind = self.kind_of(var)
        if kind == "texture":
            self.effect.textures.append(self.texture(var))
        elif kind == "sampler":
            self.effect.samplers.append(self.sampler(var))
        elif kind == "state_object":
            self.state_object(var)
        elif kind == "value":
            if (var.semantic or "").upper() == "STANDARDSGLOBAL":
                self.standards_global(var)
                return
            storage = {s.lower() for s in var.storage}
            _, mods = self.resolve_type(var.type)
            is_const = "const" in storage or "const" in mods
            if "static" in storage or "groupshared" in storage or (is_const and var.init):
                return
            self.effect.parameters.append(self.parameter(var))

    # --- parameters ------------------------------------------------------------------------
    def parameter(self, var: ast.Variable) -> Parameter:
        tname, mods = self.resolve_type(var.type)
        size = self.array_size(var)
        initial = None
        if var.init is not None:
            try:
                initial = consteval.evaluate(var.init, self.lookup_value)
                initial = consteval.shape_value(tname, initial, size)
                if isinstance(initial, states.Sym):
                    raise NotConstant(var.init, f"'{initial.name}' is not a constant")
                if isinstance(initial, list) and any(isinstance(x, states.Sym) for x in initial):
                    raise NotConstant(var.init, "not a constant")
            except NotConstant as e:
                self.diags.warning("W0311", f"initial value of '{var.name}' is not a constant "
                                   f"({e.reason}); the parameter starts at zero", var.init.span)
                initial = None
            except (ValueError, OverflowError):         # int(inf), int(nan)
                self.diags.warning("W0311", f"initial value of '{var.name}' does not fit its "
                                   f"type '{tname}'; the parameter starts at zero", var.init.span)
                initial = None
        return Parameter(
            name=var.name, type=tname, semantic=var.semantic,
            annotations=self.annotations(var.annotations), initial=initial,
            array_size=size, row_major=self.row_major(var, tname, mods),
            storage=list(var.storage), location=self.loc(var.span),
            _members=struct_members(tname, self.structs, self.resolve_type, self.lookup_value))

    def row_major(self, var: ast.Variable, tname: str, mods: tuple[str, ...]) -> bool:
        written = {m.lower() for m in mods} | {s.lower() for s in var.storage}
        if "row_major" in written:
            return True
        if "column_major" in written:
            return False
        shape = consteval.type_shape(tname)
        is_matrix = shape is not None and shape[1] > 1
        if not is_matrix and tname not in self.structs:
            return False
        return self.pack_matrix_at(var.span.start) == "row_major"

    # --- annotations -----------------------------------------------------------------------
    def annotations(self, anns: tuple[ast.Annotation, ...]) -> list[Annotation]:
        return [self.annotation(a) for a in anns]

    def annotation(self, a: ast.Annotation) -> Annotation:
        tname, _ = self.resolve_type(a.type)
        try:
            v = consteval.evaluate(a.value, self.lookup_value)
        except NotConstant as e:
            self.diags.warning("W0308", f"annotation '{a.name}' is not a constant ({e.reason})",
                               a.value.span)
            v = None
        v = _plain(v)
        if tname.lower() == "string":
            v = v if isinstance(v, str) or v is None else str(v)
        elif v is not None and not isinstance(v, str):
            try:
                v = consteval.shape_value(tname, v)
            except (ValueError, OverflowError):          # int(inf), int(nan)
                self.diags.warning("W0308", f"annotation '{a.name}' does not fit its type "
                                   f"'{tname}'; it is ignored", a.value.span)
                v = None
        return Annotation(a.name, tname, v)

    # --- textures and samplers ---------------------------------------------------------------
    def texture(self, var: ast.Variable) -> Texture:
        tname, _ = self.resolve_type(var.type)
        anns = self.annotations(var.annotations)
        tex = Texture(name=var.name, type=tname, semantic=var.semantic, annotations=anns,
                      location=self.loc(var.span))
        get = tex.annotation
        # The file: the first ResourceName with a file name, else the first such ResourceFile;
        # its value and its place from the same annotation (a ResourceName that names no
        # file, "" or not a string, gave way to ResourceFile's value but kept its place).
        named = [(written, a) for written, a in zip(var.annotations, anns)
                 if a.name.lower() in ("resourcename", "resourcefile")
                 and isinstance(a.value, str) and a.value]
        if named:
            written, a = min(named, key=lambda wa: wa[1].name.lower() != "resourcename")
            tex.resource_name = a.value
            tex.resource_location = self.loc(written.value.span)
        rtype = get("ResourceType")
        if isinstance(rtype, str) and rtype.strip():
            tex.resource_type = rtype.strip().upper()
        else:
            tex.resource_type = RESOURCE_TYPE_OF.get(tname.lower(), "2D")
        sem = (var.semantic or "").lower()
        tex.render_target = sem == "rendercolortarget"
        tex.depth_target = sem == "renderdepthstenciltarget"
        tex.dimensions = self.dimensions(var, get)
        ratio = get("ViewportRatio")
        if isinstance(ratio, list) and len(ratio) >= 2 and all(map(_finite, ratio[:2])):
            tex.viewport_ratio = (float(ratio[0]), float(ratio[1]))
        elif _finite(ratio):
            tex.viewport_ratio = (float(ratio), float(ratio))
        elif ratio is not None:
            self.diags.warning("W0313", f"texture '{var.name}': ViewportRatio should be one or "
                               "two numbers; the annotation is ignored",
                               _ann_span(var, "ViewportRatio"))
        fmt = get("Format")
        if isinstance(fmt, str) and fmt.strip():
            f = fmt.strip().upper()
            tex.format = f[len("D3DFMT_"):] if f.startswith("D3DFMT_") else f
        levels = get("MipLevels", get("Levels"))
        if _finite(levels) and levels >= 0:
            tex.mip_levels = int(levels)
        elif levels is not None:
            self.diags.warning("W0313", f"texture '{var.name}': MipLevels should be a number "
                               "(0: a full chain); the annotation is ignored",
                               _ann_span(var, "MipLevels", "Levels"))
        return tex

    def dimensions(self, var: ast.Variable,
                   get: Callable[..., Any]) -> tuple[int, int] | None:
        dims = get("Dimensions")
        w, h = get("Width"), get("Height")
        size: tuple[Any, Any] | None = None
        if isinstance(dims, list) and len(dims) >= 2:
            size = (dims[0], dims[1])
        elif dims is None and (w is not None or h is not None):
            size = (w, h)
        if size is not None and all(_finite(x) and int(x) >= 1 for x in size):
            return int(size[0]), int(size[1])
        if size is not None and all(_finite(x) for x in size):
            # Numbers, but no texture has them (D3DXCreateTexture fails): an error, not the
            # output size in silence. Sizes too large are the runtime's (target-pixels).
            self.diags.error("E0316", f"texture '{var.name}': size {int(size[0])}x{int(size[1])}"
                             " is not positive (Dimensions, Width and Height are 1 or more)",
                             _ann_span(var, "Dimensions", "Width", "Height"))
            return None
        if dims is not None or w is not None or h is not None:
            self.diags.warning("W0312", f"texture '{var.name}': Dimensions (or Width and "
                               "Height) should give two positive numbers; the size is ignored",
                               _ann_span(var, "Dimensions", "Width", "Height"))
        return None

    def sampler(self, var: ast.Variable) -> Sampler:
        tname, _ = self.resolve_type(var.type)
        smp = Sampler(name=var.name, type=tname, annotations=self.annotations(var.annotations),
                      location=self.loc(var.span))
        block = var.init
        if block is None:
            return smp
        if not isinstance(block, ast.StateBlock):
            self.diags.error("E0314", f"sampler '{var.name}' must be initialised with "
                             "sampler_state { ... }", block.span)
            return smp
        d3d10 = tname.lower() in ("samplerstate", "samplercomparisonstate")
        for sa in block.states:
            sdef = states.sampler_state(sa.name, tname)
            if sdef is None:
                known = states.OBJECT_STATES["samplerstate"] if d3d10 else states.SAMPLER_STATES
                self.unknown_state(sa, "sampler state", known)
                continue
            if sdef.kind == "texture":
                smp.texture = self.texture_ref(sa)
                continue
            v = self.state_value(sdef, sa)
            if v is _UNSET:
                continue
            if d3d10:
                smp.states[sdef.name] = v
            else:
                smp.states.update(states.d3d9_sampler_states(sdef.name, v))
        return smp

    def infer_resource_types(self) -> None:
        """A plain ``texture`` without ResourceType takes its kind from the sampler bound to it
        (``samplerCUBE s = sampler_state { Texture = <env>; }`` makes ``env`` a cube map), as
        FX Composer did when loading the file named by ResourceName."""
        for tex in self.effect.textures:
            if tex.type.lower() != "texture" or tex.annotation("ResourceType") is not None:
                continue
            for smp in self.effect.samplers:
                kind = RESOURCE_TYPE_OF.get(smp.type.lower())
                if smp.texture == tex.name and kind is not None:
                    tex.resource_type = kind
                    break

    def texture_ref(self, sa: ast.StateAssign) -> str | None:
        e = sa.value
        if isinstance(e, ast.Ident):
            name = e.name
            var = self.globals.get(name)
            if var is not None and self.kind_of(var) == "texture":
                return name
            self.diags.error("E0307", f"'{name}' is not a texture", e.span)
            return None
        self.diags.error("E0307", "Texture takes a texture name: Texture = <tex>;", e.span)
        return None

    def sampler_ref(self, sa: ast.StateAssign) -> str | None:
        e = sa.value
        if isinstance(e, ast.Ident):
            var = self.globals.get(e.name)
            if var is not None and self.kind_of(var) == "sampler":
                return e.name
        self.diags.error("E0307", "Sampler takes a sampler name: Sampler[0] = (s);", e.span)
        return None

    def unknown_state(self, sa: ast.StateAssign, what: str,
                      table: dict[str, states.StateDef]) -> None:
        names = states.known_names(table)
        import difflib  # here: only an unknown state needs it
        close = difflib.get_close_matches(sa.name, names, n=1, cutoff=0.6)
        if not close:
            low = {n.lower(): n for n in names}
            close = difflib.get_close_matches(sa.name.lower(), list(low), n=1, cutoff=0.6)
            close = [low[c] for c in close]
        hint = f"; did you mean '{close[0]}'?" if close else ""
        self.diags.error("E0301", f"unknown {what} '{sa.name}'{hint}", Span(
            sa.span.start, sa.span.start + len(sa.name)))

    def state_value(self, sdef: states.StateDef, sa: ast.StateAssign) -> Any:
        """The canonical value of one assignment, or _UNSET after reporting an error."""
        if sa.index is not None and sdef.max_index == 0:
            self.diags.error("E0309", f"state '{sdef.name}' takes no index", sa.span)
            return _UNSET
        if sa.index is not None and not 0 <= sa.index < sdef.max_index:
            self.diags.error("E0309", f"index {sa.index} of '{sdef.name}' is out of range "
                             f"(0..{sdef.max_index - 1})", sa.span)
            return _UNSET
        used_params: list[str] = []

        def lookup(name: str) -> Any:
            sym = states.symbol_value(sdef, name)
            if sym is not None:
                return sym
            var = self.globals.get(name)
            if var is None or self.kind_of(var) != "value":
                return None
            if "static" not in {s.lower() for s in var.storage}:
                used_params.append(name)
            return self.lookup_value(name)

        try:
            raw = consteval.evaluate(sa.value, lookup)
            value = states.convert(sdef, raw)
        except NotConstant as e:
            self.diags.error("E0302", f"value of '{sdef.name}' is not a constant ({e.reason})",
                             sa.value.span)
            return _UNSET
        except states.StateValueError as e:
            self.diags.error("E0302", str(e), sa.value.span)
            return _UNSET
        for p in used_params:
            self.diags.warning("W0302", f"state '{sdef.name}' uses parameter '{p}': its initial "
                               "value is used (state expressions are not re-evaluated)",
                               sa.value.span)
        return value

    # --- state objects -----------------------------------------------------------------------
    def state_object(self, var: ast.Variable) -> None:
        tname, _ = self.resolve_type(var.type)
        out: list[State] = []
        block = var.init
        if isinstance(block, ast.StateBlock):
            for sa in block.states:
                sdef = states.object_state(tname, sa.name)
                if sdef is None:
                    self.unknown_state(sa, f"{tname} field", states.OBJECT_STATES[tname.lower()])
                    continue
                v = self.state_value(sdef, sa)
                if v is not _UNSET:
                    out.append(State(sdef.name, v, sa.index, self.loc(sa.span)))
        self.object_states[var.name] = out

    # --- standards global ------------------------------------------------------------------
    def standards_global(self, var: ast.Variable) -> None:
        sg = StandardsGlobal()
        v = self.lookup_value(var.name)
        if _finite(v):
            sg.version = float(v)
        allowed = {"scriptclass": ("object", "scene", "sceneorobject"),
                   "scriptorder": ("standard", "preprocess", "postprocess")}
        for a in var.annotations:
            key = a.name.lower()
            if key == "script":
                continue
            ann = self.annotation(a)
            if key in ("scriptclass", "scriptorder", "scriptoutput") and isinstance(ann.value, str):
                val = ann.value.strip().lower()
                if key in allowed and val not in allowed[key]:
                    self.diags.warning("W0303", f"{a.name} = \"{ann.value}\": expected one of "
                                       f"{', '.join(allowed[key])}", a.value.span)
                setattr(sg, {"scriptclass": "script_class", "scriptorder": "script_order",
                             "scriptoutput": "script_output"}[key], val)
        self.effect.standards_global = sg
        self._sg_script = self.find_script(var.annotations)

    # --- techniques ------------------------------------------------------------------------
    def technique_items(self) -> list[tuple[ast.Technique, str | None]]:
        return technique_items(self.module)

    def techniques(self) -> None:
        seen: dict[str, ast.Technique] = {}
        for i, (t, group) in enumerate(self.technique_items()):
            name = t.name or f"technique{i}"
            if name in seen:
                self.diags.error("E0303", f"technique '{name}' is defined twice", t.span,
                                 notes=(("first defined here", self.origin(seen[name].span)),))
            seen.setdefault(name, t)
            self.effect.techniques.append(self.technique(t, name, group))

    def technique(self, t: ast.Technique, name: str, group: str | None) -> Technique:
        anns = [a for a in t.annotations if a.name.lower() != "script"]
        tech = Technique(name=name, kind=t.kind, group=group,
                         annotations=self.annotations(tuple(anns)), location=self.loc(t.span))
        seen: dict[str, ast.Pass] = {}
        for i, p in enumerate(t.passes):
            pname = p.name or f"p{i}"
            if pname in seen:
                self.diags.error("E0304", f"pass '{pname}' is defined twice in technique "
                                 f"'{name}'", p.span,
                                 notes=(("first defined here", self.origin(seen[pname].span)),))
            seen.setdefault(pname, p)
            tech.passes.append(self.pass_(p, pname, name, i))
        return tech

    def pass_(self, p: ast.Pass, name: str, tech: str, index: int) -> Pass:
        anns = [a for a in p.annotations if a.name.lower() != "script"]
        out = Pass(name=name, annotations=self.annotations(tuple(anns)), location=self.loc(p.span))
        info = self.binder.begin(p, tech, name, index, out)
        for sa in p.states:
            key = sa.name.lower()
            if key in states.SHADER_STATES:
                self.binder.shader_state(sa, states.SHADER_STATES[key], out, info)
            elif key in states.OBJECT_SETTERS:
                self.object_setter(sa, states.OBJECT_SETTERS[key], out)
            else:
                self.render_state(sa, out)
        # What the generated fixed-function pipeline does not do, located at its state
        ff = info.ff_plan = fixed_function.plan(out)
        if ff.vertex or ff.pixel:
            info.fixed_function = {st.parameter for st in out.states if st.parameter} | {
                str(st.value) for st in out.states if st.name in ("Texture", "Sampler")}
        for st, msg in ff.issues:
            self.diags.warning("W0301", msg, self.state_spans.get(id(st), p.span)
                               if st is not None else p.span)
        return out

    def render_state(self, sa: ast.StateAssign, out: Pass) -> None:
        sdef = states.pass_state(sa.name)
        if sdef is None:
            table = {**states.RENDER_STATES, **states.SAMPLER_STATES}
            self.unknown_state(sa, "render state", table)
            return
        ref = self.parameter_ref(sa) if sdef.fixed_function and \
            sdef.kind in states.PARAMETER_KINDS else None
        if ref is not None:
            # The generated fixed-function shader reads the parameter (fxc.effect.model.State)
            st = State(sdef.name, self.parameter_initial(sdef, ref), sa.index,
                       self.loc(sa.span), parameter=ref)
            out.states.append(st)
            self.state_spans[id(st)] = sa.span
            return
        if sdef.kind == "texture":
            value: Any = self.texture_ref(sa)
        elif sdef.kind == "sampler":
            value = self.sampler_ref(sa)
        else:
            value = self.state_value(sdef, sa)
        if value is _UNSET or value is None:
            return
        st = State(sdef.name, value, sa.index, self.loc(sa.span))
        out.states.append(st)
        self.state_spans[id(st)] = sa.span

    def parameter_ref(self, sa: ast.StateAssign) -> str | None:
        """The parameter a fixed-function state's value names (``<World>``, ``(World)``,
        ``World``), or None for any other value (folded as a constant)."""
        e = sa.value
        if not isinstance(e, ast.Ident):
            return None
        var = self.globals.get(e.name)
        if var is None or self.kind_of(var) != "value" or \
                {"static", "const"} & {s.lower() for s in var.storage}:
            return None
        return e.name

    def parameter_initial(self, sdef: states.StateDef, name: str) -> Any:
        v = self.lookup_value(name)
        if v is None:
            return None
        try:
            return states.convert(sdef, v)
        except states.StateValueError:
            return None

    def object_setter(self, sa: ast.StateAssign, otype: str, out: Pass) -> None:
        e = sa.value
        if is_null(e):
            objs: list[State] = []
        elif isinstance(e, ast.Ident) and e.name in self.object_states and \
                self.resolve_type(self.globals[e.name].type)[0].lower() == otype:
            objs = self.object_states[e.name]
        else:
            self.diags.error("E0310", f"{sa.name} needs a {_OBJECT_NAMES[otype]} variable",
                             e.span)
            return
        out.states.extend(State(s.name, s.value, s.index, self.loc(sa.span)) for s in objs)
        extra_names = {"blendstate": (("BlendFactor", "float4"), ("SampleMask", "int")),
                       "depthstencilstate": (("StencilRef", "int"),),
                       "rasterizerstate": ()}[otype]
        for x, (nm, kind) in zip(sa.extra, extra_names):
            try:
                raw = consteval.evaluate(x, self.lookup_value)
                v = states.convert(states.StateDef(nm, kind), raw)
            except (NotConstant, states.StateValueError) as err:
                self.diags.error("E0302", f"{sa.name}: {nm} is not a constant "
                                 f"{'float4' if kind == 'float4' else 'integer'} ({err})", x.span)
                continue
            out.states.append(State(nm, v, None, self.loc(x.span)))

    # --- SAS scripts -------------------------------------------------------------------------
    def find_script(self, anns: tuple[ast.Annotation, ...]) -> ast.Annotation | None:
        for a in anns:
            if a.name.lower() == "script":
                return a
        return None

    def script(self, a: ast.Annotation, context: str, **names: Any) -> list[ScriptCommand] | None:
        """Parse a Script annotation and check the names it uses (``names``: the keyword
        arguments of ``sas.check_references``), each command located with its macro chain."""
        if not isinstance(a.value, ast.StringLit):
            self.diags.error("E0651", "Script must be a string", a.value.span)
            return None
        origins: list[Origin | None] = []
        cmds = sas.parse_script(a.value.value, self.diags, self.string_origins(a.value),
                                context, origins)
        sas.check_references(cmds, self.diags, origins=origins, **names)
        return cmds

    def string_origins(self, lit: ast.StringLit) -> sas.OriginAt:
        """Map character i of the literal's value to its place in the user's file, through the
        pieces of a concatenated literal ("a" "b") and escapes."""
        offsets = _decode_offsets(self.text(lit.span))
        start = lit.span.start
        sm = self.sm
        if sm is None:
            return lambda i: None
        if offsets is None or len(offsets) != len(lit.value):
            return lambda i: sm.origin(start)
        if not offsets:
            return lambda i: sm.origin(start)
        end = offsets[-1] + 1
        return lambda i: sm.origin(start + (offsets[i] if i < len(offsets) else end))

    def scripts(self) -> None:
        textures = {t.name: t for t in self.effect.textures}
        params = [p.name for p in self.effect.parameters]
        for (t_ast, _), tech in zip(self.technique_items(), self.effect.techniques):
            pass_names = [p.name for p in tech.passes]
            a = self.find_script(t_ast.annotations)
            if a is not None:
                tech.script = self.script(a, "technique", pass_names=pass_names,
                                          textures=textures, parameters=params)
            for p_ast, p in zip(t_ast.passes, tech.passes):
                a = self.find_script(p_ast.annotations)
                if a is not None:
                    p.script = self.script(a, "pass", textures=textures, parameters=params)
        sg = self.effect.standards_global
        if sg is not None and self._sg_script is not None:
            cmds = self.script(self._sg_script, "global", textures=textures, parameters=params,
                               techniques=[t.name for t in self.effect.techniques])
            if cmds is not None:
                sg.script = cmds

_OBJECT_NAMES = {"blendstate": "BlendState", "depthstencilstate": "DepthStencilState",
                 "rasterizerstate": "RasterizerState"}


def technique_items(module: ast.Module) -> list[tuple[ast.Technique, str | None]]:
    """The file's techniques with their fxgroup's name (or None): the effect's, in order."""
    items: list[tuple[ast.Technique, str | None]] = []
    for item in module.items:
        if isinstance(item, ast.Technique):
            items.append((item, None))
        elif isinstance(item, ast.FxGroup):
            items.extend((t, item.name) for t in item.techniques)
    return items


def _ann_span(var: ast.Variable, *names: str) -> Span:
    """The value of the first annotation of ``var`` called one of ``names`` (where a warning
    about it points), else the declaration."""
    low = [n.lower() for n in names]
    for n in low:
        for a in var.annotations:
            if a.name.lower() == n:
                return a.value.span
    return var.span


def _finite(v: Any) -> bool:
    """A number an annotation may give a size or ratio with (int() and float() of it cannot
    raise): not a bool, a string or a list, and not inf/nan."""
    if not isinstance(v, (int, float)) or isinstance(v, bool):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:              # an int beyond float range
        return False


def _plain(v: Any) -> Any:
    """Annotation values: a bare identifier reads as its name."""
    if isinstance(v, states.Sym):
        return v.name
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _decode_offsets(raw: str) -> list[int] | None:
    """For the source text of (possibly several adjacent) string literals, the offset of the
    character each value character came from; None if the text is not plain literals. (A run
    without escapes is one ``range``: scripts are long, and escapes are rare in them.)"""
    out: list[int] = []
    i, n = 0, len(raw)
    while i < n:
        c = raw[i]
        if c.isspace():
            i += 1
            continue
        if c != '"':
            return None
        i += 1
        while True:
            q = raw.find('"', i)
            b = raw.find("\\", i, n if q < 0 else q)
            if b < 0:
                if q < 0:
                    return None                  # no closing quote
                out.extend(range(i, q))
                i = q + 1
                break
            out.extend(range(i, b))
            if b + 1 >= n:
                return None                      # a backslash ends the text
            out.append(b)
            i = b + 2
            if raw[b + 1] == "x":
                while i < n and raw[i] in "0123456789abcdefABCDEF":
                    i += 1
    return out
