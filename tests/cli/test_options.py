"""fxc/cli/options.py: the option rules several commands share. ``name_values`` is the one
reading of NAME=VALUE items (render's --set and --texture, accuracy's --set, tradeoff's
--best, which each wrote it before), each command keeping its own error code."""
from __future__ import annotations

import pytest

from fxc.cli import main
from fxc.cli.options import name_values


class Bad(Exception):
    pass


def test_name_values_strips_and_a_later_name_wins():
    assert name_values([" a = 1 ", "b=", "a=2", "c=x=y"], Bad) == {"a": "2", "b": "", "c": "x=y"}
    assert name_values([], Bad) == {}


@pytest.mark.parametrize("item", ["noequals", "=1", "  =1", ""])
def test_name_values_raises_the_commands_error_for_a_malformed_item(item):
    with pytest.raises(Bad) as e:
        name_values(["ok=1", item], Bad)
    assert e.value.args == (item,)


@pytest.mark.parametrize("argv, want", [
    (["render", "samples/phong.fx", "-o", "x.png", "--set", "=3"],
     "fxc: error[E0614]: --set '=3': expected NAME=VALUE\n"),
    (["render", "samples/phong.fx", "-o", "x.png", "--texture", "abc"],
     "fxc: error[E0614]: --texture 'abc': expected NAME=VALUE\n"),
    (["tradeoff", "samples/blur.fx", "-t", "Repeat", "--vary", "Passes=1,2", "--best", "nope"],
     "fxc: error[E0575]: --best 'nope': expected NAME=VALUE\n"),
])
def test_each_command_says_its_own_code_for_a_malformed_item(argv, want, capsys, monkeypatch,
                                                              tmp_path):
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[2]
    monkeypatch.chdir(root)
    argv = [str(tmp_path / a) if a == "x.png" else a for a in argv]
    assert main(argv) == 1
    assert capsys.readouterr().err == want
    assert not (tmp_path / "x.png").exists()
