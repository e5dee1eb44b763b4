"""Who gives way to whom where fleet robots share a building, as each robot decides it from its own
pose (its localization's) and the states the others published (app.fleet.peers), never from where
they really are.

A robot makes room for one whose last state says it is busy and its way is blocked, and which may
be within NEAR metres of it (a silent robot's disc of uncertainty counted: Seen.gap): an idle robot
always; a busy one only when its own way is blocked too and its name sorts after the other's (of
two that block each other, one steps aside, the same one whichever looks first). A robot already
giving way does not start again.
"""

from __future__ import annotations

from dataclasses import dataclass

from app.fleet.peers import Peers, Seen
from hal.interfaces import Pose2D

NEAR = 2.5  # metres: a robot this close to a busy one that is blocked gives way


@dataclass(frozen=True)
class Me:
    """A robot as it knows itself."""

    robot: str
    pose: Pose2D
    busy: bool
    blocked: bool
    away: bool  # it is giving way already


def to_make_room_for(me: Me, peers: Peers, now: float) -> list[Seen]:
    """The robots `me` should give way to, by what they said, the likeliest nearest first."""
    if me.away:
        return []
    found = []
    for seen in peers.near(me.pose, NEAR, now):
        if not (seen.busy and seen.blocked):
            continue
        if me.busy and not (me.blocked and me.robot > seen.robot):
            continue  # busy and not in a standoff with it, or it has the way
        found.append(seen)
    return found
