"""fxc/cli/quick.py: the compile lines read without argparse give exactly argparse's namespace,
and every other line is left to argparse (None), so its help and usage errors stay as they are."""
from __future__ import annotations

import argparse

import pytest

from fxc.cli import build_parser
from fxc.cli.quick import COMPILE_LINE, OPTIONS, _defaults, parse_compile

TAKEN = [
    ["x.fx"],
    ["x.fx", "--all", "-T", "spirv", "-o", "build/x"],
    ["-T", "glsl450", "a.fx", "b.fx", "dir/", "-q", "--no-cache", "-j", "4"],
    ["x.fx", "-t", "A", "--technique", "B", "-D", "X=1", "-D", "Y", "-I", "inc", "-I", "inc2"],
    ["x.fx", "-E", "PS", "-T", "ps_3_0", "--lang", "wgsl", "-o", "ps.wgsl", "--Fh", "ps.h",
     "--vn", "g_ps"],
    ["x.fx", "--Vn", "v", "-MD", "-MF", "x.d", "--depfile", "y.d", "--isolate", "--quiet"],
    ["x.fx", "--cache-dir=c", "--output=o", "--target=msl", "--jobs=2", "--technique="],
    ["x.fx", "--cache-dir", "c", "--diagnostics-format", "json", "--limit",
     "script-passes=10", "--limit=loop-trips=5", "--allow-path", "p", "--allow-any-path"],
    ["x.fx", "-o", "", "-T", "spirv", "-T", "glsl330"],          # the last one wins
    ["/abs/x.fx", "y z.fx", "-o", "out dir"],
    ["x.fx", "--output=-odd"],                                   # attached: any value
]

LEFT = [
    [], ["-h"], ["--help"], ["x.fx", "--"], ["-"], [""], ["x.fx", "--al"], ["x.fx", "-qT", "spirv"],
    ["x.fx", "-Tspirv"], ["x.fx", "-o=out"], ["x.fx", "-o"], ["x.fx", "-o", "-q"],
    ["x.fx", "-j", "four"], ["x.fx", "-j", "-1"], ["x.fx", "--all=1"], ["x.fx", "-MD=x"],
    ["a.fx", "-q", "b.fx"], ["x.fx", "--diagnostics-format", "xml"], ["x.fx", "--limit", "nope=1"],
    ["x.fx", "--limit", "loop-trips=0"], ["x.fx", "--size", "4x4"], ["x.fx", "-V"],
    ["-T", "spirv"], ["x.fx", "--no-such-option"],
]


def _argparse(argv: list[str]) -> argparse.Namespace | None:
    try:
        return build_parser("compile").parse_args(["compile", *argv])
    except SystemExit:
        return None


@pytest.mark.parametrize("argv", TAKEN, ids=lambda a: " ".join(a) or "empty")
def test_a_common_line_gives_argparse_namespace(argv):
    quick = parse_compile(argv)
    assert quick is not None
    want = _argparse(argv)
    assert want is not None and vars(quick) == vars(want)


@pytest.mark.parametrize("argv", LEFT, ids=lambda a: " ".join(a) or "empty")
def test_any_other_line_is_left_to_argparse(argv, capsys):
    assert parse_compile(argv) is None


def _compile_parser() -> argparse.ArgumentParser:
    sub = next(a for a in build_parser("compile")._actions
               if isinstance(a, argparse._SubParsersAction))
    parser: argparse.ArgumentParser = sub.choices["compile"]
    return parser


def test_compile_parser_is_made_from_the_one_table():
    """argparse's compile options are quick.py's table: the same spellings (each action's, in
    order), destination and default; nothing added beside it."""
    actions = [a for a in _compile_parser()._actions if a.option_strings and a.dest != "help"]
    assert [tuple(a.option_strings) for a in actions] == [o.spellings for o in COMPILE_LINE]
    for a, o in zip(actions, COMPILE_LINE):
        assert (a.dest, a.default) == (o.dest, o.default)
    assert vars(_argparse(["x.fx"])) == {**_defaults(), "inputs": ["x.fx"]}


# a value each option takes (argparse would refuse any other for these)
VALUE = {"diagnostics_format": "json", "limits": "loop-trips=7", "jobs": "3",
         "pack_matrix": "row_major"}


def _lines(spelling: str) -> list[list[str]]:
    o = OPTIONS[spelling]
    if o.kind == "flag":
        return [["x.fx", spelling], [spelling, "x.fx"]]
    v = VALUE.get(o.dest, "v1")
    out = [["x.fx", spelling, v], [spelling, v, "x.fx"], ["x.fx", spelling, v, spelling, v]]
    if spelling.startswith("--"):
        out.append(["x.fx", f"{spelling}={v}"])
    return out


@pytest.mark.parametrize("spelling", sorted(OPTIONS))
def test_every_option_quick_takes_parses_as_argparse_does(spelling):
    """Each spelling of the table, alone, before and after the input, twice, and attached by
    '=': the same namespace from both readers, with the option's value where it belongs."""
    o = OPTIONS[spelling]
    for argv in _lines(spelling):
        quick = parse_compile(argv)
        assert quick is not None, argv
        assert vars(quick) == vars(_argparse(argv)), argv
        assert getattr(quick, o.dest) != o.default, argv
    for choice in o.choices or ():
        assert vars(parse_compile(["x.fx", spelling, choice])) == \
            vars(_argparse(["x.fx", spelling, choice]))
    if o.choices or o.check:        # a value argparse refuses: left to it (its usage error)
        assert parse_compile(["x.fx", spelling, "bad"]) is None
        assert _argparse(["x.fx", spelling, "bad"]) is None
