"""HAL contract: what every backend's devices must do. Written once; run against each backend."""

import math

import numpy as np

from hal.interfaces import ArmReading, Hypothesis, Pose2D, Question, Velocity
from hal.request import DONE, FAILED

# -- Base ---------------------------------------------------------------------------------

def test_base_follows_commands_within_its_limits(rig):
    base = rig.robot.base
    start = base.odometry()
    base.set_velocity(Velocity(0.4, 0.0))
    rig.advance(2.0)
    moving = base.odometry()
    assert math.isclose(moving.velocity.linear, 0.4, abs_tol=0.05)
    assert moving.stamp > start.stamp
    assert 0.5 < moving.pose.x - start.pose.x < 0.8  # about 0.4 m/s for 2 s, less the speed-up
    base.set_velocity(Velocity(10.0, 10.0))
    rig.advance(3.0)
    v = base.odometry().velocity
    assert v.linear <= 1.0 and v.angular <= 1.5  # never past the base's own limits
    base.stop()
    rig.advance(2.0)
    v = base.odometry().velocity
    assert v.linear == 0.0 and v.angular == 0.0


# -- Lidar ----------------------------------------------------------------------------------

def test_lidar_sees_the_wall_ahead_come_closer(rig):
    scan = rig.robot.lidar.scan()
    assert np.all(np.diff(scan.angles) > 0) and -math.pi <= scan.angles[0] and scan.angles[-1] < math.pi
    assert scan.ranges.shape == scan.angles.shape and len(scan.ranges) >= 180
    ahead = int(np.argmin(np.abs(scan.angles)))
    left = int(np.argmin(np.abs(scan.angles - math.pi / 2)))
    assert 0.5 < scan.ranges[left] < 2.0  # the corridor's wall, 1.5 m to the left
    first = scan.ranges[ahead]
    rig.robot.base.set_velocity(Velocity(0.5, 0.0))
    rig.advance(3.0)
    rig.robot.base.stop()
    rig.advance(1.0)
    later = rig.robot.lidar.scan()
    assert later.stamp > scan.stamp
    assert later.ranges[ahead] < first - 0.8
    valid = np.isfinite(later.ranges)
    assert np.all(later.ranges[valid] <= later.range_max + 0.1)


# -- Camera ---------------------------------------------------------------------------------

