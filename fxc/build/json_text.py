"""``json.dumps(value, indent=2)``, byte for byte, without json's pure-Python encoder.

Input:  plain data: dicts with str keys, lists and tuples, str, int, float, bool, None (what
        the manifest's programs are, fxc/build/manifest.py).
Output: ``dumps_indent2(value)``: exactly the text ``json.dumps(value, indent=2)`` gives
        (ASCII only, ``,`` between items, ``": "`` after keys, ``[]`` / ``{}`` when empty).
Why:    with ``indent`` json encodes in Python, one generator per nested list and dict (its
        C encoder only runs without ``indent``): the manifests of a batch of the samples cost
        about as much as writing all their files. Here one recursive function joins strings,
        and every string goes through json's own ``encode_basestring_ascii`` (C).
Invariants: the text is json's in every case: anything this does not spell itself (a key
        that is not a str, NaN or infinity, a subclass of a plain type, a cycle) is handed to
        ``json.dumps(value, indent=2)`` whole (tests/build/test_json_text.py compares the two).
"""
from __future__ import annotations

import json
from json.encoder import encode_basestring_ascii as _str
from typing import Any

_INF = float("inf")


class _NotPlain(Exception):
    """Something json spells in a way this module does not (see the module docstring)."""


def dumps_indent2(value: Any) -> str:
    """``json.dumps(value, indent=2)``."""
    try:
        return _encode(value, "\n")
    except (_NotPlain, RecursionError):
        return json.dumps(value, indent=2)


def _encode(v: Any, nl: str) -> str:
    """``v`` at the indentation ``nl`` (a newline and the spaces of ``v``'s own line)."""
    t = type(v)
    if t is str:
        return _str(v)
    if t is dict:
        if not v:
            return "{}"
        inner = nl + "  "
        items = []
        for k, x in v.items():
            if type(k) is not str:
                raise _NotPlain
            # the usual values (str, None, int) spelled here: a manifest's leaves are most
            # of its values, and a call each was most of the encoding
            tx = type(x)
            items.append(f"{_str(k)}: " + (_str(x) if tx is str else "null" if x is None
                                            else int.__repr__(x) if tx is int
                                            else _encode(x, inner)))
        return "{" + inner + ("," + inner).join(items) + nl + "}"
    if t is list or t is tuple:
        if not v:
            return "[]"
        inner = nl + "  "
        return "[" + inner + ("," + inner).join([
            _str(x) if type(x) is str else _encode(x, inner) for x in v]) + nl + "]"
    if v is None:
        return "null"
    if v is True:
        return "true"
    if v is False:
        return "false"
    if t is int:
        return int.__repr__(v)
    if t is float and v == v and v != _INF and v != -_INF:
        return float.__repr__(v)
    raise _NotPlain
