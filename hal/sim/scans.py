"""Every due lidar of a world cast at once: walls on the floors' grids, robots and people as the
upright capsules they are (`hal.sim.raycast.cast_lidars`), and what else moves (door leaves)
through pybullet.

The lidars of a floor are cast in one compiled call per group of robots, which lets go of the GIL:
the groups run in the threads the robots' navigation steps in. pybullet and each lidar's noise
stay in the calling thread, in the robots' order, so scans are the same however many threads cast.

A lidar that has not moved, with nothing within its reach moved, opened or closed since its last cast,
meets what it met then: its rays are not cast again (a robot standing watch among people far off),
only their noise is drawn afresh, from its own generator as always, so its scans are the same.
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
    reach = float(np.max(length + r0))
    meets = [_what_it_meets(world, lidar, pose, circles, ids, capsules, reach) for lidar, pose in zip(due, poses)]
    cast_again = [i for i, lidar in enumerate(due) if lidar.last_cast is None or lidar.last_cast[0] != meets[i]]
    for i in sorted(set(range(len(due))) - set(cast_again)):
        fractions[i] = due[i].last_cast[1]
    for floor in sorted({poses[i][0] for i in cast_again}):
        grid = world.building.floors[floor].grid
        dx, dy, dz = world.origins[floor]
        rows = np.array([i for i in cast_again if poses[i][0] == floor], dtype=np.int64)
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
    for i in cast_again:
        due[i].last_cast = (meets[i], fractions[i].copy())
    for lidar, f in zip(due, fractions):
        lidar.update(f, world.now)


def _what_it_meets(world: SimWorld, lidar: SimLidar, pose: tuple[str, float, float, float], circles: np.ndarray,
                   ids: np.ndarray, capsules: np.ndarray, reach: float) -> tuple:
    """What a lidar's rays depend on, beside the walls: where it is, and each body that can be within their
    reach (`cast_lidars` and pybullet leave out whatever lies further than that, with a metre to spare),
    where and as what shape it is. Two casts with the same meet the same."""
    if lidar.last_cast is not None and lidar.last_cast[0][0] != pose:
        return (pose,)  # it moved: cast again, and nothing of the bodies is worth comparing
    floor, x, y, _ = pose
    dx, dy, _ = world.origins[floor]
    within = np.hypot(circles[:, 0] - (x + dx), circles[:, 1] - (y + dy)) <= reach + circles[:, 2] + 2.0
    return pose, ids[within].tobytes(), circles[within].tobytes(), capsules[within].tobytes()
