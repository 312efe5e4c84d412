"""Option parsing shared by several commands (one place for each spelling).

Input:  argparse values: ``-D NAME[=VALUE]`` items, ``--limit NAME=N`` items, the path policy
        options, ``NAME=VALUE`` items (``--set``, ``--texture``, ``--best``).
Output: a defines dict, a validated ``--limit`` item (argparse ``type=``), the ``Limits``, a
        ``NAME=VALUE`` dict; ``folded_table`` is the reports' rich table;
        ``counted`` spells a count in a message ("1 pass", "3 passes"); ``werror_failure``
        -W's line about an input.
Invariants: a bad ``--limit`` is a usage error (exit 2) before any work; ``-D NAME`` means
        NAME=1, as fxc.exe and the C preprocessor take it.
"""
from __future__ import annotations

from fxc.diagnostics import CODES

CODES.update({"E0510": "warnings treated as errors (-W, fxc.exe's /WX)"})

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (a cache hit)
if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    from rich.table import Table

    from fxc.limits import Limits


def parse_defines(items: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        name, _, value = item.partition("=")
        out[name] = value if value else "1"
    return out


def name_values(items: list[str], bad: "Callable[[str], Exception]") -> dict[str, str]:
    """``NAME=VALUE`` items (``--set``, ``--texture``, ``--best``) as a dict, name and value
    stripped, a later NAME winning; ``bad(item)`` (the command's own error) is raised for an
    item with no ``=`` or no name."""
    out: dict[str, str] = {}
    for it in items:
        k, sep, v = it.partition("=")
        if not sep or not k.strip():
            raise bad(it)
        out[k.strip()] = v.strip()
    return out


def limit_item(item: str) -> str:
    """argparse ``type=`` for ``--limit NAME=N``: a bad item is a usage error (exit 2)."""
    import argparse

    from fxc.limits import parse_limit
    try:
        parse_limit(item)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None
    return item


def limits_of(args: object) -> "Limits":
    """The ``Limits`` the options ``--limit``, ``--allow-path`` and ``--allow-any-path`` give."""
    from fxc.limits import DEFAULT
    return DEFAULT.with_options(getattr(args, "limits", None) or (),
                                getattr(args, "allow_paths", None) or (),
                                bool(getattr(args, "allow_any_path", False)))


def werror_failure(path: str, warnings: int) -> str:
    """What ``-W`` (fxc.exe's /WX) says of an input that gave warnings (E0510), ``fxc
    compile``'s and ``fxc check``'s alike: the path first, as a line of the command's."""
    return f"{path}: {counted(warnings, 'warning')} treated as errors (-W)"


def counted(n: int, noun: str) -> str:
    """``n`` and ``noun`` in the plural unless n is 1: "1 technique", "2 passes"."""
    if n == 1:
        return f"1 {noun}"
    return f"{n} {noun}" + ("es" if noun.endswith(("s", "sh", "ch", "x")) else "s")


def folded_table(title: str, columns: "Iterable[str]") -> "Table":
    """A rich table titled ``title`` with ``columns`` that fold long cells, as the commands'
    reports lay theirs out (rich imported here: a compile never needs it)."""
    from rich.table import Table
    table = Table(title=title)
    for col in columns:
        table.add_column(col, overflow="fold")
    return table
