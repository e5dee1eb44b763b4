"""Silencing what pybullet's C code prints (its build date, URDF warnings) so `bwi`'s output stays clean."""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def silenced(*fds: int) -> Iterator[None]:
    """Send what C code writes to these file descriptors (default: stdout and stderr) to /dev/null."""
    fds = fds or (1, 2)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(fd) for fd in fds]
    try:
        with open(os.devnull, "w") as devnull:
            for fd in fds:
                os.dup2(devnull.fileno(), fd)
            yield
            ctypes.CDLL(None).fflush(None)
    finally:
        for fd, copy in zip(fds, saved):
            os.dup2(copy, fd)
            os.close(copy)
