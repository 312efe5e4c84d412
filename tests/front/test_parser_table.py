"""The marshalled parser table (fxc/front/lalr.py get_table): a process parses without
building the Lark object (or importing lark: tests/cli/test_startup.py), the loaded table
gives the same AST as the built one, and a stale, torn, corrupt or foreign table file is
rebuilt, never used."""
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
    built_rows, built_specs = L.get_table().rows, L.get_table().specs
    fresh(monkeypatch, tmp_path)
    loaded = module_of(SAMPLE)
    assert L._parser is None                      # no Lark object was needed
    assert loaded.items == built.items
    # the same actions, each distinct one a single object (written once, then referred to)
    rows = L.get_table().rows
    assert rows == built_rows and L.get_table().specs == built_specs
    assert all(type(s) is tuple and type(s[4]) is tuple for s in L.get_table().specs)
    actions = [a for row in rows.values() for a in row.values()]
    assert len({id(a) for a in actions}) == len(set(actions)) < len(actions) // 5
    # a syntax error gets its expected-token message from the table alone
    d = Diagnostics()
    pp = preprocess.preprocess("technique T { pass P { } } technique\n", "e.fx", defines={},
                               include_dirs=[], diags=d)
    P.parse(pp, d)
    assert "unexpected end of file, expected '<', '{', a name or a type" in d.render("caret")
    assert L._parser is None


def test_torn_or_foreign_table_is_rebuilt(monkeypatch, tmp_path):
    fresh(monkeypatch, tmp_path)
    L.get_table()
    [path] = list(tmp_path.glob("parser-*.marshal"))
    whole = path.read_bytes()
    flipped = bytearray(whole)
    flipped[len(whole) // 2] ^= 0x01                         # one bit of one state number
    for bad in (whole[:100], whole[:-1], b"", b"\x00garbage", bytes(flipped)):
        path.write_bytes(bad)
        fresh(monkeypatch, tmp_path)
        assert L._load_table(path.name[len("parser-"):-len(".marshal")]) is None
        table = L.get_table()
        assert L._parser is not None and table.rows           # rebuilt through Lark
        assert L._load_table(path.name[len("parser-"):-len(".marshal")]) is not None  # saved


def test_stale_table_is_not_used(monkeypatch, tmp_path):
    # Another grammar (or lark version) has another key, so another file name; a file whose
    # name says this key but whose content was made for another is refused too.
    fresh(monkeypatch, tmp_path)
    key = L._grammar_key(L.grammar_text())
    assert L._grammar_key(L.grammar_text() + "\n// edited\n") != key
    monkeypatch.setattr(L, "lark_version", lambda: "0.0.0")
    assert L._grammar_key(L.grammar_text()) != key
    monkeypatch.undo()
    fresh(monkeypatch, tmp_path)
    L.get_table()
    other = L._table_path("0" * 32)
    pathlib.Path(L._table_path(key)).rename(other)
    assert L._load_table("0" * 32) is None                    # the key inside is not '0...'
    assert L._load_table(key) is None                          # absent


def test_lark_version_is_read_without_importing_lark():
    import lark
    assert L.lark_version() == lark.__version__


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


def test_lark_version_line_spellings():
    assert L._version_line('__version__ = "1.2.2"\n') == "1.2.2"
    assert L._version_line("__version__: str = '1.1.9'\n") == "1.1.9"
    assert L._version_line("__version__ : str='0.12.0'") == "0.12.0"
    for other in ("__version_info__ = (1, 2)\n", "__version__ = VERSION\n", "# __version__ = '1'",
                  '__version__ = ""\n', "__version__: int = 3\n"):
        assert L._version_line(other) is None, other
