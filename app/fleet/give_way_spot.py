"""Where a robot steps aside to when it makes room for another: a free spot a few metres from it, in
its sight (no wall between), as far as can be from where the other robot is. The fleet's shared
world (app.fleet.sim) and the traffic bench use it, from the poses the robots themselves know.

It tries GIVE_WAY metres in 16 directions; a spot counts as free when the static map leaves the
robot's radius and a margin around it. With `off` (the way the other robot is going: the line it
drives along), spots on that line are worth less: backing off along the other's way only moves the
standoff; beside it (a room's doorway, a wider part) it ends.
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


def away_from(building: Building, here: Pose2D, waiting: Pose2D, off: Sequence[tuple[float, float]] = (),
              reaches: Sequence[float] = GIVE_WAY) -> Pose2D | None:
    """The spot (see above) for a robot at `here` making room for one at `waiting` (None: none free).
    `off`: points along the other robot's way (its path ahead), to be kept clear of."""
    grid = building.floors[here.floor].grid
    static = static_costs(grid, FLEET_NAVIGATION.costmap)
    best, far = None, -math.inf
    for reach in reaches:
        for a in np.linspace(-math.pi, math.pi, 16, endpoint=False):
            x, y = here.x + reach * math.cos(a), here.y + reach * math.sin(a)
            row, col = grid.cell_of(x, y)
            if not (0 <= row < grid.rows and 0 <= col < grid.cols) or static.distance[row, col] < ROOM:
                continue
            steps = np.linspace(0.0, 1.0, int(reach / grid.resolution) + 1)
            rows, cols = zip(*(grid.cell_of(here.x + t * (x - here.x), here.y + t * (y - here.y)) for t in steps))
            if (static.distance[list(rows), list(cols)] < ROOM * 0.5).any():
                continue  # not in sight: a wall between
            gap = math.hypot(x - waiting.x, y - waiting.y)
            if off:
                clear = min(math.hypot(x - px, y - py) for px, py in off)
                gap += 10.0 * min(clear, OFF_THE_WAY)  # clear of the other's way first, then far from it
            if gap > far:
                best, far = Pose2D(x, y, here.theta, here.floor), gap
    return best
