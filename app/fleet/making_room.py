"""Robots of one world making room for each other by the local give-way rules (app.fleet.giving_way),
from what each heard of the others (app.fleet.peers), for a loop that steps a shared world (the
traffic bench; app.fleet.sim keeps its own, with parking).

Each tick, every robot that should make room for another steps aside to a free spot off the
other's probable way (the line through the two robots, on past the one stepping aside:
`probable_way`; app.fleet.give_way_spot): a busy one that is driving through its navigator's `give_way`
(its goal kept, resumed after WAIT_AWAY / 2 seconds), an idle one or one standing still by driving
there (what it waits for, an elevator say, finds it there). It then gives way to nobody else
for WAIT_AWAY seconds. `steps_aside(name, other)` lets the caller (the coordinator's traffic rule)
send a robot away for another in the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from app.fleet.give_way_spot import TAKEN, away_from
from app.fleet.giving_way import Me, cabs, holders_to_make_room_for, to_make_room_for
from app.fleet.peers import Peers
from hal.interfaces import NavigationFeedback, Pose2D, Request
from hal.nav.navigator import Navigator
from world.building import Building

WAIT_AWAY = 15.0  # seconds a robot that stepped aside gives way to nobody else
# A busy robot blocked this long with a person its lidar tracks this near (none of the robots it heard of)
# steps aside for them: a walker who yields to robots waits for it, turns back, and comes again (a room
# with one door on their route), so a robot waiting in front of a doorway for them waits for ever.
# 3 s: a walker who yields turns back after 5 (hal.sim.people.GIVE_WAY_AFTER); at 2 s robots stepped aside for
# people passing by, and bench/traffic's 5 robots took 234.1 s instead of 216.9 (seed 0)
PERSON_BLOCKS = (3.0, 2.0)  # (seconds blocked, metres)


def probable_way(there: Pose2D, here: Pose2D, beyond: float = 6.0) -> list[tuple[float, float]]:
    """Where a robot at `there` blocked by one at `here` may be going, as far as the other can tell from
    two published poses: along the line through both, on past `here` by `beyond` metres."""
    gap = math.hypot(here.x - there.x, here.y - there.y)
    if gap < 1e-6:
        return []
    ux, uy = (here.x - there.x) / gap, (here.y - there.y) / gap
    return [(there.x + ux * d, there.y + uy * d) for d in np.arange(0.0, gap + beyond, 0.25)]


def standing_by(peers: Peers, other: str, floor: str) -> list[tuple[float, float]]:
    """Where the robots a robot has heard of stand on `floor`, but `other` (the one it makes room for)."""
    return [(seen.pose.x, seen.pose.y) for seen in peers.seen.values()
            if seen.robot != other and seen.pose.floor == floor]


@dataclass
class StepAside:
    """One robot stepping aside: who, for whom, where to, when, and by which rule."""

    robot: str
    to: str
    spot: Pose2D
    at: float
    by: str  # "local" (app.fleet.giving_way) or the coordinator's reason
    drive: Request[NavigationFeedback] | None = None  # the drive to the spot of one without a goal (else it waits)


@dataclass
class MakingRoom:
    building: Building
    away_until: dict[str, float] = field(default_factory=dict)
    log: list[StepAside] | None = field(default_factory=list)  # every step aside (None: kept by nobody, a live world)

    def __post_init__(self) -> None:
        self.in_cab = cabs(self.building)

    def away(self, robot: str, now: float) -> bool:
        return self.away_until.get(robot, 0.0) > now

    def tick(self, navigators: dict[str, Navigator], busy: dict[str, bool], peers: dict[str, Peers],
             now: float, local: dict[str, bool] | None = None,
             waiting_for: dict[str, set[str]] | None = None) -> list[StepAside]:
        """Every robot that should, by the local rules, steps aside (see above), or else for a person in
        its way (`for_people`); those that did.
        `local[name]` False: that robot's head-on meetings are the coordinator's to settle, not its own
        (it still makes room when idle). `waiting_for[name]`: the robots whose turns it stands waiting
        for (app.fleet.giving_way.holders_to_make_room_for)."""
        moved = []
        for name, navigator in navigators.items():
            me = Me(name, navigator.pose(), busy[name], navigator.blocked, self.away(name, now),
                    standing=busy[name] and navigator.goal is None)
            holders = holders_to_make_room_for(me, peers[name], now, (waiting_for or {}).get(name, set()))
            for seen in holders + to_make_room_for(me, peers[name], now, self.in_cab):
                if me.busy and not me.standing and local is not None and not local.get(name, True):
                    continue  # a standoff of two busy robots: the coordinator says who backs off
                step = self.steps_aside(name, navigator, busy[name], seen.robot, seen.pose, now, "local",
                                        off=probable_way(seen.pose, me.pose),
                                        taken=standing_by(peers[name], seen.robot, me.pose.floor))
                if step is not None:
                    moved.append(step)
                    break
            else:
                step = self.for_people(name, navigator, busy[name], peers[name], now)
                if step is not None:
                    moved.append(step)
        return moved

    def for_people(self, name: str, navigator: Navigator, busy: bool, peers: Peers, now: float) -> StepAside | None:
        """Robot `name`, busy and blocked for PERSON_BLOCKS[0] seconds with a person within PERSON_BLOCKS[1]
        metres (by its lidar; a cluster where a robot it heard of stands is that robot), steps aside off the
        line through the person and itself; None when it does not."""
        seconds, near = PERSON_BLOCKS
        if not busy or self.away(name, now) or navigator.blocked_for() < seconds - 1e-9:
            return None
        here = navigator.pose()
        robots = standing_by(peers, "", here.floor)
        people = [p for p in navigator.people_near(near) if all(math.dist(p, r) > TAKEN for r in robots)]
        if not people:
            return None
        x, y = min(people, key=lambda p: math.hypot(p[0] - here.x, p[1] - here.y))
        person = Pose2D(x, y, 0.0, here.floor)
        return self.steps_aside(name, navigator, busy, "a person", person, now, "person",
                                off=probable_way(person, here), taken=robots)

    def steps_aside(self, name: str, navigator: Navigator, busy: bool, other: str, there: Pose2D, now: float,
                    by: str, off: list[tuple[float, float]] | None = None,
                    taken: list[tuple[float, float]] | None = None) -> StepAside | None:
        """Robot `name` steps aside for `other` (at `there`, going along `off`, other robots standing at
        `taken`); None when it cannot."""
        spot = away_from(self.building, navigator.pose(), there, off or (), taken=taken or ())
        if spot is None:
            return None
        drive = None
        if busy and navigator.goal is not None:
            if not navigator.give_way(spot, WAIT_AWAY / 2):
                return None
        else:
            drive = navigator.go_to(spot)
        self.away_until[name] = now + WAIT_AWAY
        step = StepAside(name, other, spot, now, by, drive)
        if self.log is not None:
            self.log.append(step)
        return step
