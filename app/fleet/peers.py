"""What one robot of a fleet knows of the others: the last state each published (app.fleet.contract:
state, heard over MQTT), and when it heard it on its own clock. It gives way from these, never from
where the others really are.

A robot publishes its state every STATE_EVERY seconds (app.fleet.agent; the shared world also when
its way becomes blocked or clear), so a state younger than FRESH says where it is. An older one
(the robot fell silent: its link, its agent, a fault) says where it was: it is taken to be anywhere
within `spread` of that pose, a disc growing at the fleet's top speed (SPEED, the base's velocity
limit) from FRESH on, so it is given way to from farther off the longer it is silent. After FORGET
seconds of silence its state is dropped: a robot that said nothing for that long is not waited on
(its last will marks it offline, app.fleet.link.KEEPALIVE, long before).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

from app.fleet.agent import STATE_EVERY
from hal.interfaces import DriveLimits, Pose2D

FRESH = STATE_EVERY + 0.25  # seconds: a state is due every STATE_EVERY; a little slack for the tick
SPEED = DriveLimits().max_linear  # metres a second: the farthest a silent robot may have gone
FORGET = 30.0  # seconds of silence after which a robot's last state is no longer counted


@dataclass(frozen=True)
class Seen:
    """A robot as its last state said: where, busy, its way blocked, and when that was heard."""

    robot: str
    pose: Pose2D
    busy: bool
    blocked: bool
    heard_at: float

    def age(self, now: float) -> float:
        return max(0.0, now - self.heard_at)

    def spread(self, now: float) -> float:
        """Metres from `pose` it may be by `now`: 0 while its state is fresh, then growing at SPEED."""
        return max(0.0, self.age(now) - FRESH) * SPEED

    def gap(self, pose: Pose2D, now: float) -> float:
        """The least distance from `pose` it may be at (inf on another floor)."""
        if pose.floor != self.pose.floor:
            return math.inf
        return max(0.0, math.hypot(pose.x - self.pose.x, pose.y - self.pose.y) - self.spread(now))


class Peers:
    """The states robot `me` has heard of the others."""

    def __init__(self, me: str):
        self.me = me
        self.seen: dict[str, Seen] = {}
        self.heard_count: Counter[str] = Counter()  # states heard per robot (to know all sent have come)

    def heard(self, body: dict[str, Any], now: float) -> None:
        """A state message's payload (checked by the contract), heard at `now`."""
        robot = body["robot"]
        if robot == self.me:
            return
        p = body["pose"]
        self.seen[robot] = Seen(robot, Pose2D(p["x"], p["y"], p["theta"], p["floor"]), bool(body["busy"]),
                                bool(body.get("blocked", False)), now)
        self.heard_count[robot] += 1

    def near(self, pose: Pose2D, reach: float, now: float) -> list[Seen]:
        """The robots that may be within `reach` metres of `pose` by what they said, nearest first."""
        found = [s for s in self.seen.values() if s.age(now) <= FORGET and s.gap(pose, now) <= reach]
        return sorted(found, key=lambda s: (s.gap(pose, now), s.robot))
