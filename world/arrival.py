"""Where a robot sent to a location arrives: the location's most central cell its navigation can reach.

A location's centre (world/rooms.py) is its most central free cell by the map alone; the robot's
navigation may still refuse it (a free patch too narrow for the robot, a room whose doorways the
map leaves narrower than it). Then the most central cell it can reach is where it goes instead,
and a location with no such cell is one it cannot be sent to. Whether a point can be reached is
the navigation's to say (`Navigator.can_reach`), passed in: the world knows no robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from world.building import Building
from world.geometry import Point
from world.rooms import central_cells

CanReach = Callable[[str, float, float], bool]  # (floor, x, y) -> whether navigation can drive there
# Asking the navigation is not free (a millisecond or so on a big floor): the cells tried are at least
# SPACING apart (a robot is wider), and farther apart in a large location, about TRIES of them at most.
SPACING = 0.25  # metres
TRIES = 64
AWAY = 1.0  # metres from a spot found blocked (someone standing there) to the next one tried


def arrival(building: Building, location: str, can_reach: CanReach, blocked: Sequence[Point] = ()) -> Point | None:
    """The point the robot drives to in `location`: its centre if it can reach it, else its most
    central cell it can reach (of a lattice of cells: see SPACING); None when it can reach none.
    Spots within AWAY of a `blocked` one (a goal the navigation found taken) are passed over."""
    loc = building.locations[location]

    def fits(point: Point) -> bool:
        return all(math.dist(point, b) >= AWAY for b in blocked) and can_reach(loc.floor, *point)

    if fits(loc.centre):
        return loc.centre
    floor = building.floors[loc.floor]
    mask = floor.labels == floor.location_names.index(location)
    cells = central_cells(mask, floor.grid)
    step = max(1, round(SPACING / floor.grid.resolution), math.ceil(math.sqrt(len(cells) / TRIES)))
    for row, col in cells:
        if row % step or col % step:
            continue
        point = floor.grid.centre_of(int(row), int(col))
        if fits(point):
            return point
    return None


def arrivals(building: Building, can_reach: CanReach) -> dict[str, Point | None]:
    """The locations (not elevator cabs) whose arrival point is not their centre, with that point, or
    None where the robot can reach no cell of it: for the planner's facts."""
    out: dict[str, Point | None] = {}
    for name, loc in building.locations.items():
        if loc.kind != "elevator" and (point := arrival(building, name, can_reach)) != loc.centre:
            out[name] = point
    return out
