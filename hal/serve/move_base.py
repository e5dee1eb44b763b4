"""move_base on a served robot, as move_base behaves, backed by the robot's own navigation (hal/nav).

- `move_base` (move_base_msgs/MoveBase action): a goal in any frame tf can transform to `map` (odom,
  base_link, a frame someone else publishes), transformed when it arrives, with the latest transform
  (as move_base's goalToGlobalFrame); a frame tf cannot transform is REJECTED, saying why. A new goal
  preempts the one under way (the old ends PREEMPTED, actionlib's rule); a cancel ends it PREEMPTED
  (RECALLED before it started). Feedback each step: `base_position`, the pose believed, in `map`.
- `move_base_simple/goal` (geometry_msgs/PoseStamped): made an action goal, as move_base's goalCB
  does, so it shows in the status and preempts like any other.
- `move_base/make_plan` (nav_msgs/GetPlan): the planner's path from start (the robot when its frame
  is empty) to goal, in `map`, its first pose the start and its last the goal; with a tolerance, to
  the nearest goal within it that has a path (move_base's search around the goal); none (a goal in a
  wall, say): an empty path.
  Unlike move_base, it also plans while a goal is under way (move_base refuses then): Nav2's trees
  replan as they drive.
- `move_base/clear_costmaps` (std_srvs/Empty): the obstacles the lidar marked are forgotten.
- `move_base/global_costmap/costmap` (nav_msgs/OccupancyGrid, latched): the costmap, in costmap_2d's
  values (0 free .. 98 near something, 99 the body would touch, 100 inside), once a second while
  someone listens and at once after clearing.

Handlers run on rospy's threads; they hand their work to the serving thread through a queue and the
services wait for its answer, given in `before_step`.
"""

from __future__ import annotations

import collections
import logging
import math
import queue
import threading
from dataclasses import dataclass, field
from typing import Any

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Quaternion
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.msg import Path as PathMsg
from nav_msgs.srv import GetPlan, GetPlanResponse
from std_srvs.srv import Empty, EmptyResponse

from hal.interfaces import Pose2D
from hal.nav.costmap import INSCRIBED
from hal.request import Request
from hal.ros import checks
from hal.ros import messages as m
from hal.ros.checks import guarded
from hal.sim.robot import SimRobot

log = logging.getLogger(__name__)
GLOBAL_FRAME = "map"
TF_PATIENCE = 0.5  # seconds of simulated time a goal waits for tf to know its frame before it is rejected
ANSWER_LIMIT = 30.0  # wall seconds a service waits for the serving thread (it stopped, if longer)
COSTMAP_PERIOD = 1.0  # seconds between costmaps while someone listens (costmap_2d's publish_frequency)
TOLERANCE_TRIES = 16  # goals tried around the one asked, within make_plan's tolerance
EPOCH = 0.0  # the served ROS time is the simulated time (hal.serve.server)


class Untransformable(Exception):
    """tf cannot (yet) put a pose in the map frame."""


@dataclass
class _Goal:
    handle: Any
    request: Request | None = None


@dataclass
class _Asked:
    """A service call waiting for the serving thread's answer."""

    kind: str
    message: Any = None
    answer: Any = None
    error: str = ""
    done: threading.Event = field(default_factory=threading.Event)


_buffer: tf2_ros.Buffer | None = None
_buffer_lock = threading.Lock()


def tf_buffer() -> tf2_ros.Buffer:
    """This process's tf buffer, fed by /tf and /tf_static (started once, with the first move_base)."""
    global _buffer
    with _buffer_lock:
        if _buffer is None:
            _buffer = tf2_ros.Buffer(rospy.Duration(10.0))
            tf2_ros.TransformListener(_buffer)
        return _buffer


