"""The coordinator's side of guiding visitors (issue 45): a `guide` task submitted with a destination
(`to`, and `visitor`, optionally `from` and `escort`) is a visitor asking the way. It is not
auctioned: the planner (app.fleet.guidance) picks the robots to stand at the decision points of the
visitor's way, from the robots online and idle on that floor (where their last state says they are),
and each is assigned a `guide` task of its own (missions/guide.yaml: go there, show the arrow, say
the way when the visitor comes near). With `escort` true, one robot is assigned an `escort` task
instead (missions/escort.yaml); without `escort`, whichever of the two costs less by the planner's
objective (app.fleet.guidance.best). The visitor's request stays assigned until they arrive.

Robots say what they saw of the visitor (the contract's `visitor`): passed the right way, took a
wrong turn (into `went`), arrived. A wrong turn is re-planned from where the visitor went (the robot
that saw it may ask them to wait there, `hold` in the guidance message, for a robot to come): robots
whose point is no longer on the way have their tasks aborted (they go back to their own), robots
newly needed are assigned. Robots already standing for this visitor count as where they stand.
Everything is journalled (the tasks on the board; the guidance's moves beside) and the retained
`fleet/guidance` message shows each visitor's way, where they are, and who stands where.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from app.fleet import contract
from app.fleet.board import Board, Task
from app.fleet.contract import Message
from app.fleet.guidance import HOLDS, Plan, Robot, best, plan, plan_escort, words
from hal.interfaces import Pose2D
from world.building import Building
from world.walkways import Walkways, entrance, walkways

log = logging.getLogger("bwi.fleet")
WAIT_MARGIN = 60.0  # seconds a robot waits at its point after the visitor was due there
SHOWN = 100  # visitors on the retained message at most (the contract's limit)


def asks_the_way(mission: str, params: dict) -> bool:
    """Whether a submitted task is a visitor's request (not a robot's own `guide` task)."""
    return mission == "guide" and "to" in params


@dataclass
class Visit:
    """One visitor being guided: their request's task, where they are, the plan, who stands where."""

    task: str
    visitor: str
    goal: str
    at: str
    came_from: str | None
    plan: Plan
    stands: dict[str, str] = field(default_factory=dict)  # robot -> its guide task
    status: str = "guided"
    count: int = 0  # guide tasks made so far (their names)


