"""The marshalled parser table (fxc/front/lalr.py get_table): a process parses without
building the Lark object, the loaded table gives the same AST as the built one, and a torn
or foreign table file is rebuilt, never used."""
from __future__ import annotations

import pathlib

from fxc.diagnostics import Diagnostics
from fxc.front import lalr as L
from fxc.front import parse as P
from fxc.front import preprocess

SAMPLE = pathlib.Path(__file__).resolve().parents[2] / "samples" / "bloom.fx"


def fresh(monkeypatch, tmp_path) -> None:
    monkeypatch.setenv("FXC_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(L, "_table", None)
    monkeypatch.setattr(L, "_parser", None)


def module_of(path: pathlib.Path):
    d = Diagnostics()
    pp = preprocess.preprocess(path.read_text(), str(path), defines={},
                               include_dirs=[], diags=d)
    m = P.parse(pp, d)
    assert not d.has_errors
    return m


def test_loaded_table_parses_like_the_built_one_without_lark(monkeypatch, tmp_path):
    fresh(monkeypatch, tmp_path)
    built = module_of(SAMPLE)                     # builds with Lark, saves the table
    files = list(tmp_path.glob("parser-*.marshal"))
    assert len(files) == 1
    fresh(monkeypatch, tmp_path)
    loaded = module_of(SAMPLE)
    assert L._parser is None                      # no Lark object was needed
    assert loaded.items == built.items
    # a syntax error still gets lark's expected-token message (the parser is built then)
    d = Diagnostics()
    pp = preprocess.preprocess("float4 x = ;\n", "e.fx", defines={}, include_dirs=[], diags=d)
    P.parse(pp, d)
    assert d.has_errors and "expected" in d.render("caret")


def test_torn_or_foreign_table_is_rebuilt(monkeypatch, tmp_path):
    fresh(monkeypatch, tmp_path)
    L.get_table()
    [path] = list(tmp_path.glob("parser-*.marshal"))
    for bad in (path.read_bytes()[:100], b"", b"\x00garbage"):
        path.write_bytes(bad)
        fresh(monkeypatch, tmp_path)
        assert L._load_table(path.name[len("parser-"):-len(".marshal")]) is None
        table = L.get_table()
        assert L._parser is not None and table.rows           # rebuilt through Lark
        assert len(path.read_bytes()) > 1000                   # and saved whole again


def test_table_is_saved_when_lark_compiles_the_grammar_itself(monkeypatch, tmp_path):
    # Without lark's own cache, lark names rules and symbols with Tokens (str subclasses that
    # marshal refuses): saving must still work, and the saved table must load.
    import tempfile
    lark_tmp = tmp_path / "lark"
    lark_tmp.mkdir()
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(lark_tmp))
    fresh(monkeypatch, tmp_path)
    built = module_of(SAMPLE)
    assert list(lark_tmp.iterdir())                       # lark compiled and cached it here
    [path] = list(tmp_path.glob("parser-*.marshal"))
    fresh(monkeypatch, tmp_path)
    assert L._load_table(path.name[len("parser-"):-len(".marshal")]) is not None
    assert module_of(SAMPLE).items == built.items
