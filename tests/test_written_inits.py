"""Frozen dataclasses whose ``__init__`` is written out (fxc/source.py's _FAST_INIT and
``slot_setters``: cheaper than the generated one, which stores each field through
``object.__setattr__``) behave as the generated ``__init__`` did: the same parameters and
defaults, each argument stored in its own field, and the dataclass's frozen assignment,
equality, hashing, repr, ``replace()`` and pickling on top.

The classes are found, not listed: every frozen dataclass of fxc.source and the modules of
fxc.sema, fxc.effect and fxc.ir with an ``__init__`` of its own, so a new written-out one is
checked without being named here (the hot ones must be among them: see HOT)."""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import pickle
import pkgutil
from typing import ClassVar

import pytest

import fxc
from fxc.source import slot_setters

PACKAGES = ("fxc.sema", "fxc.effect", "fxc.ir")
HOT = {"fxc.source.Span", "fxc.source.Origin", "fxc.sema.symbols.Convert",
       "fxc.sema.consteval.Const", "fxc.effect.model.Location", "fxc.sema.types.Numeric",
       "fxc.sema.types.StructField", "fxc.sema.semantics.IOSlot",
       "fxc.sema.intrinsic_sigs.Sig", "fxc.effect.fixed_function.Value", "fxc.effect.sas._Seg"}


def _written_out() -> dict[str, type]:
    names = ["fxc.source"]
    for pkg in PACKAGES:
        path = importlib.import_module(pkg).__path__
        names += [f"{pkg}.{m.name}" for m in pkgutil.iter_modules(path)]
    found: dict[str, type] = {}
    for name in names:
        module = importlib.import_module(name)
        for cls in vars(module).values():
            params = getattr(cls, "__dataclass_params__", None)
            if (isinstance(cls, type) and cls.__module__ == name and params is not None
                    and params.frozen and cls.__init__.__code__.co_filename != "<string>"):
                found[f"{name}.{cls.__qualname__}"] = cls
    return found


WRITTEN = _written_out()


def test_the_hot_records_are_written_out_and_found():
    assert HOT <= set(WRITTEN), sorted(HOT - set(WRITTEN))
    assert fxc.__name__ == "fxc"


@pytest.mark.parametrize("name", sorted(WRITTEN))
def test_written_init_takes_the_fields_with_their_defaults(name):
    cls = WRITTEN[name]
    fields = [f for f in dataclasses.fields(cls) if f.init]
    params = list(inspect.signature(cls.__init__).parameters.values())[1:]
    assert [p.name for p in params] == [f.name for f in fields]
    for p, f in zip(params, fields):
        assert f.default_factory is dataclasses.MISSING, f.name   # not spelled by hand here
        want = inspect.Parameter.empty if f.default is dataclasses.MISSING else f.default
        assert p.default == want and type(p.default) is type(want), f.name
        assert p.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD, f.name


@pytest.mark.parametrize("name", sorted(WRITTEN))
def test_written_init_stores_each_argument_in_its_own_field(name):
    cls = WRITTEN[name]
    fields = dataclasses.fields(cls)
    # distinct values (strings: hashable, picklable and equal across a pickle), so a setter
    # bound to the wrong field shows
    values = {f.name: f"value of {f.name}" for f in fields}
    obj = cls(**values)
    assert {f.name: getattr(obj, f.name) for f in fields} == values
    positional = cls(*values.values())
    assert positional == obj and hash(positional) == hash(obj)
    assert repr(obj) == f"{cls.__qualname__}(" + ", ".join(
        f"{f.name}={values[f.name]!r}" for f in fields if f.repr) + ")"
    for f in fields:
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, f.name, "changed")
    assert pickle.loads(pickle.dumps(obj)) == obj
    first = fields[0].name
    changed = dataclasses.replace(obj, **{first: "other"})
    assert getattr(changed, first) == "other" and getattr(obj, first) == values[first]
    compared = [f.name for f in fields if f.compare]
    assert (changed == obj) is (first not in compared)


def test_defaults_are_stored_when_left_out():
    from fxc.sema.types import Numeric
    from fxc.sema.symbols import Convert
    n = Numeric("float")
    assert (n.rows, n.cols, n.shape, n.minprec) == (1, 1, "scalar", "")
    assert Convert(n, n, "cast").span is None
    # minprec is not compared (nor hashed), as the generated methods did
    half = Numeric("half", minprec="min16float")
    assert half == Numeric("half") and hash(half) == hash(Numeric("half"))
    assert str(half) == "min16float"


def test_numeric_equality_is_the_generated_one():
    """Numeric's own __eq__ (identity first) answers as a generated one would, over every
    pair of a set of types: shared and separately made instances, minprec spellings, another
    type, a non-type."""
    from fxc.sema import types as T

    @dataclasses.dataclass(frozen=True, slots=True)
    class Generated:
        base: str
        rows: int = 1
        cols: int = 1
        shape: str = "scalar"
        minprec: str = dataclasses.field(default="", compare=False)

    kinds = [("float", 1, 1, "scalar", ""), ("half", 1, 1, "scalar", "min16float"),
             ("half", 1, 1, "scalar", ""), ("float", 1, 3, "vector", ""),
             ("int", 1, 3, "vector", ""), ("float", 3, 1, "matrix", ""),
             ("float", 1, 3, "matrix", ""), ("float", 4, 4, "matrix", "")]
    ours = [T.Numeric(*k) for k in kinds] + [T.vec("float", 3), T.FLOAT, T.HALF]
    ref = [Generated(*k) for k in kinds] + [Generated("float", 1, 3, "vector"),
                                            Generated("float"), Generated("half")]
    for a, ra in zip(ours, ref):
        for b, rb in zip(ours, ref):
            assert (a == b) is (ra == rb) and (a != b) is (ra != rb), (a, b)
            assert (hash(a) == hash(b)) is (hash(ra) == hash(rb))
        assert a.__eq__(T.ArrayType(a, 2)) is NotImplemented and a != "float"


def test_slot_setters_are_the_fields_in_order_and_skip_class_variables():
    # (ClassVar is imported at the top: dataclasses reads a string annotation's ClassVar in
    # the module's namespace)

    @dataclasses.dataclass(frozen=True, slots=True)
    class Pair:
        LIMIT: ClassVar[int] = 3
        a: int
        b: str = "k"

        def __init__(self, a: int, b: str = "k") -> None:
            set_b(self, b)
            set_a(self, a)

    set_a, set_b = slot_setters(Pair)
    p = Pair(1, "x")
    assert (p.a, p.b) == (1, "x") and Pair.LIMIT == 3
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.a = 2
