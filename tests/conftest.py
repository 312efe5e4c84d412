"""Shared by every test folder: pytest puts this folder on sys.path (prepend import mode), so the
helpers beside it (``execgl``, ``needs``) import the same way from tests/front/ as from tests/.

``@pytest.mark.tools("glslangValidator", ...)``: the external tools a test runs; a missing one
skips it on a developer's machine and fails it under ``CI=1`` (tests/needs.py).
"""
from __future__ import annotations

import pytest


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "tools(*names): external tools the test needs "
                                       "(missing: skip, or a failure under CI=1)")
    _as_from_a_terminal()


def _as_from_a_terminal() -> None:
    """SIGINT, SIGQUIT and SIGHUP handled as in a run from a terminal. A suite started in the
    background (``make test &``: POSIX has the shell ignore SIGINT and SIGQUIT there) or
    under nohup (SIGHUP) hands those ignored signals to every process it starts, and a client
    that ignores SIGINT neither takes nor forwards Ctrl-C: the tests of a served compile's
    Ctrl-C then waited forever (seen in session 12). A test that wants a signal ignored says
    so (``preexec_fn``)."""
    import signal
    for sig, default in ((signal.SIGINT, signal.default_int_handler),
                         (signal.SIGQUIT, signal.SIG_DFL), (signal.SIGHUP, signal.SIG_DFL)):
        if signal.getsignal(sig) == signal.SIG_IGN:
            signal.signal(sig, default)


def pytest_runtest_setup(item: pytest.Item) -> None:
    import needs
    for mark in item.iter_markers("tools"):
        needs.tools(*mark.args)
