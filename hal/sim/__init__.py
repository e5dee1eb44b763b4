"""Simulation backend: a pybullet world of the building, stepped by the runner on simulated time."""

import sys

from hal.sim.quiet import silenced
from world.storage import use_numba_cache

use_numba_cache()  # before the ray caster imports numba (world/storage.py says why)


def _import_pybullet_quietly() -> None:
    """pybullet prints its build date on stderr when first imported; keep `bwi`'s output clean."""
    if "pybullet" in sys.modules:
        return
    with silenced(2):
        import pybullet  # noqa: F401


_import_pybullet_quietly()

from hal.sim.robot import SimBackend, SimRobot  # noqa: E402
from hal.sim.world import SimConfig, SimWorld  # noqa: E402

__all__ = ["SimBackend", "SimRobot", "SimConfig", "SimWorld"]
