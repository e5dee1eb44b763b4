"""Simulated visitors walking one floor's walkways (world.walkways) to a room, tick by tick.

A visitor has their own pace and ways (`Traits`, drawn from the run's seed when the visitor is made,
never from how the run goes): walking speed, the chance of a wrong turn where a robot shows the way,
the chance of finding the right way alone, and how long they stop to ask or read the signs.

They walk in straight lines from link to link (a door, an open border) and decide where to go on as
they come into a location:
- the goal: they walk to its centre, and have arrived;
- only one way on (besides back): they take it; none: a dead end, they turn back;
- walking with an escort: where it leads, at the slower of their paces;
- a choice, and a robot showing the way there (`shown`): they follow it, or with their chance of a
  wrong turn take another way on, picked at random;
- a choice and nobody showing the way: they stop ASK seconds (asking someone, reading the signs),
  then take the right way (the shortest from there) with their chance of finding it alone, else
  another way on at random.
A way on other than the shortest from where they are is a wrong turn (counted, and said as an event).
Nothing else changes their mind: a visitor who went wrong goes on deciding the same way.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from dataclasses import dataclass, field

from world.walkways import Point, Walkways

SPEED = (0.9, 1.4)  # m/s, the range of visitors' paces
WRONG_SHOWN = (0.05, 0.25)  # chance of a wrong turn where a robot shows the way
RIGHT_ALONE = (0.3, 0.7)  # chance of finding the right way without anyone showing it
ASK = (8.0, 20.0)  # seconds stopping to ask or read the signs


@dataclass(frozen=True)
class Traits:
    speed: float
    wrong_shown: float
    right_alone: float
    ask: float


def draw_traits(rng: random.Random) -> Traits:
    """A visitor's traits, from `rng` (the run's seed)."""
    return Traits(rng.uniform(*SPEED), rng.uniform(*WRONG_SHOWN), rng.uniform(*RIGHT_ALONE), rng.uniform(*ASK))


@dataclass
class Visitor:
    """One visitor on their way from `location` to `goal`; `rng` draws their choices."""

    name: str
    walkways: Walkways
    location: str
    goal: str
    traits: Traits
    rng: random.Random
    point: Point = (0.0, 0.0)
    came_from: str | None = None
    toward: str | None = None  # the location they are walking to (None: to this one's centre)
    target: Point | None = None
    stopped: float = 0.0  # seconds left standing (asking, or waiting for an escort)
    arrived: bool = False
    wrong_turns: int = 0
    walked: float = 0.0  # metres
    led_by: str | None = None  # the robot escorting them, if any: they follow it, at its pace
    pace_cap: float = math.inf  # m/s: walking with a slower robot
    events: list[dict] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.point = self.walkways.centres[self.location]

    @property
    def heading(self) -> float:
        """Where they are facing (their last leg's direction), radians."""
        if self.target is None or self.target == self.point:
            return 0.0
        return math.atan2(self.target[1] - self.point[1], self.target[0] - self.point[0])

    def start(self, shown: Callable[[str], str | None]) -> None:
        """Decide the first way on, from where they stand."""
        self._decide(shown)

    def step(self, dt: float, shown: Callable[[str], str | None], now: float) -> None:
        """`dt` seconds of walking; `shown(location)` is the way on a robot shows there, if any."""
        if self.arrived:
            return
        if self.stopped > 0:
            self.stopped = max(0.0, self.stopped - dt)
            if self.stopped > 0 or self.target is not None:
                return
            self._choose(shown, asked=True, now=now)
            return
        if self.target is None:
            return
        left = min(self.traits.speed, self.pace_cap) * dt
        while left > 0 and self.target is not None and self.stopped == 0:
            gap = math.dist(self.point, self.target)
            if gap > left:
                f = left / gap
                self.point = (self.point[0] + f * (self.target[0] - self.point[0]),
                              self.point[1] + f * (self.target[1] - self.point[1]))
                self.walked += left
                return
            self.point, self.walked, left = self.target, self.walked + gap, left - gap
            self._reached(shown, now)

    def _reached(self, shown: Callable[[str], str | None], now: float) -> None:
        if self.toward is None:  # the goal's centre
            self.target, self.arrived = None, True
            self.events.append({"kind": "visitor", "visitor": self.name, "event": "arrived", "at": self.goal,
                                "time": round(now, 2)})
            return
        self.came_from, self.location, self.toward = self.location, self.toward, None
        self.events.append({"kind": "visitor", "visitor": self.name, "event": "entered", "at": self.location,
                            "from": self.came_from, "time": round(now, 2)})
        self._decide(shown, now)

    def _decide(self, shown: Callable[[str], str | None], now: float = 0.0) -> None:
        if self.location == self.goal:
            self.toward, self.target = None, self.walkways.centres[self.goal]
            return
        on = self._ways_on()
        if len(on) == 1 or shown(self.location) is not None:
            self._choose(shown, asked=False, now=now)
        else:
            self.target, self.stopped = None, self.traits.ask  # nobody to show the way: they ask
            self.events.append({"kind": "visitor", "visitor": self.name, "event": "asks", "at": self.location,
                                "time": round(now, 2)})

    def _ways_on(self) -> list[str]:
        on = [n for n in self.walkways.ways_on(self.location) if n != self.came_from]
        if not on and self.came_from is not None:
            return [self.came_from]  # a dead end: back
        return on

    def right_way(self) -> str:
        return self.walkways.way(self.location, self.goal, self.came_from)[1]

    def _choose(self, shown: Callable[[str], str | None], asked: bool, now: float) -> None:
        on, right = self._ways_on(), self.right_way()
        told = shown(self.location)
        # Two draws at every choice, whatever is chosen: two runs of one visitor that differ only in who
        # shows them the way make the same draws at their first choices (common random numbers).
        chance, which = self.rng.random(), self.rng.random()
        if len(on) == 1:
            pick = on[0]
        elif self.led_by is not None and told is not None:
            pick = told  # walking with the robot: where it goes
        elif told is not None and told in on:
            others = [n for n in on if n != told]
            pick = others[int(which * len(others))] if chance < self.traits.wrong_shown else told
        else:
            others = [n for n in on if n != right]
            pick = right if chance < self.traits.right_alone or not others else others[int(which * len(others))]
        self.go(pick, now, asked)

    def go(self, pick: str, now: float, asked: bool = False) -> None:
        """Walk on to `pick` (a neighbour of where they are)."""
        right = self.right_way()
        if pick != right:
            self.wrong_turns += 1
            self.events.append({"kind": "visitor", "visitor": self.name, "event": "wrong turn", "at": self.location,
                                "took": pick, "right": right, "time": round(now, 2)})
        self.toward, self.target = pick, self.walkways.link(self.location, pick)


def destinations(walkways: Walkways) -> list[str]:
    """The rooms visitors ask for: every location that is no decision point of any way (no junction,
    no lobby) and no cab, by name."""
    return sorted(n for n in walkways.centres if n not in walkways.cabs and len(walkways.ways_on(n)) < 3
                  and not walkways.is_lobby(n))
