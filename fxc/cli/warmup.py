"""What the compile server (fxc/cli/zygote.py) runs to warm itself before it listens, and what
its spares' probe (fxc/cli/spare.py) compiles again.

Input:  a scratch folder (removed by the caller).
Output: ``warm``: the compiler imported and run (glslang's built-in tables built for every GLSL
        it checks or compiles, ``WARM_EFFECT`` compiled to each of ``WARM_TARGETS`` cold,
        cached and uncached, the modules a compile imports only on some paths imported),
        then the per-process memos a compile fills emptied; the effect's path.
Invariants: when ``warm`` returns no thread of its runs (glslang's warm-up) is left, so the
        server can fork; what it compiled left no memo a request would find.
"""
from __future__ import annotations

import os
import threading

# What the server compiles to warm itself, and its spares' probe (fxc/cli/spare.py) again: what
# most effects have (annotated parameters, a struct in and out, a texture sampled with and
# without a level, a loop, a branch, intrinsics, two passes with render states), so that the
# code and the pages a request's compile first runs and writes are mostly the warm-up's.
WARM_EFFECT = """float Script : STANDARDSGLOBAL <
    string ScriptClass = "object"; string Script = "Technique=T;"; > = 0.8;
float4x4 wvp : WorldViewProjection;
float4x4 world : World < string UIWidget = "None"; >;
float3 lightDir < string UIName = "Light"; > = {0.5, -1.0, 0.25};
float4 tint = float4(1, 0.5, 0.25, 1);
float shininess < string UIWidget = "slider"; float UIMin = 1; float UIMax = 64; > = 16;
texture tex;
sampler2D smp = sampler_state {
    Texture = <tex>; MinFilter = Linear; MagFilter = Linear; MipFilter = Linear;
    AddressU = Wrap; AddressV = Clamp;
};
struct VSIn { float4 pos : POSITION; float3 normal : NORMAL; float2 uv : TEXCOORD0; };
struct VSOut { float4 pos : POSITION; float2 uv : TEXCOORD0; float3 n : TEXCOORD1; };
VSOut vs(VSIn i) {
    VSOut o;
    o.pos = mul(i.pos, wvp);
    o.uv = i.uv;
    o.n = normalize(mul(i.normal, (float3x3)world));
    return o;
}
float4 ps(VSOut i) : COLOR {
    float3 n = normalize(i.n);
    float d = saturate(dot(n, -normalize(lightDir)));
    float s = pow(max(d, 0.001), shininess);
    float3 c = 0;
    for (int k = 0; k < 4; k++) {
        float2 off = float2(k, -k) * 0.01;
        c += tex2Dlod(smp, float4(i.uv + off, 0, 0)).rgb;
    }
    c = lerp(c / 4, tint.rgb, 0.5) * d + s;
    if (c.r > 1)
        c = c / c.r;
    return float4(c, tint.a) * tex2D(smp, i.uv);
}
technique T {
    pass P {
        VertexShader = compile vs_3_0 vs(); PixelShader = compile ps_3_0 ps();
        ZEnable = true; CullMode = CCW;
    }
    pass Q {
        AlphaBlendEnable = true; SrcBlend = SrcAlpha; DestBlend = InvSrcAlpha;
        VertexShader = compile vs_3_0 vs(); PixelShader = compile ps_3_0 ps();
    }
}
"""


# The targets the server compiles its warm-up effect to (and the spares' probe again).
WARM_TARGETS = ("spirv", "glsl330")


def _forget_compiles() -> None:
    """Empty the per-process memos a compile fills (tool runs, walk lists, files read), so a
    request finds none of the warm-up's."""
    from fxc.back.tools import process
    from fxc.front import ast, pp_lexer
    process._MEMO.clear()
    process.LAUNCHES.clear()
    ast._FLAT.clear()
    pp_lexer._FILES.clear()


def warm(scratch: str) -> str:
    """Import and run the compiler once (the module docstring); the warm-up effect's path."""
    from fxc import cli, codecache
    from fxc.back.targets import GLSL_SOURCE
    from fxc.back.tools.glslang import warm_up
    for glsl in sorted(set(GLSL_SOURCE.values())):
        warm_up(glsl, background=False)
    fx = os.path.join(scratch, "warm.fx")
    with open(fx, "w", encoding="utf-8") as f:
        f.write(WARM_EFFECT)
    for target in WARM_TARGETS:
        out = os.path.join(scratch, target)
        cache = ["--cache-dir", os.path.join(scratch, "cache")]
        for extra in (cache, cache, ["--no-cache"]):
            cli.main(["compile", fx, "--all", "-T", target, "-o", out, "-q", *extra])
    cli.build_parser("compile")          # argparse, for the lines quick.py leaves to it
    # what a compile imports only on some paths: a batch, its summary table and (on a
    # terminal) progress bar, an effect read with a BOM, the report of a syntax error
    for name in ("fxc.cli.batch", "fxc.build.batch", "rich.console", "rich.progress",
                 "rich.table", "encodings.utf_8_sig", "fxc.front.syntax_errors"):
        try:
            __import__(name)
        except ImportError:
            pass
    _forget_compiles()
    codecache.save()
    for t in threading.enumerate():
        if t is not threading.current_thread():
            t.join()
    return fx
