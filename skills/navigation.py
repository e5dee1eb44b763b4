"""Navigation-level skills in the building's terms: approach a door, go through it, go to an object or
into a location.

Each sends one goal to the robot's Navigator and is RUNNING until it is reached. The side of a
door is the location the knowledge base puts the robot in (else where its localization says it
is). What a skill sees on the way (a door open or closed, the location it arrived in) goes to
`context.observe` for the knowledge base.
"""

from __future__ import annotations

from py_trees.common import Status

from hal.interfaces import Navigator, Pose2D, Question
from hal.nav.recovery import LOST, STUCK, UNSURE
from hal.request import DONE, FAILED, Request
from skills.asking import ANSWER_TIMEOUT, answer_text
from skills.base import Skill
from skills.ports import PortInformation
from world.arrival import arrival
from world.building import Building, Door
from world.facts import atom, term

WHERE_AM_I = "Excuse me, I am lost. Which room is this?"
WHICH_OF_THESE = "Excuse me, I am not sure where I am. Which room is this?"
NO_PATH = "no path"  # how the reason of a goal the navigation has no way to begins (hal/nav: a goal taken)
OTHER_SPOTS = 2  # go_to_location: other spots of a location tried when the one it drove to is taken


class Navigate(Skill):
    """Drive to `target()` through the robot's Navigator; subclasses say where and what to observe."""

    def target(self) -> Pose2D | str:
        """Where to go, or why the skill cannot go anywhere (it then fails at once)."""
        raise NotImplementedError

    def arrived(self) -> Status:
        """Called on arrival; the default observes nothing and succeeds."""
        return Status.SUCCESS

    def navigator(self) -> Navigator:
        navigator = self.context.require_robot(self.TAG).navigator
        if navigator is None:
            raise RuntimeError(f"{self.TAG} needs a navigator, and this robot has none")
        return navigator

    def building(self) -> Building:
        if self.context.building is None:
            raise RuntimeError(f"{self.TAG} needs the building")
        return self.context.building

    def here(self) -> str | None:
        """The robot's location: by the knowledge base, else by its localization."""
        if self.context.knowledge is not None and self.context.knowledge.location() is not None:
            return self.context.knowledge.location()
        pose = self.navigator().pose()
        return self.building().location_at(pose.x, pose.y, pose.floor)

    def initialise(self) -> None:
        self._asked: Request | None = None  # "which room is this?", while it waits for the answer
        self._was_lost = False
        self._unsure = False  # asked because rooms alike fit its scans, not because none did
        self._go()

    def _go(self) -> None:
        goal = self.target()
        self._request: Request | str = goal if isinstance(goal, str) else self.navigator().go_to(goal)
        if not isinstance(goal, str):
            self.emit("navigate", x=round(goal.x, 3), y=round(goal.y, 3), floor=goal.floor)

    def update(self) -> Status:
        if self._asked is not None:
            return self._told()
        waiting = self.awaiting(self._request)
        if waiting == Status.FAILURE and self.feedback_message.startswith((LOST, UNSURE)) and not self._was_lost:
            # Relocalizing found nowhere its scans fit, or several rooms alike: a person here knows which.
            self._was_lost, self._unsure = True, self.feedback_message.startswith(UNSURE)
            text = WHICH_OF_THESE if self._unsure else WHERE_AM_I
            self._asked = self.context.require_robot(self.TAG).voice.ask(Question(text, kind="where_am_i"),
                                                                          ANSWER_TIMEOUT)
            self.emit("asked", text=text, question="where_am_i", channel="voice")
            return Status.RUNNING
        if waiting == Status.FAILURE:
            self._observe_where()
        return waiting if waiting is not None else self.arrived()

    def _observe_where(self) -> str | None:
        """A goal failed: say where the localization puts the robot, when that is not where the knowledge
        base has it, and return it. A robot carried off (and relocalized) or one that drove a way of its own
        is elsewhere than the plan assumed, and a plan made again from the old place would send it the
        same failing way."""
        pose = self.navigator().pose()
        where = self.building().location_at(pose.x, pose.y, pose.floor)
        if where is not None and where != self.here():
            self.context.observe(atom("loc", term(where)))
        return where

    def _told(self) -> Status:
        """The answer to "which room is this?": start the filter over that room, and go on."""
        assert self._asked is not None
        if self._asked.pending:
            return Status.RUNNING
        text = answer_text(self._asked.result).strip() if self._asked.status == DONE else ""
        self._asked = None
        rooms = self.building().locations
        place = next((n for n in rooms if n.lower() == text.lower() or text.lower() in
                      [m.lower() for m in rooms[n].names]), None)
        if place is None and self._unsure:
            # Its scans fit here as well as there: it goes on by its own best guess, and says so.
            guess = self._observe_where()
            self.emit("went_on", reason="nobody here could say which room this is", guess=guess)
            self._go()
            return Status.RUNNING
        if place is None:
            said = f": '{text}'" if text else ""
            self.feedback_message = f"lost, and nobody here could say which room this is{said}"
            self.emit("failed", reason=self.feedback_message)
            return Status.FAILURE
        room = rooms[place]
        xs, ys = [x for x, _ in room.polygon], [y for _, y in room.polygon]
        navigator = self.navigator()
        pose = Pose2D(room.centre[0], room.centre[1], navigator.pose().theta, room.floor)
        if room.floor != navigator.pose().floor:
            navigator.change_floor(room.floor, pose)
        navigator.localize_at(pose, ((max(xs) - min(xs)) / 4, (max(ys) - min(ys)) / 4, 3.2))
        self.context.observe(atom("loc", term(place)))
        self.emit("told_where", place=place)
        self._go()
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        request = getattr(self, "_request", None)
        if new_status == Status.INVALID and isinstance(request, Request) and request.pending:
            self.navigator().cancel()

    # -- shared by the door skills ------------------------------------------------------------

    def door(self) -> Door | str:
        name = self.get_input("door")
        doors = self.building().doors
        return doors[name] if name in doors else f"no door '{name}' in {self.building().name}"

    def side(self, door: Door) -> str | None:
        """The side of the door the robot is on, or can drive to without a door."""
        here = self.here()
        return self.building().approach_side(door.name, here) if here is not None else None

    def look_at(self, door: Door, report_open: bool = True) -> str:
        """Observe whether the door is open, if the robot can tell from where it is. (Observations
        describe the state after the action: a door seen open before going through it may close.)"""
        seen = self.context.require_robot(self.TAG).doors.state(door.name)
        if seen == "closed" or seen == "open" and report_open:
            self.context.observe(("" if seen == "open" else "-") + atom("open", term(door.name)))
        return seen


