"""The simulated world: several robots with their own HAL, people on their routes, determinism."""

import math

import numpy as np
import pytest

from hal.interfaces import Pose2D, Question, Velocity
from hal.sim import SimBackend, SimConfig, bodies
from hal.sim.people import PeopleConfig
from hal.sim.raycast import BODY_MASK, capsule_fractions
from perception.doors import DoorPerception, see_doors
from tests.conftest import data_set
from world.loader import load_building


def backend(robots, seed=0, events=None):
    return SimBackend(load_building("default"), robots, seed, (events if events is not None else []).append)


def step(b, seconds):
    for _ in range(int(round(seconds / 0.1))):
        b.step(0.1)


def test_robots_see_and_block_each_other():
    b = backend([("a", Pose2D(5.0, 7.5, 0.0, "1")), ("b", Pose2D(8.0, 7.5, math.pi, "1"))])
    a, other = b.robots
    ahead = int(np.argmin(np.abs(a.lidar.scan().angles)))
    # b's near side: 3 m minus its radius, from a's lidar (mounted ahead of its centre)
    assert abs(a.lidar.scan().ranges[ahead] - (2.7 - a.lidar.mount[0])) < 0.1
    a.base.set_velocity(Velocity(0.5, 0.0))
    step(b, 8.0)
    assert a.base.bumped
    gap = b.world.robot_poses["b"].x - b.world.robot_poses["a"].x
    assert 0.6 <= gap < 0.7  # they touch, they do not overlap
    assert other.base.odometry().pose == Pose2D(0.0, 0.0, 0.0, "1")  # b felt nothing: it was not driving
    b.close()


def test_each_robot_has_its_own_devices():
    b = backend([("a", Pose2D(3.0, 7.5, 0.0, "1")), ("b", Pose2D(30.0, 7.5, 0.0, "1"))])
    a, other = b.robots
    for robot in b.robots:
        see_doors(robot, b.world.building)
    assert a.doors.state("d1_101") == "open" and other.doors.state("d1_101") == "unknown"
    assert other.doors.state("d1_104") == "open"
    a.base.set_velocity(Velocity(0.3, 0.0))
    step(b, 1.0)
    assert a.base.odometry().velocity.linear > 0 and other.base.odometry().velocity.linear == 0
    b.close()


def test_people_walk_their_routes_through_doors():
    b = backend([])
    dan = b.world.people["dan"]
    seen = set()
    for _ in range(600):
        b.step(0.1)
        seen.add(b.world.person_location("dan"))
    assert {"l2_cor", "l2_lab", "l2_210"} <= seen and dan.floor == "2"
    b.close()


def test_a_walker_a_robot_blocks_waits_then_turns_back():
    """People wait for a robot in their way, but not for ever: the soak run's robot on GDC floor 3 stood
    in a corridor between four walkers, each waiting for the others, for 17 minutes."""
    from hal.sim.people import GIVE_WAY_AFTER
    b = backend([("r", Pose2D(21.5, 7.9, 0.0, "2"))])  # on dan's way along the corridor to the lab
    dan, robot = b.world.people["dan"], b.world.robot_poses["r"]
    gap = []
    for _ in range(900):
        b.step(0.1)
        gap.append(math.hypot(dan.x - robot.x, dan.y - robot.y))
    gap = np.array(gap)
    waited = np.flatnonzero(np.abs(np.diff(gap)) < 1e-9)  # steps he stood still
    assert len(waited) and gap[waited[0]] < 1.0  # he came up to the robot and stopped
    stood = np.split(waited, np.flatnonzero(np.diff(waited) > 1) + 1)[0]
    assert GIVE_WAY_AFTER - 0.2 <= len(stood) * 0.1 <= GIVE_WAY_AFTER + 0.2  # then gave up waiting
    assert gap[stood[-1] + 30] > gap[stood[-1]] + 2.0  # and walked back the way he came
    b.close()


