"""Nav2's conditions on our robot: GoalUpdated, GlobalUpdatedGoal, GoalReached, IsGoalNearby, IsStuck,
IsBatteryLow, and the error-code checks (AreErrorCodesPresent, Would...RecoveryHelp)."""

from __future__ import annotations

import math

from py_trees.common import Status

from hal.interfaces import Pose2D
from skills.nav2 import codes
from skills.nav2.base import MISSING, Nav2Node
from skills.nav2.paths import Path
from skills.ports import PortInformation

GOAL_REACHED_TOL = 0.25  # metres: Nav2's goal_reached_tol
BRAKE_ACCEL_LIMIT = -10.0  # m/s^2: IsStuck's deceleration that means the robot hit something


def goal_ports() -> dict[str, PortInformation]:
    return {"goal": PortInformation(Pose2D, required=False, description="the goal (else the blackboard's)"),
            "goals": PortInformation(list, required=False, description="the goals (else the blackboard's)")}


class GoalUpdated(Nav2Node, tag="goal_updated"):
    """SUCCESS when `goal` or `goals` changed since the tick before, while it was ticked (Nav2's
    GoalUpdated: FAILURE on its first tick, where it only takes note of them)."""

    CONDITION = True
    INPUT_PORTS = goal_ports()
    OUTPUT_PORTS: dict[str, PortInformation] = {}
    FIRST = Status.FAILURE

    def __init__(self, name: str, context) -> None:
        super().__init__(name, context)
        self._seen: tuple = (MISSING, MISSING)
        self._first = True

    def initialise(self) -> None:
        # BT.CPP's "not active": never ticked, or reset by its parent since (py_trees: INVALID). A condition
        # that failed stays FAILURE while its parent runs, and is compared with the goals it noted.
        if self.FIRST == Status.FAILURE:
            self._first = self.status == Status.INVALID

    def update(self) -> Status:
        now = (self.goal_or_blackboard("goal"), self.goal_or_blackboard("goals"))
        if self._first:
            self._first, self._seen = False, now
            return self.FIRST
        if now != self._seen:
            self._seen = now
            return Status.SUCCESS
        return Status.FAILURE


class GlobalUpdatedGoal(GoalUpdated, tag="global_updated_goal"):
    """SUCCESS on its first tick ever and whenever `goal` or `goals` changed since it last looked,
    ticked or not in between (Nav2's GloballyUpdatedGoal)."""

    FIRST = Status.SUCCESS


