"""One visitor guided to a room by the fleet, in-process and tick by tick: the planner
(app.fleet.guidance) sends robots to stand at decision points, a simulated visitor
(hal.sim.humans.visitors) walks, each robot shows an arrow and says the way when the visitor comes
within NEAR metres (app.fleet.guidance; on its way to its point, too), stays LINGER seconds after it
has shown them the way and they walked on, then drives back to its task. A wrong turn is seen (by
the robot standing there, or by the building's tracking of the visitor where none stands: the
coordinator knows the location they walk into) and the plan is made again from where they are
going: robots sent to points no longer on the way go back, others are sent; a robot that saw the
turn may ask the visitor to wait where they are for them. With `escort`, one robot fetches the
visitor and walks with them.

Robots drive the walkways at the planner's speed (no physics: this is the coordination, not the
driving; the fleet sim has that). Every robot second away from its task is diverted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from app.fleet.guidance import (
    HOLDS,
    LINGER,
    NEAR,
    ROBOT_SPEED,
    WEIGHT,
    Plan,
    Robot,
    Stand,
    best,
    plan,
    plan_escort,
    words,
)
from hal.sim.humans.visitors import Visitor
from world.walkways import Point, Walkways

DT = 0.5  # seconds a tick
LIMIT = 900.0  # seconds the visitor has to reach the goal
BACK_LIMIT = 600.0  # seconds more for the robots to get back to their tasks


@dataclass
class GuideRobot:
    """A robot of the episode: where it is, where it drives, what it does for the visitor."""

    name: str
    home: str
    location: str
    point: Point
    legs: list[tuple[str, Point]] = field(default_factory=list)  # (location it is in there, point)
    job: str = "working"  # working, going, standing, returning, fetching, escorting
    stand: Stand | None = None
    passed_at: float | None = None
    shown_to: bool = False
    diverted: float = 0.0

    def as_robot(self) -> Robot:
        return Robot(self.name, self.location, self.point, self.home)


@dataclass
class VisitResult:
    reached: bool
    time: float  # seconds until the visitor reached the goal (LIMIT if they did not)
    wrong_turns: int
    diverted_minutes: float
    replans: int
    events: list[dict]


class GuidedVisit:
    def __init__(self, walkways: Walkways, robots: list[GuideRobot], visitor: Visitor, escort: bool | None = False,
                 weight: float = WEIGHT, dt: float = DT, limit: float = LIMIT):
        """`escort`: True, one robot escorts the visitor; False, robots stand along the way; None, the
        cheaper of the two by the planner's objective (app.fleet.guidance.best)."""
        self.walkways, self.visitor, self.escort, self.weight = walkways, visitor, escort, weight
        self.robots = {r.name: r for r in robots}
        self.dt, self.limit, self.now = dt, limit, 0.0
        self.events: list[dict] = visitor.events  # one list, the visitor's and the robots' in the order they happen
        self.replans = 0
        self.plan: Plan | None = None
        self.reached_at: float | None = None
        self.start_at: float | None = None  # when the visitor sets off (after the wait they were asked for)

    def emit(self, event: dict) -> None:
        self.events.append({**event, "time": round(self.now, 2)})

    # -- planning --------------------------------------------------------------------------------

    def _replan(self, at: str, came_from: str | None, holds: tuple[float, ...] = (0.0,)) -> None:
        robots = [r.as_robot() for r in self.robots.values() if r.job in ("working", "going", "standing",
                                                                          "returning")]
        self.plan = plan(self.walkways, at, came_from, self.visitor.goal, robots, self.weight, holds)
        self.emit({"kind": "guide", "event": "plan", "from": at, "way": self.plan.way,
                   "stands": {s.at: s.robot for s in self.plan.stands}, "hold": self.plan.hold})
        for robot in self.robots.values():
            stand = self.plan.stand_of(robot.name)
            if stand is not None:
                if robot.stand is None or (robot.stand.at, robot.stand.point) != (stand.at, stand.point):
                    self._send(robot, stand.at, stand.point, "going")
                    self.emit({"kind": "guide", "robot": robot.name, "event": "sent", "to": stand.at})
                robot.stand, robot.passed_at, robot.shown_to = stand, None, False
            elif robot.stand is not None:
                self._home(robot)

    def _send(self, robot: GuideRobot, to: str, point: Point, job: str) -> None:
        robot.job = job
        if robot.location == to:
            robot.legs = [(to, point)]
            return
        way = self.walkways.way(robot.location, to)
        robot.legs = [(b, self.walkways.link(a, b)) for a, b in zip(way, way[1:])] + [(to, point)]

    def _home(self, robot: GuideRobot) -> None:
        robot.stand, robot.passed_at = None, None
        self._send(robot, robot.home, self.walkways.centres[robot.home], "returning")
        self.emit({"kind": "guide", "robot": robot.name, "event": "returns to its task", "to": robot.home})

    # -- what the visitor sees -------------------------------------------------------------------

    def shown(self, location: str) -> str | None:
        """The way on a robot shows the visitor at `location`, if one stands there near them."""
        for robot in self.robots.values():
            if robot.job == "escorting":
                return self.walkways.way(location, self.visitor.goal, self.visitor.came_from)[1]
            stand = robot.stand
            if (robot.job in ("standing", "going") and stand is not None and stand.at == location
                    and math.dist(robot.point, self.visitor.point) <= NEAR):
                if not robot.shown_to:
                    screen, said = words(self.walkways, stand, self.visitor.goal)
                    self.emit({"kind": "guide", "robot": robot.name, "event": "shows", "at": location, "text": screen})
                    self.emit({"kind": "guide", "robot": robot.name, "event": "says", "at": location, "text": said})
                    robot.shown_to = True
                return stand.toward
        return None

    # -- the loop --------------------------------------------------------------------------------

    def start(self) -> None:
        """The first plan, as the visitor asks at the entrance (or the escort sent for them)."""
        visitor = self.visitor
        robots = [r.as_robot() for r in self.robots.values()]
        if self.escort is None:
            chosen = best(self.walkways, visitor.location, visitor.goal, robots, self.weight)
            self.escort = chosen.escort is not None
        if self.escort:
            self.plan = plan_escort(self.walkways, visitor.location, None, visitor.goal, robots, self.weight)
            escort = self.robots[str(self.plan.escort)]
            self._send(escort, visitor.location, visitor.point, "fetching")
            self.emit({"kind": "guide", "robot": escort.name, "event": "sent to escort", "to": visitor.location})
        else:
            self._replan(visitor.location, None, HOLDS)  # at the entrance, they may wait for the robots
            self.start_at = self.plan.hold if self.plan else 0.0

    @property
    def over(self) -> bool:
        """The visitor there (or out of time) and every robot back at its task (or out of time too)."""
        working = all(r.job == "working" for r in self.robots.values())
        return ((self.visitor.arrived or self.now >= self.limit)
                and (working or self.now >= self.limit + BACK_LIMIT))

    def result(self) -> VisitResult:
        visitor = self.visitor
        return VisitResult(visitor.arrived, round(self.reached_at if self.reached_at is not None else self.limit, 2),
                           visitor.wrong_turns, round(sum(r.diverted for r in self.robots.values()) / 60, 3),
                           self.replans, list(self.events))

    def run(self) -> VisitResult:
        self.start()
        while not self.over:
            self.tick()
        return self.result()

    def tick(self) -> None:
        visitor, before = self.visitor, len(self.visitor.events)
        if self.start_at is not None and self.now >= self.start_at - 1e-9:
            self.start_at = None
            visitor.start(self.shown)
        if not visitor.arrived and not self._waiting_for_escort() and self.start_at is None:
            visitor.step(self.dt, self.shown, self.now)
        self.now += self.dt
        for event in [e for e in visitor.events[before:] if e["kind"] == "visitor"]:
            if event["event"] == "wrong turn" and not self.escort:
                self._wrong_turn(event)
            if event["event"] == "arrived" and self.reached_at is None:
                self.reached_at = self.now
        for robot in self.robots.values():
            self._robot_tick(robot)

    def _wrong_turn(self, event: dict) -> None:
        """Plan again from where the visitor is going. A robot that showed them the way there saw the
        turn: it may ask them to wait where they are for the robots of the new plan (HOLDS)."""
        self.replans += 1
        seen = next((r for r in self.robots.values() if r.job == "standing" and r.stand is not None
                     and r.stand.at == event["at"] and r.shown_to), None)
        self._replan(event["took"], event["at"], HOLDS if seen is not None else (0.0,))
        if seen is not None and self.plan is not None and self.plan.hold > 0:
            self.visitor.stopped = self.plan.hold
            self.emit({"kind": "guide", "robot": seen.name, "event": "says", "at": event["at"],
                       "text": f"Not that way: please wait there, a robot will show you the way to "
                               f"{self.visitor.goal}"})

    def _waiting_for_escort(self) -> bool:
        return self.escort and not any(r.job == "escorting" for r in self.robots.values())

    def _robot_tick(self, robot: GuideRobot) -> None:
        visitor = self.visitor
        if robot.job != "working":
            robot.diverted += self.dt
        if robot.job == "escorting":
            robot.location, robot.point = visitor.location, visitor.point  # side by side
            if visitor.arrived:
                robot.job = "standing"
                self._home(robot)
            return
        if robot.legs:
            self._drive(robot, ROBOT_SPEED * self.dt)
            if not robot.legs:
                self._arrived(robot)
            return
        if robot.job == "standing" and robot.stand is not None:
            if (robot.passed_at is None and robot.shown_to and visitor.location == robot.stand.at
                    and visitor.toward is not None):  # shown the way, they have walked on
                robot.passed_at = self.now
            if visitor.arrived or (robot.passed_at is not None and self.now - robot.passed_at >= LINGER):
                self._home(robot)

    def _drive(self, robot: GuideRobot, metres: float) -> None:
        while metres > 0 and robot.legs:
            location, point = robot.legs[0]
            gap = math.dist(robot.point, point)
            if gap > metres:
                f = metres / gap
                robot.point = (robot.point[0] + f * (point[0] - robot.point[0]),
                               robot.point[1] + f * (point[1] - robot.point[1]))
                return
            robot.point, robot.location, metres = point, location, metres - gap
            robot.legs.pop(0)

    def _arrived(self, robot: GuideRobot) -> None:
        if robot.job == "going":
            robot.job = "standing"
            self.emit({"kind": "guide", "robot": robot.name, "event": "stands", "at": robot.location})
        elif robot.job == "returning":
            robot.job = "working"
            self.emit({"kind": "guide", "robot": robot.name, "event": "back at its task", "at": robot.location})
        elif robot.job == "fetching":
            robot.job = "escorting"
            self.visitor.led_by, self.visitor.pace_cap = robot.name, ROBOT_SPEED
            self.emit({"kind": "guide", "robot": robot.name, "event": "says", "at": robot.location,
                       "text": f"Follow me to {self.visitor.goal}"})
            self.visitor.start(self.shown)

