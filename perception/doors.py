"""Whether a door is open, from the laser: the robot's door sensor on every backend.

A door near the robot (on its floor, its doorway within `SIGHT`) is judged from the latest scan
against where the map puts the doorway, from where the robot believes it is: beams aimed at the
middle of the doorway that go on past it say open; beams that stop in the doorway say closed;
beams that stop short of it (someone in front) or that graze it edge-on say nothing. Too few beams
that say something, and the door is 'unknown'. A leaf spans the doorway and is flat: where some
beams went through, or those that stopped in the doorway stopped at depths more than FLAT apart,
what stopped them is someone or another robot standing in the doorway, and the door is 'unknown'
too (read as closed, a robot waiting in a fleet's doorway had the one behind it ask people to open
a door that was open). Nothing here reads a simulator's truth, so a real robot gets the same.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from hal.interfaces import Lidar, Pose2D, Robot, wrap_angle
from hal.robot_description import sensor_pose
from world.building import Building, Door

SIGHT = 3.0  # metres from the doorway's middle
MARGIN = 0.25  # metres: a return this close to the doorway is in it
SAMPLES = 7  # points aimed at, across the middle of the doorway
MIDDLE = 0.6  # share of the doorway's width they span (away from the frame)
MIN_SEEN = 3  # beams that must say something
GRAZING = math.radians(65)  # beams further than this from the doorway's normal say nothing
FLAT = 0.06  # metres: the most a leaf's returns differ in depth (the lidar's noise, a pose's tilt of 0.05 rad)


class DoorPerception:
    """The DoorSensor of one robot: its lidar and its pose estimate against the building's doors."""

    def __init__(self, building: Building, lidar: Lidar, pose: Callable[[], Pose2D]):
        self.building, self.lidar, self.pose = building, lidar, pose

    def state(self, door: str) -> str:
        d = self.building.doors.get(door)
        if d is None:
            raise KeyError(f"no door '{door}' in {self.building.name}")
        here = self.pose()
        cx, cy = d.centre
        if d.floor != here.floor or math.hypot(cx - here.x, cy - here.y) > SIGHT:
            return "unknown"
        passed, depths = self._beams(d, here)
        if passed + len(depths) < MIN_SEEN:
            return "unknown"
        if passed > len(depths):
            return "open"
        return "closed" if len(depths) > 2 * passed and max(depths) - min(depths) <= FLAT else "unknown"

    def _beams(self, door: Door, here: Pose2D) -> tuple[int, list[float]]:
        """How many beams aimed across the doorway went through it, and how far past the doorway's line
        (metres, negative before it) each that stopped in it stopped."""
        scan = self.lidar.scan()
        if len(scan.angles) < 2:
            return 0, []
        x, y, theta = sensor_pose(here.x, here.y, here.theta, scan.mount)  # the beams start at the lidar
        here = Pose2D(x, y, theta, here.floor)
        step = float(np.median(np.diff(scan.angles)))
        (x1, y1), (x2, y2) = door.corners
        normal = math.atan2(y2 - y1, x2 - x1) + math.pi / 2
        passed, depths = 0, []
        for t in np.linspace(0.5 - MIDDLE / 2, 0.5 + MIDDLE / 2, SAMPLES):
            px, py = x1 + t * (x2 - x1), y1 + t * (y2 - y1)
            distance = math.hypot(px - here.x, py - here.y)
            heading = math.atan2(py - here.y, px - here.x)
            across = abs(wrap_angle(heading - normal))
            if min(across, math.pi - across) > GRAZING or distance < 0.05:
                continue
            bearing = wrap_angle(heading - here.theta)
            beam = int(np.argmin(np.abs(wrap_angle(scan.angles - bearing))))
            if abs(wrap_angle(float(scan.angles[beam]) - bearing)) > 1.5 * step:
                continue  # outside the scanner's field of view
            reach = float(scan.ranges[beam])
            if not math.isfinite(reach) or reach > distance + MARGIN:
                passed += 1
            elif reach >= distance - MARGIN:
                depths.append(reach - distance)
        return passed, depths


def see_doors(robot: Robot, building: Building) -> None:
    """Give a robot its door sensor: this perception, over its lidar and its navigator's pose."""
    if robot.navigator is not None:
        robot.doors = DoorPerception(building, robot.lidar, robot.navigator.pose)
