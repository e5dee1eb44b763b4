"""The navigation stack's parts on small synthetic maps: costmap layers, planners, the controller
getting out of a tight spot, and the particle filter recovering from a wrong initial guess."""

import math

import numpy as np
import pytest

from hal.interfaces import LidarScan, Pose2D, Velocity
from hal.nav.astar import plan_astar
from hal.nav.controller import DWAController
from hal.nav.costmap import FAR, INSCRIBED, Costmap, face_distance
from hal.nav.localization import ParticleFilter
from hal.nav.planner import GridGraph, plan_dijkstra
from hal.sim.base import unicycle
from world.occupancy import OccupancyGrid

RES = 0.05


def room(width: float = 8.0, height: float = 5.0) -> OccupancyGrid:
    """A walled room with a pillar in the middle and a wall across the west half at y = 1."""
    rows, cols = int(height / RES), int(width / RES)
    cells = np.zeros((rows, cols), dtype=np.int8)
    cells[[0, -1], :] = 100
    cells[:, [0, -1]] = 100
    cells[int(2.0 / RES):int(3.0 / RES), int(3.5 / RES):int(4.5 / RES)] = 100  # pillar 3.5-4.5 x 2-3
    cells[int(1.0 / RES), :int(3.0 / RES)] = 100
    return OccupancyGrid(cells, RES, (0.0, 0.0, 0.0))


def ray_cast(grid: OccupancyGrid, pose: Pose2D, angles: np.ndarray, max_range: float = 8.0) -> np.ndarray:
    """Ranges from `pose` to the first blocked cell, marched every quarter cell."""
    steps = np.arange(0.0, max_range, RES / 4)
    a = pose.theta + angles
    x = pose.x + np.cos(a)[:, None] * steps[None, :]
    y = pose.y + np.sin(a)[:, None] * steps[None, :]
    rows = np.clip(np.floor(y / RES).astype(int), 0, grid.rows - 1)
    cols = np.clip(np.floor(x / RES).astype(int), 0, grid.cols - 1)
    hit = grid.blocked[rows, cols]
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(steps) - 1)
    return steps[first]


def test_inflation_keeps_paths_off_walls_and_lidar_marks_then_clears():
    grid = room()
    costmap = Costmap(grid)
    assert costmap.cost_at(np.array([6.0]), np.array([0.2]))[0] == INSCRIBED  # 0.15 m from the wall
    assert costmap.cost_at(np.array([6.0]), np.array([2.5]))[0] == 1.0  # open floor
    assert math.isinf(costmap.cost_at(np.array([4.0]), np.array([2.5]))[0])  # inside the pillar
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.full(360, math.inf)
    ranges[180] = 1.0  # straight ahead of a robot at (1.5, 2.5) facing east: something at (2.5, 2.5)
    costmap.update(1.5, 2.5, 0.0, angles, ranges)
    assert math.isinf(costmap.cost_at(np.array([2.5]), np.array([2.5]))[0])
    assert costmap.distance_at(np.array([2.0]), np.array([2.5]))[0] < 0.5
    ranges[180] = math.inf  # it walked away: the beam passes through
    costmap.update(1.5, 2.5, 0.0, angles, ranges)
    assert not costmap.obstacles.any()
    assert np.array_equal(costmap.cost, costmap.static_cost)


def test_the_obstacle_layer_is_a_distance_transform_of_everything_seen_out_to_far():
    """Computed box by box around the marks (and forgotten where the beams show nothing), the
    distance field equals one transform of the whole floor's walls and marks wherever it is nearer
    than FAR: several things seen apart, then some of them gone."""
    grid = room(16.0, 12.0)
    costmap = Costmap(grid)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    rng = np.random.default_rng(3)
    for step in range(6):
        ranges = np.full(360, math.inf)
        seen = rng.choice(360, size=12, replace=False)
        ranges[seen] = rng.uniform(0.8, 5.5, size=12) if step < 5 else np.inf
        costmap.update(8.0, 6.0, 0.3 * step, angles, ranges)
        every = face_distance(~(grid.blocked | costmap.obstacles), RES)
        layer = costmap.distance
        near = every < FAR
        assert np.allclose(layer[near], every[near], atol=1e-5)
        assert np.all(layer[~near] >= FAR - 1e-5)
    assert not costmap.obstacles.any() and np.array_equal(costmap.cost, costmap.static_cost)


