"""Fixtures of the runtime tests: ``host``, a host program's own GL context (tests/hostgl.py)."""
from hostgl import host  # noqa: F401  (a pytest fixture, found by name)
