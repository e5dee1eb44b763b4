"""What the simulation leaves out to run faster must not change what it gives: a lidar whose rays are
not cast again (it stood still, nothing near it moved) scans as one cast afresh every tick; the beams
the lost-robot check walks end short exactly as a numpy grid of them says."""

import math

import numpy as np

from hal.interfaces import Pose2D, Velocity
from hal.nav.scan_fit import SHORT_MARGIN, _crosses
from hal.sim import SimBackend
from world.loader import load_building


def twins():
    """Two worlds alike: robot a stands, b drives up to it and stops, the building's people walk."""
    robots = [("a", Pose2D(5.0, 7.5, 0.0, "1")), ("b", Pose2D(12.0, 7.5, math.pi, "1"))]
    return [SimBackend(load_building("default"), robots, 3, lambda event: None) for _ in range(2)]


def test_a_lidar_not_cast_again_scans_as_one_cast_every_tick():
    reused, fresh = twins()
    kept = 0
    for tick in range(300):
        for world in (reused, fresh):
            world.robots[1].base.set_velocity(Velocity(0.5, 0.0) if 50 <= tick < 100 else Velocity())
        before = [robot.lidar.last_cast for robot in reused.robots]
        for robot in fresh.robots:
            robot.lidar.last_cast = None  # cast afresh, whatever it met before
        reused.step(0.1)
        fresh.step(0.1)
        kept += sum(robot.lidar.last_cast is last for robot, last in zip(reused.robots, before))
        for a, b in zip(reused.robots, fresh.robots):
            assert np.array_equal(a.lidar.scan().ranges, b.lidar.scan().ranges), (tick, a.name)
    assert reused.world.robot_poses == fresh.world.robot_poses
    assert kept > 300  # most scans of the standing robots were not cast again
    for world in (reused, fresh):
        world.close()


def test_beams_walked_one_by_one_end_short_as_the_grid_of_them_says():
    grid = next(iter(load_building("default").floors.values())).grid
    rng = np.random.default_rng(1)
    free = np.argwhere(grid.cells == 0)
    seen = np.zeros(2, dtype=int)  # beams that crossed a wall, and beams that did not
    for _ in range(200):
        row, col = free[rng.integers(len(free))]
        x = grid.origin[0] + (col + rng.random()) * grid.resolution
        y = grid.origin[1] + (row + rng.random()) * grid.resolution
        heading = rng.uniform(-math.pi, math.pi, 60)
        ranges = rng.uniform(0.3, 12.0, 60)
        steps = np.arange(0.0, float(ranges.max()), grid.resolution)
        cols = np.floor((x + np.cos(heading)[:, None] * steps - grid.origin[0]) / grid.resolution).astype(np.int64)
        rows = np.floor((y + np.sin(heading)[:, None] * steps - grid.origin[1]) / grid.resolution).astype(np.int64)
        inside = (rows >= 0) & (cols >= 0) & (rows < grid.rows) & (cols < grid.cols)
        wall = np.ones(rows.shape, dtype=bool)
        wall[inside] = grid.cells[rows[inside], cols[inside]] != 0
        expected = (wall & (steps[None, :] < (ranges - SHORT_MARGIN)[:, None])).any(axis=1)
        walked = _crosses(grid.cells, np.cos(heading), np.sin(heading), steps, ranges - SHORT_MARGIN, x, y,
                          float(grid.origin[0]), float(grid.origin[1]), float(grid.resolution))
        assert np.array_equal(walked, expected)
        seen += expected.sum(), (~expected).sum()
    assert seen.min() > 1000  # both kinds, many times