class Guiding:
    def __init__(self, building: Building, board: Board, now: Callable[[], float], out: Callable[..., object],
                 states: dict[str, dict], online: set[str]):
        """`states` and `online`: the coordinator's own (each robot's last state; who is online)."""
        self.building, self.board, self.now, self.out = building, board, now, out
        self.states, self.online = states, online
        self.floors: dict[str, Walkways] = {}
        self.visits: dict[str, Visit] = {}  # visitor -> their visit
        for task in board.tasks():  # a journal from before a restart: where those visitors are is not known now
            if asks_the_way(task.mission, task.params) and task.status not in ("done", "failed"):
                board.move(task.task, "failed", now(), reason="the coordinator started again: the visitor asks again")

    def _ways(self, floor: str) -> Walkways:
        if floor not in self.floors:
            self.floors[floor] = walkways(self.building, floor)
        return self.floors[floor]

    # -- a visitor asks --------------------------------------------------------------------------

    def submitted(self, task: Task) -> list:
        params, now = task.params, self.now()
        goal, visitor = str(params["to"]), str(params.get("visitor", task.task))
        why = self._refusal(goal, visitor, params)
        if why:
            self.board.move(task.task, "failed", now, reason=why)
            return []
        ways = self._ways(self.building.locations[goal].floor)
        start = str(params.get("from") or entrance(ways))
        robots = self._robots(ways, visitor)
        escort = params.get("escort")  # true: one robot escorts; false: robots stand; none: the cheaper
        if escort is True and not robots:
            self.board.move(task.task, "failed", now, reason="no robot online and idle on its floor to escort")
            return []
        if escort is True:
            chosen = plan_escort(ways, start, None, goal, robots)
        elif escort is False:
            chosen = plan(ways, start, None, goal, robots, holds=HOLDS)
        else:
            chosen = best(ways, start, goal, robots)
        visit = Visit(task.task, visitor, goal, start, None, chosen)
        self.visits[visitor] = visit
        self.board.move(task.task, "assigned", now, reason=_summary(chosen))
        self.board.note_guidance(visitor, "planned", _summary(chosen), now)
        return self._orders(visit, ways) + [self.message()]

    def _refusal(self, goal: str, visitor: str, params: dict) -> str:
        if goal not in self.building.locations:
            return f"'{goal}' is no location of {self.building.name}"
        if not re.match(contract.VISITOR_NAME, visitor):
            return f"'{visitor}' is not a visitor's name (letters, digits, _.:-; up to 64)"
        if visitor in self.visits and self.visits[visitor].status == "guided":
            return f"{visitor} is being guided already"
        start = params.get("from")
        if start is not None and (start not in self.building.locations
                                  or self.building.locations[str(start)].floor != self.building.locations[goal].floor):
            return f"'{start}' is no location on the floor of {goal} (guidance is on one floor)"
        if start is None and not any(loc.kind == "elevator" and loc.floor == self.building.locations[goal].floor
                                     for loc in self.building.locations.values()):
            return f"the floor of {goal} has no elevator to come in by: say where the visitor is ('from')"
        return ""

    def _robots(self, ways: Walkways, visitor: str) -> list[Robot]:
        """The robots the planner may send: online, on the floor, idle or standing for this visitor."""
        mine = set(self.visits[visitor].stands) if visitor in self.visits else set()
        tasked = {t.robot for t in self.board.tasks() if t.status in ("assigned", "running")}  # said busy or not
        out = []
        for name in sorted(self.online):
            state = self.states.get(name)
            if state is None or state["pose"]["floor"] != ways.floor or (
                    (state.get("busy") or name in tasked) and name not in mine):
                continue
            pose = state["pose"]
            here = self.building.nearest_location(Pose2D(pose["x"], pose["y"], 0.0, pose["floor"]))
            if here not in ways.centres:
                continue
            out.append(Robot(name, here, (float(pose["x"]), float(pose["y"])), here))
        return out

    # -- orders ----------------------------------------------------------------------------------

    def _orders(self, visit: Visit, ways: Walkways, before: dict[str, str] | None = None) -> list:
        """The tasks for `visit`'s plan: assigned to robots newly needed (or needed elsewhere, or to show
        another way), aborted for robots no longer needed. `before`: robot -> its task under the last plan."""
        before = before or {}
        outs, now, chosen = [], self.now(), visit.plan
        keep: dict[str, str] = {}
        needed = {s.robot: s for s in chosen.stands}
        for robot, task in sorted(before.items()):
            stand, entry = needed.get(robot), self.board.get(task)
            if (stand is not None and entry.status not in ("done", "failed") and entry.params.get("point") == stand.at
                    and entry.params.get("direction") == words(ways, stand, visit.goal)[1][:256]):
                keep[robot] = task  # the same point, the same way to show
                continue
            outs += self._abort(robot, task, f"{visit.visitor}'s way changed")
        for stand in chosen.stands:
            if stand.robot in keep:
                continue
            arrow, said = words(ways, stand, visit.goal)
            wait = math.ceil(stand.visitor_eta + WAIT_MARGIN)
            keep[stand.robot] = self._assign(visit, stand.robot, {"point": stand.at, "arrow": arrow[:256],
                                                                  "direction": said[:256], "wait_for": wait,
                                                                  "visitor": visit.visitor, "toward": stand.toward,
                                                                  "destination": visit.goal})  # what it says it saw
        if chosen.escort is not None and not before:
            keep[chosen.escort] = self._assign(visit, chosen.escort, {"meet": visit.at, "to": visit.goal,
                                                                      "visitor": visit.visitor}, mission="escort")
        new = {robot: task for robot, task in keep.items() if before.get(robot) != task}
        for robot, task in sorted(new.items()):
            entry = self.board.get(task)
            outs.append(self.out(contract.topic("task", robot),
                                 contract.write("task", order="assign", task=task, mission=entry.mission,
                                                params=entry.params)))
        visit.stands = keep
        self.board.note_guidance(visit.visitor, "stands", ", ".join(f"{r}: {t}" for r, t in sorted(keep.items()))
                                 or "none", now)
        return outs

    def _assign(self, visit: Visit, robot: str, params: dict, mission: str = "guide") -> str:
        visit.count += 1
        name = f"{visit.task}.{visit.count}"[:64]
        self.board.submit(mission, params, self.now(), task=name)
        self.board.move(name, "assigned", self.now(), robot=robot, reason=f"guiding {visit.visitor}")
        return name

    def _abort(self, robot: str, task: str, why: str) -> list:
        if self.board.get(task).status in ("done", "failed"):
            return []
        self.board.move(task, "failed", self.now(), reason=why)
        return [self.out(contract.topic("task", robot), contract.write("task", order="abort", task=task, reason=why))]

    # -- what robots saw -------------------------------------------------------------------------

    def heard(self, message: Message) -> list:
        body, now = message.body, self.now()
        visit = self.visits.get(body["visitor"])
        if visit is None or visit.status != "guided":
            log.info("%s saw visitor %s, whom nobody guides now", message.robot, body["visitor"])
            return []
        event, at, went = body["event"], body["at"], body.get("went")
        self.board.note_guidance(visit.visitor, event, f"{message.robot} at {at}" + (f", into {went}" if went else ""),
                                 now)
        ways = self._ways(self.building.locations[visit.goal].floor)
        if event == "arrived":
            visit.status, visit.at = "arrived", visit.goal  # the robots' tasks end by themselves
            self.board.move(visit.task, "done", now, reason=f"{visit.visitor} reached {visit.goal}")
            return [self.message()]
        if went is None or went not in ways.centres or at not in ways.centres:
            return []
        visit.at, visit.came_from = went, at
        if event == "passed":
            return [self.message()]
        before = dict(visit.stands)
        robots = self._robots(ways, visit.visitor)
        visit.plan = plan(ways, went, at, visit.goal, robots, holds=HOLDS)  # the robot that saw it asks them to wait
        self.board.note_guidance(visit.visitor, "re-planned", _summary(visit.plan), now)
        return self._orders(visit, ways, before) + [self.message()]

    def message(self):
        """The retained guidance: every visitor being guided, and the last ones there."""
        visits = sorted(self.visits.values(), key=lambda v: (v.status != "guided", v.task))[:SHOWN]
        shown = []
        for visit in visits:
            stands = []
            for robot, task in sorted(visit.stands.items()):
                stand = visit.plan.stand_of(robot)
                if stand is not None:
                    stands.append({"robot": robot, "at": stand.at, "toward": stand.toward, "task": task})
            shown.append({"visitor": visit.visitor, "task": visit.task, "goal": visit.goal, "at": visit.at,
                          "way": visit.plan.way[:200], "stands": stands, "escort": visit.plan.escort,
                          "hold": visit.plan.hold, "status": visit.status})
        return self.out(contract.topic("guidance"), contract.write("guidance", time=round(self.now(), 2),
                                                                   visitors=shown), True)


def _summary(chosen: Plan) -> str:
    if chosen.escort is not None:
        return f"{chosen.escort} escorts the visitor"
    stands = ", ".join(f"{s.robot} at {s.at}" for s in chosen.stands) or "nobody stands"
    wait = f"; the visitor waits {chosen.hold:g} s" if chosen.hold else ""
    return f"{stands}{wait} (way {' > '.join(chosen.way)})"[:512]
