"""The ``server`` fixture of tests/cli: a started ``fxc server`` in a temporary folder
(tests/serving.py), stopped, or killed if it did not stop, on teardown."""
from __future__ import annotations

import os
import pathlib
import shutil
import tempfile

import pytest
from serving import Server, start_server, stop_servers


@pytest.fixture
def server():
    # a short folder: a Unix socket's path is at most 107 bytes
    folder = pathlib.Path(tempfile.mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder / "srv"),
               FXC_CACHE_DIR=str(folder / "cache"))
    env.pop("FXC_NO_SERVER", None)
    env.pop("PYTHONUNBUFFERED", None)    # buffered unless a test says -u (see the -u test)
    srv = Server(folder / "srv", env)
    try:                    # a failed start too leaves no folder behind
        yield start_server(folder / "srv", env)
    finally:
        stop_servers(srv)
        shutil.rmtree(folder, ignore_errors=True)
