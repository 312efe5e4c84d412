"""``json.dumps(value, indent=2)``, byte for byte, without json's pure-Python encoder.

Input:  plain data: dicts with str keys, lists and tuples, str, int, float, bool, None (what
        the manifest's programs are, fxc/build/manifest.py).
Output: ``dumps_indent2(value)``: exactly the text ``json.dumps(value, indent=2)`` gives
        (ASCII only, ``,`` between items, ``": "`` after keys, ``[]`` / ``{}`` when empty);
        ``dumps_indent2(value, depth=N)``: that text as it reads nested N levels in (every line
        break followed by 2*N more spaces), for a caller that splices it into a document.
Why:    with ``indent`` json encodes in Python, one generator per nested list and dict (its
        C encoder only runs without ``indent``): the manifests of a batch of the samples cost
        about as much as writing all their files. Here one recursive function appends the pieces
        to one list, joined once at the end (a string per nested value, joined into its
        parent's, copied every byte once per level), and every string goes through json's own ``encode_basestring_ascii`` (C).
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


def dumps_indent2(value: Any, depth: int = 0) -> str:
    """``json.dumps(value, indent=2)``; ``depth``: as nested that many levels in (every line
    after the first indented by 2 * ``depth`` more spaces, which is the same text, JSON having
    no raw newline inside a value, as replacing each newline by a newline and the spaces)."""
    nl = "\n" + "  " * depth
    out: list[str] = []
    try:
        _encode(value, nl, out)
    except (_NotPlain, RecursionError):
        return json.dumps(value, indent=2).replace("\n", nl)
    return "".join(out)


def _encode(v: Any, nl: str, out: list[str]) -> None:
    """Append the pieces of ``v`` at the indentation ``nl`` (a newline and the spaces of
    ``v``'s own line) to ``out``: one join at the end, where a string per nested value,
    joined into its parent's, copied every byte once per level of nesting (most of the
    encoding's instructions)."""
    t = type(v)
    if t is str:
        out.append(_str(v))
    elif t is dict:
        if not v:
            out.append("{}")
            return
        inner = nl + "  "
        sep, between = "{" + inner, "," + inner
        for k, x in v.items():
            if type(k) is not str:
                raise _NotPlain
            out.append(sep)
            sep = between
            out.append(_str(k))
            out.append(": ")
            # the usual values (str, None, int) spelled here: a manifest's leaves are most
            # of its values, and a call each was a good part of the encoding
            tx = type(x)
            if tx is str:
                out.append(_str(x))
            elif x is None:
                out.append("null")
            elif tx is int:
                out.append(int.__repr__(x))
            else:
                _encode(x, inner, out)
        out.append(nl + "}")
    elif t is list or t is tuple:
        if not v:
            out.append("[]")
            return
        inner = nl + "  "
        sep, between = "[" + inner, "," + inner
        for x in v:
            out.append(sep)
            sep = between
            if type(x) is str:
                out.append(_str(x))
            else:
                _encode(x, inner, out)
        out.append(nl + "]")
    elif v is None:
        out.append("null")
    elif v is True:
        out.append("true")
    elif v is False:
        out.append("false")
    elif t is int:
        out.append(int.__repr__(v))
    elif t is float and v == v and v != _INF and v != -_INF:
        out.append(float.__repr__(v))
    else:
        raise _NotPlain
