"""What Nav2's leaves share here: the robot's navigator, optional ports read as Nav2's getInput does,
`{goal}` read from the port or else the blackboard (getInputOrBlackboard), and error codes written out."""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status
from py_trees.ports import NoDataAvailable

from hal.interfaces import Navigator, Pose2D
from hal.paths import PathPlanning, path_planning
from skills.base import Skill
from skills.ports import PortInformation

MISSING = object()


def server_ports() -> dict[str, PortInformation]:
    """Ports every Nav2 action and service node has: which server, how long to wait for it. Read and
    kept for the tree's sake: here the servers are the robot's own navigation, there at once."""
    return {"server_name": PortInformation(str, default_value="", description="Nav2's action or service name"),
            "server_timeout": PortInformation(int, required=False, description="ms to wait for the server")}


def error_ports() -> dict[str, PortInformation]:
    return {"error_code_id": PortInformation(int, default_value=0, description="Nav2's error code (0: none)"),
            "error_msg": PortInformation(str, default_value="", description="why it failed")}


class Nav2Node(Skill):
    """A leaf of Nav2's node library running on this robot's HAL."""

    def navigator(self) -> Navigator:
        navigator = self.context.require_robot(self.TAG).navigator
        if navigator is None:
            raise RuntimeError(f"{self.TAG} needs a navigator, and this robot has none")
        return navigator

    def planning(self) -> PathPlanning | None:
        return path_planning(self.navigator())

    def optional(self, port: str) -> Any:
        """The port's value, or MISSING when it has none (a port Nav2 leaves optional)."""
        try:
            value = self.get_input(port)
        except NoDataAvailable:
            return MISSING
        return MISSING if value is None else value

    def goal_or_blackboard(self, port: str = "goal") -> Any:
        """Nav2's getInputOrBlackboard: the port when the tree wires it, else the blackboard entry of that
        name (the navigator writes `goal` there), else MISSING."""
        value = self.optional(port)
        if value is not MISSING:
            return value
        return py_trees.blackboard.Blackboard.storage.get("/" + port, MISSING)

    def failed(self, code: int, why: str) -> Status:
        """FAILURE with Nav2's error code and message on the node's error ports."""
        self.feedback_message = why
        self.emit("failed", reason=why, error_code=code)
        self.written(code, why)
        return Status.FAILURE

    def written(self, code: int = 0, why: str = "") -> None:
        if "error_code_id" in self.output_ports():
            self._set_output("error_code_id", code)
            self._set_output("error_msg", why)

    def here(self) -> Pose2D:
        return self.navigator().pose()
