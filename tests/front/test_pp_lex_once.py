"""A header that several effects include is lexed once per process (pp_lexer ``lex_file``):
the lexer's work counted; an edited header, a header under another name and a file whose
lexing reports an error are lexed again, and every effect gets the output it got before."""
from __future__ import annotations

import pytest

import fxc.front.pp_lexer as PL
from fxc.diagnostics import Diagnostics
from fxc.front.preprocess import preprocess

HEADER = "#define SCALE 2.0\nfloat4 tint(float4 c) { return c * SCALE; } /* a\ncomment */\n"


@pytest.fixture
def lexed(monkeypatch):
    """The file names ``lex`` is called for, in order (a clean memo first)."""
    monkeypatch.setattr(PL, "_FILES", {})
    calls: list[str] = []
    real = PL.lex

    def counting(text, file, diags=None):
        calls.append(file)
        return real(text, file, diags)

    monkeypatch.setattr(PL, "lex", counting)
    return calls


def _pp(tmp_path, name: str, body: str):
    main = tmp_path / name
    main.write_text(body)
    d = Diagnostics()
    res = preprocess(body, str(main), defines={}, include_dirs=[], diags=d)
    return res.text, [(x.code, str(x.origin)) for x in d.items]


def test_a_shared_header_is_lexed_once_and_edits_are_seen(tmp_path, lexed):
    header = tmp_path / "common.fxh"
    header.write_text(HEADER)
    inc = '#include "common.fxh"\n'
    first = [_pp(tmp_path, f"e{i}.fx", inc + f"float4 f{i}() {{ return tint(SCALE); }}\n")
             for i in range(3)]
    assert lexed.count(str(header)) == 1
    assert all("return c * 2.0;" in text and not diags for text, diags in first)
    # the output of an effect with a remembered header is the output without one
    PL._FILES.clear()
    assert _pp(tmp_path, "e2.fx", inc + "float4 f2() { return tint(SCALE); }\n") == first[2]
    header.write_text(HEADER.replace("2.0", "3.0"))
    text, _ = _pp(tmp_path, "e3.fx", inc + "float4 g() { return 0; }\n")
    assert "return c * 3.0;" in text and lexed.count(str(header)) == 3


def test_a_header_that_does_not_lex_is_reported_by_every_effect(tmp_path, lexed):
    (tmp_path / "bad.fxh").write_text("float x; /* never closed\n")
    for i in range(2):
        _, diags = _pp(tmp_path, f"b{i}.fx", '#include "bad.fxh"\n')
        assert [code for code, _ in diags] == ["E0101"]
        assert diags[0][1].endswith("bad.fxh:1:10")
    assert lexed.count(str(tmp_path / "bad.fxh")) == 2
