"""Localization in the simulation as a robot meets it: tracking while it drives with a noisy lidar
in a world that is not its map (furniture the map lacks, people), with the recovery (augmented
MCL) off and on, and recovering from a wrong start several metres away on the default building
and on the real map of GDC floor 3.

A wrong start is recovered by relocalizing when the filter notices it is lost, then driving on:
the robot is steered by hand along a path (as someone with a joystick would), since what a mission
does while its robot is lost is the recovery behaviours' job. A start off by exactly the default
building's seven-metre office pitch along its corridor is not noticed until a corridor end is in
view: every beam but a few fits there as well."""

import math
from dataclasses import replace

import numpy as np
import pybullet
import pytest

from hal.interfaces import Pose2D, Velocity, wrap_angle
from hal.nav.astar import plan_astar
from hal.nav.costmap import Costmap
from hal.nav.relocalization import GlobalSearch
from hal.sim import SimBackend, SimConfig, bodies
from tests.conftest import data_set
from world.loader import load_building

GDC_3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"

DT = 0.1
NOISY = SimConfig(lidar_noise=0.03)  # a Hokuyo UST-10LX's accuracy is +-40 mm
FURNITURE = [(6.0, 6.4, 0.6, 0.3), (14.0, 8.6, 0.4, 0.3), (20.0, 6.5, 0.3, 0.3), (28.0, 8.5, 0.8, 0.3),
             (12.5, 7.0, 0.3, 0.2)]  # x, y, half sizes: boxes in the first floor's corridor, not on the map


def furnish(world):
    for x, y, hx, hy in FURNITURE:
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[hx, hy, 0.5],
                                              physicsClientId=world.client)
        bodies.place(world.client, pybullet.createMultiBody(0, shape, physicsClientId=world.client),
                     *world.to_sim("1", x, y, 0.5))


def recovering(navigator):
    navigator.filter.config = replace(navigator.filter.config, alpha_slow=0.001, alpha_fast=0.1)


def error(backend):
    truth, estimate = backend.world.robot_poses["r"], backend.robots[0].navigator.pose()
    return math.hypot(truth.x - estimate.x, truth.y - estimate.y)


def patrol_corridor(backend, seconds):
    """Drive the corridor end to end and back on the navigator; the localization error each tick."""
    robot, errors = backend.robots[0], []
    goals = [Pose2D(33.0, 7.5, 0.0, "1"), Pose2D(3.0, 7.5, math.pi, "1")]
    request, turn = robot.navigator.go_to(goals[0]), 0
    for _ in range(int(seconds / DT)):
        backend.step(DT)
        errors.append(error(backend))
        if not request.pending:
            assert request.status == "done", request.reason
            turn += 1
            request = robot.navigator.go_to(goals[turn % 2])
    return np.array(errors)


def test_tracking_while_driving_with_a_noisy_lidar_past_furniture_and_people_the_map_lacks():
    for recovery in (False, True):
        b = SimBackend(load_building("default"), [("r", Pose2D(10.0, 7.5, 0.0, "1"))], 1, lambda e: None, NOISY)
        furnish(b.world)
        bob = b.world.people["bob"]
        bob.x, bob.y = 24.0, 8.2  # standing in the corridor
        if recovery:
            recovering(b.robots[0].navigator)
        errors = patrol_corridor(b, 150.0)
        pf = b.robots[0].navigator.filter
        assert errors.max() < 0.3 and errors.mean() < 0.08, (recovery, errors.max(), errors.mean())
        assert not pf.lost
        b.close()


def lost_robot(building, truth, believed, events=None, furnished=True):
    """A robot with the recovery on, told it starts at `believed` while it stands at `truth`."""
    b = SimBackend(building, [("r", truth)], 1, (events if events is not None else []).append, NOISY)
    if furnished:
        furnish(b.world)
    recovering(b.robots[0].navigator)
    b.robots[0].navigator.filter.initialise(believed, std=(0.3, 0.3, 0.1))
    return b


