"""Nav2's planning nodes on the robot's own planner: ComputePathToPose, ComputePathThroughPoses,
SmoothPath, TruncatePath, TruncatePathLocal, ValidatePath (ports and defaults of nav2_tree_nodes.xml).

Planning is the navigator's search (`hal.paths.PathPlanning`), done within the tick: these nodes
answer on their first tick where Nav2's wait a tick or more for the planner server (over ROS, the tick
waits for move_base's make_plan: hal.ros.planning). A navigator that plans only as it drives is given
the goal itself as the path: two points, here and there.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from hal.interfaces import Pose2D
from skills.nav2 import codes
from skills.nav2.base import MISSING, Nav2Node, error_ports, server_ports
from skills.nav2.paths import Path, along
from skills.ports import PortInformation


def plan_code(reason: str) -> int:
    """Nav2's planner error code for one of our planners' reasons."""
    if "start" in reason and "free space" in reason:
        return codes.PLAN_START_OCCUPIED
    if "goal" in reason and "free space" in reason:
        return codes.PLAN_GOAL_OCCUPIED
    if "floor" in reason:
        return codes.PLAN_GOAL_OUTSIDE_MAP
    return codes.PLAN_NO_VALID_PATH if reason.startswith("no path") else codes.PLAN_UNKNOWN


class Planning(Nav2Node):
    def plan(self, start: Pose2D, goal: Pose2D) -> tuple[tuple[float, float], ...] | str:
        planner = self.planning()
        if planner is None:
            return (start.x, start.y), (goal.x, goal.y)
        planned = planner.plan_path(start, goal)
        return planned.points if planned.points else planned.reason

    def start(self) -> Pose2D:
        given = self.optional("start")
        use = self.optional("use_start") if "use_start" in self.input_ports() else given is not MISSING
        return given if use is True and isinstance(given, Pose2D) else self.here()


class ComputePathToPose(Planning, tag="compute_path_to_pose"):
    """Plan a path from the robot (or `start`) to `goal` on the robot's planner (Nav2's ComputePathToPose)."""

    INPUT_PORTS = {
        "goal": PortInformation(Pose2D, required=False, description="where to go (else the blackboard's goal)"),
        "start": PortInformation(Pose2D, required=False, description="where to plan from (with use_start)"),
        "use_start": PortInformation(bool, default_value=False, description="plan from start, not the robot"),
        "viapoints": PortInformation(list, required=False, description="poses to pass (not used by our planners)"),
        "planner_id": PortInformation(str, default_value="", description="which planner (ours has one)"),
        **server_ports(),
    }
    OUTPUT_PORTS = {"path": PortInformation(Path, required=False, description="the path planned"), **error_ports()}

    def update(self) -> Status:
        goal = self.goal_or_blackboard()
        if not isinstance(goal, Pose2D):
            return self.failed(codes.PLAN_UNKNOWN, "no goal: the blackboard has no Pose2D under 'goal'")
        found = self.plan(self.start(), goal)
        if isinstance(found, str):
            self._set_output("path", Path((), goal.floor or self.here().floor, goal))
            return self.failed(plan_code(found), found)
        path = Path(found, goal.floor or self.here().floor, goal)
        self._set_output("path", path)
        self.written()
        self.emit("path", points=len(path), length=round(path.length(), 2))
        return Status.SUCCESS


class ComputePathThroughPoses(Planning, tag="compute_path_through_poses"):
    """Plan one path through `goals` in order, leg by leg (Nav2's ComputePathThroughPoses)."""

    INPUT_PORTS = {
        "goals": PortInformation(list, required=False, description="poses to go through (else the blackboard's)"),
        "start": PortInformation(Pose2D, required=False, description="where to plan from"),
        "planner_id": PortInformation(str, default_value="", description="which planner (ours has one)"),
        **server_ports(),
    }
    OUTPUT_PORTS = {"path": PortInformation(Path, required=False, description="the path planned"),
                    "last_reached_index": PortInformation(int, default_value=-1, description="goals passed"),
                    **error_ports()}

    def update(self) -> Status:
        goals = self.goal_or_blackboard("goals")
        if not isinstance(goals, list) or not goals or not all(isinstance(g, Pose2D) for g in goals):
            return self.failed(codes.PLAN_UNKNOWN + codes.THROUGH, "no goals: a list of Pose2D is needed")
        points: list[tuple[float, float]] = []
        leg_from = self.start()
        for goal in goals:
            found = self.plan(leg_from, goal)
            if isinstance(found, str):
                return self.failed(plan_code(found) + codes.THROUGH, found)
            points.extend(found[1:] if points else found)
            leg_from = goal
        path = Path(tuple(points), goals[-1].floor or self.here().floor, goals[-1], tuple(goals[:-1]))
        self._set_output("path", path)
        self.written()
        self.emit("path", points=len(path), length=round(path.length(), 2), goals=len(goals))
        return Status.SUCCESS


class SmoothPath(Nav2Node, tag="smooth_path"):
    """Smooth a path: each inner point moved towards the mean of its neighbours, ends kept (Nav2's
    SimpleSmoother), keeping only changes that leave the robot clear where `check_for_collisions`."""

    INPUT_PORTS = {
        "unsmoothed_path": PortInformation(Path, required=False, description="the path to smooth"),
        "max_smoothing_duration": PortInformation(float, default_value=3.0, description="seconds allowed"),
        "check_for_collisions": PortInformation(bool, default_value=False, description="refuse a path that touches"),
        "smoother_id": PortInformation(str, default_value="", description="which smoother"),
        **server_ports(),
    }
    OUTPUT_PORTS = {"smoothed_path": PortInformation(Path, required=False, description="the smoothed path"),
                    "smoothing_duration": PortInformation(float, default_value=0.0, description="seconds taken"),
                    "was_completed": PortInformation(bool, default_value=False, description="smoothed in time"),
                    **error_ports()}

    def update(self) -> Status:
        path = self.optional("unsmoothed_path")
        if not isinstance(path, Path) or len(path) < 2:
            return self.failed(codes.SMOOTH_INVALID_PATH, "no path to smooth")
        points = [list(p) for p in path.points]
        for _ in range(10):
            for i in range(1, len(points) - 1):
                for k in (0, 1):
                    points[i][k] += 0.3 * ((points[i - 1][k] + points[i + 1][k]) / 2 - points[i][k])
        smoothed = Path(tuple((round(x, 3), round(y, 3)) for x, y in points), path.floor, path.goal, path.via)
        planner = self.planning()
        checked = self.get_input("check_for_collisions") and planner is not None
        if checked and planner.first_blocked(smoothed.points) >= 0:
            return self.failed(codes.SMOOTH_UNKNOWN + 3, "the smoothed path touches an obstacle")
        self._set_output("smoothed_path", smoothed)
        self._set_output("smoothing_duration", 0.0)
        self._set_output("was_completed", True)
        self.written()
        return Status.SUCCESS


class TruncatePath(Nav2Node, tag="truncate_path"):
    """The path without its last `distance` metres (it ends short of the goal, facing it)."""

    INPUT_PORTS = {"input_path": PortInformation(Path, required=False, description="the path"),
                   "distance": PortInformation(float, default_value=1.0, description="metres to cut off the end")}
    OUTPUT_PORTS = {"output_path": PortInformation(Path, required=False, description="the path cut short")}

    def update(self) -> Status:
        path = self.optional("input_path")
        if not isinstance(path, Path) or not path.points:
            if isinstance(path, Path):
                self._set_output("output_path", path)
            return Status.SUCCESS
        points, final = list(path.points), path.points[-1]
        while math.hypot(points[-1][0] - final[0], points[-1][1] - final[1]) < self.get_input("distance") \
                and len(points) > 2:
            points.pop()
        end = points[-1]
        heading = math.atan2(final[1] - end[1], final[0] - end[0])
        self._set_output("output_path", Path(tuple(points), path.floor, Pose2D(end[0], end[1], heading, path.floor),
                                             path.via))
        return Status.SUCCESS


class TruncatePathLocal(Nav2Node, tag="truncate_path_local"):
    """The part of the path around the robot: from `distance_backward` metres behind its nearest point
    to `distance_forward` ahead (negative: to the end)."""

    INPUT_PORTS = {
        "input_path": PortInformation(Path, required=False, description="the path"),
        "distance_forward": PortInformation(float, default_value=8.0, description="metres ahead (<0: all)"),
        "distance_backward": PortInformation(float, default_value=4.0, description="metres behind"),
        "robot_base_frame": PortInformation(str, default_value="", description="(Nav2's tf frame)"),
        "transform_tolerance": PortInformation(float, default_value=0.2, description="(Nav2's tf tolerance)"),
        "pose": PortInformation(Pose2D, required=False, description="where from (else the robot)"),
        "angular_distance_weight": PortInformation(float, default_value=0.0, description="(headings not kept)"),
        "max_robot_pose_search_dist": PortInformation(float, default_value=math.inf,
                                                      description="metres along the path to look for the robot"),
    }
    OUTPUT_PORTS = {"output_path": PortInformation(Path, required=False, description="the part kept")}

    def __init__(self, name: str, context) -> None:
        super().__init__(name, context)
        self._last: Path | None = None  # the path it last pruned, and where on it the robot was (kept, as Nav2's)
        self._begin = 0

    def update(self) -> Status:
        path = self.optional("input_path")
        if not isinstance(path, Path):
            return Status.FAILURE
        if not path.points:
            self._set_output("output_path", path)
            return Status.SUCCESS
        search = self.get_input("max_robot_pose_search_dist")
        if not math.isfinite(search) or path != self._last:
            self._last, self._begin = path, 0
        pose = self.optional("pose")
        here = pose if isinstance(pose, Pose2D) else self.here()
        near = path.nearest(here.x, here.y, self._begin, search)
        if math.isfinite(search):
            self._begin = near
        forward = self.get_input("distance_forward")
        last = along(path.points, near, forward if forward >= 0 else math.inf, 1)
        first = along(path.points, near, self.get_input("distance_backward"), -1)
        self._set_output("output_path", path.cut(first, last))
        return Status.SUCCESS


class ValidatePath(Nav2Node, tag="validate_path"):
    """SUCCESS when the robot fits all along the path on its costmap now (Nav2's ValidatePath)."""

    CONDITION = True
    INPUT_PORTS = {
        "path": PortInformation(Path, required=False, description="the path to check"),
        "max_cost": PortInformation(int, default_value=254, description="(Nav2's cost scale; ours: touching)"),
        "consider_unknown_as_obstacle": PortInformation(bool, default_value=False, description="(no unknown here)"),
        "layer_name": PortInformation(str, default_value="", description="(one costmap here)"),
        "footprint": PortInformation(str, default_value="", description="(the robot's radius here)"),
        "stop_at_first_collision": PortInformation(bool, default_value=True, description="(always)"),
        "max_lookahead_distance": PortInformation(float, default_value=-1.0, description="metres checked (<0: all)"),
        **server_ports(),
        "service_name": PortInformation(str, default_value="", description="Nav2's service name"),
    }
    OUTPUT_PORTS = {"collision_poses": PortInformation(list, required=False, description="where it touches")}

    def update(self) -> Status:
        path = self.optional("path")
        if not isinstance(path, Path) or not path.points:
            return Status.FAILURE
        points = path.points
        ahead = self.get_input("max_lookahead_distance")
        if ahead >= 0:
            points = points[:along(points, 0, ahead, 1) + 1]
        planner = self.planning()
        blocked = planner.first_blocked(points) if planner is not None else -1
        # The first point is where the robot stood when it planned: it may touch there and drive out.
        if blocked > 0:
            self._set_output("collision_poses", [Pose2D(*points[blocked], 0.0, path.floor)])
            return Status.FAILURE
        self._set_output("collision_poses", [])
        return Status.SUCCESS