def _pose(building: Building, door: Door, side: str) -> Pose2D:
    p = door.approach[side]
    return Pose2D(p.x, p.y, p.theta, building.locations[side].floor)


class ApproachDoor(Navigate, tag="approach_door"):
    """Drive to a door's approach point on this side, facing it, and look whether it is open."""

    INPUT_PORTS = {"door": PortInformation(str, description="the door's name")}
    OUTPUT_PORTS = {"state": PortInformation(str, default_value="unknown", description="open, closed or unknown")}

    def target(self) -> Pose2D | str:
        door = self.door()
        if isinstance(door, str):
            return door
        side = self.side(door)
        if side is None:
            return f"{door.name} is not a door of {self.here()}"
        return _pose(self.building(), door, side)

    def arrived(self) -> Status:
        door = self.door()
        assert not isinstance(door, str)
        pose = self.navigator().pose()
        where = self.building().location_at(pose.x, pose.y, pose.floor)
        if where is not None and where != self.here():  # driven to another location, no door between
            self.context.observe(atom("loc", term(where)))
        self._set_output("state", self.look_at(door))
        return Status.SUCCESS


class GoThroughDoor(Navigate, tag="go_through_door"):
    """Go through a door to its approach point on the far side; fails at once when the door is closed."""

    INPUT_PORTS = {"door": PortInformation(str, description="the door's name")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def target(self) -> Pose2D | str:
        door = self.door()
        if isinstance(door, str):
            return door
        side = self.here()
        if side not in door.approach:
            return f"{door.name} is not a door of {side}"
        if self.look_at(door, report_open=False) == "closed":
            return f"{door.name} is closed"
        far = next(s for s in door.approach if s != side)
        pose = _pose(self.building(), door, far)
        near = door.approach[side]
        return Pose2D(pose.x, pose.y, near.theta, pose.floor)  # keep heading the way it went through

    def update(self) -> Status:
        status = super().update()
        if status == Status.FAILURE and self.feedback_message.startswith(STUCK):
            # It drove at the doorway and got no closer, backing off and all: too tight for it as things
            # are. For this errand the planner goes another way (the next errand may try it again).
            self.context.observe(atom("impassable", term(self.get_input("door"))))
        elif status == Status.FAILURE and self._at_a_landing() and self.look_at(self.door(), False) == "unknown":
            # An elevator's door closes by itself and its car goes where others call it. Still believed
            # open, the replan drove at the closed door again and again until it gave up (a fleet
            # robot that gave way to another rider); forgotten, the plan calls the car again. (Seen
            # closed, look_at said so already.)
            self.context.observe("-" + atom("open", term(self.get_input("door"))))
        return status

    def _at_a_landing(self) -> bool:
        """Whether the door is an elevator's, and the robot on its landing's side (where it stands now: the
        belief is the location it set off from)."""
        door, building, pose = self.door(), self.building(), self.navigator().pose()
        where = building.location_at(pose.x, pose.y, pose.floor) or self.here()
        return not isinstance(door, str) and door.name in building.elevator_doors() \
            and where not in building.elevator_cabs()

    def arrived(self) -> Status:
        pose = self.navigator().pose()
        where = self.building().location_at(pose.x, pose.y, pose.floor)
        if where is not None:
            self.context.observe(atom("loc", term(where)))
        return Status.SUCCESS


class GoToObject(Navigate, tag="go_to_object"):
    """Drive to an object (or the charger) in the robot's location."""

    INPUT_PORTS = {"object": PortInformation(str, description="the object's name (or 'charger')")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def target(self) -> Pose2D | str:
        name = self.get_input("object")
        b = self.building()
        thing = b.charger if b.charger is not None and name == b.charger.name else b.objects.get(name)
        if thing is None:
            return f"no object '{name}' in {b.name}"
        return Pose2D(thing.pose.x, thing.pose.y, thing.pose.theta, thing.floor)


class GoToLocation(Navigate, tag="go_to_location"):
    """Drive into a location on the robot's floor, by whatever way is open (the planner's `enter`).

    It goes to the location's centre (its most central free cell), else to its most central cell the
    robot's navigation can reach (world/arrival.py)."""

    INPUT_PORTS = {"location": PortInformation(str, description="the location's name")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def initialise(self) -> None:
        # Spots the navigation found taken (someone standing at the centre, as people in a room often do):
        # the robot goes to another spot of the location, AWAY from each, up to OTHER_SPOTS times.
        self._blocked: list[tuple[float, float]] = []
        super().initialise()

    def target(self) -> Pose2D | str:
        b, name = self.building(), self.get_input("location")
        if name not in b.locations:
            return f"no location '{name}' in {b.name}"
        loc, floor = b.locations[name], self.navigator().pose().floor
        if loc.floor != floor:
            return f"{name} is on floor {loc.floor}, the robot on floor {floor} (plan to take the elevator)"
        navigator = self.navigator()
        point = arrival(b, name, navigator.can_reach, self._blocked)
        if point is None and self._blocked:
            return f"no spot of {name} the robot can reach is free"
        if point is None:
            return f"the robot's navigation can reach no part of {name} (its map leaves it no way in)"
        self._spot = point
        return Pose2D(point[0], point[1], navigator.pose().theta, floor)

    def update(self) -> Status:
        request = self._request
        if isinstance(request, Request) and request.status == FAILED and request.reason.startswith(NO_PATH) \
                and self._asked is None and len(self._blocked) < OTHER_SPOTS:
            self._blocked.append(self._spot)
            self.emit("spot_taken", at=[round(v, 3) for v in self._spot], reason=request.reason)
            self._go()
            return Status.RUNNING
        return super().update()

    def arrived(self) -> Status:
        self.context.observe(atom("loc", term(self.get_input("location"))))
        return Status.SUCCESS
