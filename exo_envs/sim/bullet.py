"""PyBullet, imported once for the three worlds (the ``pybullet`` extra), and :func:`quiet`,
which keeps its C-level banners out of the terminal."""

from __future__ import annotations

import contextlib
import os
import sys

from exo_envs.optional import require


@contextlib.contextmanager
def quiet(fd: int):
    """Send what C code writes to file descriptor ``fd`` in the block to /dev/null
    (PyBullet's "pybullet build time" on stderr at import, "argv[0]=" on stdout at every
    connection)."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    saved, devnull = os.dup(fd), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


with quiet(2):
    p = require("pybullet")
    bullet_client = require("pybullet_utils.bullet_client")
    pybullet_data = require("pybullet_data")