def test_people_answer_where_their_office_neighbour_usually_is():
    events = []
    config = SimConfig(people=PeopleConfig(error_rate=0.0))
    b = SimBackend(load_building("default"), [("r", Pose2D(3.0, 11.0, 0.0, "1"))], 0, events.append, config)
    request = b.robots[0].screen.ask(Question("Where is bob?", "where_is", "bob"), 10.0)
    step(b, 3.0)
    assert request.result == "l1_110"
    said = [e for e in events if e["kind"] == "person"]
    assert said == [{"kind": "person", "person": "alice", "robot": "r", "says": "l1_110"}]
    b.close()


def test_same_seed_same_world():
    def run(seed):
        events = []
        b = backend([("a", Pose2D(5.0, 7.5, 0.0, "1"))], seed, events)
        b.robots[0].base.set_velocity(Velocity(0.5, 0.2))
        step(b, 5.0)
        scan, odom = b.robots[0].lidar.scan().ranges.copy(), b.robots[0].base.odometry()
        b.close()
        return scan, odom

    s1, o1 = run(1)
    s2, o2 = run(1)
    s3, o3 = run(2)
    assert np.array_equal(s1, s2) and o1 == o2
    assert not np.array_equal(s1, s3) and o1 != o3


def test_level_rays_meet_an_upright_capsule_where_the_plane_cuts_it():
    """Straight at a capsule, in its straight part and through its cap; past it, away from it, from inside."""
    centres = np.array([[2.0, 0.0]])
    capsule = np.array([[0.5, 0.2, 0.3]])  # centre z, half straight part, radius
    starts = np.array([[0.0, 0.0], [2.0, -3.0], [0.0, 0.5], [3.0, 0.0], [2.1, 0.0]])
    directions = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    reach = np.full(5, 4.0)
    straight = capsule_fractions(starts, directions, reach, 0.6, centres, capsule)
    assert math.isclose(straight[0], 1.7 / 4.0, rel_tol=1e-12) and math.isclose(straight[1], 2.7 / 4.0, rel_tol=1e-12)
    assert list(straight[2:]) == [1.0, 1.0, 1.0]  # passes beside, points away, starts inside
    cap = capsule_fractions(starts[:1], directions[:1], reach[:1], 0.2, centres, capsule)  # 0.1 into the cap
    assert math.isclose(cap[0], (2.0 - math.sqrt(0.3 ** 2 - 0.1 ** 2)) / 4.0, rel_tol=1e-12)
    assert capsule_fractions(starts[:1], directions[:1], reach[:1], 1.2, centres, capsule)[0] == 1.0  # above it
    assert capsule_fractions(starts[:1], directions[:1], np.array([1.0]), 0.6, centres, capsule)[0] == 1.0  # short


