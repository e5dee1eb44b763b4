"""The soak's people who do not yield (hal/sim/people.py, world non_yielding): a robot keeps clear of one
crossing its corridor at 1.4 m/s from what its lidar sees of them (hal/nav/people_ahead.py), tick by tick.

The DWA takes the world as standing still: a walker who steps out of a doorway 1.5 m ahead crosses
the robot's line in a second, and a robot that reacts to where she is, not where she is going, is
still in her way when she gets there (a contact; in the seed-0 8-hour soak, four with the robot moving)."""

import math

from hal.interfaces import Pose2D
from hal.nav.people_ahead import PeopleAhead, clusters
from hal.sim import SimBackend, SimConfig, bodies
from hal.sim.safety import SafetyWatch
from world.loader import load_building


def crossing(sets_off: float) -> tuple[SafetyWatch, float, str, list[float]]:
    """The robot drives floor 2's corridor east from (3, 7.5) to (18, 7.5); carol, not yielding, at 1.4 m/s,
    sets off at `sets_off` s from l2_202 through its door, across the corridor and into l2_211 opposite."""
    b = SimBackend(load_building("default"), [("r", Pose2D(3.0, 7.5, 0.0, "2"))], 0, lambda e: None, SimConfig())
    robot, carol = b.robots[0], b.world.people["carol"]
    carol.yields, carol.speed = False, 1.4
    carol.x, carol.y = 10.5, 12.0  # in l2_202, out of the lidar's sight
    watch = SafetyWatch(b)
    request = robot.navigator.go_to(Pose2D(18.0, 7.5, 0.0, "2"))
    gap, speeds = math.inf, []  # body to body; the speeds the robot tracked her at
    for _ in range(500):
        if abs(b.world.now - sets_off) < 0.05:
            carol.walk_to(10.5, 3.0)
            carol.speed = 1.4
        b.step(0.1)
        watch.step()
        pose = b.world.robot_poses["r"]
        gap = min(gap, math.hypot(carol.x - pose.x, carol.y - pose.y) - bodies.ROBOT_RADIUS - bodies.PERSON_RADIUS)
        speeds += [math.hypot(t.vx, t.vy) for t in robot.navigator.people.tracks if abs(t.seen[-1][1] - carol.x) < 0.3]
        if not request.pending:
            break
    b.close()
    return watch, gap, request.status, speeds


def test_a_robot_keeps_clear_of_a_walker_who_crosses_its_corridor_without_yielding_tick_by_tick():
    # out of l2_202's door as the robot, at full speed, is 1.5 m short of her line: reacting to where she
    # stands, it stopped 0.3 m into her way and she walked into it (struck while stopped, closest 0.43 m)
    watch, gap, status, speeds = crossing(7.25)
    assert watch.safety.collisions == 0 and watch.safety.struck_while_stopped == 0, watch.safety.where
    assert gap > 0.1 and status == "done"
    assert speeds and 1.2 < max(speeds) < 1.6  # it tracked her walking, from its scans


def test_people_are_the_clusters_of_returns_the_map_does_not_explain():
    b = SimBackend(load_building("default"), [("r", Pose2D(8.0, 7.5, 0.0, "2"))], 0, lambda e: None, SimConfig())
    carol = b.world.people["carol"]
    carol.x, carol.y = 10.0, 7.6
    b.step(0.2)
    nav = b.robots[0].navigator
    seen = clusters(nav.lidar.scan(), nav.pose(), nav.costmap)
    # the corridor's walls are the map's; carol's front, 2 m ahead, is what is left (its centre on her surface)
    assert len(seen) == 1 and math.dist(seen[0], (10.0, 7.6)) < bodies.PERSON_RADIUS + 0.1
    tracker = PeopleAhead(nav.config.controller.limits)
    tracker.see(nav.lidar.scan(), nav.pose(), nav.costmap)
    assert len(tracker.tracks) == 1 and (tracker.tracks[0].vx, tracker.tracks[0].vy) == (0.0, 0.0)
    b.close()
