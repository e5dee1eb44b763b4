"""Who gives way to whom where fleet robots share a building, as each robot decides it from its own
pose (its localization's) and the states the others published (app.fleet.peers), never from where
they really are.

A robot makes room for one whose last state says it is busy and its way is blocked, and which may
be within NEAR metres of it (a silent robot's disc of uncertainty counted: Seen.gap): an idle robot
always, and so does a busy one standing still with nowhere to drive (waiting for an elevator or for
someone to open a door: standing on the landing, it is in the way of whoever comes out); another busy
one only when its own way is blocked too and its name sorts after the other's (of two that block each
other, one steps aside, the same one whichever looks first). A robot already giving way does not
start again. An idle robot whose way is blocked (going home, or out of an elevator's cab, where the car
would wait for it) is made room for by idle robots whose own way is clear (of two idle ones blocking
each other, by name as above).

An elevator's cab is the exception: a robot in one never steps aside for one outside it (it has nowhere
to go, and the car waits for it: those inside come out first), and of two busy robots blocking each
other in its doorway, the one outside steps aside, whatever their names.

With the coordinator's turns, a robot standing still for its turn at a resource makes room for the
robot whose turn it is when that one's way is blocked within HOLDER_NEAR metres (`holders_to_make_room_for`):
the one with the turn is on its way to the resource, and its way there may end on the very spot the
waiting one stands on (the spot inside a room's door that the waiting one came in by), farther than
NEAR from where it is held up.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from app.fleet.peers import Peers, Seen
from hal.interfaces import Pose2D
from world.building import Building

NEAR = 2.5  # metres: a robot this close to a busy one that is blocked gives way
HOLDER_NEAR = 5.0  # metres: a robot waiting for its turn this close to the blocked robot whose turn it is


@dataclass(frozen=True)
class Me:
    """A robot as it knows itself."""

    robot: str
    pose: Pose2D
    busy: bool
    blocked: bool
    away: bool  # it is giving way already
    standing: bool = False  # busy, with no goal to drive to (it waits where it is)


def cabs(building: Building) -> Callable[[Pose2D], bool]:
    """Whether a pose is in one of `building`'s elevator cabs."""
    names = building.elevator_cabs()
    return lambda pose: pose.floor in building.floors and building.location_at(pose.x, pose.y, pose.floor) in names


def to_make_room_for(me: Me, peers: Peers, now: float,
                     in_cab: Callable[[Pose2D], bool] = lambda pose: False) -> list[Seen]:
    """The robots `me` should give way to, by what they said, the likeliest nearest first (`in_cab`: whether
    a pose is in an elevator's cab, see above)."""
    if me.away:
        return []
    found, mine = [], None
    for seen in peers.near(me.pose, NEAR, now):
        if not seen.blocked:
            continue
        mine = in_cab(me.pose) if mine is None else mine  # only once someone near is blocked
        theirs = in_cab(seen.pose)
        if mine and not theirs:
            continue  # those in the cab come out first
        if not seen.busy:  # an idle one on its way home (or out of a cab): idle robots make room for it
            steps_aside = not me.busy and (not me.blocked or me.robot > seen.robot)
        elif me.busy and not me.standing:  # a standoff: the one outside the cab steps aside, else by name
            steps_aside = me.blocked and (theirs if theirs != mine else me.robot > seen.robot)
        else:
            steps_aside = True
        if steps_aside:
            found.append(seen)
    return found


def holders_to_make_room_for(me: Me, peers: Peers, now: float, holders: set[str]) -> list[Seen]:
    """The robots whose turn `me` stands waiting for (`holders`, by the coordinator's answers) that are
    blocked within HOLDER_NEAR metres, the nearest first (see above)."""
    if me.away or not holders:
        return []
    return [seen for seen in peers.near(me.pose, HOLDER_NEAR, now) if seen.robot in holders and seen.blocked]
