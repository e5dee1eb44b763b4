"""Skills of a robot guiding a visitor (issue 45): what it saw the visitor do, said as a `visitor` event
for the fleet to pass on to the coordinator (app.fleet.agent publishes it on the contract's
`bwi/v1/<robot>/visitor`; the coordinator re-plans a wrong turn: app.fleet.guiding).

`watch_visitor`, at a decision point: it waits for someone to come within `near` metres (in its
lidar, perception/people.py), then follows them from scan to scan (the nearest person to where they
were) until they are in a location other than the one they were first seen in and the point
itself: that is the way they went. Into the way shown (`toward`): passed; into their destination: arrived;
anywhere else: a wrong turn into there. A person lost from sight (behind a door jamb, out of
range) is taken to have gone on the way they were walking: where their last steps lead.

`visitor_arrived`: an escort says the visitor is in the room they asked for.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from perception.people import detect_people
from skills.base import Skill
from skills.ports import PortInformation

FOLLOW_RANGE = 10.0  # metres from the robot it follows someone in its scans
STEP = 1.5  # metres a person may move between two scans and still be the one followed
LOST_AFTER = 2.0  # seconds out of sight after which they have gone where their last steps lead
AHEAD = 1.5  # metres ahead of where they were last seen, along their steps, taken as where they went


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
        self._track: tuple[float, float] | None = None
        self._before: tuple[float, float] | None = None  # where they were a scan earlier (their heading)
        self._first: str | None = None  # the location they were in when they came near
        self._seen_at = 0.0

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        building = self.context.building
        pose, now = robot.navigator.pose(), self.context.clock.now()
        people = detect_people(robot.lidar.scan(), pose, building.floors[pose.floor].grid, max_range=FOLLOW_RANGE)
        if self._track is None:
            near = [p for p in people if math.hypot(p.x - pose.x, p.y - pose.y) <= self.get_input("near")]
            if not near:
                self.feedback_message = "waiting for the visitor to come near"
                return Status.RUNNING
            first = min(near, key=lambda p: math.hypot(p.x - pose.x, p.y - pose.y))
            self._track, self._seen_at = (first.x, first.y), now
            self._first = building.location_at(first.x, first.y, pose.floor)
            self.emit("came_near", visitor=self.get_input("visitor"), at=[round(first.x, 2), round(first.y, 2)])
            return Status.RUNNING
        x, y = self._track
        steps = [p for p in people if math.hypot(p.x - x, p.y - y) <= STEP]
        if steps:
            step = min(steps, key=lambda p: math.hypot(p.x - x, p.y - y))
            if math.hypot(step.x - x, step.y - y) > 0.05:
                self._before = self._track
            self._track, self._seen_at = (step.x, step.y), now
            where = (step.x, step.y)
        elif now - self._seen_at >= LOST_AFTER:
            where = self._ahead()
        else:
            return Status.RUNNING
        went = building.location_at(where[0], where[1], pose.floor)
        if went is None or went in (self._first, self.get_input("point")):
            if not steps:  # lost, and nowhere new: watch for them again
                self._track = None
            return Status.RUNNING
        return self._went(went)

    def _ahead(self) -> tuple[float, float]:
        (x, y), before = self._track, self._before
        if before is None:
            return x, y
        dx, dy = x - before[0], y - before[1]
        length = math.hypot(dx, dy) or 1.0
        return x + AHEAD * dx / length, y + AHEAD * dy / length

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