class GoalReached(Nav2Node, tag="goal_reached"):
    """SUCCESS when the robot is within 0.25 m of `goal` (Nav2's goal_reached_tol)."""

    CONDITION = True
    INPUT_PORTS = {"goal": PortInformation(Pose2D, required=False, description="the goal (else the blackboard's)"),
                   "robot_base_frame": PortInformation(str, default_value="", description="(Nav2's tf frame)")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        goal = self.goal_or_blackboard("goal")
        if not isinstance(goal, Pose2D):
            return Status.FAILURE
        return Status.SUCCESS if self.here().distance_to(goal) <= GOAL_REACHED_TOL else Status.FAILURE


class IsGoalNearby(Nav2Node, tag="is_goal_nearby"):
    """SUCCESS when less than `proximity_threshold` metres of `path` are left from the robot's place on it."""

    CONDITION = True
    INPUT_PORTS = {
        "path": PortInformation(Path, required=False, description="the path"),
        "proximity_threshold": PortInformation(float, default_value=1.0, description="metres"),
        "max_robot_pose_search_dist": PortInformation(float, default_value=-1.0,
                                                      description="metres along the path to look for the robot"),
        "global_frame": PortInformation(str, default_value="", description="(Nav2's tf frame)"),
        "robot_base_frame": PortInformation(str, default_value="", description="(Nav2's tf frame)"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def __init__(self, name: str, context) -> None:
        super().__init__(name, context)
        self._path: Path | None = None
        self._begin = 0

    def update(self) -> Status:
        path = self.optional("path")
        if not isinstance(path, Path) or not path.points:
            return Status.FAILURE
        search = self.get_input("max_robot_pose_search_dist")
        if search < 0 or path != self._path:
            self._path, self._begin = path, 0
        here = self.here()
        near = path.nearest(here.x, here.y, self._begin, search if search >= 0 else math.inf)
        self._begin = near
        return Status.SUCCESS if path.length(near) < self.get_input("proximity_threshold") else Status.FAILURE


class IsStuck(Nav2Node, tag="is_stuck"):
    """SUCCESS when the odometry shows the robot braking harder than 10 m/s^2 (it hit something), Nav2's IsStuck."""

    CONDITION = True
    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def __init__(self, name: str, context) -> None:
        super().__init__(name, context)
        self._last: tuple[float, float] | None = None

    def update(self) -> Status:
        odometry = self.context.require_robot(self.TAG).base.odometry()
        last, self._last = self._last, (odometry.velocity.linear, odometry.stamp)
        if last is None or odometry.stamp <= last[1]:
            return Status.FAILURE
        accel = (odometry.velocity.linear - last[0]) / (odometry.stamp - last[1])
        return Status.SUCCESS if accel < BRAKE_ACCEL_LIMIT else Status.FAILURE


class IsBatteryLow(Nav2Node, tag="is_battery_low"):
    """SUCCESS when the battery's charge, as a fraction (sensor_msgs/BatteryState's percentage, 0 to 1,
    which Nav2 compares), is at or below `min_battery`. `is_voltage` is refused: our batteries give charge."""

    CONDITION = True
    INPUT_PORTS = {"min_battery": PortInformation(float, description="charge as a fraction, 0 to 1"),
                   "battery_topic": PortInformation(str, default_value="/battery_status", description="(ROS topic)"),
                   "is_voltage": PortInformation(bool, default_value=False, description="(charge only here)")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    @classmethod
    def check_literals(cls, literals: dict) -> dict[str, str]:
        return {"is_voltage": "our batteries report their charge, not a voltage"} if literals.get("is_voltage") else {}

    def update(self) -> Status:
        level = self.context.require_robot(self.TAG).battery.level() / 100.0
        return Status.SUCCESS if level <= self.get_input("min_battery") else Status.FAILURE


class AreErrorCodesPresent(Nav2Node, tag="are_error_codes_present"):
    """SUCCESS when `error_code` is one of `error_codes_to_check` (unset: 0, none)."""

    CONDITION = True
    CHECKED: tuple[int, ...] = ()
    INPUT_PORTS = {"error_code": PortInformation(int, required=False, description="the error code"),
                   "error_codes_to_check": PortInformation(list, default_value=[], description="codes")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        code = self.optional("error_code")
        wanted = {int(c) for c in self.get_input("error_codes_to_check")} | set(self.CHECKED)
        return Status.SUCCESS if (codes.NONE if code is MISSING else code) in wanted else Status.FAILURE


class WouldAControllerRecoveryHelp(AreErrorCodesPresent, tag="would_a_controller_recovery_help"):
    """SUCCESS when FollowPath's error code is one a recovery may help (unknown, patience, no progress,
    no valid control)."""

    CHECKED = codes.CONTROLLER_RECOVERY_HELPS


class WouldAPlannerRecoveryHelp(AreErrorCodesPresent, tag="would_a_planner_recovery_help"):
    """SUCCESS when the planner's error code is one a recovery may help (unknown, no valid path, timeout)."""

    CHECKED = codes.PLANNER_RECOVERY_HELPS


class PathExpiringTimer(Nav2Node, tag="path_expiring_timer"):
    """SUCCESS once `path` has stayed the same for `seconds` of mission time (then the timer starts
    again); FAILURE on its first tick ever and before (Nav2's PathExpiringTimer)."""

    CONDITION = True
    INPUT_PORTS = {"seconds": PortInformation(float, default_value=1.0, description="seconds"),
                   "path": PortInformation(Path, required=False, description="the path watched")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def __init__(self, name: str, context) -> None:
        super().__init__(name, context)
        self._start: float | None = None
        self._path: object = MISSING

    def update(self) -> Status:
        now, path = self.context.clock.now(), self.optional("path")
        if self._start is None:
            self._start, self._path = now, path
            return Status.FAILURE
        if path != self._path:
            self._start, self._path = now, path
        if now - self._start < self.get_input("seconds") - 1e-9:
            return Status.FAILURE
        self._start = now
        return Status.SUCCESS


class IsWithinPathTrackingBounds(Nav2Node, tag="is_within_path_tracking_bounds"):
    """SUCCESS while FollowPath's tracking feedback has the robot within `max_error_left` / `max_error_right`
    metres of its path and `max_error_heading` radians of its heading (and with no feedback yet)."""

    CONDITION = True
    INPUT_PORTS = {
        "max_error_left": PortInformation(float, default_value=0.5, description="metres left of the path"),
        "max_error_right": PortInformation(float, default_value=0.5, description="metres right of the path"),
        "max_error_heading": PortInformation(float, default_value=3.14, description="radians"),
        "tracking_feedback": PortInformation(dict, required=False, description="FollowPath's tracking feedback"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        feedback = self.optional("tracking_feedback")
        if not isinstance(feedback, dict) or "position_tracking_error" not in feedback:
            return Status.SUCCESS
        off, heading = feedback["position_tracking_error"], feedback["heading_tracking_error"]
        within = off <= self.get_input("max_error_left") if off >= 0 else -off <= self.get_input("max_error_right")
        return Status.SUCCESS if within and abs(heading) <= self.get_input("max_error_heading") else Status.FAILURE