@pytest.mark.data("utexas_gdc")
def test_lidar_scans_match_pybullet_ray_tests_of_the_whole_scene():
    """The lidar walks the map's grid for the walls and asks pybullet only about what moves: the same
    ranges as pybullet's own ray tests against every body, walls included (GDC floor 3, real map),
    but for rays that graze a wall's corner."""
    building = load_building(str(data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"))
    grid = building.floors["3"].grid
    rng = np.random.default_rng(4)
    free = np.argwhere(~grid.blocked)
    robots = []
    while len(robots) < 12:  # scattered, and a pair close enough to see each other
        row, col = free[rng.integers(len(free))]
        x, y = grid.centre_of(int(row), int(col))
        if grid.blocked[row - 8:row + 9, col - 8:col + 9].any():
            continue
        robots.append((f"r{len(robots)}", Pose2D(x, y, float(rng.uniform(-3, 3)), "3")))
        if len(robots) == 1:
            robots.append(("twin", Pose2D(x + 1.5, y, 0.0, "3")))
    backend = SimBackend(building, robots, 0, lambda event: None, SimConfig(lidar_noise=0.0))
    met, rays, differ = 0, 0, 0
    for robot in backend.robots:
        floor, origins, directions, length = robot.lidar.beams()
        starts, _ = backend.world.level_rays(floor, origins, directions, length, backend.world.config.lidar_height)
        ends = starts.copy()
        ends[:, :2] += directions * length[:, None]
        whole = backend.world.cast_rays(starts, ends)  # pybullet alone, every body
        expected = np.where(whole >= 1.0, np.inf, robot.lidar.starts + whole * length)
        ranges = robot.lidar.scan().ranges
        # pybullet counts a ray that grazes a wall's corner (within 0.1 mm of it) as a hit; the grid does
        # not. Robots and people are met exactly (capsules cut by the plane); pybullet's convex ray cast
        # finds them within its GJK tolerance, a few millimetres.
        on_body = backend.world.cast_rays(starts, ends, BODY_MASK) < 1.0
        same = np.isclose(ranges, expected, rtol=0.0, atol=1e-9) | (on_body & np.isclose(ranges, expected, atol=5e-3))
        rays, differ = rays + len(ranges), differ + int((~same).sum())
        if robot.name == "r0":  # the twin's near side, from where the lidar sits (off the base centre)
            twin = dict(robots)["twin"]
            _, lx, ly, _ = robot.lidar.pose()
            gap = math.hypot(twin.x - lx, twin.y - ly) - bodies.ROBOT_RADIUS
            met += int(np.sum(np.abs(ranges - gap) < 0.02))
    assert differ <= rays // 500, (differ, rays)
    assert met > 0  # r0 sees its twin, a body pybullet found
    backend.close()


def test_an_actor_walking_at_a_standing_robot_stops_short_and_the_watch_sees_how_close():
    from hal.sim.humans.director import ActivityConfig
    from hal.sim.safety import SafetyWatch

    robot = Pose2D(3.5, 8.0, 0.0, "1")
    config = SimConfig(activities=ActivityConfig(scenes=[(0.0, "side_pass")]))
    b = SimBackend(load_building("default"), [("r", robot)], 0, [].append, config)
    watch = SafetyWatch(b)
    b.step(0.1)
    actor = b.world.director.actor
    actor.y, actor.heading = robot.y, math.pi  # straight at the robot instead of past it
    gaps = []
    for _ in range(60):
        b.step(0.1)
        watch.step()
        gaps.append(math.hypot(actor.x - robot.x, actor.y - robot.y) - bodies.ROBOT_RADIUS - bodies.PERSON_RADIUS)
    assert actor.x > robot.x and 0.0 <= min(gaps) < 0.1  # within a hand's breadth, never touching
    assert watch.safety.collisions == 0 and watch.safety.person_m <= min(gaps) + 1e-9  # the watch counts actors
    for _ in range(20):  # held back, the scene still ends by its clock
        b.step(0.1)
    assert b.world.director.actor is None
    b.close()


def test_a_door_is_closed_by_its_flat_leaf_not_by_someone_standing_in_its_doorway():
    """From d2_201's corridor side: the closed leaf's returns all lie on the doorway's line (closed);
    a robot or a person standing in the open doorway stops the beams too, but at depths a round body
    gives, or lets some by: 'unknown', never 'closed' (a fleet robot behind one waiting in a doorway
    asked for an open door to be opened, waited for nobody, and gave up its errand)."""
    building = load_building("default")
    door, side = building.doors["d2_201"], building.doors["d2_201"].approach["l2_cor"]

    def seen(door_open: bool, robot_at: float | None = None, carol_at: float | None = None) -> str:
        robots = [("a", Pose2D(side.x, side.y, side.theta, "2"))]
        robots += [("b", Pose2D(3.5, robot_at, -math.pi / 2, "2"))] if robot_at is not None else []
        backend = SimBackend(building, robots, 0, lambda e: None)
        backend.world.set_door(door.name, door_open)
        if carol_at is not None:
            carol = backend.world.people["carol"]
            carol.x, carol.y, carol.floor = 3.5, carol_at, "2"
        backend.step(0.2)
        robot = backend.robots[0]
        state = DoorPerception(building, robot.lidar, robot.navigator.pose).state(door.name)
        backend.close()
        return state

    assert seen(False) == "closed" and seen(True) == "open"
    assert [seen(True, robot_at=y) for y in (9.0, 9.3)] == ["unknown", "unknown"]
    assert [seen(True, carol_at=y) for y in (9.0, 9.25)] == ["unknown", "unknown"]
