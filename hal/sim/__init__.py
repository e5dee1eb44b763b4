"""Simulation backend: a simulated robot stepped by the runner on simulated time."""

from hal.sim.robot import SimRobot

__all__ = ["SimRobot"]
