"""move_base as a ROS user meets it (issue 43), on `bwi sim serve`, with ROS's own libraries in this
process (actionlib's SimpleActionClient, rospy.ServiceProxy, tf2_ros) against the real rosmaster: a
goal in `odom` reaches its place; a new goal preempts the old one (PREEMPTED seen by its client);
`move_base_simple/goal` moves the robot; make_plan's path runs from the start to the goal in `map`;
clear_costmaps forgets what the lidar marked, as the global costmap (costmap_2d's values) shows; and
the ROS navigator's planning (hal.ros.planning, what Nav2's trees use) over those services.

One served world for the module (the robot in the ground floor's corridor of the default building,
at alice's door); each test goes on from where the last left the robot. Waits are on conditions,
with limits."""

from __future__ import annotations

import math
import threading

import pytest

from tests.ros_support import process_master, ros_or_skip, serve, stop, wait_until

ros_or_skip()

import actionlib  # noqa: E402  (ROS is on the path once hal.ros is imported: tests.ros_support did)
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from actionlib_msgs.msg import GoalStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, TransformStamped  # noqa: E402
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from nav_msgs.msg import Odometry as OdometryMsg  # noqa: E402
from nav_msgs.srv import GetPlan, GetPlanRequest  # noqa: E402
from std_srvs.srv import Empty  # noqa: E402

from hal.interfaces import Pose2D  # noqa: E402
from hal.ros import messages as m  # noqa: E402
from hal.ros.clock import RosClock  # noqa: E402
from hal.ros.config import RosConfig  # noqa: E402
from hal.ros.node import node  # noqa: E402
from hal.ros.planning import MoveBasePlanning  # noqa: E402
from hal.serve.move_base import in_map  # noqa: E402

RATE = "4"  # the served simulation's pace: times real time
CORRIDOR_Y = 7.5  # the ground floor's corridor runs east-west along y = 7.5 m
START = (3.5, 8.0)  # in the corridor, at the door of alice's office (room 101), facing it
ALICE = (3.525, 12.025)  # she stands in her office
DRIVE_LIMIT = 120.0  # wall seconds a short drive may take on a loaded machine
ARRIVED = 0.35  # metres: move_base's goal tolerance (0.25) and a little localization


class Robot:
    """What a ROS user has of the served robot: its estimate, odometry and tf."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.amcl: PoseWithCovarianceStamped | None = None
        self.odom: OdometryMsg | None = None
        self.subscribers = [rospy.Subscriber("amcl_pose", PoseWithCovarianceStamped, self._on_amcl),
                            rospy.Subscriber("odom", OdometryMsg, self._on_odom)]
        self.tf = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.tf)
        self.move_base = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert self.move_base.wait_for_server(rospy.Duration(30)), "no move_base action server"

    def close(self) -> None:
        """Leave the process's node as it was found (later modules serve worlds of their own on it)."""
        for subscriber in self.subscribers:
            subscriber.unregister()
        self.listener.unregister()
        self.move_base.action_client.stop()

    def _on_amcl(self, msg: PoseWithCovarianceStamped) -> None:
        with self.lock:
            self.amcl = msg

    def _on_odom(self, msg: OdometryMsg) -> None:
        with self.lock:
            self.odom = msg

    def where(self) -> tuple[float, float]:
        """Where the robot believes it is, in map."""
        wait_until(lambda: self.amcl is not None, 30, "amcl_pose")
        with self.lock:
            p = self.amcl.pose.pose.position
        return p.x, p.y

    def odometry(self) -> tuple[float, float]:
        wait_until(lambda: self.odom is not None, 30, "odom")
        with self.lock:
            p = self.odom.pose.pose.position
        return p.x, p.y

    def map_to_odom(self):
        wait_until(lambda: self.tf.can_transform("odom", "map", rospy.Time(0)), 30, "tf map -> odom")
        return self.tf.lookup_transform("odom", "map", rospy.Time(0)).transform  # map points into odom

    def near(self, xy: tuple[float, float]) -> bool:
        return math.dist(self.where(), xy) <= ARRIVED