def in_map(target: PoseStamped, buffer: tf2_ros.Buffer, what: str = "goal") -> tuple[float, float, float]:
    """(x, y, yaw) in the map frame of a pose in any frame tf knows, with the latest transform."""
    frame = target.header.frame_id.lstrip("/")
    p = target.pose
    if frame in (GLOBAL_FRAME, ""):
        return p.position.x, p.position.y, m.yaw_of(p.orientation)
    try:
        t = buffer.lookup_transform(GLOBAL_FRAME, frame, rospy.Time(0)).transform
    except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as exc:
        raise Untransformable(f"cannot transform the {what} from '{frame}' to '{GLOBAL_FRAME}': {exc}") from None
    q, v = t.rotation, (p.position.x, p.position.y, p.position.z)
    x, y, _ = _rotate((q.x, q.y, q.z, q.w), v)
    turned = _multiply((q.x, q.y, q.z, q.w), (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))
    return x + t.translation.x, y + t.translation.y, m.yaw_of(Quaternion(*turned))


def _multiply(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def _rotate(q: tuple[float, ...], v: tuple[float, float, float]) -> tuple[float, float, float]:
    norm = math.sqrt(sum(c * c for c in q))
    unit = tuple(c / norm for c in q)
    x, y, z, _ = _multiply(_multiply(unit, (*v, 0.0)), (-unit[0], -unit[1], -unit[2], unit[3]))
    return x, y, z


class MoveBaseServer:
    """One served robot's move_base: the action, its simple goal topic, make_plan, clear_costmaps and
    the global costmap."""

    def __init__(self, robot: SimRobot, namespace: str):
        self.robot, self.ns = robot, namespace.rstrip("/")
        ns = self.ns
        self.buffer = tf_buffer()
        self._arrived: queue.Queue[tuple[str, Any]] = queue.Queue()
        self._waiting: collections.deque[tuple[Any, float]] = collections.deque()  # goals tf cannot place yet
        self._goal: _Goal | None = None
        self._now = 0.0
        self._next_costmap = 0.0
        self.ids = actionlib.GoalIDGenerator()
        self.server = actionlib.ActionServer(f"{ns}/move_base", MoveBaseAction, self._on_goal,
                                             lambda h: self._arrived.put(("cancel", h)), auto_start=False)
        self.server.start()
        rospy.Subscriber(f"{ns}/move_base_simple/goal", PoseStamped,
                         guarded(f"{ns}/move_base_simple/goal", checks.pose_stamped, self._on_simple_goal),
                         queue_size=1)
        self.costmap = rospy.Publisher(f"{ns}/move_base/global_costmap/costmap", GridMsg, queue_size=1, latch=True)
        self.services = [rospy.Service(f"{ns}/move_base/make_plan", GetPlan, self._on_make_plan),
                         rospy.Service(f"{ns}/move_base/clear_costmaps", Empty, self._on_clear)]

    @property
    def active(self) -> bool:
        """Whether a goal is under way (cmd_vel drives the base only while none is)."""
        return self._goal is not None

    # -- incoming (rospy's threads) ---------------------------------------------------------

    def _on_goal(self, handle: Any) -> None:
        """A goal whose target is not a pose (hal.ros.checks) is rejected at once, saying why."""
        try:
            checks.pose_stamped(handle.get_goal().target_pose, "target_pose.")
        except checks.Bad as exc:
            checks.DROPS.drop(f"{self.ns}/move_base/goal", str(exc))
            handle.set_rejected(text=f"not a goal: {exc}")
            return
        self._arrived.put(("goal", handle))

    def _on_simple_goal(self, target: PoseStamped) -> None:
        """As move_base's goalCB: the pose becomes an action goal of the move_base server."""
        goal = MoveBaseActionGoal()
        goal.header.stamp = rospy.Time.now()
        goal.goal_id = self.ids.generate_ID()
        goal.goal.target_pose = target
        self.server.internal_goal_callback(goal)

    def _ask(self, asked: _Asked) -> _Asked:
        self._arrived.put(("ask", asked))
        if not asked.done.wait(ANSWER_LIMIT):
            raise rospy.ServiceException("the simulation did not answer: it has stopped")
        if asked.error:
            raise rospy.ServiceException(asked.error)
        return asked

    def _on_make_plan(self, request: Any) -> GetPlanResponse:
        try:
            if request.start.header.frame_id.strip("/"):  # no frame: from the robot, its pose unread
                checks.pose_stamped(request.start, "start.")
            checks.pose_stamped(request.goal, "goal.")
            checks.finite([("tolerance", request.tolerance)], checks.POSITION_LIMIT)
        except checks.Bad as exc:
            checks.DROPS.drop(f"{self.ns}/move_base/make_plan", str(exc))
            raise rospy.ServiceException(f"not a plan request: {exc}") from None
        return self._ask(_Asked("plan", request)).answer

    def _on_clear(self, request: Any) -> EmptyResponse:
        self._ask(_Asked("clear"))
        return EmptyResponse()

    # -- each step (the serving thread) -------------------------------------------------------

    def before_step(self, now: float) -> None:
        self._now = now
        while not self._arrived.empty():
            kind, item = self._arrived.get()
            if kind == "goal":
                self._waiting.append((item, now))
            elif kind == "cancel":
                self._cancel(item)
            else:
                self._answer(item)
        while self._waiting:
            handle, since = self._waiting[0]
            try:
                x, y, yaw = in_map(handle.get_goal().target_pose, self.buffer)
            except Untransformable as exc:
                if now - since < TF_PATIENCE:
                    break  # tf may not have heard of the frame yet: the next step tries again
                self._waiting.popleft()
                handle.set_rejected(text=str(exc))
                continue
            self._waiting.popleft()
            self._start(handle, Pose2D(x, y, yaw, self.robot.navigator.floor))

    def _cancel(self, handle: Any) -> None:
        if any(h == handle for h, _ in self._waiting):
            self._waiting = collections.deque((h, t) for h, t in self._waiting if h != handle)
            handle.set_canceled(text="cancelled by the client")  # before it started: RECALLED
        elif self._goal is not None and self._goal.handle == handle:
            self.robot.navigator.cancel()
            handle.set_canceled(text="cancelled by the client")  # under way: PREEMPTED
            self._goal = None

    def _start(self, handle: Any, pose: Pose2D) -> None:
        if self._goal is not None:  # a new goal preempts the old one, as move_base does
            self._goal.handle.set_canceled(text="preempted by a new goal")
        handle.set_accepted()
        self._goal = _Goal(handle, self.robot.navigator.go_to(pose))

    def _answer(self, asked: _Asked) -> None:
        try:
            if asked.kind == "plan":
                asked.answer = self._plan(asked.message)
            else:
                self.robot.navigator.clear_costmap(None)
                self._next_costmap = self._now  # show the cleared costmap at once
        except Untransformable as exc:
            asked.error = str(exc)
        except Exception as exc:  # a request that breaks the planner is answered, not the world stopped
            log.exception("move_base could not answer a %s request", asked.kind)
            asked.error = f"move_base could not answer: {type(exc).__name__}: {exc}"
        finally:
            asked.done.set()

    def _plan(self, request: Any) -> GetPlanResponse:
        navigator = self.robot.navigator
        floor = navigator.floor
        if request.start.header.frame_id.strip("/"):
            start = Pose2D(*in_map(request.start, self.buffer, "start"), floor)
        else:
            start = navigator.pose()  # move_base plans from the robot when the start has no frame
        goal = Pose2D(*in_map(request.goal, self.buffer), floor)
        response = GetPlanResponse()
        response.plan.header.frame_id = GLOBAL_FRAME
        response.plan.header.stamp = m.ros_time(self._now, EPOCH)
        for target in _around(goal, float(request.tolerance), navigator.costmap.grid.resolution):
            planned = navigator.plan_path(start, target)
            # our planner stops short of a goal it cannot stand on; move_base's plans end at the goal
            if planned.points and math.dist(planned.points[-1], (target.x, target.y)) <= navigator.config.xy_tolerance:
                response.plan = path_msg(start, list(planned.points), target, self._now)
                break
        return response

    def after_step(self, now: float) -> None:
        self._feedback()
        if now >= self._next_costmap and self.costmap.get_num_connections():
            self._next_costmap = now + COSTMAP_PERIOD
            self.costmap.publish(costmap_msg(self.robot.navigator.costmap, now))

    def _feedback(self) -> None:
        goal = self._goal
        if goal is None or goal.request is None:
            return
        request = goal.request
        if request.pending:
            believed = m.pose_msg(self.robot.navigator.pose(), GLOBAL_FRAME, self._now, EPOCH)
            feedback = MoveBaseFeedback()
            feedback.base_position.header = believed.header
            feedback.base_position.pose = believed.pose.pose
            goal.handle.publish_feedback(feedback)
        elif request.status == "done":
            goal.handle.set_succeeded(MoveBaseResult(), "Goal reached.")
            self._goal = None
        else:
            goal.handle.set_aborted(MoveBaseResult(), request.reason or request.status)
            self._goal = None

    def close(self) -> None:
        if self._goal is not None:
            self._goal.handle.set_aborted(MoveBaseResult(), "the simulation stopped")
        for handle, _ in self._waiting:
            handle.set_rejected(text="the simulation stopped")
        for service in self.services:
            service.shutdown()


def _around(goal: Pose2D, tolerance: float, resolution: float) -> list[Pose2D]:
    """The goal, then goals within `tolerance` of it, nearest first (move_base's search around a goal
    it cannot plan to), at most TOLERANCE_TRIES of them."""
    out = [goal]
    if tolerance <= 0:
        return out
    step = max(resolution, tolerance / 2)
    rings = max(1, int(tolerance / step))
    for ring in range(1, rings + 1):
        r = ring * step
        for k in range(8):
            a = k * math.pi / 4
            out.append(Pose2D(goal.x + r * math.cos(a), goal.y + r * math.sin(a), goal.theta, goal.floor))
    return out[:TOLERANCE_TRIES + 1]


def path_msg(start: Pose2D, points: list[tuple[float, float]], goal: Pose2D, now: float) -> PathMsg:
    """A planned path as nav_msgs/Path in the map frame: from the start to the goal, each pose facing the
    next, the last the goal's pose (as move_base's global planners end theirs)."""
    xy = [(start.x, start.y), *points[1:-1], (goal.x, goal.y)]
    path = PathMsg()
    path.header.frame_id, path.header.stamp = GLOBAL_FRAME, m.ros_time(now, EPOCH)
    for i, (x, y) in enumerate(xy):
        pose = PoseStamped()
        pose.header = path.header
        pose.pose.position.x, pose.pose.position.y = x, y
        if i + 1 < len(xy):
            nx, ny = xy[i + 1]
            yaw = math.atan2(ny - y, nx - x) if (nx, ny) != (x, y) else start.theta
        else:
            yaw = goal.theta
        pose.pose.orientation = m.quaternion_of(yaw)
        path.poses.append(pose)
    return path


def costmap_msg(costmap: Any, now: float) -> GridMsg:
    """Our costmap as costmap_2d publishes one: 0 free, 1..98 rising near things, 99 where the robot's
    body would touch (inscribed), 100 inside something or off the map's known part."""
    cost = costmap.cost
    near = np.clip(np.rint((cost - 1.0) / (INSCRIBED - 1.0) * 97.0), 0, 97).astype(np.int8)
    near[near > 0] += 1
    values = np.where(cost < INSCRIBED, near, np.where(np.isfinite(cost), 99, 100)).astype(np.int8)
    grid = costmap.grid
    msg = GridMsg()
    msg.header.stamp, msg.header.frame_id = m.ros_time(now, EPOCH), GLOBAL_FRAME
    msg.info.map_load_time = msg.header.stamp
    msg.info.resolution = grid.resolution
    msg.info.width, msg.info.height = grid.cols, grid.rows
    msg.info.origin.position.x, msg.info.origin.position.y = grid.origin[0], grid.origin[1]
    msg.info.origin.orientation = m.quaternion_of(grid.origin[2])
    msg.data = values.ravel().tolist()
    return msg
