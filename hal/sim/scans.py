"""Every due lidar of a world cast at once: walls on the floors' grids, robots and people as the
upright capsules they are, and what else moves (door leaves) through pybullet.

The compiled parts let go of the GIL, so groups of lidars are cast in the threads the robots'
navigation steps in; pybullet and each lidar's noise stay in the calling thread, in the robots'
order, so scans are the same however many threads cast them.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from hal.sim.raycast import BODY_MASK, capsule_fractions, may_meet
from hal.sim.sensors import SimLidar
from hal.sim.world import SimWorld


@dataclass
class Bodies:
    """What moves in the lidars' planes: bounding circles (x, y, radius), ids, and for the upright
    capsules among them (robots, people) their (centre z, half straight part, radius), NaN for others."""

    circles: np.ndarray
    ids: np.ndarray
    capsules: np.ndarray

    @property
    def round(self) -> np.ndarray:
        return ~np.isnan(self.capsules[:, 0])


@dataclass
class Cast:
    """One lidar's rays: fractions of their length to the first wall or capsule, and the rays (in
    the simulation's frame, cut there) that pass near another body, for pybullet."""

    fractions: np.ndarray
    pick: np.ndarray
    starts: np.ndarray
    ends: np.ndarray


def cast(world: SimWorld, lidar: SimLidar, bodies: Bodies) -> Cast:
    floor, origins, directions, length = lidar.beams()
    height = world.config.lidar_height
    walls, s, _ = world.cast_beams(floor, origins, directions, length, height)
    others = bodies.ids != world.robot_bodies[lidar.robot]
    mine = others & bodies.round
    walls *= capsule_fractions(s[:, :2], directions, length * walls, float(s[0, 2]), bodies.circles[mine],
                               bodies.capsules[mine])
    pick = np.flatnonzero(may_meet(s[:, :2], directions, length * walls, bodies.circles[others & ~bodies.round]))
    ends = s[pick].copy()
    ends[:, :2] += directions[pick] * (length * walls[pick])[:, None]
    return Cast(walls, pick, s[pick], ends)


def scan_all(world: SimWorld, lidars: Sequence[SimLidar], pool: ThreadPoolExecutor | None, groups: int) -> None:
    """Cast the rays of every lidar that is due and give each its scan."""
    due = [lidar for lidar in lidars if lidar.due(world.now)]
    if not due:
        return
    bodies = Bodies(*world.bodies_at(world.config.lidar_height))
    if pool is None or groups < 2 or len(due) < 2:
        casts = [cast(world, lidar, bodies) for lidar in due]
    else:
        parts = list(pool.map(lambda part: [cast(world, lidar, bodies) for lidar in part],
                              [due[i::groups] for i in range(groups)]))
        casts = [None] * len(due)
        for i, part in enumerate(parts):
            casts[i::groups] = part
    # What else moves is met before the wall or capsule, along each ray cut there: fractions of fractions.
    met = world.cast_rays(np.concatenate([c.starts for c in casts]), np.concatenate([c.ends for c in casts]),
                          BODY_MASK)
    offset = 0
    for lidar, c in zip(due, casts):
        c.fractions[c.pick] *= met[offset:offset + len(c.pick)]
        offset += len(c.pick)
        lidar.update(c.fractions, world.now)