def steer_along(backend, waypoints, seconds):
    """Steer the robot by hand (from where it truly is) along a path planned on the map through
    `waypoints`; the localization error at each tick."""
    robot, truth = backend.robots[0], backend.world.robot_poses
    costmap, start, points = Costmap(robot.navigator.costmap.grid), truth["r"], []  # the map's costs alone
    for goal in waypoints:
        plan = plan_astar(costmap, (start.x, start.y), goal)
        assert plan.found, plan.reason
        points += [tuple(p) for p in plan.points[10::10]] + [goal]
        start = Pose2D(*goal, 0.0)
    errors = []
    for _ in range(int(seconds / DT)):
        here = truth["r"]
        while points and math.hypot(points[0][0] - here.x, points[0][1] - here.y) < 0.3:
            points.pop(0)
        if not points:
            break
        turn = wrap_angle(math.atan2(points[0][1] - here.y, points[0][0] - here.x) - here.theta)
        robot.base.set_velocity(Velocity(0.5 if abs(turn) < 0.3 else 0.0, max(-1.0, min(1.0, 2 * turn))))
        backend.step(DT)
        errors.append(error(backend))
    assert not points, "the path was not driven to its end"
    return np.array(errors)


def test_a_filter_that_starts_right_stays_put_and_one_that_starts_wrong_relocalizes_in_place():
    here = Pose2D(10.0, 7.5, 0.0, "1")
    b = lost_robot(load_building("default"), here, here)
    pf, scan = b.robots[0].navigator.filter, b.robots[0].lidar.scan()
    for _ in range(20):
        pf.correct(scan)
    assert not pf.lost and pf.relocalizations == 0  # furniture in view is not being lost
    pf.initialise(Pose2D(10.0, 12.0, 0.0, "1"), std=(0.3, 0.3, 0.1))  # 4.5 m off, in the next room
    for _ in range(10):
        pf.correct(scan)
    assert pf.relocalizations == 1
    for _ in range(10):
        pf.correct(scan)
    assert error(b) < 0.2 and not pf.lost and pf.relocalizations == 1
    b.close()


def test_a_wrong_start_along_the_corridor_is_noticed_and_recovered_while_driving():
    events = []
    b = lost_robot(load_building("default"), Pose2D(4.0, 7.5, 0.0, "1"), Pose2D(8.5, 7.5, 0.0, "1"), events)
    errors = steer_along(b, [(30.0, 7.5)], 80.0)
    assert errors[0] > 4.0
    assert errors[-100:].max() < 0.2  # the last ten seconds
    relocalized = [e for e in events if e.get("event") == "relocalized"]
    assert relocalized and relocalized[0]["robot"] == "r"
    b.close()


@pytest.mark.data("utexas_gdc")
def test_a_wrong_start_on_the_real_gdc_map_recovers_out_of_the_room_and_along_the_corridor():
    for truth, wrong, way in [(Pose2D(9.0, 9.3, 1.5, "3"), Pose2D(4.0, 12.0, 1.5, "3"), [(9.0, 3.0), (3.0, -2.0)]),
                              (Pose2D(-44.0, -4.5, 0.0, "3"), Pose2D(-38.0, -4.5, 0.0, "3"),
                               [(-15.0, -4.5), (-30.0, -4.5)])]:
        b = lost_robot(load_building(GDC_3), truth, wrong, furnished=False)
        errors = steer_along(b, way, 120.0)
        assert errors[0] > 5.0 and errors[-100:].max() < 0.2, (truth, errors[-100:].max())
        assert b.robots[0].navigator.filter.relocalizations >= 1
        b.close()


def test_the_global_search_finds_the_true_pose_among_its_hypotheses():
    building = load_building("default")
    for x, y, theta in [(27.7, 7.3, 2.7), (14.1, 7.8, -2.1), (34.0, 12.4, -1.1), (21.3, 4.3, -0.5), (17.5, 0.6, 0.2)]:
        b = SimBackend(building, [("r", Pose2D(x, y, theta, "1"))], 1, lambda e: None, NOISY)
        b.step(DT)
        search = GlobalSearch(building.floors["1"].grid, 20.0)
        hypotheses = search.best(b.robots[0].lidar.scan())
        assert len(hypotheses) == search.config.hypotheses
        assert any(math.hypot(p.x - x, p.y - y) < 0.5 and abs(wrap_angle(p.theta - theta)) < 0.2
                   for p, _ in hypotheses), (x, y, theta)
        b.close()


