"""Scenario: a person steps into the corridor ahead of the robot; it goes around (or waits) and arrives.

Run tick by tick in the simulation of the default building: the robot drives the length of the
first floor's corridor on its own sensing while bob walks out of his office into its way.
"""

import math

from hal.interfaces import Pose2D
from hal.sim import SimBackend
from world.loader import load_building

DT = 0.1


def test_person_steps_into_the_corridor():
    events = []
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(2.0, 7.5, 0.0, "1"))], 4, events.append)
    world, robot = backend.world, backend.robots[0]
    bob = world.people["bob"]
    request = robot.navigator.go_to(Pose2D(33.0, 7.5, 0.0, "1"))

    def step_out():  # bob leaves his office and stands in the middle of the corridor, ahead of the robot
        bob.x, bob.y = 15.0, 7.5

    world.at(3.0, step_out)
    closest, went_around, ticks = math.inf, False, 0
    while request.pending and ticks < 900:
        backend.step(DT)
        ticks += 1
        truth = world.robot_poses["bwibot"]
        gap = math.hypot(truth.x - bob.x, truth.y - bob.y)
        closest = min(closest, gap)
        assert not robot.base.bumped, f"the robot touched something at tick {ticks}"
        if abs(truth.x - bob.x) < 0.5:
            went_around = went_around or abs(truth.y - bob.y) > 0.5
        estimate = robot.navigator.pose()
        assert math.hypot(truth.x - estimate.x, truth.y - estimate.y) < 0.3, f"lost at tick {ticks}"
    assert request.status == "done", request.reason
    truth = world.robot_poses["bwibot"]
    assert math.hypot(truth.x - 33.0, truth.y - 7.5) < 0.35
    assert closest > 0.25 + 0.3  # bob's radius plus the robot's: never touched
    assert went_around  # passed beside him, not through him
    assert ticks < 900 and [e["event"] for e in events if e["kind"] == "nav"][-1] == "arrived"
    backend.close()


def test_no_path_is_a_clear_failure():
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(2.0, 7.5, 0.0, "1"))], 0, lambda e: None)
    robot = backend.robots[0]
    walled_in = robot.navigator.go_to(Pose2D(22.5, 1.5, 0.0, "1"))  # the unused space below the elevator cab
    assert walled_in.status == "failed" and "not in free space" in walled_in.reason
    # Inside the elevator cab, behind its closed door: the map has a doorway there, so the robot
    # sets off, sees the closed door with its lidar, and then finds no way in.
    shut = robot.navigator.go_to(Pose2D(22.5, 4.5, 0.0, "1"))
    for _ in range(600):
        backend.step(DT)
        if not shut.pending:
            break
    assert shut.status == "failed" and "no path" in shut.reason
    truth = backend.world.robot_poses["bwibot"]
    assert truth.y > 6.0 and math.hypot(truth.x - 22.5, truth.y - 6.0) < 6.0  # stopped in the corridor, near it
    upstairs = robot.navigator.go_to(Pose2D(3.0, 7.5, 0.0, "2"))
    assert upstairs.status == "failed" and "take an elevator" in upstairs.reason
    backend.close()


def drive(backend, request, seconds):
    ticks = 0
    while request.pending and ticks < int(seconds / DT):
        backend.step(DT)
        ticks += 1
    return ticks


def test_someone_in_the_doorway_is_waited_for_then_passed():
    events = []
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(3.5, 7.0, 1.5708, "1"))], 0, events.append)
    world, robot = backend.world, backend.robots[0]
    bob = world.people["bob"]
    bob.x, bob.y, bob.floor = 3.5, 9.0, "1"  # in d1_101's doorway, the only way into alice's office
    world.at(6.0, lambda: setattr(bob, "y", 3.0))  # after 6 s he steps back into his own office
    request = robot.navigator.go_to(Pose2D(5.5, 13.0, 1.5708, "1"))  # beside alice, at her desk
    ticks = drive(backend, request, 60.0)
    assert request.status == "done", request.reason
    nav = [(e["event"], e.get("reason", "")) for e in events if e["kind"] == "nav"]
    assert ("blocked", "no path: the goal cannot be reached from the start") in nav
    assert nav[-1][0] == "arrived" and "failed" not in [n for n, _ in nav]
    assert ticks * DT > 6.0  # it waited for him
    backend.close()


