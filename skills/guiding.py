"""Skills of a robot guiding a visitor (issue 45): what it saw the visitor do, said as a `visitor` event
for the fleet to pass on to the coordinator (app.fleet.agent publishes it on the contract's
`bwi/v1/<robot>/visitor`; the coordinator re-plans a wrong turn: app.fleet.guiding).

`watch_visitor`, at a decision point: it waits for someone to come within `near` metres (in its
lidar, perception/people.py), then follows them from scan to scan (the nearest person to where they
were) until they are in a location other than the one they were first seen in and the point
itself: that is the way they went (everyone who comes near is followed: a cluster of returns that
is no one, never moving, never goes anywhere). Into the way shown (`toward`): passed; into their destination: arrived;
anywhere else: a wrong turn into there. A person lost from sight (behind a door jamb, out of
range) is taken to have gone on the way they were walking: where their last steps lead.

`visitor_arrived`: an escort says the visitor is in the room they asked for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from py_trees.common import Status

from perception.people import detect_people
from skills.base import Skill
from skills.ports import PortInformation

FOLLOW_RANGE = 10.0  # metres from the robot it follows someone in its scans
STEP = 1.5  # metres a person may move between two scans and still be the one followed
LOST_AFTER = 2.0  # seconds out of sight after which they have gone where their last steps lead
AHEAD = 1.5  # metres ahead of where they were last seen, along their steps, taken as where they went


@dataclass
class Track:
    """Someone followed from scan to scan: where they are, where they were a step before (their
    heading), when last seen, and the location they were in when they came near."""

    at: tuple[float, float]
    seen_at: float
    first: str | None
    before: tuple[float, float] | None = None

    def moved_to(self, at: tuple[float, float], now: float) -> None:
        if math.dist(at, self.at) > 0.05:
            self.before = self.at
        self.at, self.seen_at = at, now

    def ahead(self) -> tuple[float, float]:
        """Where their last steps lead, AHEAD metres on (where they are when they have no heading)."""
        if self.before is None:
            return self.at
        (x, y), (bx, by) = self.at, self.before
        length = math.hypot(x - bx, y - by) or 1.0
        return x + AHEAD * (x - bx) / length, y + AHEAD * (y - by) / length


def sighting(visitor: str, at: str, event: str, went: str | None = None) -> dict:
    """The fields of a `visitor` event (the contract's `visitor` message without the robot)."""
    return {"visitor": visitor, "at": at, "event": event, **({"went": went} if went else {})}


class WatchVisitor(Skill, tag="watch_visitor"):
    """At decision point `point`, watch the visitor come near and go on (see the module's doc): SUCCESS
    once it is known which way they went (`event`: passed, wrong_turn or arrived; `went`: where), said
    as a `visitor` event. RUNNING until then (a timeout above bounds the wait)."""

    INPUT_PORTS = {
        "visitor": PortInformation(str, default_value="", description="the visitor's name (as the fleet knows them)"),
        "point": PortInformation(str, description="the decision point the robot stands at"),
        "toward": PortInformation(str, description="the way shown: the next location of the visitor's way"),
        "destination": PortInformation(str, default_value="", description="the visitor's goal (a room)"),
        "near": PortInformation(float, default_value=3.0, description="metres at which they count as come near"),
    }
    OUTPUT_PORTS = {
        "event": PortInformation(str, default_value="", description="passed, wrong_turn or arrived"),
        "went": PortInformation(str, default_value="", description="the location they went into"),
    }

    def initialise(self) -> None:
        self._tracks: list[Track] = []

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        building = self.context.building
        pose, now = robot.navigator.pose(), self.context.clock.now()
        people = detect_people(robot.lidar.scan(), pose, building.floors[pose.floor].grid, max_range=FOLLOW_RANGE)
        unmatched = [(p.x, p.y) for p in people]
        for track in self._tracks:  # each one followed to the nearest person where they could have walked
            steps = [p for p in unmatched if math.dist(p, track.at) <= STEP]
            if steps:
                step = min(steps, key=lambda p: math.dist(p, track.at))
                unmatched.remove(step)
                track.moved_to(step, now)
        for x, y in unmatched:  # someone new come near (a cluster that never moves never goes anywhere)
            if math.hypot(x - pose.x, y - pose.y) <= self.get_input("near"):
                self._tracks.append(Track((x, y), now, building.location_at(x, y, pose.floor)))
                self.emit("came_near", visitor=self.get_input("visitor"), at=[round(x, 2), round(y, 2)])
        for track in list(self._tracks):
            lost = now - track.seen_at > 1e-9
            if lost and now - track.seen_at < LOST_AFTER:
                continue
            where = track.ahead() if lost else track.at
            went = building.location_at(where[0], where[1], pose.floor)
            if went is not None and went not in (track.first, self.get_input("point")):
                return self._went(went)
            if lost:
                self._tracks.remove(track)  # gone back the way they came, or out of sight: watch again
        self.feedback_message = "watching the visitor" if self._tracks else "waiting for the visitor to come near"
        return Status.RUNNING

    def _went(self, went: str) -> Status:
        toward, goal = self.get_input("toward"), self.get_input("destination")
        event = "arrived" if went == goal else "passed" if went == toward else "wrong_turn"
        self._set_output("event", event)
        self._set_output("went", went)
        self.context.emit({"kind": "visitor", "skill": self.TAG,
                           **sighting(self.get_input("visitor"), self.get_input("point"), event, went)})
        self.feedback_message = f"{self.get_input('visitor') or 'the visitor'} {event.replace('_', ' ')} into {went}"
        return Status.SUCCESS


class VisitorArrived(Skill, tag="visitor_arrived"):
    """Say (a `visitor` event) that `visitor` is in `room`, where the robot has brought them; SUCCESS."""

    INPUT_PORTS = {
        "visitor": PortInformation(str, default_value="", description="the visitor's name (as the fleet knows them)"),
        "room": PortInformation(str, description="where they are now: the room they asked for"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        goal = self.get_input("room")
        self.context.emit({"kind": "visitor", "skill": self.TAG,
                           **sighting(self.get_input("visitor"), goal, "arrived", goal)})
        return Status.SUCCESS
