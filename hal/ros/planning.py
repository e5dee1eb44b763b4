"""Path planning over move_base's own services (hal/paths.PathPlanning on a ROS robot), so that Nav2's
trees (skills/nav2) plan, check and clear there as they do in simulation.

- `plan_path`: `move_base/make_plan` (nav_msgs/GetPlan) from start to goal in the map frame, tolerance
  0; its path (checked: hal.ros.checks.path) a point every half metre or so; an empty path says no path.
- `first_blocked`: the path's points against `move_base/global_costmap/costmap` (costmap_2d's values:
  99 inscribed, 100 lethal, -1 unknown; from 99 up, or off the map, the body touches).
- `clear_costmap`: `move_base/clear_costmaps` (std_srvs/Empty). move_base clears whole costmaps only, so
  a square around the robot clears all of it, and how many cells went is not known (-1).

Each call blocks the tick until move_base answers (make_plan takes one step of the served world).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.srv import GetPlan, GetPlanRequest
from std_srvs.srv import Empty, EmptyRequest

from hal.interfaces import BackendError, Pose2D
from hal.paths import PlannedPath
from hal.ros import checks
from hal.ros import messages as m
from hal.ros.clock import RosClock
from hal.ros.config import RosConfig
from hal.ros.node import Latest
from world.occupancy import OccupancyGrid

SPACING = 0.5  # metres between the points kept of a planned path
TOUCHES = 99  # costmap_2d's inscribed cost, as its OccupancyGrid shows it: the robot's body touches there


class ServiceMissing(BackendError):
    """move_base does not offer a service the tree needs."""


class MoveBasePlanning:
    """make_plan, the global costmap and clear_costmaps of the robot's move_base."""

    def __init__(self, config: RosConfig, clock: RosClock, floor: Callable[[], str]):
        self.config, self.clock, self.floor_now = config, clock, floor
        self.frame = config.frames["map"]
        self.make_plan_name = f"{config.topic('move_base')}/make_plan"
        self.clear_name = f"{config.topic('move_base')}/clear_costmaps"
        self.costmap_topic = f"{config.topic('move_base')}/global_costmap/costmap"
        self._proxies: dict[str, rospy.ServiceProxy] = {}
        self._costmap: Latest[GridMsg] | None = None  # subscribed when first asked (it is large)
        self._grid: tuple[int, OccupancyGrid] | None = None

    def _proxy(self, name: str, kind: type) -> rospy.ServiceProxy:
        if name not in self._proxies:
            try:
                rospy.wait_for_service(name, self.config.start_timeout)
            except rospy.ROSException:
                raise ServiceMissing(f"move_base offers no {name} service (waited "
                                     f"{self.config.start_timeout:g} s)") from None
            # persistent: one connection for the run (a tick should not wait for the master and a handshake)
            self._proxies[name] = rospy.ServiceProxy(name, kind, persistent=True)
        return self._proxies[name]

    def _call(self, name: str, kind: type, request: object) -> object:
        try:
            return self._proxy(name, kind)(request)
        except (rospy.ServiceException, OSError):
            self._proxies.pop(name).close()  # the next call connects afresh (move_base restarted, say)
            raise

    def _stamped(self, pose: Pose2D) -> PoseStamped:
        stamped = PoseStamped()
        stamped.header.frame_id = self.frame
        stamped.header.stamp = m.ros_time(self.clock.now(), self.clock.epoch)
        stamped.pose = m.pose_msg(pose, "", 0.0, self.clock.epoch).pose.pose
        return stamped

    def plan_path(self, start: Pose2D, goal: Pose2D) -> PlannedPath:
        floor = self.floor_now()
        if goal.floor and goal.floor != floor:
            return PlannedPath((), f"the goal is on floor {goal.floor} and the robot on floor {floor}")
        ends = f"({start.x:.2f}, {start.y:.2f}) to ({goal.x:.2f}, {goal.y:.2f})"
        try:
            answer = self._call(self.make_plan_name, GetPlan,
                                GetPlanRequest(start=self._stamped(start), goal=self._stamped(goal), tolerance=0.0))
            plan = checks.path(answer.plan)  # type: ignore[attr-defined]
        except (rospy.ServiceException, OSError) as exc:
            return PlannedPath((), f"move_base's make_plan failed from {ends}: {checks.status_text(exc)}")
        except checks.Bad as exc:
            checks.DROPS.drop(self.make_plan_name, str(exc))
            return PlannedPath((), f"move_base's make_plan answered with a path not taken: {exc}")
        if plan.header.frame_id.lstrip("/") != self.frame.lstrip("/"):
            return PlannedPath((), f"move_base's make_plan answered in '{plan.header.frame_id}', not '{self.frame}'")
        if not plan.poses:
            return PlannedPath((), f"no path from {ends}: move_base's make_plan found none")
        return PlannedPath(spaced([(p.pose.position.x, p.pose.position.y) for p in plan.poses], SPACING))

    def first_blocked(self, points: tuple[tuple[float, float], ...]) -> int:
        if not points:
            return -1
        grid = self._global_costmap()
        xy = np.array(points, dtype=np.float64)
        cols = np.floor((xy[:, 0] - grid.origin[0]) / grid.resolution).astype(np.int64)
        rows = np.floor((xy[:, 1] - grid.origin[1]) / grid.resolution).astype(np.int64)
        inside = (rows >= 0) & (rows < grid.rows) & (cols >= 0) & (cols < grid.cols)
        cost = np.full(len(xy), -1, dtype=np.int16)
        cost[inside] = grid.cells[rows[inside], cols[inside]]
        touching = np.flatnonzero((cost >= TOUCHES) | (cost < 0))
        return int(touching[0]) if len(touching) else -1

    def _global_costmap(self) -> OccupancyGrid:
        if self._costmap is None:
            self._costmap = Latest(self.costmap_topic, GridMsg, checks.grid)
        message = self._costmap.wait(self.config.start_timeout)
        if self._grid is None or self._grid[0] != self._costmap.count:  # read each costmap once
            self._grid = (self._costmap.count, m.grid_of(message))
        return self._grid[1]

    def clear_costmap(self, around: float | None = None) -> int:
        try:
            self._call(self.clear_name, Empty, EmptyRequest())
        except (rospy.ServiceException, OSError) as exc:
            raise ServiceMissing(f"move_base's clear_costmaps failed: {checks.status_text(exc)}") from None
        return -1

    def close(self) -> None:
        for proxy in self._proxies.values():
            proxy.close()
        if self._costmap is not None:
            self._costmap.close()


def spaced(points: list[tuple[float, float]], spacing: float) -> tuple[tuple[float, float], ...]:
    """A path's points about `spacing` metres apart along it, first and last kept, to the centimetre (a
    planner's path comes a cell apart: the tree and its trace need no more than hal/nav gives them)."""
    kept = [points[0]]
    run = 0.0
    for a, b in zip(points, points[1:]):
        run += math.dist(a, b)
        if run >= 0.9 * spacing:  # a path already spaced so (as ours comes) keeps its every point
            kept.append(b)
            run = 0.0
    if kept[-1] != points[-1]:
        kept.append(points[-1])
    return tuple((round(x, 2), round(y, 2)) for x, y in kept)
