"""Every due lidar of a world cast at once: walls on the floors' grids, robots and people as the
upright capsules they are (`hal.sim.raycast.cast_lidars`), and what else moves (door leaves)
through pybullet.

The lidars of a floor are cast in one compiled call per group of robots, which lets go of the GIL:
the groups run in the threads the robots' navigation steps in. pybullet and each lidar's noise
stay in the calling thread, in the robots' order, so scans are the same however many threads cast.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from hal.sim.raycast import BODY_MASK, cast_lidars
from hal.sim.sensors import SimLidar
from hal.sim.world import SimWorld


def scan_all(world: SimWorld, lidars: Sequence[SimLidar], pool: ThreadPoolExecutor | None, groups: int) -> None:
    """Cast the rays of every lidar that is due and give each its scan."""
    due = [lidar for lidar in lidars if lidar.due(world.now)]
    if not due:
        return
    height = world.config.lidar_height
    circles, ids, capsules = world.bodies_at(height)
    round_ = ~np.isnan(capsules[:, 0])
    others = np.ascontiguousarray(circles[~round_])  # bodies pybullet tests (door leaves)
    at = {int(body): k for k, body in enumerate(ids)}
    # One robot description for the world: every lidar has the same rays, starts and lengths.
    angles, r0, length = due[0].angles, due[0].starts, due[0].lengths
    fractions = np.ones((len(due), len(angles)))
    near = np.zeros((len(due), len(angles)), dtype=np.bool_)
    poses = [lidar.pose() for lidar in due]  # where each lidar is: floor, x, y, heading
    pose_rows = np.array([p[1:] for p in poses], dtype=np.float64)
    own = np.array([at.get(world.robot_bodies[lidar.robot], -1) for lidar in due], dtype=np.int64)
    for floor in sorted({p[0] for p in poses}):
        grid = world.building.floors[floor].grid
        dx, dy, dz = world.origins[floor]
        rows = np.array([i for i, p in enumerate(poses) if p[0] == floor], dtype=np.int64)
        parts = [rows[i::groups] for i in range(groups)] if pool is not None and len(rows) > 1 else [rows]

        def cast(part: np.ndarray) -> None:
            cast_lidars(world.clear[floor], grid.origin[0], grid.origin[1], grid.resolution, np.array([dx, dy]),
                        dz + height, pose_rows, part, angles, r0, length, circles, capsules, own, others,
                        fractions, near)

        if len(parts) > 1:
            list(pool.map(cast, parts))
        else:
            cast(parts[0])
    # What else moves is met before the wall or capsule, along each ray cut there: fractions of fractions.
    tested = list(np.flatnonzero(near.any(axis=1)))
    if tested:
        picks = [np.flatnonzero(near[i]) for i in tested]
        starts, ends = [], []
        for i, pick in zip(tested, picks):
            floor, x, y, heading = poses[i]
            a = heading + angles[pick]
            unit = np.column_stack([np.cos(a), np.sin(a)])
            begin, end = world.level_rays(floor, np.array([x, y]) + unit * r0[pick, None], unit,
                                          length[pick] * fractions[i, pick], height)
            starts.append(begin)
            ends.append(end)
        met = world.cast_rays(np.concatenate(starts), np.concatenate(ends), BODY_MASK)
        offset = 0
        for i, pick in zip(tested, picks):
            fractions[i, pick] *= met[offset:offset + len(pick)]
            offset += len(pick)
    for lidar, f in zip(due, fractions):
        lidar.update(f, world.now)
