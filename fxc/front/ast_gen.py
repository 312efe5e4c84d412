"""Generates ``fxc/front/ast_nodes.py`` (the AST's node classes) from ``fxc/front/ast.cfg``.

Input:  the node table ``ast.cfg`` (pycparser's ``_c_ast.cfg`` idea: every node declared once,
        its fields, their types, defaults and comments; the format is described at its top).
Output: the text of ``ast_nodes.py``: one plain class per node with the shape and behaviour of
        ``@dataclass(frozen=True, slots=True)`` written out as source, so importing it costs
        only the class statements (``dataclass`` builds each method with ``exec`` at import,
        which was most of the front end's start-up).

Invariants of the generated classes (what ``dataclass(frozen=True, slots=True)`` gives):
- ``__slots__`` and ``__match_args__`` are the fields in order; ``__init__`` takes them
  positionally or by name, with the table's defaults; assigning or deleting an attribute
  raises ``dataclasses.FrozenInstanceError``.
- ``__eq__``/``__hash__`` use the fields not marked ``compare=False``; ``__repr__`` the fields
  not marked ``repr=False``; pickling and ``copy`` rebuild through ``__init__``.
- ``__dataclass_fields__`` holds real ``dataclasses.Field`` records, so ``dataclasses.fields``,
  ``replace``, ``is_dataclass`` and ``asdict`` work on nodes as before.

Run ``python -m fxc.front.ast_gen`` after editing ``ast.cfg``; tests/front/test_ast_gen.py
fails while the checked-in module differs from what the table generates.
"""
from __future__ import annotations

import pathlib
import re
import sys
from dataclasses import dataclass, field

HERE = pathlib.Path(__file__).resolve().parent
CFG = HERE / "ast.cfg"
OUT = HERE / "ast_nodes.py"


@dataclass
class FieldSpec:
    name: str
    type: str
    default: str | None = None            # Python source of the default, None: required
    compare: bool = True
    repr: bool = True
    comment: str = ""


@dataclass
class NodeSpec:
    name: str
    doc: list[str] = field(default_factory=list)
    fields: list[FieldSpec] = field(default_factory=list)


@dataclass
class Section:
    title: str
    items: list[NodeSpec | tuple[str, list[str]]] = field(default_factory=list)  # node or alias


_FIELD = re.compile(r"^(\w+):\s*(.+?)(?:\s*=\s*(.+?))?(?:\s+\[(\w+=\w+(?:,\s*\w+=\w+)*)\])?"
                    r"\s*(?:#\s?(.*))?$")


class SpecError(ValueError):
    pass


def parse(text: str) -> list[Section]:
    """The sections of ``ast.cfg`` (see its header for the format)."""
    sections: list[Section] = [Section("")]
    node: NodeSpec | None = None
    alias: tuple[str, list[str]] | None = None
    for no, raw in enumerate(text.splitlines(), 1):
        line = raw.rstrip()
        if alias is not None:                      # a union continued on this line
            alias[1].extend(n.strip() for n in line.split("|") if n.strip())
            if not line.endswith("|"):
                alias = None
            continue
        if not line.strip() or (line.startswith("#") and not line.startswith("##")):
            node = None if not line.strip() else node
            continue
        if line.startswith("## "):
            sections.append(Section(line[3:].strip()))
            node = None
        elif not line[0].isspace():
            m = re.match(r"^(\w+)\s*=\s*(.*)$", line)
            if m:                                  # Expr = IntLit | FloatLit | ...
                alias = (m[1], [n.strip() for n in m[2].split("|") if n.strip()])
                sections[-1].items.append(alias)
                if not line.endswith("|"):
                    alias = None
                node = None
            elif re.fullmatch(r"\w+", line):
                node = NodeSpec(line)
                sections[-1].items.append(node)
            else:
                raise SpecError(f"ast.cfg:{no}: expected a node name, 'Name = A | B' or '## title'")
        elif node is None:
            raise SpecError(f"ast.cfg:{no}: an indented line outside a node")
        elif line.strip().startswith("|"):
            if node.fields:
                raise SpecError(f"ast.cfg:{no}: {node.name}'s docstring must come before "
                                "its fields")
            node.doc.append(line.strip()[1:].removeprefix(" "))
        else:
            m = _FIELD.match(line.strip())
            if not m:
                raise SpecError(f"ast.cfg:{no}: expected 'name: type [= default] [flags] "
                                "[# comment]'")
            flags = {k.strip(): v.strip() for k, _, v in
                     (f.partition("=") for f in (m[4] or "").split(",") if f.strip())}
            unknown = set(flags) - {"compare", "repr"} or \
                {v for v in flags.values() if v not in ("True", "False")}
            if unknown:
                raise SpecError(f"ast.cfg:{no}: unknown flag {sorted(unknown)[0]}")
            if node.fields and node.fields[-1].default is not None and m[3] is None:
                raise SpecError(f"ast.cfg:{no}: a field without a default after one with a default")
            node.fields.append(FieldSpec(m[1], m[2], m[3], flags.get("compare") != "False",
                                         flags.get("repr") != "False", m[5] or ""))
    return [s for s in sections if s.items]


