"""Simulation backend: a pybullet world of the building, stepped by the runner on simulated time."""

import ctypes
import os
import sys


def _import_pybullet_quietly() -> None:
    """pybullet prints its build date on stderr when first imported; keep `bwi`'s output clean."""
    if "pybullet" in sys.modules:
        return
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            import pybullet  # noqa: F401

            ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 2)
        os.close(saved)


_import_pybullet_quietly()

from hal.sim.robot import SimBackend, SimRobot  # noqa: E402
from hal.sim.world import SimConfig, SimWorld  # noqa: E402

__all__ = ["SimBackend", "SimRobot", "SimConfig", "SimWorld"]
