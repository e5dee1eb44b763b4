"""Where a robot steps aside to when it makes room for another: a free spot a few metres from it, in
its sight (no wall between), as far as can be from where the other robot is. The fleet's shared
world (app.fleet.sim) and the traffic bench use it, from the poses the robots themselves know.

It tries GIVE_WAY metres in 16 directions; a spot counts as free when the static map leaves the
robot's radius and a margin around it, no other robot stands there and it is in no elevator's cab.
With `off` (the way the other robot is going: the line it drives along), spots on that line are
worth less: backing off along the other's way only moves the standoff; beside it (a room's doorway,
a wider part) it ends. In a narrow way nothing in sight is
off it: then a spot FARTHER off, round a corner (reachable: in the same free region of the map;
the navigator finds the way there or refuses).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hal.interfaces import Pose2D
from hal.nav.costmap import static_costs
from hal.nav.floor_maps import FLEET_NAVIGATION
from world.building import Building

GIVE_WAY = (1.5, 2.0, 2.5, 3.0)  # metres it tries to move away, in 16 directions
ROOM = FLEET_NAVIGATION.costmap.robot_radius + 0.15  # metres of free space a spot needs around the robot
OFF_THE_WAY = 0.9  # metres from the other's way beyond which a spot is clear of it
FARTHER = (3.5, 4.5, 5.5)  # metres it tries, out of sight, when nothing in sight is off the other's way
TAKEN = 1.0  # metres from another robot within which a spot is not free
DOORWAY = 1.0  # metres from a door's approach point within which a robot stands in the door's way


def away_from(building: Building, here: Pose2D, waiting: Pose2D, off: Sequence[tuple[float, float]] = (),
              reaches: Sequence[float] = GIVE_WAY, taken: Sequence[tuple[float, float]] = ()) -> Pose2D | None:
    """The spot (see above) for a robot at `here` making room for one at `waiting` (None: none free).
    `off`: points along the other robot's way (its path ahead), to be kept clear of; `taken`: where other
    robots stand (a spot within TAKEN metres of one is not free)."""
    best, clear = _best(building, here, waiting, off, reaches, True, taken)
    if off and clear < OFF_THE_WAY:  # in a narrow way: out of it, to a spot beyond a corner
        farther, clear_there = _best(building, here, waiting, off, FARTHER, False, taken)
        if farther is not None and clear_there >= OFF_THE_WAY:
            return farther
    return best


def _best(building: Building, here: Pose2D, waiting: Pose2D, off: Sequence[tuple[float, float]],
          reaches: Sequence[float], in_sight: bool,
          taken: Sequence[tuple[float, float]] = ()) -> tuple[Pose2D | None, float]:
    """The best spot (see above) at `reaches` metres, and how far it is from the other's way."""
    grid = building.floors[here.floor].grid
    static = static_costs(grid, FLEET_NAVIGATION.costmap)
    cabs = building.elevator_cabs()
    best, far, best_clear = None, -math.inf, 0.0
    for reach in reaches:
        for a in np.linspace(-math.pi, math.pi, 16, endpoint=False):
            x, y = here.x + reach * math.cos(a), here.y + reach * math.sin(a)
            row, col = grid.cell_of(x, y)
            if not (0 <= row < grid.rows and 0 <= col < grid.cols) or static.distance[row, col] < ROOM:
                continue
            if in_sight:
                steps = np.linspace(0.0, 1.0, int(reach / grid.resolution) + 1)
                rows, cols = zip(*(grid.cell_of(here.x + t * (x - here.x), here.y + t * (y - here.y))
                                   for t in steps))
                if (static.distance[list(rows), list(cols)] < ROOM * 0.5).any():
                    continue  # not in sight: a wall between
            elif static.regions[row, col] != static.regions[grid.cell_of(here.x, here.y)]:
                continue  # not reachable from here
            if _passes(here, (x, y), waiting):
                continue  # through the other robot
            if any(math.hypot(x - tx, y - ty) < TAKEN for tx, ty in taken):
                continue  # where another robot stands
            if building.location_at(x, y, here.floor) in cabs:
                continue  # in an elevator's cab: the car may leave with it
            gap = math.hypot(x - waiting.x, y - waiting.y)
            clear = min((math.hypot(x - px, y - py) for px, py in off), default=0.0)
            if off:
                gap += 10.0 * min(clear, OFF_THE_WAY)  # clear of the other's way first, then far from it
            if gap > far:
                best, far, best_clear = Pose2D(x, y, here.theta, here.floor), gap, clear
    return best, best_clear


def _passes(here: Pose2D, spot: tuple[float, float], other: Pose2D, width: float = 2 * ROOM) -> bool:
    """Whether the straight way from `here` to `spot` goes within `width` metres of `other`, closer than
    it starts: a robot already that near (face to face in a doorway) may still back away from it."""
    dx, dy = spot[0] - here.x, spot[1] - here.y
    length = dx * dx + dy * dy
    t = 0.0 if length == 0 else max(0.0, min(1.0, ((other.x - here.x) * dx + (other.y - here.y) * dy) / length))
    nearest = math.hypot(here.x + t * dx - other.x, here.y + t * dy - other.y)
    return nearest < width and t > 0.0


def off_doorway(building: Building, here: Pose2D, taken: Sequence[tuple[float, float]] = ()) -> Pose2D | None:
    """Where a robot standing in a door's way (within DOORWAY metres of one of its approach points, on
    `here`'s floor) goes to wait: a spot away from that approach point, off the line through the door;
    None when it stands in no door's way (or no spot is free). Idle, it would block whoever comes
    through (the approach points are where robots stop before a door, and where people walk through)."""
    for door in building.doors.values():
        if door.floor != here.floor:
            continue
        sides = list(door.approach.values())
        near = next((p for p in sides if math.hypot(p.x - here.x, p.y - here.y) <= DOORWAY), None)
        if near is None or len(sides) != 2:
            continue
        (ax, ay), (bx, by) = (sides[0].x, sides[0].y), (sides[1].x, sides[1].y)
        way = [(ax + (bx - ax) * t, ay + (by - ay) * t) for t in np.linspace(-1.0, 2.0, 13)]  # through the door
        return away_from(building, here, Pose2D(near.x, near.y, 0.0, here.floor), way, taken=taken)
    return None