def test_a_search_within_a_room_finds_its_places_there_even_when_the_floor_has_better_ones():
    """A room a person named is searched on its own: of a scan full of phantoms, the floor's best places
    may all lie elsewhere (the fault run's robot in l1_110 kept none of them)."""
    building = load_building("default")
    b = SimBackend(building, [("r", Pose2D(4.3, 3.7, 2.0, "1"))], 1, lambda e: None, NOISY)
    b.step(DT)
    search, scan = GlobalSearch(building.floors["1"].grid, 20.0), b.robots[0].lidar.scan()
    rng = np.random.default_rng(3)
    phantoms = np.flatnonzero(rng.random(len(scan.ranges)) < 0.7)  # most beams end short, anywhere
    ranges = scan.ranges.copy()
    ranges[phantoms] = rng.uniform(0.3, 2.0, len(phantoms))
    scan = replace(scan, ranges=ranges)
    in_room = lambda x, y: 0.0 <= x <= 7.0 and 0.0 <= y <= 6.0  # noqa: E731 (l1_110)
    assert not any(in_room(p.x, p.y) for p, _ in search.best(scan)[:3])
    found = search.best(scan, in_room)
    assert len(found) == search.config.hypotheses and all(in_room(p.x, p.y) for p, _ in found)
    assert search.best(scan, in_room) == found  # the room's candidates, kept for the next search
    b.close()


def test_a_relocalization_keeps_only_places_where_the_robot_can_be():
    """A place the scan fits but the robot cannot stand in (a gap too narrow, a pocket the map leaves free)
    is no hypothesis: sent there, the robot could not plan a step (the soak run met it on GDC floor 3)."""
    here = Pose2D(10.0, 7.5, 0.0, "1")
    b = lost_robot(load_building("default"), here, here)
    pf, scan = b.robots[0].navigator.filter, b.robots[0].lidar.scan()
    wall = next((x, y) for x in np.arange(0.0, 40.0, 0.05) for y in (10.0,)
                if not pf.can_be(x, y))  # the navigator told the filter where its planner can start
    assert pf.can_be(here.x, here.y) and not pf.can_be(*wall)
    pf.can_be = lambda x, y: x > 20.0  # as if the west half were nowhere the robot could be
    pf.relocalize(scan)
    assert (pf.particles[:, 0] > 19.0).mean() >= 1 - 0.1 - 1e-9  # all but the share kept where they were
    b.close()


def test_people_crowding_round_a_blocked_robot_do_not_make_it_look_lost():
    """Beams that end in open space short of the map's walls met what the map lacks: the soak run's robot,
    boxed in by walkers on GDC floor 3, scored 0.38 and relocalized to the far end of the floor."""
    from hal.nav.recovery import LOST_FIT
    here = Pose2D(10.0, 7.5, 0.0, "1")
    b = lost_robot(load_building("default"), here, here)
    pf, scan = b.robots[0].navigator.filter, b.robots[0].lidar.scan()
    for _ in range(10):
        pf.correct(scan)
    rng = np.random.default_rng(1)

    def crowded(share: float):
        ranges = scan.ranges.copy()
        k = int(len(ranges) * share)
        start = (len(ranges) - k) // 2
        ranges[start:start + k] = rng.uniform(0.4, 0.9, k)  # people half a metre to a metre ahead
        return replace(scan, ranges=ranges)

    for share in (0.3, 0.5, 0.7):
        assert pf.fit(crowded(share)) > LOST_FIT, share
    # short nearly all round is more like a smaller place than it believes (the soak run again: a wrong
    # relocalization into an open hall, while it stood in a corridor): every beam counts, and it is lost
    assert pf.fit(crowded(0.9)) < LOST_FIT
    for wrong in [Pose2D(10.0, 12.0, 0.0, "1"), Pose2D(10.0, 7.5, 1.0, "1"), Pose2D(30.0, 3.0, 0.0, "1")]:
        pf.initialise(wrong, std=(0.05, 0.05, 0.02))
        assert pf.fit(scan) < LOST_FIT and pf.fit(crowded(0.3)) < LOST_FIT, wrong
    b.close()