HEADER = """\
\"\"\"The AST's node classes. GENERATED from ast.cfg by ``python -m fxc.front.ast_gen``: do not
edit; edit ast.cfg and run the generator (tests/front/test_ast_gen.py checks they agree).

Import the nodes from ``fxc.front.ast``, which re-exports them with the tree helpers and
documents the tree's invariants. Each class behaves as ``@dataclass(frozen=True, slots=True)``
(see fxc/front/ast_gen.py for what that covers), written out so import costs no ``exec``.
\"\"\"
from __future__ import annotations

import dataclasses as _dc
from operator import attrgetter as _key
from typing import TYPE_CHECKING, Any, ClassVar, Union

# Each generated ``__init__`` stores its fields through their slots' setters
# (``slot_setters``: Span's and Origin's way; assignment itself is refused by
# ``Node.__setattr__``), bound after each class once its field records are made.
from fxc.source import slot_setters

if TYPE_CHECKING:
    from fxc.source import SourceMap, Span


# dataclasses.fields() keeps the records whose kind is the module's (private) _FIELD marker;
# fetched once here, and tests/front/test_ast_gen.py checks that fields()/replace() still work.
_KIND = getattr(_dc, "_FIELD")


class Node:
    \"\"\"What every node shares: immutability, equality and hashing by the compared fields
    (``_cmp``), the repr of the shown ones, and the dataclass field records (made once per
    class from its annotations and ``__init__`` defaults).\"\"\"
    __slots__ = ()
    __match_args__: ClassVar[tuple[str, ...]] = ()
    __dataclass_fields__: ClassVar[dict[str, _dc.Field[Any]]]
    _cmp: ClassVar[Any]                          # operator.attrgetter of the compared fields
    _hidden: ClassVar[tuple[str, ...]] = ()      # fields left out of repr
    _uncompared: ClassVar[tuple[str, ...]] = ()  # fields left out of ==, hash

    def __init_subclass__(cls) -> None:
        names = cls.__match_args__
        defaults = cls.__init__.__defaults__ or ()
        first = len(names) - len(defaults)
        out: dict[str, _dc.Field[Any]] = {}
        for i, name in enumerate(names):
            f: _dc.Field[Any] = _dc.field(
                default=defaults[i - first] if i >= first else _dc.MISSING,
                compare=name not in cls._uncompared, repr=name not in cls._hidden)
            f.name, f.type, f.kw_only = name, cls.__annotations__[name], False
            setattr(f, "_field_type", _KIND)
            out[name] = f
        cls.__dataclass_fields__ = out

    def __setattr__(self, name: str, value: object) -> None:
        raise _dc.FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise _dc.FrozenInstanceError(f"cannot delete field {name!r}")

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return bool(self._cmp(self) == self._cmp(other))

    def __hash__(self) -> int:
        return hash(self._cmp(self))

    def __repr__(self) -> str:
        shown = ", ".join(f"{n}={getattr(self, n)!r}" for n in self.__match_args__
                          if n not in self._hidden)
        return f"{type(self).__name__}({shown})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), tuple(getattr(self, n) for n in self.__match_args__))
"""


