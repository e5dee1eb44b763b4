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


class RemovePassedGoals(Nav2Node, tag="remove_passed_goals"):
    """Drop the goals at the front of `input_goals` the robot is within `radius` of (the last is kept),
    marking them completed in the waypoint statuses (Nav2's RemovePassedGoals)."""

    INPUT_PORTS = {
        "radius": PortInformation(float, default_value=0.5, description="metres: a goal this near is passed"),
        "robot_base_frame": PortInformation(str, default_value="", description="(Nav2's tf frame)"),
        "input_goals": PortInformation(list, required=False, description="the goals"),
        "input_waypoint_statuses": PortInformation(list, required=False, description="each goal's status"),
    }
    OUTPUT_PORTS = {"output_goals": PortInformation(list, required=False, description="the goals left"),
                    "output_waypoint_statuses": PortInformation(list, required=False, description="statuses")}

    def update(self) -> Status:
        goals = self.optional("input_goals")
        goals = list(goals) if isinstance(goals, list) else []
        statuses = self.optional("input_waypoint_statuses")
        statuses = [dict(s) for s in statuses] if isinstance(statuses, list) else []
        here, radius = self.here(), self.get_input("radius")
        while len(goals) > 1 and isinstance(goals[0], Pose2D) and here.distance_to(goals[0]) <= radius:
            passed = goals.pop(0)
            for status in statuses:
                if status.get("goal") == passed and status.get("status") != "completed":
                    status["status"] = "completed"
                    break
        self._set_output("output_goals", goals)
        self._set_output("output_waypoint_statuses", statuses)
        return Status.SUCCESS