def test_camera_gives_rgb_and_metric_depth(rig):
    k = rig.robot.camera.intrinsics
    image = rig.robot.camera.capture()
    assert image.rgb.shape == (k.height, k.width, 3) and image.rgb.dtype == np.uint8
    assert image.depth.shape == (k.height, k.width)
    # turned to the right, facing the corridor wall 1.5 m away: the centre of the image is that wall
    rig.robot.base.set_velocity(Velocity(0.0, -0.5))
    while rig.robot.base.odometry().pose.theta > -math.pi / 2 + 0.03:
        rig.advance(0.1)
    rig.robot.base.stop()
    rig.advance(1.0)
    image = rig.robot.camera.capture()
    lidar = rig.robot.lidar.scan()
    ahead = lidar.ranges[int(np.argmin(np.abs(lidar.angles)))]
    centre = float(image.depth[k.height // 2, k.width // 2])
    forward, _ = rig.robot.camera.mount
    lidar_forward = lidar.mount[0]  # both distances from the base's centre: the mounts differ
    assert 1.0 < ahead < 2.0 and abs(centre + forward - (ahead + lidar_forward)) < 0.15
    assert image.rgb.std() > 5  # not a blank picture


# -- Door sensor ---------------------------------------------------------------------------

def test_doors_in_sight_are_known_and_others_are_not(rig):
    assert rig.robot.doors.state(rig.near_door) == "closed"
    assert rig.robot.doors.state(rig.far_door) == "unknown"


# -- Voice and screen ------------------------------------------------------------------------

def test_asking_a_person_near_to_open_a_door(rig):
    request = rig.robot.screen.ask(Question("Could you open the lab door?", "open_door", rig.near_door), 30.0)
    assert request.pending
    rig.wait_for(request)
    assert request.status == DONE and request.result == "yes"
    rig.advance(10.0)
    assert rig.robot.doors.state(rig.near_door) == "open"


def test_voice_answers_come_as_scored_hypotheses(rig):
    rig.robot.voice.say("Hello, I am a robot.")
    request = rig.wait_for(rig.robot.voice.ask(Question("Where is ann?", "where_is", rig.helper), 20.0))
    assert request.status == DONE
    assert request.result and all(isinstance(h, Hypothesis) and 0.0 <= h.score <= 1.0 for h in request.result)
    assert request.result[0].text == "l1_cor"
    silence = rig.wait_for(rig.robot.voice.listen(2.0))
    assert silence.status == FAILED


def test_screen_shows_and_a_question_nobody_can_answer_times_out(rig):
    rig.robot.screen.show("On my way")
    unanswerable = rig.wait_for(rig.robot.screen.ask(Question("Pick a colour", "choice", "", ("red", "blue")), 5.0))
    assert unanswerable.status == FAILED and unanswerable.reason


# -- Arm --------------------------------------------------------------------------------------

def test_arm_explores_an_object_within_reach(rig):
    arm = rig.robot.arm
    assert rig.wait_for(arm.grasp()).status == FAILED  # nothing reached yet
    reached = rig.wait_for(arm.reach(rig.reachable))
    assert reached.status == DONE and isinstance(reached.result, ArmReading)
    grasp = rig.wait_for(arm.grasp()).result
    lift = rig.wait_for(arm.lift()).result
    assert grasp.forces.shape == (6,) and grasp.joints.ndim == 1 and len(grasp.joints) >= 2
    assert lift.forces[2] < -0.1  # the weight of what it holds
    assert rig.wait_for(arm.drop()).status == DONE
    press = rig.wait_for(arm.press()).result
    assert press.forces[2] > 0
    assert rig.wait_for(arm.reach(rig.unreachable)).status == FAILED


# -- Elevator ---------------------------------------------------------------------------------

def test_elevator_call_and_ride(rig):
    lift = rig.robot.elevator
    assert rig.wait_for(lift.ride(rig.elevator, rig.there)).status == FAILED  # not in the cab
    called = rig.wait_for(lift.call(rig.elevator, rig.here))
    assert called.status == DONE and called.result == rig.here
    rig.place_in_elevator()
    ride = rig.wait_for(lift.ride(rig.elevator, rig.there))
    assert ride.status == DONE and ride.result == rig.there
    scan = rig.robot.lidar.scan()
    rig.advance(0.2)
    assert rig.robot.lidar.scan().stamp > scan.stamp
    assert rig.wait_for(lift.call(rig.elevator, "9")).status == FAILED


# -- Battery --------------------------------------------------------------------------------

def test_battery_drains_while_the_robot_drives_away_from_a_charger(rig):
    battery = rig.robot.battery
    rig.advance(1.0)
    start = battery.level()
    assert 0.0 < start <= 100.0 and not battery.charging()
    rig.robot.base.set_velocity(Velocity(0.5, 0.0))
    rig.advance(3.0)
    rig.robot.base.stop()
    rig.advance(2.0)
    assert battery.level() < start and not battery.charging()


# -- Navigator --------------------------------------------------------------------------------

def test_navigator_goes_to_a_pose_and_reports_progress(rig):
    nav = rig.robot.navigator
    start = nav.pose()
    goal = Pose2D(start.x - 3.0, start.y, start.theta, start.floor)
    request = nav.go_to(goal)
    rig.advance(1.0)
    first = request.feedback["distance_left"]
    rig.wait_for(request, 40.0)
    assert request.status == DONE
    here = nav.pose()
    assert math.hypot(here.x - goal.x, here.y - goal.y) < 0.3 and first > 2.0
    rig.advance(1.0)  # the base brakes within its deceleration limit
    assert rig.robot.base.odometry().velocity.linear == 0.0


def test_navigator_cancel_and_impossible_goals(rig):
    nav = rig.robot.navigator
    start = nav.pose()
    request = nav.go_to(Pose2D(start.x - 6.0, start.y, start.theta, start.floor))
    rig.advance(2.0)
    nav.cancel()
    assert request.status == "cancelled"
    rig.advance(2.0)
    assert rig.robot.base.odometry().velocity.linear == 0.0
    inside_wall = nav.go_to(Pose2D(start.x, start.y + 50.0, 0.0, start.floor))
    rig.wait_for(inside_wall, 5.0)
    assert inside_wall.status == FAILED and inside_wall.reason