def goal_in(frame: str, x: float, y: float, yaw: float = 0.0) -> PoseStamped:
    target = PoseStamped()
    target.header.frame_id = frame
    target.pose.position.x, target.pose.position.y = x, y
    target.pose.orientation = m.quaternion_of(yaw)
    return target


def in_odom(transform, x: float, y: float) -> tuple[float, float]:
    """A map point in odom, by the map -> odom transform tf gives (a rotation about z and a shift)."""
    yaw = m.yaw_of(transform.rotation)
    c, s = math.cos(yaw), math.sin(yaw)
    return c * x - s * y + transform.translation.x, s * x + c * y + transform.translation.y


@pytest.fixture(scope="module")
def robot():
    master = process_master()
    served = serve(master, "--robot", f"bwibot@{START[0]},{START[1]},{math.pi / 2},1", "--rate", RATE)
    try:
        node(RosConfig())
        user = Robot()
        yield user
        user.close()
    finally:
        stop(served)


def marked_near(costmap: OccupancyGrid, xy: tuple[float, float], within: float) -> int:
    """Cells of the costmap within `within` metres of `xy` where the robot's body would touch (99 and up)."""
    info, count = costmap.info, 0
    k = int(within / info.resolution)
    col0 = int((xy[0] - info.origin.position.x) / info.resolution)
    row0 = int((xy[1] - info.origin.position.y) / info.resolution)
    for row in range(row0 - k, row0 + k + 1):
        for col in range(col0 - k, col0 + k + 1):
            count += costmap.data[row * info.width + col] >= 99
    return count


def test_clear_costmaps_forgets_what_the_lidar_marked(robot):
    """Alice stands in her office, seen through its door: a plan takes the scan into the costmap, which
    shows her; clear_costmaps forgets her, and the costmap shown at once says so."""
    costmaps: list[OccupancyGrid] = []
    subscriber = rospy.Subscriber("move_base/global_costmap/costmap", OccupancyGrid, costmaps.append)
    wait_until(lambda: costmaps, 30, "the global costmap")
    first = costmaps[-1]
    assert first.header.frame_id == "map" and len(first.data) == first.info.width * first.info.height
    assert set(first.data) <= set(range(0, 101)) and 99 in first.data and 0 in first.data
    assert marked_near(first, ALICE, 0.4) == 0  # the map has her office empty
    rospy.wait_for_service("move_base/make_plan", 30)
    rospy.ServiceProxy("move_base/make_plan", GetPlan)(
        GetPlanRequest(start=PoseStamped(), goal=goal_in("map", START[0] + 2.0, CORRIDOR_Y), tolerance=0.0))
    wait_until(lambda: marked_near(costmaps[-1], ALICE, 0.4) > 0, 30, "alice on the costmap")
    rospy.wait_for_service("move_base/clear_costmaps", 30)
    rospy.ServiceProxy("move_base/clear_costmaps", Empty)()
    seen = len(costmaps)
    wait_until(lambda: len(costmaps) > seen, 30, "the costmap after clearing")
    assert marked_near(costmaps[-1], ALICE, 0.4) == 0
    subscriber.unregister()


def test_a_goal_in_odom_is_transformed_at_receipt_and_reached(robot):
    target_map = (START[0] + 3.0, CORRIDOR_Y)
    x, y = in_odom(robot.map_to_odom(), *target_map)
    assert math.dist((x, y), target_map) > 1.0  # odom is not map here: a goal taken as in map would go astray
    feedback: list[PoseStamped] = []
    robot.move_base.send_goal(MoveBaseGoal(target_pose=goal_in("odom", x, y)),
                              feedback_cb=lambda f: feedback.append(f.base_position))
    wait_until(lambda: robot.move_base.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), DRIVE_LIMIT,
               "the goal in odom to end")
    assert robot.move_base.get_state() == GoalStatus.SUCCEEDED, robot.move_base.get_goal_status_text()
    assert robot.near(target_map)
    assert math.dist(robot.odometry(), (x, y)) <= ARRIVED  # where the goal was, in odom too
    # move_base's feedback: the robot's pose in the map frame, on its way east
    assert feedback and {f.header.frame_id for f in feedback} == {"map"}
    assert feedback[-1].pose.position.x > feedback[0].pose.position.x