def test_someone_who_stays_in_the_doorway_makes_it_fail_after_its_patience():
    events = []
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(3.5, 7.0, 1.5708, "1"))], 0, events.append)
    world, robot = backend.world, backend.robots[0]
    bob = world.people["bob"]
    bob.x, bob.y, bob.floor = 3.5, 9.0, "1"
    request = robot.navigator.go_to(Pose2D(5.5, 13.0, 1.5708, "1"))  # beside alice, at her desk
    ticks = drive(backend, request, 60.0)
    assert request.status == "failed" and request.reason.startswith("blocked: no path")
    assert "10 s" in request.reason and 0 <= ticks * DT - robot.navigator.config.patience < 1.5  # retried every second
    assert [e["event"] for e in events if e["kind"] == "nav"][-3:] == ["blocked", "cleared", "failed"]
    backend.close()


def test_an_obstacle_below_the_lidar_leaves_the_robot_stuck_after_one_escape():
    import pybullet

    from hal.sim import bodies

    events: list[dict] = []
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(2.0, 7.5, 0.0, "1"))], 0, events.append)
    world, robot = backend.world, backend.robots[0]
    # A low box across the corridor (a fallen sign): 0.15 m high, under the lidar at 0.38 m.
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.1, 1.5, 0.075],
                                          physicsClientId=world.client)
    box = pybullet.createMultiBody(0, shape, physicsClientId=world.client)
    bodies.place(world.client, box, *world.to_sim("1", 5.0, 7.5, 0.075))
    request = robot.navigator.go_to(Pose2D(12.0, 7.5, 0.0, "1"))
    ticks = drive(backend, request, 90.0)
    assert request.status == "failed" and request.reason == "stuck: no closer to the goal for 20 s"
    assert robot.base.bumped or world.robot_poses["bwibot"].x < 5.0
    # Stuck once, it backs off (it knows where it is: no relocalization) and tries again; stuck again, it gives up.
    nav = [e for e in events if e["kind"] == "nav" and e["event"] in ("recovery", "recovered", "failed")]
    assert [(e["event"], e.get("recovery")) for e in nav] == [("recovery", "escape"), ("recovered", "escape"),
                                                               ("failed", None)]
    assert nav[0]["fit"] > 0.5 and 40.0 < ticks * DT < 65.0
    backend.close()


def test_a_goal_reached_by_its_position_is_turned_to_without_swinging_back():
    """A fleet robot's next mission began where the last left it: inside office 201, 0.23 m from the
    door's approach pose (in its xy tolerance) and facing away from its yaw, the door closed behind it.
    Turning moves the estimate over the tolerance's edge; latched, the robot goes on turning, then out
    through the door (it swung between turning and driving back for 20 s, its estimate 0.17 m off at the
    end, too far for the doorway: four tries blocked, a fleet's delivery failed)."""
    backend = SimBackend(load_building("default"), [("bwibot", Pose2D(3.508, 9.466, 1.513, "2"))], 0, lambda e: None)
    robot, world = backend.robots[0], backend.world
    world.set_door("d2_201", False)
    request = robot.navigator.go_to(Pose2D(3.5, 9.7, -math.pi / 2, "2"))
    turns, ticks = [], 0
    while request.pending and ticks < 100:
        backend.step(DT)
        ticks += 1
        turns.append(robot.base.odometry().velocity.angular)
    assert request.status == "done", request.reason
    assert ticks < 60  # half a turn at 1 rad/s, and the ramps
    assert all(w <= 1e-9 for w in turns)  # one way round, never back
    world.set_door("d2_201", True)  # and out through the door, as the mission went on
    request = robot.navigator.go_to(Pose2D(3.5, 8.3, -math.pi / 2, "2"))
    while request.pending and ticks < 400:
        backend.step(DT)
        ticks += 1
    assert request.status == "done", request.reason
    backend.close()