def test_the_global_search_scores_in_full_only_poses_that_could_be_among_the_best():
    """The search's bound leaves out poses that cannot reach its best scores: what it finds is what
    scoring every pose of the lattice in full (numpy, as it was first written) finds."""
    building = load_building("default")
    b = SimBackend(building, [("r", Pose2D(27.7, 7.3, 2.7, "1"))], 1, lambda e: None, NOISY)
    b.step(DT)
    search, scan = GlobalSearch(building.floors["1"].grid, 20.0), b.robots[0].lidar.scan()
    angles, ranges, kept = search._beams(scan)
    g, n = search.grid, len(angles)
    full = np.empty((search.config.headings, len(search.rows)), np.float32)
    for h in range(search.config.headings):
        theta = search._heading(h)
        rows = search.rows[:, None] + np.rint(ranges * np.sin(angles + theta) / g.resolution).astype(np.int32)
        cols = search.cols[:, None] + np.rint(ranges * np.cos(angles + theta) / g.resolution).astype(np.int32)
        inside = (rows >= 0) & (cols >= 0) & (rows < g.rows) & (cols < g.cols)
        per_beam = np.where(inside, search.log_field[np.clip(rows, 0, g.rows - 1), np.clip(cols, 0, g.cols - 1)],
                            search.outside)
        full[h] = np.partition(per_beam, n - kept, axis=1)[:, n - kept:].sum(axis=1)
    expected, found = search._distinct(full, kept), search.best(scan)
    # the same scores, best first; where two places score alike to the last bits (offices alike, or a
    # tie at the list's end with a place left out), the sums' rounding may put either first: then both
    # score that in full
    assert np.allclose([s for _, s in found], [s for _, s in expected], rtol=0, atol=1e-6)

    def in_full(pose: Pose2D) -> float:
        xs = g.origin[0] + (search.cols + 0.5) * g.resolution
        ys = g.origin[1] + (search.rows + 0.5) * g.resolution
        i = int(np.argmin(np.hypot(xs - pose.x, ys - pose.y)))
        h = round((pose.theta + math.pi) / (2 * math.pi) * search.config.headings) % search.config.headings
        return float(full[h, i]) / kept

    for (p, s), (q, _) in zip(found, expected):
        assert p == q or (abs(in_full(p) - s) < 1e-6 and abs(in_full(q) - s) < 1e-6), (p, q, s)
    b.close()


def test_a_robot_that_looks_lost_in_a_crowd_searches_the_floor_at_most_once_a_minute():
    """A lidar that sees things the map lacks nearly all round (a crowd: here 300 phantom returns of 360
    for three minutes) makes a robot give up goal after goal with a scan that fits badly. Each give-up
    asking the global search (a second of computing on GDC floor 3) made 100 robots there run 2.4 times
    slower: a robot starts one at most every SEARCH_GAP (a minute), and the turn after it may search once
    more."""
    from hal.nav.floor_maps import FLEET_NAVIGATION
    from hal.sim.faults import make_fault
    crowd = 180.0
    events = []
    b = SimBackend(load_building("default"), [("r", Pose2D(10.0, 7.5, 0.0, "1"))], 0, events.append,
                   SimConfig(navigation=FLEET_NAVIGATION,
                             faults=[make_fault("lidar_spurious", 1.0, {"seconds": crowd, "returns": 300})]))
    navigator, request, sent, searches = b.robots[0].navigator, None, 0, []
    for _ in range(int((crowd + 60.0) / DT)):
        if request is None or not request.pending:  # to and fro along the corridor
            request, sent = navigator.go_to(Pose2D(30.0 if sent % 2 == 0 else 5.0, 7.5, 0.0, "1")), sent + 1
        b.step(DT)
        searches.append(navigator.filter.searches)
    given_up = [e for e in events if e.get("event") in ("failed", "recovery") and e.get("robot") == "r"]
    assert len(given_up) >= 10  # the check was set off again and again
    minute = int(60.0 / DT)  # simulated; searching at each give-up, 4 in one minute
    assert max(searches[i + minute] - searches[i] for i in range(len(searches) - minute)) <= 2
    assert searches[-1] >= 2  # ... and it did search: a lost robot is still looked for
    assert any(e.get("event") == "arrived" for e in events)  # and once the crowd is gone, it drives on
    b.close()
