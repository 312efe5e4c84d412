"""The ``server`` fixtures of tests/cli: a started ``fxc server`` in a temporary folder
(tests/serving.py), stopped, or killed if it did not stop, on teardown."""
from __future__ import annotations

import os
import pathlib
import shutil
import tempfile

import pytest
from serving import Server, start_server, stop_servers, wait_for


def _server(spare: bool):
    # a short folder: a Unix socket's path is at most 107 bytes
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"),
               FXC_CACHE_DIR=str(folder / "cache"), FXC_SERVER_SPARE="1" if spare else "0")
    env.pop("FXC_NO_SERVER", None)
    env.pop("PYTHONUNBUFFERED", None)    # buffered unless a test says -u (see the -u test)
    srv = Server(folder / "srv", env)
    try:                    # a failed start too leaves no folder behind
        started = start_server(folder / "srv", env)
        if spare:           # the test's first request is a spare's (fxc/cli/spare.py)
            wait_for(lambda: started.status()["spare"] == "ready", "the spare is ready")
        yield started
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(params=["spare", "forked"])
def server(request):
    """A server whose first request is handed to its spare child, or one without spares
    (each request a child forked for it): every test of a served request runs both ways."""
    yield from _server(request.param == "spare")


@pytest.fixture
def spare_server():
    """A server with spare children, the first one ready."""
    yield from _server(True)
