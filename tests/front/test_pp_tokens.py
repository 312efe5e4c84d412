"""The parser reads the preprocessor's tokens (``Preprocessed.tokens``) instead of lexing its
text again: the tokens, the tree and the diagnostics must be exactly those of lexing the text,
on inputs where a preprocessor token is not one token of the parser's (``->``, ``1.xx``,
``#``, a stray character, a digit that is not ASCII) as much as on ordinary ones.
"""
from __future__ import annotations

import pathlib

import pytest

import fxc.front.lalr as lalr
import fxc.front.lexer as lexer
from fxc.diagnostics import Diagnostics
from fxc.front.parse import parse
from fxc.front.preprocess import preprocess
from fxc.source import Preprocessed

FX = pathlib.Path(__file__).parents[1] / "fx"

CASES = {
    "swizzled literals": "float4 a = 1.xxxx; float b = 1.0.x; float c = 1.0f.x;\n"
                         "float4 main() : COLOR { return a * b * c; }\n",
    "numbers": "static const float f = 1.0h + 2.0L + 3u + 4ul + 0x1FUL + 08 + 1.e5 + .5e-2f;\n"
               "int c = 0x1e+5; float d = 1e+5f;\n",
    "arrow": "struct S { float x; }; float f(S s) { return s->x; }\n",
    "arrow then shift": "float f(float a) { return a->>1; }\n",
    "stray hash": "float a = 1 # 2;\nint b = 3;\n",
    "line of a hash": "float a = 1;\n  # 4 5\nfloat b = 2;\n",
    "character literal": "float a = 'c';\n",
    "stray character": "float a = 1@2;\n",
    "digit not ascii": "float a = 1\u0663;\nfloat b = .\u0663;\n",
    "templates and annotations": "Texture2D<float4> t; Buffer<vector<float,4>> b;\n"
                                 "float c <string s = \"x\";> = 1; float d <float m=1;>= 0.8;\n"
                                 "int e = 1>>2;\n",
    "asm block": "technique T { pass P { VertexShader = asm { vs_1_1 \"}\" mov oPos, v0 };"
                 " } }\n",
    "pasting and stringizing": "#define CAT(a,b) a##b\n#define S(x) #x\n"
                               "float CAT(x,1) = CAT(1,.5); float e = CAT(.,5);\n"
                               "float g = CAT(-,>)1; string s = S(a \"b\" c);\n",
    "dots and colons": "float t = 1...2; int u = 1 ::2;\n",
    "operators": "float a = 2-1; float b = a--1; float c = a+++b; float d = -->a;"
                 " float e = a<<=1;\n",
    "keywords in any case": "TECHNIQUE T { PASS p { } }\nASM { nop }\n",
    "string continued": "string s = \"abc\\\ndef\";\n",
}


def _tokens(pp: Preprocessed, tokens: tuple[list[int], list[str]] | None,
            monkeypatch: pytest.MonkeyPatch) -> tuple[list, str, list]:
    """The tokens the parser read, the tree and the diagnostics, with or without the
    preprocessor's."""
    seen: list = []
    real = lexer._lex

    def spy(*args, **kw):  # type: ignore[no-untyped-def]
        for t in real(*args, **kw):
            seen.append((t.type, t.value, t.start_pos, t.end_pos))
            yield t

    monkeypatch.setattr(lalr, "_lex", spy)
    diags = Diagnostics()
    module = parse(Preprocessed(pp.text, pp.source_map, pp.pragmas, pp.includes, pp.work,
                                tokens), diags)
    monkeypatch.undo()
    return seen, repr(module.items), [(d.code, d.message, str(d.origin), d.end_col) for d in diags.items]


def _pp(src: str, path: str = "t.fx") -> Preprocessed:
    return preprocess(src, path, defines={}, include_dirs=[], diags=Diagnostics())


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_preprocessors_tokens_parse_as_its_text_does(name, monkeypatch):
    pp = _pp(CASES[name])
    assert pp.tokens is not None
    starts, texts = pp.tokens
    assert [pp.text[s:s + len(t)] for s, t in zip(starts, texts)] == texts
    assert _tokens(pp, pp.tokens, monkeypatch) == _tokens(pp, None, monkeypatch)


def test_every_effect_in_the_tests_parses_the_same_from_its_tokens(monkeypatch):
    files = sorted(FX.rglob("*.fx"))
    assert len(files) > 20
    for f in files:
        pp = preprocess(f.read_text(encoding="utf-8", errors="replace"), str(f), defines={},
                        include_dirs=[], diags=Diagnostics())
        assert _tokens(pp, pp.tokens, monkeypatch) == _tokens(pp, None, monkeypatch), f


def test_a_digit_that_is_not_ascii_makes_the_text_lexed():
    # `1` then U+0663 is one INT in the text (the master regex's \d), two tokens of the
    # preprocessor's
    assert not lexer._tokens_fit("float a = 1\u0663;")
    assert lexer._tokens_fit("string s = \"caf\u00e9\"; float a = 1;")


class _Counting:
    """The master regex, counting its matches in the text."""

    def __init__(self) -> None:
        self.calls = 0

    def match(self, text: str, pos: int = 0):  # type: ignore[no-untyped-def]
        self.calls += 1
        return _REAL_MASTER.match(text, pos)


_REAL_MASTER = lexer._MASTER


def test_ordinary_tokens_are_not_lexed_again(monkeypatch):
    src = (FX / "phong.fx").read_text(encoding="utf-8")
    pp = _pp(src, str(FX / "phong.fx"))
    assert pp.tokens is not None
    texts = pp.tokens[1]
    for spelling in texts:          # every spelling's class known: only the text is counted
        if spelling not in lexer._WHOLE:
            lexer._whole(spelling)
    counting = _Counting()
    monkeypatch.setattr(lexer, "_MASTER", counting)
    parse(pp, Diagnostics())
    assert counting.calls == 0
    counting.calls = 0
    parse(Preprocessed(pp.text, pp.source_map, pp.pragmas, pp.includes), Diagnostics())
    # lexing the text instead: one match a token
    assert counting.calls > len(texts) > 200