def test_dijkstra_and_astar_agree_and_say_when_there_is_no_path():
    grid = room()
    costmap = Costmap(grid)
    graph = GridGraph(grid, costmap.static_cost)
    start, goal = (1.0, 2.5), (7.0, 2.5)
    dijkstra, astar = plan_dijkstra(graph, costmap, start, goal), plan_astar(costmap, start, goal)
    assert dijkstra.found and astar.found
    assert dijkstra.cost == pytest.approx(astar.cost, rel=1e-6)
    # around the pillar, never through it, and never touching anything
    assert dijkstra.length > 6.0
    assert np.all(costmap.cost_at(dijkstra.points[:, 0], dijkstra.points[:, 1]) < INSCRIBED)
    closed_off = (1.0, 0.5)  # under the wall across the west half: reachable only from the east
    assert plan_dijkstra(graph, costmap, start, closed_off).found
    grid.cells[:int(1.0 / RES), int(3.0 / RES)] = 100  # close the gap
    shut = Costmap(grid)
    for plan in (plan_dijkstra(GridGraph(grid, shut.static_cost), shut, start, closed_off),
                 plan_astar(shut, start, closed_off)):
        assert not plan.found and plan.reason.startswith("no path")
    inside = plan_dijkstra(graph, costmap, start, (4.0, 2.5))
    assert not inside.found and "not in free space" in inside.reason


def test_the_controller_makes_room_before_it_drives_when_touching_a_wall():
    grid = room()
    costmap = Costmap(grid)
    controller = DWAController()
    # 0.31 m from the pillar's west face, facing it; the path leads north past the pillar.
    pose, velocity = Pose2D(3.5 - 0.31, 2.5, 0.0), Velocity()
    path = np.column_stack([np.full(60, 3.0), np.linspace(2.5, 5.0, 60)])
    start = float(costmap.distance_at(np.array([pose.x]), np.array([pose.y]))[0])
    clearances, commands = [], []
    for _ in range(60):
        velocity = controller.command(pose, velocity, path, costmap)
        commands.append(velocity)
        pose = unicycle(pose, velocity.linear, velocity.angular, 0.1)
        clearances.append(float(costmap.distance_at(np.array([pose.x]), np.array([pose.y]))[0]))
    assert commands[0].linear == 0.0  # it turns before it drives: straight on would press on the pillar
    assert min(clearances) >= start - 1e-6  # never closer than it began
    assert clearances[-1] > 0.4 and pose.y > 2.8  # out of the tight spot and on its way north


def test_the_controller_slows_down_near_what_the_lidar_sees_and_the_map_lacks():
    """A person beside the way (who may step into it: the soak run's robot at 0.75 m/s touched a walker
    crossing its path) slows it to `slow_speed`; walls as near do not."""
    grid = room()
    controller = DWAController()
    path = np.column_stack([np.linspace(0.5, 7.5, 140), np.full(140, 4.0)])  # east along y = 4
    pose, fast = Pose2D(1.0, 4.0, 0.0), Velocity(0.75, 0.0)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.full(360, math.inf)
    clear_way = Costmap(grid)
    clear_way.update(pose.x, pose.y, pose.theta, angles, ranges)
    assert controller.command(pose, fast, path, clear_way).linear > 0.6  # 0.6 m from the north wall: full speed
    beside = Costmap(grid)
    ranges[int(np.argmin(np.abs(angles + 1.0)))] = 1.2  # something 1.2 m off, ahead to the right
    beside.update(pose.x, pose.y, pose.theta, angles, ranges)
    assert math.isinf(beside.seen_distance_at(5.0, 4.0, 1.3)) and beside.seen_distance_at(pose.x, pose.y, 1.3) < 1.25
    slow = controller.command(pose, fast, path, beside)
    assert 0.0 < slow.linear <= controller.config.slow_speed + 1e-9


def test_particle_filter_finds_the_robot_from_a_wrong_guess():
    grid = room()
    truth = Pose2D(6.0, 3.5, 0.3)
    pf = ParticleFilter(grid, rng=np.random.default_rng(3))
    pf.initialise(Pose2D(6.35, 3.2, 0.4), std=(0.3, 0.3, 0.2))
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    for _ in range(15):
        scan = LidarScan(angles, ray_cast(grid, truth, angles), 20.0, 0.0)
        pf.predict(truth, truth)
        pf.correct(scan)
    estimate, _ = pf.estimate()
    assert math.hypot(estimate.x - truth.x, estimate.y - truth.y) < 0.1
    assert abs(estimate.theta - truth.theta) < 0.05


def test_a_refresh_after_a_scan_reweighs_only_what_changed_and_matches_a_full_one():
    grid = room()
    costmap = Costmap(grid)
    graph = GridGraph(grid, costmap.static_cost)
    start, goal = (1.5, 2.5), (7.0, 2.5)
    before = plan_dijkstra(graph, costmap, start, goal, 0)
    angles = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    ranges = np.full(360, math.inf)
    ranges[175:186] = 1.5  # a person ahead of the robot
    costmap.update(*start, 0.0, angles, ranges)
    incremental = plan_dijkstra(graph, costmap, start, goal, 1)
    full = GridGraph(grid, costmap.static_cost)
    fresh = plan_dijkstra(full, costmap, start, goal, 1)
    assert np.array_equal(graph.graph.data, full.graph.data)  # the same weights as computed from scratch
    assert incremental.cost == fresh.cost > before.cost  # around the person now
    moved = (1.6, 2.4)  # a new start: the escape region around it moves too
    assert plan_dijkstra(graph, costmap, moved, goal, 1).cost == plan_dijkstra(
        GridGraph(grid, costmap.static_cost), costmap, moved, goal, 1).cost
