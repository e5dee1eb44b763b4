"""What Nav2's bt_navigator does before it ticks a tree: put the goal pose on the blackboard. Here a
node does it, from a location's name or from coordinates, so a tree of ours can call Nav2's trees."""

from __future__ import annotations

from py_trees.common import Status

from hal.interfaces import Pose2D
from skills.nav2.base import MISSING, Nav2Node
from skills.ports import PortInformation


class GoalPose(Nav2Node, tag="goal_pose"):
    """Write the goal pose for Nav2's trees: the centre of `location`, or (x, y, theta) on the robot's floor."""

    INPUT_PORTS = {
        "location": PortInformation(str, default_value="", description="a location of the building"),
        "x": PortInformation(float, required=False, description="metres, map frame (without a location)"),
        "y": PortInformation(float, required=False, description="metres, map frame"),
        "theta": PortInformation(float, default_value=0.0, description="heading to arrive with, radians"),
    }
    OUTPUT_PORTS = {"goal": PortInformation(Pose2D, required=False, description="the goal pose")}

    def update(self) -> Status:
        name, theta = self.get_input("location"), self.get_input("theta")
        building = self.context.building
        if name:
            if building is None or name not in building.locations:
                self.feedback_message = f"no location '{name}' here"
                self.emit("failed", reason=self.feedback_message)
                return Status.FAILURE
            place = building.locations[name]
            goal = Pose2D(place.centre[0], place.centre[1], theta, place.floor)
        else:
            x, y = self.optional("x"), self.optional("y")
            if x is MISSING or y is MISSING:
                self.feedback_message = "goal_pose needs a location, or x and y"
                self.emit("failed", reason=self.feedback_message)
                return Status.FAILURE
            goal = Pose2D(x, y, theta, self.here().floor)
        self._set_output("goal", goal)
        return Status.SUCCESS
