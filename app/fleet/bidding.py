"""A robot's bid for a task: the cost (in seconds, by the planner's action costs) of the cost-optimal
plans for the task's goals from where the robot is, or why it cannot do the task. A busy robot
adds the cost to finish what it is doing, from where it is now, and plans the new task from where
that one ends.

A task is a mission of the robot's catalogue and its params (app.fleet.catalogue: bound to the
entry read when the robot started, no file loaded); its goals are the `goal` ports written in its
tree (the planner's goals, `served(alice,coffee)`). A mission with no goal to plan for costs nothing
to bid.
The planning is done on a copy of the knowledge: a bid never changes a running mission.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from app.fleet.catalogue import Catalogue, TaskError
from app.run.mission import Mission, building_of
from app.run.runner import PLANNER_CONFLICTS, knowledge_at
from hal.interfaces import Pose2D
from world.building import Building
from world.knowledge import KnowledgeBase
from world.planner import Planner, PlanningError


@dataclass(frozen=True)
class Estimate:
    """What a task would cost from somewhere: seconds (None: it cannot be done, and why), where
    the robot would be at the end (None: where it started), and how many of the seconds are work
    the robot has first (0: it is idle)."""

    cost: float | None
    reason: str = ""
    ends: str | None = None
    ahead: float = 0.0


def goals_of(mission: Mission) -> list[str]:
    return [spec.args["goal"] for spec in mission.tree.root.walk()
            if isinstance(spec.args.get("goal"), str) and spec.args["goal"]]


def plan_cost(building: Building, knowledge: KnowledgeBase, goals: list[str]) -> Estimate:
    """The cost of reaching `goals` in turn from `knowledge` (a copy is planned on)."""
    knowledge = copy.deepcopy(knowledge)
    planner = Planner(building, knowledge, timings=False, conflicts=PLANNER_CONFLICTS)
    total = 0.0
    for goal in goals:
        try:
            plan = planner.plan(goal, optimal=True)
        except PlanningError as exc:
            return Estimate(None, f"{goal}: {exc}")
        if not plan.found:
            return Estimate(None, f"no plan for {goal}: {plan.reason}")
        total += plan.cost
        if plan.states:
            knowledge.state = set(plan.states[-1])
    return Estimate(round(total, 2), ends=knowledge.location())


def task_cost(catalogue: Catalogue, mission_name: str, params: dict[str, Any], pose: Pose2D) -> Estimate:
    """What the task would cost a robot at `pose`, idle."""
    try:
        mission = catalogue.mission(mission_name, params)
    except TaskError as exc:
        return Estimate(None, str(exc))
    building = building_of(mission)
    goals = goals_of(mission)
    if not goals:
        return Estimate(0.0, "no goal to plan for")
    return plan_cost(building, knowledge_at(mission, building, pose), goals)


def pose_of(building: Building, location: str) -> Pose2D:
    place = building.locations[location]
    return Pose2D(place.centre[0], place.centre[1], 0.0, place.floor)
