"""Type checker (placeholder until the checker lands): returns None, reports nothing."""
from __future__ import annotations


def check(module, diags):
    return None