def test_a_goal_is_placed_in_map_by_the_transform_tf_holds(robot):
    held = tf2_ros.Buffer()
    turned = TransformStamped()  # a frame a quarter turn round from map, 1 m east and 2 m north of it
    turned.header.frame_id, turned.child_frame_id, turned.header.stamp = "map", "turned", rospy.Time(5)
    turned.transform.translation.x, turned.transform.translation.y = 1.0, 2.0
    turned.transform.rotation = m.quaternion_of(math.pi / 2)
    held.set_transform(turned, "test")
    x, y, yaw = in_map(goal_in("turned", 1.0, 0.0, 0.3), held)
    assert (x, y, yaw) == pytest.approx((1.0, 3.0, math.pi / 2 + 0.3))
    assert in_map(goal_in("map", 4.0, 5.0, -1.0), held) == pytest.approx((4.0, 5.0, -1.0))


def test_a_goal_in_a_frame_tf_does_not_know_is_rejected_saying_so(robot):
    robot.move_base.send_goal(MoveBaseGoal(target_pose=goal_in("nowhere", 1.0, 1.0)))
    wait_until(lambda: robot.move_base.get_state() == GoalStatus.REJECTED, 30, "the goal to be rejected")
    assert "cannot transform the goal from 'nowhere' to 'map'" in robot.move_base.get_goal_status_text()


def test_a_new_goal_preempts_the_one_under_way(robot):
    x0, _ = robot.where()
    far, near = (x0 + 8.0, CORRIDOR_Y), (x0 + 1.5, CORRIDOR_Y)
    first = robot.move_base
    first.send_goal(MoveBaseGoal(target_pose=goal_in("map", *far)))
    wait_until(lambda: first.get_state() == GoalStatus.ACTIVE and robot.where()[0] > x0 + 0.3, DRIVE_LIMIT,
               "the first goal under way")
    second = actionlib.SimpleActionClient("move_base", MoveBaseAction)  # another user of the same move_base
    assert second.wait_for_server(rospy.Duration(30))
    second.send_goal(MoveBaseGoal(target_pose=goal_in("map", *near)))
    wait_until(lambda: first.get_state() == GoalStatus.PREEMPTED, 30, "the first goal preempted")
    assert first.get_goal_status_text() == "preempted by a new goal"
    wait_until(lambda: second.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE), DRIVE_LIMIT,
               "the second goal to end")
    assert second.get_state() == GoalStatus.SUCCEEDED
    assert robot.near(near)
    second.action_client.stop()


def test_a_goal_cancelled_under_way_ends_preempted_and_the_robot_stops(robot):
    x0, _ = robot.where()
    robot.move_base.send_goal(MoveBaseGoal(target_pose=goal_in("map", x0 + 6.0, CORRIDOR_Y)))
    wait_until(lambda: robot.where()[0] > x0 + 0.3, DRIVE_LIMIT, "the goal under way")
    robot.move_base.cancel_goal()
    wait_until(lambda: robot.move_base.get_state() == GoalStatus.PREEMPTED, 30, "the goal preempted")
    assert robot.move_base.get_goal_status_text() == "cancelled by the client"

    def standing() -> bool:
        with robot.lock:
            twist = robot.odom.twist.twist
        return abs(twist.linear.x) < 0.01 and abs(twist.angular.z) < 0.01

    wait_until(standing, 30, "the robot to stop")
    assert robot.where()[0] < x0 + 6.0 - 1.0  # it stopped well short of the goal


