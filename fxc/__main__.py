"""``python -m fxc``: the same command line as the ``fxc`` console script."""
from fxc.cli import run

run()
