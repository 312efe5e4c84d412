"""fxc.effect.sas: SAS Script strings -> ScriptCommand lists, errors located inside the literal."""
import pytest

from fxc.effect import sas
from fxc.diagnostics import Diagnostics
from fxc.effect.model import Texture
from fxc.source import Origin


def parse(text, context="technique"):
    d = Diagnostics()
    # Column = offset + 1 on line 1 of 's.fx' (as if the string began at column 1).
    cmds = sas.parse_script(text, d, lambda i: Origin("s.fx", 1, i + 1), context)
    return cmds, d


def codes(d):
    return [x.code for x in d.items]


def triples(cmds):
    return [(c.command, c.value, c.index) for c in cmds]


def test_every_command_canonical_and_case_insensitive():
    text = ("rendercolortarget0=A;RENDERCOLORTARGET3=B;RenderColorTarget=;"
            "renderdepthstenciltarget=D;clearsetcolor=c;ClearSetDepth=z;CLEARSETSTENCIL=s;"
            "clear=color;Clear=Color2;clear=DEPTH;Clear=stencil;scriptexternal=color;"
            "pass=p0;draw=geometry;Draw=SCENE;draw=buffer;loopbycount=n;loopgetindex=i;"
            "loopend=;renderport=left;hint=foo;geometrylist=g;scriptsignature=sig;")
    cmds, d = parse(text)
    assert d.items == []
    assert triples(cmds) == [
        ("RenderColorTarget", "A", 0), ("RenderColorTarget", "B", 3), ("RenderColorTarget", "", 0),
        ("RenderDepthStencilTarget", "D", 0), ("ClearSetColor", "c", 0), ("ClearSetDepth", "z", 0),
        ("ClearSetStencil", "s", 0), ("Clear", "Color", 0), ("Clear", "Color", 2),
        ("Clear", "Depth", 0), ("Clear", "Stencil", 0), ("ScriptExternal", "color", 0),
        ("Pass", "p0", 0), ("Draw", "Geometry", 0), ("Draw", "Scene", 0), ("Draw", "Buffer", 0),
        ("LoopByCount", "n", 0), ("LoopGetIndex", "i", 0), ("LoopEnd", "", 0),
        ("RenderPort", "left", 0), ("Hint", "foo", 0), ("GeometryList", "g", 0),
        ("ScriptSignature", "sig", 0)]


def test_columns_point_at_each_command():
    cmds, _ = parse("Clear=Color;  Pass=p0;\n")
    assert [(c.location.line, c.location.col) for c in cmds] == [(1, 1), (1, 15)]


def test_whitespace_and_missing_final_semicolon():
    cmds, d = parse("  Pass = p0 ;\n Draw=Buffer")
    assert d.items == [] and triples(cmds) == [("Pass", "p0", 0), ("Draw", "Buffer", 0)]


def test_technique_alternatives_stay_one_command():
    cmds, d = parse("Technique=Main?Main10:Main11;", context="global")
    assert d.items == [] and triples(cmds) == [("Technique", "Main?Main10:Main11", 0)]
    assert sas.technique_alternatives(cmds[0].value) == ["Main", "Main10", "Main11"]


def test_nested_loops_balance():
    cmds, d = parse("LoopByCount=a;LoopByCount=b;Pass=p;LoopEnd;LoopEnd=;")
    assert d.items == [] and [c.command for c in cmds][-2:] == ["LoopEnd", "LoopEnd"]


@pytest.mark.parametrize("text, code, col", [
    ("Pass=p0;Frobnicate=1;", "E0640", 9),
    ("Clear=Color;Clear;", "E0641", 13),
    ("=Color;", "E0642", 1),
    ("Pass=p0;LoopEnd=;", "E0643", 9),
    ("LoopByCount=n;Pass=p0;", "E0644", 1),
    ("Clear=Everything;", "E0648", 1),
    ("Draw=Teapot;", "E0648", 1),
])
def test_errors_have_code_and_column(text, code, col):
    _, d = parse(text)
    assert codes(d) == [code]
    assert d.items[0].origin.col == col


def test_commands_only_allowed_in_their_script():
    _, d = parse("Pass=p0;", context="pass")
    assert codes(d) == ["E0649"]
    _, d = parse("Technique=Main;", context="technique")
    assert codes(d) == ["E0649"]


def test_clearcolor_alias_warns():
    cmds, d = parse("ClearColor=ClearColor;")
    assert codes(d) == ["W0640"]
    assert triples(cmds) == [("ClearSetColor", "ClearColor", 0)]


def test_missing_semicolon_between_known_commands_recovers():
    # The seed's BlendPass script: "RenderColorTarget0=" "RenderDepthStencilTarget=" "Draw=Buffer;"
    cmds, d = parse("RenderColorTarget0=RenderDepthStencilTarget=Draw=Buffer;")
    assert codes(d) == ["W0641", "W0641"]
    assert triples(cmds) == [("RenderColorTarget", "", 0), ("RenderDepthStencilTarget", "", 0),
                             ("Draw", "Buffer", 0)]
    assert [c.location.col for c in cmds] == [1, 20, 45]