def test_move_base_simple_goal_moves_the_robot(robot):
    publisher = rospy.Publisher("move_base_simple/goal", PoseStamped, queue_size=1)
    wait_until(lambda: publisher.get_num_connections() > 0, 30, "move_base to subscribe to its simple goal")
    x0, _ = robot.where()
    target = (x0 + 2.0, CORRIDOR_Y)
    publisher.publish(goal_in("map", *target))
    wait_until(lambda: robot.near(target), DRIVE_LIMIT, "the robot at the simple goal")
    publisher.unregister()


def test_make_plan_runs_from_the_start_to_the_goal_in_map(robot):
    rospy.wait_for_service("move_base/make_plan", 30)
    make_plan = rospy.ServiceProxy("move_base/make_plan", GetPlan)
    start, goal = goal_in("map", 12.0, CORRIDOR_Y), goal_in("map", 25.0, 12.0)  # along the corridor, into the lab
    plan = make_plan(GetPlanRequest(start=start, goal=goal, tolerance=0.0)).plan
    assert plan.header.frame_id == "map" and len(plan.poses) > 10
    points = [(p.pose.position.x, p.pose.position.y) for p in plan.poses]
    assert points[0] == (12.0, CORRIDOR_Y) and points[-1] == (25.0, 12.0)
    assert all(math.dist(a, b) < 0.75 for a, b in zip(points, points[1:]))  # a point every half metre or so
    assert sum(math.dist(a, b) for a, b in zip(points, points[1:])) > math.dist(points[0], points[-1])
    # an empty start frame: from where the robot is, as move_base plans
    here = robot.where()
    from_robot = make_plan(GetPlanRequest(start=PoseStamped(), goal=goal, tolerance=0.0)).plan
    assert math.dist((from_robot.poses[0].pose.position.x, from_robot.poses[0].pose.position.y), here) < 0.2
    # a goal inside a wall has no path; with a tolerance, the nearest goal within it that has one
    wall = goal_in("map", 20.0, 9.0)
    assert make_plan(GetPlanRequest(start=start, goal=wall, tolerance=0.0)).plan.poses == []
    eased = make_plan(GetPlanRequest(start=start, goal=wall, tolerance=1.5)).plan.poses
    assert eased and math.dist((eased[-1].pose.position.x, eased[-1].pose.position.y), (20.0, 9.0)) <= 1.5
    # a start tf cannot transform is an error the caller sees
    with pytest.raises(rospy.ServiceException, match=r"cannot transform the start from .+nowhere"):
        make_plan(GetPlanRequest(start=goal_in("nowhere", 0.0, 0.0), goal=goal, tolerance=0.0))


def test_the_ros_navigator_plans_checks_and_clears_through_these_services(robot):
    """hal.ros.planning, what Nav2's trees use over ROS, against the same move_base."""
    clock = RosClock()
    planning = MoveBasePlanning(RosConfig(), clock, lambda: "1")
    try:
        here = Pose2D(*robot.where(), 0.0, "1")
        planned = planning.plan_path(here, Pose2D(25.0, 12.0, 0.0, "1"))
        assert math.dist(planned.points[0], (here.x, here.y)) < 0.01 and planned.points[-1] == (25.0, 12.0)
        assert planning.first_blocked(planned.points) == -1  # the body fits all along it
        assert planning.first_blocked(((12.0, CORRIDOR_Y), (20.0, 9.0), (20.0, CORRIDOR_Y))) == 1  # a wall
        assert planning.first_blocked(((12.0, CORRIDOR_Y), (500.0, CORRIDOR_Y))) == 1  # off the map
        into_wall = planning.plan_path(here, Pose2D(20.0, 9.0, 0.0, "1"))
        assert into_wall.points == () and into_wall.reason.startswith("no path from")
        upstairs = planning.plan_path(here, Pose2D(5.0, 5.0, 0.0, "2"))
        assert upstairs.reason == "the goal is on floor 2 and the robot on floor 1"
        assert planning.clear_costmap() == -1  # move_base does not say how many cells went
    finally:
        planning.close()
        clock.close()
