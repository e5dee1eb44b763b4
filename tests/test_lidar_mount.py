"""A lidar mounted off the base's centre (hal.robot_description): the simulation casts from the mount,
and the navigation stack (AMCL-like filter, its global search, costmap) turns its beams into points
through the mount, so the robot knows where it is and where obstacles are. Each check also runs with
the mount ignored, to show that it would fail without it."""

import dataclasses
import math

import numpy as np
import pytest

from hal.interfaces import LidarScan, Pose2D
from hal.nav.costmap import Costmap
from hal.nav.localization import ParticleFilter
from hal.nav.relocalization import GlobalSearch
from hal.robot_description import Mount, RobotDescription, in_base, sensor_pose
from hal.sim import SimBackend, SimConfig, bodies
from hal.sim.raycast import BODY_MASK
from perception.people import detect_people
from world.loader import load_building

LASER = Mount(0.25, 0.12, 0.3, yaw=0.35)  # forward, to the left, turned left
START, TWIN = Pose2D(5.0, 7.5, 0.0, "1"), Pose2D(7.0, 7.5, math.pi, "1")


@pytest.fixture(scope="module")
def world():
    config = SimConfig(lidar_noise=0.0, robot=RobotDescription(laser=LASER))
    backend = SimBackend(load_building("default"), [("a", START), ("twin", TWIN)], 0, lambda event: None, config)
    yield backend
    backend.close()


def unmounted(scan: LidarScan) -> LidarScan:
    return dataclasses.replace(scan, mount=(0.0, 0.0, 0.0))


def test_the_scan_is_cast_from_the_mount_as_pybullet_sees_it(world):
    robot = world.robots[0]
    scan = robot.lidar.scan()
    assert scan.mount == LASER.planar
    floor, origins, directions, lengths = robot.lidar.beams()
    x, y, heading = sensor_pose(START.x, START.y, START.theta, LASER.planar)
    # every ray starts where it leaves the robot's body, on its line through the lidar
    back = origins - directions * robot.lidar.starts[:, None]
    assert np.allclose(back, [x, y]) and np.allclose(np.hypot(origins[:, 0] - START.x, origins[:, 1] - START.y),
                                                     robot.lidar.OFFSET)
    starts, ends = world.world.level_rays(floor, origins, directions, lengths, world.world.config.lidar_height)
    whole = world.world.cast_rays(starts, ends)
    expected = np.where(whole >= 1.0, np.inf, robot.lidar.starts + whole * lengths)
    on_body = world.world.cast_rays(starts, ends, BODY_MASK) < 1.0
    same = np.isclose(scan.ranges, expected, atol=1e-9) | (on_body & np.isclose(scan.ranges, expected, atol=5e-3))
    assert (~same).sum() <= len(same) // 100
    # the twin, 2 m ahead of the base, seen from the lidar where its circle is
    bx, by = in_base(scan.angles, scan.ranges, scan.mount)
    gap = np.hypot(START.x + bx - TWIN.x, START.y + by - TWIN.y)
    assert np.sum(np.abs(gap - bodies.ROBOT_RADIUS) < 0.02) >= 10


def test_the_filter_finds_the_base_through_the_mount(world):
    robot = world.robots[0]
    scan, grid = robot.lidar.scan(), world.world.building.floors["1"].grid
    errors = []
    for seen in (scan, unmounted(scan)):
        f = ParticleFilter(grid, rng=np.random.default_rng(3))
        f.initialise(START, (0.3, 0.3, 0.3))
        for _ in range(8):
            f.correct(seen)
            f.predict(START, START)  # standing: the motion model's floor of noise keeps the particles apart
        pose, _ = f.estimate()
        errors.append((math.hypot(pose.x - START.x, pose.y - START.y), abs(pose.theta - START.theta)))
    (metres, turn), (wrong_metres, wrong_turn) = errors
    assert metres < 0.08 and turn < 0.05, errors
    assert wrong_metres > 0.15 or wrong_turn > 0.2, errors  # ignoring the mount puts the base where the lidar is
    covariance = ParticleFilter(grid).covariance()
    assert np.all(np.linalg.eigvalsh(covariance) > 0)


def test_the_global_search_finds_the_base_through_the_mount(world):
    scan, grid = world.robots[0].lidar.scan(), world.world.building.floors["1"].grid
    search = GlobalSearch(grid, scan.range_max)
    best = search.best(scan)
    assert any(math.hypot(p.x - START.x, p.y - START.y) < 0.3 and abs(p.theta - START.theta) < 0.1
               for p, _ in best[:3]), best[:3]
    assert search.score(scan, START) > best[0][1] - 0.01  # the truth fits as well as any lattice pose
    assert search.score(unmounted(scan), START) < best[0][1] - 0.2  # ignoring the mount, it does not


def test_the_costmap_marks_the_twin_where_it_stands(world):
    robot = world.robots[0]
    scan, grid = robot.lidar.scan(), world.world.building.floors["1"].grid
    near = []
    for seen in (scan, unmounted(scan)):
        costmap = Costmap(grid)
        costmap.update(START.x, START.y, START.theta, seen.angles, seen.ranges, seen.mount)
        row, col = grid.cell_of(TWIN.x, TWIN.y)
        k = int(1.0 / grid.resolution)
        rows, cols = np.nonzero(costmap.obstacles[row - k:row + k + 1, col - k:col + k + 1])
        x = grid.origin[0] + (col - k + cols + 0.5) * grid.resolution
        y = grid.origin[1] + (row - k + rows + 0.5) * grid.resolution
        near.append(np.hypot(x - TWIN.x, y - TWIN.y))
    right, wrong = near
    assert len(right) >= 5 and np.all(np.abs(right - bodies.ROBOT_RADIUS) < 1.5 * grid.resolution + 0.01), right
    assert np.mean(np.abs(wrong - bodies.ROBOT_RADIUS) < 1.5 * grid.resolution + 0.01) < 0.5, wrong


def test_a_robot_with_a_mounted_lidar_drives_and_stays_localized(world):
    robot = world.robots[0]
    goal = Pose2D(10.0, 7.5, 0.0, "1")
    request = robot.navigator.go_to(goal)
    worst = 0.0
    for _ in range(400):
        world.step(0.1)
        truth, believed = world.world.robot_poses["a"], robot.navigator.pose()
        worst = max(worst, math.hypot(truth.x - believed.x, truth.y - believed.y))
        if not request.pending:
            break
    assert request.status == "done", request.reason
    assert worst < 0.2


def test_people_are_found_where_they_are_through_the_mount(world):
    """The people detector turns beams into points from the lidar, not the base: the twin is one body
    where it stands, seen from wherever the robot is; with the mount ignored, walls look like people."""
    scan, grid = world.robots[0].lidar.scan(), world.world.building.floors["1"].grid
    here = world.world.robot_poses["a"]  # wherever the test before drove it
    found = detect_people(scan, here, grid)
    assert len(found) == 1 and math.hypot(found[0].x - TWIN.x, found[0].y - TWIN.y) < 0.1, found
    wrong = detect_people(unmounted(scan), here, grid)
    assert len(wrong) > 1 or math.hypot(wrong[0].x - TWIN.x, wrong[0].y - TWIN.y) > 0.3, wrong
