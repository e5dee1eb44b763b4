"""What the navigator tries once per goal before it gives up on it (Nav2's recovery behaviours).

A robot whose scan no longer fits the map where it believes it is has been carried off, or its
odometry lied: it relocalizes globally (the particle filter restarts from where the scan fits,
`hal.nav.relocalization`) and turns a full circle in place, so that the scans of the turn tell the
hypotheses apart. A robot that is where it thinks but makes no progress backs off a little with its
obstacle marks forgotten (stuck escape). Either way it then plans afresh; when that fails too, the
goal fails and the skill above decides (replan, give up). A robot whose scans still fit nowhere after
the turn fails the goal with a reason that starts with `LOST`: the navigation skills then ask a
person nearby which room this is (skills/navigation.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hal.interfaces import Velocity

LOST = "lost"  # how the reason of a goal failed because the robot does not know where it is begins
LOST_FIT = 0.5  # a scan fitting the map less than this share of how a matching scan does: lost
SPIN_SPEED = 0.6  # rad/s, turning in place to relocalize
BACK_SPEED = 0.15  # m/s, backing off when stuck
BACK_TIME = 2.0  # seconds


@dataclass(frozen=True)
class Recovery:
    kind: str  # "relocalize" or "escape"
    until: float  # simulated time the manoeuvre ends
    velocity: Velocity
    reason: str  # why the goal would have failed


def relocalize(now: float) -> Recovery:
    return Recovery("relocalize", now + 2 * math.pi / SPIN_SPEED, Velocity(0.0, SPIN_SPEED), "")


def escape(now: float, clear_behind: bool) -> Recovery:
    """Back off when nothing is behind; else turn half round in place, to see the way out."""
    if clear_behind:
        return Recovery("escape", now + BACK_TIME, Velocity(-BACK_SPEED, 0.0), "")
    return Recovery("escape", now + math.pi / SPIN_SPEED, Velocity(0.0, SPIN_SPEED), "")
