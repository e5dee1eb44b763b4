"""Warming a simulation's compiled parts before anyone waits on its clock.

The lidar, the costmap, A*, the controller and localization are compiled by numba on first use
(or loaded from its cache, once per process). A paced server (`bwi sim serve`) that compiled them
mid-run would stall its clock and its topics for seconds, and its clients would rightly take the
silence for a dead robot. `warm_up` drives a throwaway robot in a world of its own for a few
simulated seconds, so every kernel is ready before the served world starts; the served world is
not touched (its seed, its trace and its robots' state stay what they would be).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from hal.interfaces import Pose2D
from hal.sim.robot import SimBackend
from world.building import Building

STEP = 0.1  # seconds of simulated time per step
TRY = 1.0  # seconds a goal has to set the robot moving (its first plan waits a step)
SECONDS = 2.0  # then enough for the controller's rollouts, a replan and a localization update
PLACES = 4  # the nearest places tried when no goal a metre off can be reached


def warm_up(building: Building, start: Pose2D) -> None:
    """Drive a robot of a world of its own from `start` until it has moved toward some goal nearby
    (a metre off in one of eight directions, else the nearest places), then a little further."""
    backend = SimBackend(building, [("warm", start)], 0, lambda event: None)
    robot = backend.robots[0]
    try:
        for goal in _goals_near(building, start):
            robot.navigator.go_to(goal)
            _run(backend, TRY)
            if _moved(backend.world.robot_poses["warm"], start):
                _run(backend, SECONDS)
                return
            robot.navigator.cancel()
    finally:
        backend.close()


def _run(backend: SimBackend, seconds: float) -> None:
    for _ in range(int(round(seconds / STEP))):
        backend.step(STEP)


def _moved(pose: Pose2D, start: Pose2D) -> bool:
    return math.dist((pose.x, pose.y), (start.x, start.y)) > 0.02 or abs(pose.theta - start.theta) > 0.02


def _goals_near(building: Building, start: Pose2D) -> Iterator[Pose2D]:
    for k in range(8):
        heading = start.theta + k * math.pi / 4
        yield Pose2D(start.x + math.cos(heading), start.y + math.sin(heading), heading, start.floor)
    places = sorted((math.dist(place.centre, (start.x, start.y)), place.centre)
                    for place in building.locations.values() if place.floor == start.floor)
    for distance, (x, y) in places[:PLACES]:
        if distance >= 1.0:
            yield Pose2D(x, y, start.theta, start.floor)
