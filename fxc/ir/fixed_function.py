"""Fixed-function passes: a ``FixedFunction`` configuration -> the equivalent HLSL shaders.

Input:  ``fxc.effect.fixed_function.FixedFunction`` (the pass's fixed-function states with
        D3D9's defaults), the Effect (parameter types, textures, samplers), what the other
        stage reads or writes when it is an HLSL shader.
Output: ``generate(...)`` -> ``Generated``: one HLSL source with the parameters it reads
        declared under their own names (the runtime binds them as any uniform), the stage
        samplers, and the entries ``fxc_ff_VS`` / ``fxc_ff_PS``; ``lower_fixed_function``
        parses, checks and lowers it with the normal path into ``StageIR``s.
Invariants: each D3D9 formula below is written once, here; the generated HLSL takes the normal
        parse, check and lower path, so the writers and the interpreter see ordinary
        ``StageIR``s.

The formulas are the Direct3D 9 fixed-function pipeline's ("Mathematics of Lighting",
"Texture Blending", "Fog Formulas", d3d9types.h), each written once here:
- Transform: ``pos * World * View * Projection`` (row vectors); lighting happens in camera
  space; normals by the inverse transpose of WorldView (the cofactor matrix over the
  determinant), normalised only with NormalizeNormals.
- Light i (enabled ones only): directional L = -Direction; point and spot L = the unit vector
  to the light, attenuation 1 / (a0 + a1 d + a2 d^2) within Range (0 beyond); spot factor 1
  inside Theta/2, 0 outside Phi/2, ((rho - cos(Phi/2)) / (cos(Theta/2) - cos(Phi/2)))^Falloff
  between. Diffuse out = saturate(Emissive + Ca (Ambient + sum att spot La) + sum Cd Ld (N.L)
  att spot), alpha = Cd.a; specular out (SpecularEnable) = saturate(Cs sum Ls (N.H)^Power att
  spot) with H = normalize(L + V), V the unit vector to the eye (LocalViewer) or (0, 0, -1);
  a light adds diffuse and specular only where N.L > 0 (and specular where N.H > 0).
  Without lighting the vertex COLOR0 passes (specular 0).
- Texture stages 0..n up to the first DISABLE: each computes colour and alpha from its
  arguments (COMPLEMENT: 1 - x; ALPHAREPLICATE: x.aaaa), saturated; DOTPRODUCT3 writes all four
  channels; ResultArg TEMP writes the temporary register. A TEXTURE argument of a stage with no
  texture reads opaque white, so D3D9's default stage 0 (MODULATE of TEXTURE and CURRENT)
  draws untextured geometry in its diffuse colour (alpha 1). Texture coordinates: set TexCoordIndex[n] (or the
  camera-space normal, position or reflection vector), through TextureTransform[n] when
  TextureTransformFlags is COUNTn (2D coordinates padded to (u, v, 1, 0)), divided by the last
  counted component when PROJECTED.
- Then SpecularEnable adds the specular colour, and fog blends towards FogColor by
  f = (end - d) / (end - start), exp(-d density) or exp(-(d density)^2), saturated: vertex fog
  from the camera-space z (or distance, RangeFogEnable) per vertex; table fog per pixel from
  the camera-space depth w when the projection is W-friendly (_34 != 0), else from z/w.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from fxc.codecache import regex
from fxc.effect.fixed_function import FixedFunction, Stage, Value
from fxc.effect.model import Effect

VS_ENTRY = "fxc_ff_VS"
PS_ENTRY = "fxc_ff_PS"
_NUMERIC = regex(r"^(float|half|double|int|uint|bool|min16float)([1-4])?(?:x([1-4]))?$")


@dataclass(slots=True)
class Generated:
    source: str
    vertex: bool
    pixel: bool
    sampler_states: dict[str, dict[str, Any]] = field(default_factory=dict)  # by sampler name
    problems: list[str] = field(default_factory=list)


def _num(x: float) -> str:
    r = repr(float(x))
    return r if "e" in r or "." in r or "n" in r else r + ".0"


class _Writer:
    def __init__(self, ff: FixedFunction, effect: Effect) -> None:
        self.ff = ff
        self.effect = effect
        self.decls: list[str] = []
        self.declared: set[str] = set()
        self.problems: list[str] = []
        self.sampler_states: dict[str, dict[str, Any]] = {}

    # --- values ------------------------------------------------------------------------------
    def shape(self, name: str) -> tuple[int, int] | None:
        """(rows, cols) of a numeric parameter, declaring it; None for other types."""
        try:
            p = self.effect.parameter(name)
        except KeyError:
            self.problems.append(f"'{name}' is not a parameter")
            return None
        t = p.type.lower()
        t = {"matrix": "float4x4", "vector": "float4"}.get(t, t)
        m = _NUMERIC.match(t)
        if m is None or p.array_size:
            self.problems.append(f"parameter '{name}' ({p.type}) is not a number, vector or "
                                 "matrix")
            return None
        if name not in self.declared:
            self.declared.add(name)
            self.decls.append(f"{p.type} {name};")
        if m.group(3):
            return int(m.group(2)), int(m.group(3))
        return 1, int(m.group(2) or 1)

    def vec(self, v: Value, n: int, pad: float = 1.0) -> str:
        """A float{n} expression of a state value (numbers padded with 0, the last with
        ``pad``; a parameter's vector truncated or padded the same way)."""
        if v.parameter is not None:
            sh = self.shape(v.parameter)
            if sh is not None and sh[0] == 1:
                k = sh[1]
                if k == 1:
                    return f"((float{n}){v.parameter})" if n > 1 else f"((float){v.parameter})"
                if k >= n:
                    return f"((float{n}){v.parameter})" if k > n else f"((float{n}){v.parameter})"
                extra = [_num(0.0)] * (n - k - 1) + [_num(pad)]
                return f"float{n}({v.parameter}, {', '.join(extra)})"
            v = Value()
        nums = list(v.numbers[:n])
        if len(nums) < n:
            nums += [0.0] * (n - len(nums) - 1) + [pad] if nums else [0.0] * n
        if n == 1:
            return _num(nums[0])
        return f"float{n}({', '.join(_num(x) for x in nums)})"

    def scalar(self, v: Value) -> str:
        if v.parameter is not None:
            sh = self.shape(v.parameter)
            if sh is not None and sh[0] == 1:
                return f"((float){v.parameter})" if sh[1] == 1 else f"{v.parameter}.x"
            return "0.0"
        return _num(v.numbers[0] if v.numbers else 0.0)

    def matrix(self, v: Value | None) -> str:
        ident = "float4x4(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1)"
        if v is None:
            return ident
        if v.parameter is not None:
            sh = self.shape(v.parameter)
            if sh == (4, 4):
                return v.parameter
            self.problems.append(f"'{v.parameter}' is not a float4x4: identity used")
            return ident
        if len(v.numbers) == 16:
            return f"float4x4({', '.join(_num(x) for x in v.numbers)})"
        return ident

    # --- samplers ----------------------------------------------------------------------------
    def stage_sampler(self, st: Stage) -> tuple[str, str] | None:
        """(sampler name, 'tex2D' | 'texCUBE' | 'tex3D') of a stage's texture, declared."""
        kind, tex = "2D", st.texture
        name = None
        if st.sampler is not None:
            try:
                smp = self.effect.sampler(st.sampler)
            except KeyError:
                return None
            name, tex = smp.name, smp.texture or tex
            low = smp.type.lower()
            kind = "CUBE" if low == "samplercube" else "3D" if low == "sampler3d" else kind
        if tex is None and name is None:
            return None
        if tex is not None:
            try:
                kind = self.effect.texture(tex).resource_type if name is None or kind == "2D" \
                    else kind
            except KeyError:
                pass
        kind = kind if kind in ("CUBE", "3D") else "2D"
        stype = {"2D": "sampler2D", "CUBE": "samplerCUBE", "3D": "sampler3D"}[kind]
        if name is None:
            name = f"fxc_ff_sampler{st.index}"
            self.sampler_states[name] = dict(st.sampler_states)
        if name not in self.declared:
            self.declared.add(name)
            if tex is not None:
                if tex not in self.declared:
                    self.declared.add(tex)
                    self.decls.append(f"texture {tex};")
                self.decls.append(f"{stype} {name} = sampler_state {{ Texture = <{tex}>; }};")
            else:
                self.decls.append(f"{stype} {name};")
        return name, {"2D": "tex2D", "CUBE": "texCUBE", "3D": "tex3D"}[kind]

    # --- vertex stage ------------------------------------------------------------------------
    def vertex(self, outputs: list[str]) -> str:
        """``fxc_ff_VS`` writing POSITION and ``outputs`` (COLOR0, COLOR1, TEXCOORDn, FOG)."""
        ff = self.ff
        ins = ["float4 pos : POSITION"]
        body = [f"    float4x4 W = {self.matrix(ff.world)};",
                f"    float4x4 V = {self.matrix(ff.view)};",
                f"    float4x4 P = {self.matrix(ff.projection)};",
                "    float4 pv = mul(mul(float4(i.pos.xyz, 1.0), W), V);",
                "    float4 clip = mul(pv, P);",
                "    o.pos = clip;",
                "    float3 E = " + ("-normalize(pv.xyz);" if ff.local_viewer
                                    else "float3(0.0, 0.0, -1.0);")]
        stage_of = {f"TEXCOORD{s.index}": s for s in ff.stages}
        texgen = any(stage_of.get(o) is not None and stage_of[o].texgen != "PASSTHRU"
                     for o in outputs)
        need_normal = ff.lighting or texgen
        if need_normal:
            ins.append("float3 nrm : NORMAL")
            body += ["    float3x3 A = (float3x3)mul(W, V);",
                     # inverse transpose of the row-vector matrix A: cofactors / determinant
                     "    float3x3 C = float3x3(cross(A[1], A[2]), cross(A[2], A[0]), "
                     "cross(A[0], A[1]));",
                     "    float3 N = mul(i.nrm, C) / dot(A[0], cross(A[1], A[2]));"]
            if ff.normalize_normals:
                body.append("    N = normalize(N);")
        uses_color = {"COLOR0": False, "COLOR1": False}
        if ff.lighting:
            body += self.lighting(uses_color)
        else:
            uses_color["COLOR0"] = True
            body += ["    float4 diffuse = i.c0;", "    float4 specular = float4(0, 0, 0, 0);"]
        if uses_color["COLOR0"]:
            ins.append("float4 c0 : COLOR0")
        if uses_color["COLOR1"]:
            ins.append("float4 c1 : COLOR1")
        outs = ["float4 pos : POSITION"]
        sets: set[int] = set()
        for o in outputs:
            if o == "COLOR0":
                outs.append("float4 c0 : COLOR0")
                body.append("    o.c0 = diffuse;")
            elif o == "COLOR1":
                outs.append("float4 c1 : COLOR1")
                body.append("    o.c1 = specular;")
            elif o == "FOG":
                outs.append("float fog : FOG")
                body.append(f"    o.fog = {self.fog_depth()};")
            elif o.startswith("TEXCOORD"):
                n = int(o[len("TEXCOORD"):] or 0)
                st = stage_of.get(o) or Stage(n, texcoord=n)
                outs.append(f"float4 t{n} : TEXCOORD{n}")
                body.append(f"    o.t{n} = {self.texcoord(st, sets)};")
        for k in sorted(sets):
            ins.append(f"float2 t{k} : TEXCOORD{k}")
        return ("struct fxc_ff_VSIn { " + "; ".join(ins) + "; };\n"
                "struct fxc_ff_VSOut { " + "; ".join(outs) + "; };\n"
                f"fxc_ff_VSOut {VS_ENTRY}(fxc_ff_VSIn i)\n{{\n    fxc_ff_VSOut o;\n"
                + "\n".join(body) + "\n    return o;\n}\n")

    def texcoord(self, st: Stage, sets: set[int]) -> str:
        gen = {"CAMERASPACENORMAL": "float4(N, 1.0)",
               "CAMERASPACEPOSITION": "float4(pv.xyz, 1.0)",
               "CAMERASPACEREFLECTIONVECTOR":
                   "float4(2.0 * dot(E, normalize(N)) * normalize(N) - E, 1.0)"}.get(st.texgen)
        if gen is None:
            sets.add(st.texcoord)
            gen = f"float4(i.t{st.texcoord}, 1.0, 0.0)"   # D3D pads (u, v) to (u, v, 1, 0)
        if st.transform_count:
            gen = f"mul({gen}, {self.matrix(st.transform)})"
        elif gen.startswith("float4(i.t"):
            gen = f"float4(i.t{st.texcoord}, 0.0, 1.0)"    # no transform: as the vertex has it
        return gen

    def fog_depth(self) -> str:
        kind, mode = self.ff.fog_mode
        if kind == "vertex":
            d = "length(pv.xyz)" if self.ff.fog_range else "pv.z"
            return f"saturate({self.fog_factor(mode, d)})"
        # table fog: w-based for a W-friendly projection (_34 != 0), else z-based
        return "(P[2][3] != 0.0 ? clip.w : clip.z / clip.w)"

    def fog_factor(self, mode: str, d: str) -> str:
        ff = self.ff
        if mode == "LINEAR":
            start, end = self.scalar(ff.fog_start), self.scalar(ff.fog_end)
            return f"(({end}) - ({d})) / (({end}) - ({start}))"
        dens = self.scalar(ff.fog_density)
        if mode == "EXP":
            return f"exp(-({d}) * ({dens}))"
        return f"exp(-(({d}) * ({dens})) * (({d}) * ({dens})))"

    def source_of(self, which: str, uses: dict[str, bool]) -> str:
        """A material colour per its D3DMCS source (fxc.effect.fixed_function: MATERIAL unless
        the pass picks a vertex colour)."""
        ff = self.ff
        src = ff.sources.get(which, "MATERIAL") if ff.color_vertex else "MATERIAL"
        if src == "COLOR1":
            uses["COLOR0"] = True
            return "i.c0"
        if src == "COLOR2":
            uses["COLOR1"] = True
            return "i.c1"
        return self.vec(ff.material[which], 4)

    def lighting(self, uses: dict[str, bool]) -> list[str]:
        ff = self.ff
        b = [f"    float4 Cd = {self.source_of('Diffuse', uses)};",
             f"    float4 Ca = {self.source_of('Ambient', uses)};",
             f"    float4 Cs = {self.source_of('Specular', uses)};",
             f"    float4 Ce = {self.source_of('Emissive', uses)};",
             f"    float power = {self.scalar(ff.power)};",
             "    float3 amb = float3(0, 0, 0);",
             "    float3 dif = float3(0, 0, 0);",
             "    float3 spe = float3(0, 0, 0);"]
        for light in ff.lights:
            k = light.index
            b.append("    {")
            if light.type == "DIRECTIONAL":
                b += [f"        float3 L = -normalize(mul({self.vec(light.direction, 3)}, "
                      "(float3x3)V));",
                      "        float att = 1.0;", "        float spot = 1.0;"]
            else:
                a0, a1, a2 = (self.scalar(a) for a in light.attenuation)
                b += [f"        float3 lp = mul(float4({self.vec(light.position, 3)}, 1.0), V).xyz;",
                      "        float3 toL = lp - pv.xyz;",
                      "        float dist = length(toL);",
                      "        float3 L = toL / dist;",
                      f"        float att = dist <= {self.scalar(light.range)} ? 1.0 / "
                      f"({a0} + {a1} * dist + {a2} * dist * dist) : 0.0;"]
                if light.type == "SPOT":
                    th, ph = self.scalar(light.theta), self.scalar(light.phi)
                    b += [f"        float rho = dot(normalize(mul({self.vec(light.direction, 3)}"
                          ", (float3x3)V)), -L);",
                          f"        float ct = cos({th} * 0.5);",
                          f"        float cp = cos({ph} * 0.5);",
                          "        float spot = rho > ct ? 1.0 : (rho <= cp ? 0.0 : "
                          f"pow(saturate((rho - cp) / (ct - cp)), {self.scalar(light.falloff)}));"]
                else:
                    b.append("        float spot = 1.0;")
            b += [f"        amb += att * spot * {self.vec(light.ambient, 4)}.rgb;",
                  "        float NL = dot(N, L);",
                  "        if (NL > 0.0)",
                  "        {",
                  f"            dif += Cd.rgb * {self.vec(light.diffuse, 4)}.rgb * NL * att * spot;"]
            if ff.specular:
                b += ["            float NH = dot(N, normalize(L + E));",
                      "            if (NH > 0.0)",
                      f"                spe += {self.vec(light.specular, 4)}.rgb * "
                      "pow(NH, power) * att * spot;"]
            b += ["        }", "    }"]
        b += [f"    float4 diffuse = saturate(float4(Ce.rgb + Ca.rgb * ({self.vec(ff.ambient, 4)}"
              ".rgb + amb) + dif, Cd.a));",
              "    float4 specular = " + ("saturate(float4(Cs.rgb * spe, Cs.a));" if ff.specular
                                          else "float4(0, 0, 0, 0);")]
        return b

    # --- pixel stage -------------------------------------------------------------------------
    def pixel(self, vs_writes: set[str] | None) -> tuple[str, list[str]]:
        """``fxc_ff_PS`` and the semantics it reads."""
        ff = self.ff
        reads = ["COLOR0"]
        ins = ["float4 diffuse : COLOR0"]
        body: list[str] = []
        if vs_writes is not None and "COLOR0" not in vs_writes:
            body.append("    diffuse = float4(1, 1, 1, 1);    // D3DTA_DIFFUSE's default")
        if ff.specular or any(st.uses("SPECULAR") for st in ff.stages):
            reads.append("COLOR1")
            ins.append("float4 specular : COLOR1")
            if vs_writes is not None and "COLOR1" not in vs_writes:
                body.append("    specular = float4(0, 0, 0, 0);")
        body += ["    float4 cur = diffuse;", "    float4 temp = float4(0, 0, 0, 0);",
                 f"    float4 tfactor = {self.vec(ff.texture_factor, 4)};"]
        for st in ff.stages:
            n = st.index
            smp = self.stage_sampler(st)
            tex = "float4(1, 1, 1, 1)"      # a stage without a texture looks up opaque white
            if smp is not None and (st.uses("TEXTURE") or "TEXTUREALPHA" in st.color_op
                                    or "TEXTUREALPHA" in st.alpha_op):
                reads.append(f"TEXCOORD{n}")
                ins.append(f"float4 t{n} : TEXCOORD{n}")
                coord = f"t{n}"
                if st.projected and st.transform_count:
                    w = "xyzw"[max(0, st.transform_count - 1)]
                    coord = f"(t{n} / t{n}.{w})"
                uv = f"{coord}.xy" if smp[1] == "tex2D" else f"{coord}.xyz"
                body.append(f"    float4 tex{n} = {smp[1]}({smp[0]}, {uv});")
                tex = f"tex{n}"
            body.append(f"    float4 const{n} = {self.vec(st.constant, 4)};")
            body += self.stage(st, tex)
        if ff.specular:
            body.append("    cur.rgb = saturate(cur.rgb + specular.rgb);")
        kind, mode = ff.fog_mode
        if kind:
            reads.append("FOG")
            ins.append("float fog : FOG")
            f = "saturate(fog)" if kind == "vertex" else f"saturate({self.fog_factor(mode, 'fog')})"
            body += [f"    float f = {f};",
                     f"    cur.rgb = lerp({self.vec(ff.fog_color, 4)}.rgb, cur.rgb, f);"]
        code = (f"float4 {PS_ENTRY}({', '.join(ins)}) : COLOR\n{{\n" + "\n".join(body)
                + "\n    return cur;\n}\n")
        return code, reads

    def stage(self, st: Stage, tex: str) -> list[str]:
        n = st.index

        def arg(a: str) -> str:
            parts = a.split("|")
            base = {"DIFFUSE": "diffuse", "CURRENT": "cur", "TEXTURE": tex,
                    "TFACTOR": "tfactor", "SPECULAR": "specular", "TEMP": "temp",
                    "CONSTANT": f"const{n}"}[parts[0]]
            if "ALPHAREPLICATE" in parts:
                base = f"{base}.aaaa"
            if "COMPLEMENT" in parts:
                base = f"(1.0 - {base})"
            return base

        ca = [arg(a) for a in st.color_args]
        aa = [arg(a) for a in st.alpha_args]
        out = [f"    // texture stage {n}: {st.color_op} / {st.alpha_op}"]
        rgb = _op(st.color_op, [f"{x}.rgb" for x in ca], ca, tex)
        if st.color_op == "DOTPRODUCT3":
            out.append(f"    float4 r{n} = saturate({rgb}).xxxx;")
        else:
            alpha = "cur.a" if st.alpha_op == "DISABLE" else _op(
                st.alpha_op, [f"{x}.a" for x in aa], aa, tex, alpha=True)
            out.append(f"    float4 r{n} = saturate(float4({rgb}, {alpha}));")
        out.append(f"    {'temp' if st.result == 'TEMP' else 'cur'} = r{n};")
        return out


def _op(op: str, a: list[str], whole: list[str], tex: str, alpha: bool = False) -> str:
    """The D3DTEXTUREOP formula on arguments (arg0, arg1, arg2) of one channel group."""
    a0, a1, a2 = a
    blend = {"BLENDDIFFUSEALPHA": "diffuse.a", "BLENDTEXTUREALPHA": f"{tex}.a",
             "BLENDFACTORALPHA": "tfactor.a", "BLENDCURRENTALPHA": "cur.a"}
    if op in blend:
        return f"({a1} * {blend[op]} + {a2} * (1.0 - {blend[op]}))"
    w1 = f"{whole[1]}.a"
    table = {
        "SELECTARG1": a1, "SELECTARG2": a2,
        "MODULATE": f"({a1} * {a2})", "MODULATE2X": f"(2.0 * {a1} * {a2})",
        "MODULATE4X": f"(4.0 * {a1} * {a2})", "ADD": f"({a1} + {a2})",
        "ADDSIGNED": f"({a1} + {a2} - 0.5)", "ADDSIGNED2X": f"(2.0 * ({a1} + {a2} - 0.5))",
        "SUBTRACT": f"({a1} - {a2})", "ADDSMOOTH": f"({a1} + {a2} - {a1} * {a2})",
        "BLENDTEXTUREALPHAPM": f"({a1} + {a2} * (1.0 - {tex}.a))",
        "MODULATEALPHA_ADDCOLOR": f"({a1} + {w1} * {a2})",
        "MODULATECOLOR_ADDALPHA": f"({a1} * {a2} + {w1})",
        "MODULATEINVALPHA_ADDCOLOR": f"((1.0 - {w1}) * {a2} + {a1})",
        "MODULATEINVCOLOR_ADDALPHA": f"((1.0 - {a1}) * {a2} + {w1})",
        "DOTPRODUCT3": f"dot(2.0 * ({whole[1]}.rgb - 0.5), 2.0 * ({whole[2]}.rgb - 0.5))",
        "MULTIPLYADD": f"({a0} + {a1} * {a2})",
        "LERP": f"({a0} * {a1} + (1.0 - {a0}) * {a2})",
    }
    return table.get(op, a1)


def generate(ff: FixedFunction, effect: Effect, ps_reads: list[str] | None,
             vs_writes: set[str] | None) -> Generated:
    """HLSL for the stages ``ff`` generates. ``ps_reads``: the semantics an HLSL pixel shader
    of the pass reads (when only the vertex stage is generated); ``vs_writes``: what an HLSL
    vertex shader writes (when only the pixel stage is)."""
    w = _Writer(ff, effect)
    parts: list[str] = []
    reads = ["FOG" if s.startswith("FOG") else s for s in (ps_reads or [])
             if s.startswith(("FOG", "COLOR", "TEXCOORD"))]
    if ff.pixel:
        ps, reads = w.pixel(vs_writes if not ff.vertex else None)
        parts.append(ps)
    if ff.vertex:
        # the vertex stage writes exactly what the pixel stage reads
        parts.insert(0, w.vertex(reads))
    src = "\n".join(w.decls) + "\n" + "\n".join(parts)
    return Generated(src, ff.vertex, ff.pixel, w.sampler_states, w.problems)


def compile_source(gen: Generated, where: str) -> tuple[Any, Any, list[str]]:
    """Parse and check the generated HLSL: (module, checked module, error messages). The
    source is named ``<fixed-function where>`` in diagnostics; an error is a bug of this
    generator, which the caller reports at the pass."""
    from fxc.diagnostics import Diagnostics
    from fxc.front import parse, preprocess
    from fxc.sema import check
    d = Diagnostics()
    path = f"<fixed-function {where}>"
    pp = preprocess.preprocess(gen.source, path, defines={}, include_dirs=[], diags=d)
    d.source_map = pp.source_map
    module = parse.parse(pp, d)
    cm = check.check(module, d) if not d.has_errors else None
    return module, cm, [x.message for x in d.errors]