def _tuple(items: list[str]) -> str:
    return "(" + ", ".join(items) + ("," if len(items) == 1 else "") + ")"


def _class(n: NodeSpec) -> list[str]:
    names = [f.name for f in n.fields]
    out = ["", "", f"class {n.name}(Node):"]
    doc = list(n.doc)
    while doc and not doc[-1]:
        doc.pop()
    if len(doc) == 1:
        out.append(f'    """{doc[0]}"""')
    elif doc:
        out += [f'    """{doc[0]}'] + [f"    {d}".rstrip() for d in doc[1:]] + ['    """']
    out += _wrap(f"    __slots__ = {_tuple([repr(x) for x in names])}", 17)
    out += _wrap(f"    __match_args__ = {_tuple([repr(x) for x in names])}", 22)
    cmp = [repr(f.name) for f in n.fields if f.compare]
    out += _wrap(f"    _cmp = _key({', '.join(cmp)})", 16)
    uncompared = [repr(f.name) for f in n.fields if not f.compare]
    hidden = [repr(f.name) for f in n.fields if not f.repr]
    if uncompared:
        out.append(f"    _uncompared = {_tuple(uncompared)}")
    if hidden:
        out.append(f"    _hidden = {_tuple(hidden)}")
    for f in n.fields:
        decl = f"    {f.name}: {f.type}"
        out.append(f"{decl:<43} # {f.comment}" if f.comment else decl)
    params = [f"{f.name}: {f.type}" + (f" = {f.default}" if f.default is not None else "")
              for f in n.fields]
    one = f"    def __init__(self, {', '.join(params)}) -> None:"
    out.append("")
    if len(one) <= 100:
        out.append(one)
    else:
        out += ["    def __init__(", "            self,"]
        out += [f"            {p}," for p in params] + ["    ) -> None:"]
    # Each field is stored through its own slot's descriptor (``_<Class>_<field>``, bound
    # after the class below): ``object.__setattr__(self, name, v)``, the frozen dataclass's
    # way, looks the descriptor up by name on every store, ~a third of making a node.
    out += [f"        _{n.name}_{f.name}(self, {f.name})" for f in n.fields]
    setters = [f"_{n.name}_{f.name}" for f in n.fields]
    out += ["", ""]
    line = f"{', '.join(setters)}{',' if len(setters) == 1 else ''} = slot_setters({n.name})"
    out += [line] if len(line) <= 100 else \
        _wrap(f"({', '.join(setters)}) = slot_setters({n.name})", 1)
    return out


def generate(text: str) -> str:
    """The source of ``ast_nodes.py`` for the table ``text``."""
    sections = parse(text)
    names = ["Node"]
    out = HEADER.splitlines()
    for s in sections:
        if s.title:
            out += ["", "", "# " + "-" * 92, f"# {s.title}"]
        for item in s.items:
            if isinstance(item, NodeSpec):
                out += _class(item)
                names.append(item.name)
            else:
                name, members = item
                out += ["", ""] + _wrap(f"{name} = Union[{', '.join(members)}]", len(name) + 9)
                names.append(name)
    out += ["", ""] + _wrap("__all__ = [" + ", ".join(repr(x) for x in names) + "]", 11)
    return "\n".join(out) + "\n"


def _wrap(line: str, indent: int, width: int = 100) -> list[str]:
    """``line`` broken after ", " so no line is longer than ``width`` (for lists of names and
    quoted names, which hold no ", " of their own)."""
    out: list[str] = []
    while len(line) > width:
        cut = line.rfind(", ", 0, width - 1)
        if cut <= indent:
            break
        out.append(line[:cut + 1])
        line = " " * indent + line[cut + 2:]
    return out + [line]


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    text = generate(CFG.read_text(encoding="utf-8"))
    if args == ["--check"]:
        same = OUT.exists() and OUT.read_text(encoding="utf-8") == text
        print("ast_nodes.py is up to date" if same else "ast_nodes.py is stale: run "
              "python -m fxc.front.ast_gen", file=sys.stderr)
        return 0 if same else 1
    OUT.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
