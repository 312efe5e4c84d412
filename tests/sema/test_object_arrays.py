"""Arrays of samplers and textures (issue 9). HLSL lets a shader declare ``sampler s[3]`` and
``Texture2D t[2][2]``; D3D's compiler resolves every use to one resource at compile time, so an
element indexed by a constant is a resource of its own (its own register), an element indexed
by a variable is refused at these profiles, and at SM 4 one sampler array is one texture type
(its elements may not be sampled with different dimensions; 1D and 2D count as one).

These tests check the resolution (fxc.sema.objects.element / resource_name) on a checked module,
and what lowering makes of it: one GLSL sampler per element, named after it, the pairs an SM 4
texture element makes with a sampler state, and located errors for what D3D refuses."""
from __future__ import annotations

import re

import pytest

from fxc import api
from fxc.diagnostics import Diagnostics, FxcError
from fxc.front import ast
from fxc.sema import objects as O
from fxc.back.glsl.program import lower_entry
from fxc.program import Program


def _checked(src: str):  # type: ignore[no-untyped-def]
    comp = api.front_end(src, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    from fxc.sema.check import check
    cm = check(comp.module, d)
    assert not d.has_errors, d.items
    return comp, cm


def _lower(src: str, profile: str) -> tuple[Program | None, Diagnostics]:
    comp = api.front_end(src, path="t.fx")
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    try:
        prog = lower_entry(comp, "main", profile, "glsl330", d)
    except FxcError:
        return None, d
    return (None if d.has_errors else prog), d


ELEMENTS = """sampler s[2][3];
Texture2D t[2];
float k;
float4 main() : COLOR
{
    return tex2D(s[1][2], float2(0, 0)) + tex2D(s[0][k], float2(0, 0))
         + t[1 + 0].Load(int3(0, 0, 0));
}
"""


def _indexes(comp) -> list[ast.Index]:  # type: ignore[no-untyped-def]
    """The outermost index expressions of main's body, in source order."""
    out: list[ast.Index] = []
    inner: set[int] = set()
    for n in ast.walk(comp.module):
        if isinstance(n, ast.Index):
            inner.add(id(n.object))
            out.append(n)
    return sorted((n for n in out if id(n) not in inner), key=lambda n: n.span.start)


def test_constant_elements_resolve_and_variable_ones_do_not() -> None:
    comp, cm = _checked(ELEMENTS)
    s12, s0k, t1 = _indexes(comp)
    el = O.element(cm, s12)
    assert el is not None and el[0].name == "s" and el[1] == (1, 2)
    assert O.resource_name(cm, s12, {}) == "s[1][2]"
    # a folded constant expression is a constant index; a uniform is not
    assert O.resource_name(cm, t1, {}) == "t[1]"
    assert O.element(cm, s0k) is None and O.resource_name(cm, s0k, {}) is None
    # a row of a 2-D array is no single resource
    assert O.element(cm, s12.object) is None


def test_each_sampler_element_is_a_sampler_of_its_own_with_its_own_dimension() -> None:
    # SM 2/3: s[0] read as 2D and s[2] as 3D are two samplers; s[1] is never read
    src = """sampler s[3];
float4 main() : COLOR
{
    return tex2D(s[0], float2(0, 0)) + tex3D(s[2], float3(0, 0, 0));
}
"""
    prog, d = _lower(src, "ps_3_0")
    assert prog is not None, d.items
    got = {i.sampler: (i.name, i.kind) for i in prog.samplers}
    assert got == {"s[0]": ("s_0", "2D"), "s[2]": ("s_2", "3D")}
    code = prog.fragment.code
    assert "uniform sampler2D s_0;" in code and "uniform sampler3D s_2;" in code
    assert re.search(r"texture\(s_2, ", code)


def test_sm4_sampler_array_has_one_dimension() -> None:
    src = """sampler s[2];
float4 main() : SV_Target
{
    return tex2D(s[0], float2(0, 0)) + tex3D(s[1], float3(0, 0, 0));
}
"""
    prog, d = _lower(src, "ps_4_0")
    assert prog is None
    errs = [x for x in d.items if x.code == "E0506"]
    assert errs and "'s'" in errs[0].message and errs[0].origin.line == 1
    # 1D and 2D count as one dimension
    ok, d = _lower(src.replace("tex3D(s[1], float3(0, 0, 0))", "tex1D(s[1], 0)"), "ps_4_0")
    assert ok is not None, d.items


def test_sm4_texture_array_elements_pair_with_sampler_state_elements() -> None:
    src = """Texture2D t[2][2];
SamplerState ss[2];
float4 main() : SV_Target
{
    return t[1][0].Sample(ss[1], float2(0, 0)) + t[0][1].Load(int3(0, 0, 0))
         + t[1][0].Sample(ss[0], float2(0, 0));
}
"""
    prog, d = _lower(src, "ps_4_0")
    assert prog is not None, d.items
    got = sorted((i.texture, i.sampler, i.name, i.pair) for i in prog.samplers)
    assert got == [("t[0][1]", "", "t_0_1", True), ("t[1][0]", "ss[0]", "t_1_0_ss_0", True),
                   ("t[1][0]", "ss[1]", "t_1_0_ss_1", True)]
    assert "texelFetch(t_0_1," in prog.fragment.code


def test_variable_index_into_a_sampler_array_is_a_located_error() -> None:
    src = """sampler s[2];
float k;
float4 main() : COLOR
{
    return tex2D(s[k], float2(0, 0));
}
"""
    prog, d = _lower(src, "ps_3_0")
    assert prog is None
    assert d.errors and d.errors[0].origin is not None and d.errors[0].origin.line == 5


@pytest.mark.parametrize("profile", ["ps_3_0", "ps_4_0"])
def test_static_texture_initialised_with_a_global_is_that_global(profile: str) -> None:
    # static Texture2D tex = real; at global scope: tex stands for real (D3D resolves it)
    src = """Texture2D real;
static Texture2D tex = real;
sampler sam;
float4 main() : SV_Target
{
    return tex.Sample(sam, float2(0, 0));
}
"""
    prog, d = _lower(src, profile)
    assert prog is not None, d.items
    assert [(i.texture, i.sampler) for i in prog.samplers if i.pair] == [("real", "sam")]


def test_copies_and_arguments_of_elements_resolve_to_the_element() -> None:
    # sampler here = s[1]; and f(s[0]) resolve to the element's own symbol (one per element)
    src = """sampler s[2];
float4 f(sampler x) { return tex3D(x, float3(0, 0, 0)); }
float4 main() : COLOR
{
    sampler here = s[1];
    return tex2D(here, float2(0, 0)) + f(s[0]);
}
"""
    comp, cm = _checked(src)
    a, b = _indexes(comp)
    s = cm.globals["s"]
    assert O.resolve(cm, a, {}) is O.element_sym(cm, s, (1,))
    assert O.resolve(cm, b, {}) is O.element_sym(cm, s, (0,))
    assert O.element_sym(cm, s, (0,)) is not O.element_sym(cm, s, (1,))
    prog, d = _lower(src, "ps_3_0")
    assert prog is not None, d.items
    # the element read through the copy is 2D, the one read through the parameter 3D
    assert {i.sampler: i.kind for i in prog.samplers} == {"s[0]": "3D", "s[1]": "2D"}
    assert "texture(s_1, " in prog.fragment.code and "f(s_0)" in prog.fragment.code
