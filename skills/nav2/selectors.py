"""Nav2's selectors: which planner, controller, goal checker, ... the next nodes use. Nav2 takes a
new choice from a ROS topic; here no one sends one, so the selection is the default, written out as
Nav2 writes it before any message comes."""

from __future__ import annotations

from py_trees.common import Status

from skills.nav2.base import Nav2Node
from skills.ports import PortInformation


class Selector(Nav2Node):
    WHAT = ""

    def update(self) -> Status:
        self._set_output(f"selected_{self.WHAT}", self.get_input(f"default_{self.WHAT}"))
        return Status.SUCCESS


def selector_ports(what: str) -> tuple[dict[str, PortInformation], dict[str, PortInformation]]:
    return ({"topic_name": PortInformation(str, default_value=f"{what}_selector", description="(ROS topic)"),
             f"default_{what}": PortInformation(str, default_value="", description=f"the {what} to use")},
            {f"selected_{what}": PortInformation(str, required=False, description=f"the {what} chosen")})


class PlannerSelector(Selector, tag="planner_selector"):
    """Select the planner (Nav2's PlannerSelector)."""

    WHAT = "planner"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)


class ControllerSelector(Selector, tag="controller_selector"):
    """Select the controller (Nav2's ControllerSelector)."""

    WHAT = "controller"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)


class GoalCheckerSelector(Selector, tag="goal_checker_selector"):
    """Select the goal checker (Nav2's GoalCheckerSelector)."""

    WHAT = "goal_checker"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)


class ProgressCheckerSelector(Selector, tag="progress_checker_selector"):
    """Select the progress checker (Nav2's ProgressCheckerSelector)."""

    WHAT = "progress_checker"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)


class PathHandlerSelector(Selector, tag="path_handler_selector"):
    """Select the path handler (Nav2's PathHandlerSelector)."""

    WHAT = "path_handler"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)


class SmootherSelector(Selector, tag="smoother_selector"):
    """Select the smoother (Nav2's SmootherSelector)."""

    WHAT = "smoother"
    INPUT_PORTS, OUTPUT_PORTS = selector_ports(WHAT)