def test_loop_by_type_accepted_with_warning():
    cmds, d = parse("LoopUntilNull=x;Pass=p;LoopEnd;")
    assert codes(d) == ["W0642"] and cmds[0].command == "LoopUntilNull"


def test_references_checked_against_the_effect():
    cmds, _ = parse("RenderColorTarget0=RT;RenderColorTarget1=Plain;RenderDepthStencilTarget=Nope;"
                    "ClearSetColor=cc;ClearSetDepth=missing;Pass=p0;Pass=p9;LoopByCount=3;LoopEnd;")
    d = Diagnostics()
    texs = {"RT": Texture("RT", "texture", render_target=True), "Plain": Texture("Plain", "texture")}
    sas.check_references(cmds, d, pass_names=["p0"], textures=texs, parameters=["cc"])
    assert [(x.code, x.origin.col) for x in d.items] == [
        ("W0643", 23), ("W0646", 48), ("W0647", 95), ("W0645", 125)]


def test_technique_reference_needs_one_existing_alternative():
    cmds, _ = parse("Technique=Main?Main10;", context="global")
    d = Diagnostics()
    sas.check_references(cmds, d, techniques=["Main10"])
    assert d.items == []
    sas.check_references(cmds, d, techniques=["Other"])
    assert codes(d) == ["E0650"]


def test_nvidia_technique_list_form():
    assert sas.technique_alternatives("Technique?Main:Main10") == ["Main", "Main10"]
    assert sas.technique_alternatives("Main") == ["Main"]


# --- round 2: checks after parsing keep the full Origin (macro expansion chain) -------------

def test_checks_after_parsing_keep_the_macro_expansion_chain():
    """E0643/E0644 (loops) and W0645.. (references) run on parsed commands; they must locate
    each command by its full Origin, whose ``expanded_from`` gives the 'in expansion of macro'
    note, not by ScriptCommand.location (file:line:col only)."""
    inv = Origin("s.fx", 9, 31)                     # where the macro was used

    def at(i):
        return Origin("s.fx", 1, i + 17, expanded_from=inv, macro="SCRIPT")

    d = Diagnostics()
    origins: list = []
    cmds = sas.parse_script("LoopEnd;Pass=Nope;LoopByCount=n;", d, at, "technique", origins)
    assert [c.command for c in cmds] == ["LoopEnd", "Pass", "LoopByCount"]
    assert origins == [at(0), at(8), at(18)]
    assert cmds[1].location is not None and cmds[1].location.col == 25     # unchanged
    sas.check_references(cmds, d, pass_names=["P"], parameters=["n"], origins=origins)
    assert codes(d) == ["E0643", "E0644", "W0645"]
    for x in d.items:
        assert x.origin.expanded_from == inv and x.origin.macro == "SCRIPT", x
    assert [x.origin.col for x in d.items] == [17, 35, 25]


def test_check_references_without_origins_still_uses_locations():
    cmds, d = parse("Pass=Nope;")
    sas.check_references(cmds, d, pass_names=["P"])
    assert codes(d) == ["W0645"] and (d.items[0].origin.line, d.items[0].origin.col) == (1, 1)


def _offsets_one_char_at_a_time(raw: str) -> list[int] | None:
    """The definition of ``build._decode_offsets``, one character at a time: each value
    character's offset (an escape's at its backslash; ``\\x`` takes every hex digit after
    it), literals separated by white space; None for anything else or an unclosed literal."""
    out: list[int] = []
    i, n = 0, len(raw)
    while i < n:
        if raw[i].isspace():
            i += 1
            continue
        if raw[i] != '"':
            return None
        i += 1
        while i < n and raw[i] != '"':
            out.append(i)
            if raw[i] == "\\" and i + 1 < n:
                i += 2
                if raw[i - 1] == "x":
                    while i < n and raw[i] in "0123456789abcdefABCDEF":
                        i += 1
            else:
                i += 1
        if i >= n:
            return None
        i += 1
    return out


@pytest.mark.parametrize("raw", [
    '"Pass=p0;"', '"a" "b"', '""', '"a\\"b"', '"\\x41z"', '"\\x4g" \t"q"', '"tab\\tend"',
    '"unclosed', '"x" y', '"ends\\', '"a\\', '  "pad"  ', '"\\\\"', '"a""b"', "x",
    '"RenderColorTarget0=;Clear=Color;Pass=p0;ScriptExternal=color;"'])
def test_script_character_offsets(raw: str) -> None:
    """Each character of a Script string is located at the character it was written as
    (W0651-W0659 point into the string): the offsets of literals, escapes and their pieces."""
    from fxc.effect.build import _decode_offsets
    assert _decode_offsets(raw) == _offsets_one_char_at_a_time(raw)


def test_script_character_offsets_of_random_literals() -> None:
    import random
    from fxc.effect.build import _decode_offsets
    rng = random.Random(12)
    alphabet = ['"', "\\", "x", "4", "f", "g", " ", "\t", "a", ";", "="]
    for _ in range(3000):
        raw = "".join(rng.choice(alphabet) for _ in range(rng.randrange(12)))
        assert _decode_offsets(raw) == _offsets_one_char_at_a_time(raw), repr(raw)
