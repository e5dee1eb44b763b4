"""Nav2's FollowPath on the robot's navigation: drive to the end of `{path}` by the robot's own
controller (hal/nav's DWA, move_base on a ROS robot), through `Navigator.go_to`.

Our navigators plan and follow in one, so the path's end is what is sent (after each pose it was
planned through, in turn); the navigator re-plans locally along the way as Nav2's controller server
follows a re-planned path. A new `{path}` to other poses while it drives is sent at once (Nav2's
FollowPath preempts with the new path).
How the navigation fails becomes Nav2's controller error code: stuck (no progress) is
FAILED_TO_MAKE_PROGRESS, blocked (no way through what the lidar sees) NO_VALID_CONTROL.
"""

from __future__ import annotations

from py_trees.common import Status

from hal.interfaces import Pose2D
from hal.nav.recovery import STUCK
from hal.request import DONE, Request
from skills.nav2 import codes
from skills.nav2.base import Nav2Node, error_ports, server_ports
from skills.nav2.paths import Path
from skills.navigation import NO_PATH
from skills.ports import PortInformation


def follow_code(reason: str) -> int:
    if reason.startswith(STUCK):
        return codes.FOLLOW_FAILED_TO_MAKE_PROGRESS
    if reason.startswith(("blocked", NO_PATH)):
        return codes.FOLLOW_NO_VALID_CONTROL
    if "floor" in reason:
        return codes.FOLLOW_INVALID_PATH
    return codes.FOLLOW_UNKNOWN


class FollowPath(Nav2Node, tag="follow_path"):
    """Follow `path` to its goal with the robot's controller; RUNNING until there (Nav2's FollowPath)."""

    INPUT_PORTS = {
        "path": PortInformation(Path, required=False, description="the path to follow"),
        "controller_id": PortInformation(str, default_value="", description="which controller (ours has one)"),
        "goal_checker_id": PortInformation(str, default_value="", description="which goal checker"),
        "progress_checker_id": PortInformation(str, default_value="", description="which progress checker"),
        "path_handler_id": PortInformation(str, default_value="", description="which path handler"),
        **server_ports(),
    }
    OUTPUT_PORTS = {"tracking_feedback": PortInformation(dict, required=False,
                                                         description="metres to the goal, and off the path"),
                    **error_ports()}

    def initialise(self) -> None:
        self._request: Request | None = None
        self._goal: Pose2D | None = None  # where the navigator was sent
        self._targets: tuple[Pose2D, ...] = ()  # the path's poses to pass, the goal last
        self._followed: Path | None = None

    def _send(self, goal: Pose2D) -> None:
        self._goal, self._request = goal, self.navigator().go_to(goal)
        self.emit("navigate", x=round(goal.x, 3), y=round(goal.y, 3), floor=goal.floor)

    def update(self) -> Status:
        path = self.optional("path")
        if (not isinstance(path, Path) or not path.points) and self._followed is not None:
            path = self._followed  # under way, an empty new path is not taken (Nav2's on_wait_for_result)
        if not isinstance(path, Path) or not path.points:
            return self.failed(codes.FOLLOW_INVALID_PATH, "no path to follow")
        self._followed = path
        end = path.goal  # the pose the path ends at (its last point, to the centimetre)
        targets = tuple(Pose2D(p.x, p.y, p.theta, path.floor) for p in (*path.via, end))
        if targets != self._targets:  # a new path: on to the first of its poses not passed yet
            self._targets = targets
            if self._goal not in targets:
                self._send(targets[0])
        request = self._request
        assert request is not None
        if request.status == DONE and self._goal != targets[-1]:
            self._send(targets[targets.index(self._goal) + 1])  # passed one of the poses: on to the next
            request = self._request
            assert request is not None
        if request.pending:
            left = request.feedback.get("distance_left")
            if left is not None:
                off, heading = path.tracking_error(self.here())
                # Rounded: the trace records a blackboard entry each time it changes.
                self._set_output("tracking_feedback", {"distance_to_goal": round(float(left)),
                                                       "position_tracking_error": round(off, 1),
                                                       "heading_tracking_error": round(heading, 1)})
            return Status.RUNNING
        self._request = None
        if request.status == DONE:
            self.written()
            return Status.SUCCESS
        return self.failed(follow_code(request.reason), request.reason)

    def terminate(self, new_status: Status) -> None:
        request = getattr(self, "_request", None)
        if new_status == Status.INVALID and request is not None and request.pending:
            self.navigator().cancel()
        self._request, self._goal, self._targets = None, None, ()
