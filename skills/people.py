"""Skills about people: ask where someone is, look for someone, take an item, hand it over, have it
put down here (what moving it from room to room ends with).

What they learn goes to `context.observe`: where a person is (or is not), an item held or
handed over. A person who does not answer where the knowledge base puts them is taken to be
elsewhere (`notinside`), so the planner looks or asks for them next.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from hal.interfaces import Pose2D, Question
from hal.request import DONE, Request
from perception.people import Detection, detect_people
from skills.asking import ANSWER_TIMEOUT, Asking, not_here
from skills.base import Skill
from skills.ports import PortInformation
from world.building import Building
from world.diagnostics import nearest
from world.facts import atom, term
from world.spoken import spoken_name

TIMEOUT = PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait for an answer")
GREETING_DISTANCE = 1.0  # metres from a person the robot stops to talk
LOOK = 8.0  # metres the people detector sees (perception.people.detect_people's max_range)
SAME_PERSON = 1.0  # metres from someone already asked within which a detection is taken to be them
# Driving up to someone who walks: every RETARGET seconds the robot looks again, takes the person nearest
# where they were (within FOLLOW metres: a walker's second and a half) as them, and drives on to them.
RETARGET, FOLLOW = 1.0, 2.0
# In a room on the route of someone who walks about (world.knowledge: `moving`), with nobody left to ask,
# the robot stands and looks every RETARGET seconds this long for them to come by before it says they
# are not there: searched room by room, dan was missed again and again (a fleet robot took 713 s)
WALKER_WAIT = 30.0


def greeting_pose(target: tuple[float, float], here: Pose2D) -> Pose2D:
    """Where to stop to talk to someone at `target`: GREETING_DISTANCE short of them, facing them."""
    away = math.atan2(target[1] - here.y, target[0] - here.x)
    stand = max(0.0, math.hypot(target[0] - here.x, target[1] - here.y) - GREETING_DISTANCE)
    return Pose2D(here.x + stand * math.cos(away), here.y + stand * math.sin(away), away, here.floor)


def viewpoints(building: Building, room: str, here: Pose2D, reach: float = LOOK) -> list[Pose2D]:
    """Where else to look from in `room` (a corridor longer than the detector sees): points along
    the middle of its longer side, 1.5 `reach` apart, free on the map, those farther than 0.75 `reach`
    from `here` (seen from where it stands), nearest first. None for a room seen whole from anywhere."""
    location = building.locations.get(room)
    if location is None or not location.polygon:
        return []
    xs, ys = [p[0] for p in location.polygon], [p[1] for p in location.polygon]
    (x0, x1), (y0, y1) = (min(xs), max(xs)), (min(ys), max(ys))
    length = max(x1 - x0, y1 - y0)
    if length <= 1.5 * reach:
        return []
    n = math.ceil(length / (1.5 * reach))
    along = [(i + 0.5) / n for i in range(n)]
    cx, cy = location.centre
    points = [(x0 + t * (x1 - x0), cy) if x1 - x0 >= y1 - y0 else (cx, y0 + t * (y1 - y0)) for t in along]
    grid = building.floors[location.floor].grid
    points = [p for p in points if grid.is_free(*p) and building.location_at(*p, location.floor) == room
              and math.hypot(p[0] - here.x, p[1] - here.y) > 0.75 * reach]
    points.sort(key=lambda p: math.hypot(p[0] - here.x, p[1] - here.y))
    return [Pose2D(x, y, math.atan2(y - here.y, x - here.x), location.floor) for x, y in points]


class AskPersonLocation(Asking, tag="ask_person_location"):
    """Ask `person` (here) where `about` is; the answer, a location, goes to the knowledge base."""

    INPUT_PORTS = {
        "person": PortInformation(str, description="whom to ask"),
        "about": PortInformation(str, description="whom to ask about"),
        "timeout": TIMEOUT,
    }
    OUTPUT_PORTS = {"location": PortInformation(str, default_value="", description="where they said")}

    def question(self) -> Question:
        about = self.get_input("about")
        return Question(f"Excuse me, do you know where {about} is?", kind="where_is", about=about,
                        to=self.get_input("person"))

    def answered(self, text: str) -> Status:
        about, person = self.get_input("about"), self.get_input("person")
        locations = self.context.building.locations if self.context.building is not None else {}
        place = text if text in locations else next((n for n in locations if n.lower() == text.lower()), None)
        if place is None:
            if "know" in text.lower():  # "I don't know"
                self.context.observe("-" + atom("knows", term(person), atom("ploc", term(about))))
                return self.unanswered(f"{person} does not know where {about} is")
            return self.unanswered(f"'{text}' is not a place here{nearest(text, locations)}")
        kb = self.context.knowledge
        if kb is not None and (about, place) in kb.notinside:
            # Where they usually are, but the robot looked there: this person's knowledge is stale.
            self.context.observe("-" + atom("knows", term(person), atom("ploc", term(about))))
            return self.unanswered(f"{person} says {place}, but {about} was not there")
        self._set_output("location", place)
        if kb is not None:
            kb.told[(about, place)] = person
        self.context.observe(atom("inside", term(about), term(place)))
        return Status.SUCCESS

    def unanswered(self, reason: str) -> Status:
        if reason == "nobody answered":
            not_here(self, self.get_input("person"))
        return super().unanswered(reason)


class HandOver(Asking, tag="hand_over"):
    """Give `item` to `person`, here, and have them confirm they took it."""

    INPUT_PORTS = {
        "person": PortInformation(str, description="to whom"),
        "item": PortInformation(str, description="what"),
        "timeout": TIMEOUT,
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def question(self) -> Question:
        person, item = self.get_input("person"), self.get_input("item")
        said = spoken_name(self.context.building, item, article=False)
        return Question(f"Hello {person}, I have your {said}. Please take it and say yes.", kind="favour",
                        about=item, to=person)

    def answered(self, text: str) -> Status:
        if text.lower() != "yes":
            said = spoken_name(self.context.building, self.get_input("item"), article=False)
            return self.unanswered(f"{self.get_input('person')} did not take the {said}")
        person, item = term(self.get_input("person")), term(self.get_input("item"))
        self.context.observe(atom("served", person, item), "-" + atom("holding", item))
        return Status.SUCCESS

    def unanswered(self, reason: str) -> Status:
        if reason == "nobody answered":
            not_here(self, self.get_input("person"))
        return super().unanswered(reason)


class PickUp(Asking, tag="pick_up"):
    """Have someone here put `item` on the robot, and confirm it."""

    INPUT_PORTS = {"item": PortInformation(str, description="what to take"), "timeout": TIMEOUT}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def question(self) -> Question:
        item = self.get_input("item")
        said = spoken_name(self.context.building, item, article=False)
        return Question(f"Hello, could you put a {said} in my basket, please? Say yes when it is there.",
                        kind="favour", about=item)

    def answered(self, text: str) -> Status:
        if text.lower() != "yes":
            said = spoken_name(self.context.building, self.get_input("item"), article=False)
            return self.unanswered(f"nobody gave me the {said}")
        self.context.observe(atom("holding", term(self.get_input("item"))))
        return Status.SUCCESS


class PutDown(Asking, tag="put_down"):
    """Have someone here take `item` off the robot and leave it here, and confirm it."""

    INPUT_PORTS = {"item": PortInformation(str, description="what to leave here"), "timeout": TIMEOUT}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def question(self) -> Question:
        said = spoken_name(self.context.building, self.get_input("item"), article=False)
        return Question(f"Hello, could you take the {said} out of my basket and leave it here, please? "
                        "Say yes when it is there.", kind="favour", about=self.get_input("item"))

    def answered(self, text: str) -> Status:
        if text.lower() != "yes":
            said = spoken_name(self.context.building, self.get_input("item"), article=False)
            return self.unanswered(f"nobody took the {said} out of my basket")
        self.context.observe("-" + atom("holding", term(self.get_input("item"))))
        return Status.SUCCESS


class SearchRoom(Skill, tag="search_room"):
    """Look for `person` in the room the robot is in: find people in the lidar scan, drive up to each
    and ask whether they are the one; in a corridor longer than the detector sees, drive on along it and
    look again (`viewpoints`). Nobody, or nobody who is: the person is not in this room."""

    INPUT_PORTS = {
        "person": PortInformation(str, description="whom to look for"),
        "location": PortInformation(str, default_value="", description="the room (default: where the robot is)"),
        "timeout": TIMEOUT,
    }
    OUTPUT_PORTS = {"seen": PortInformation(int, default_value=0, description="people found in the room")}

    def initialise(self) -> None:
        robot = self.context.require_robot(self.TAG)
        pose, building = robot.navigator.pose(), self.context.building
        self.room = self.get_input("location") or building.location_at(pose.x, pose.y, pose.floor)
        self.asked: list[tuple[float, float]] = []  # where those asked stood
        self.seen = 0
        self.candidates: list[Detection] = []
        self._look()
        self.views = viewpoints(building, self.room, pose) if self.room else []
        self.step: Request | None = None
        self.asking = False
        self.to_view = False
        self.watch_until: float | None = None  # waiting for a walker to come by: until then

    def _in_room(self) -> list[Detection]:
        robot, building = self.context.require_robot(self.TAG), self.context.building
        pose = robot.navigator.pose()
        return [d for d in detect_people(robot.lidar.scan(), pose, building.floors[pose.floor].grid, max_range=LOOK)
                if building.location_at(d.x, d.y, pose.floor) == self.room]

    def _look(self, quiet: bool = False) -> None:
        """The people the lidar sees in the room now, but those already asked (`quiet`: said only if any)."""
        found = [d for d in self._in_room() if all(math.hypot(d.x - x, d.y - y) > SAME_PERSON for x, y in self.asked)]
        self.candidates = found
        self.seen += len(found)
        self._set_output("seen", self.seen)
        if found or not quiet:
            self.emit("detected", people=[[round(d.x, 2), round(d.y, 2)] for d in found], room=self.room)

    def _watching(self, person: str) -> bool:
        """Nobody left to ask: whether it still waits for `person`, who walks a route through this room,
        to come by (see WALKER_WAIT), looking again every RETARGET seconds."""
        knowledge, now = self.context.knowledge, self.context.clock.now()
        if knowledge is None or self.room not in knowledge.moving.get(person, ()):
            return False
        if self.watch_until is None:
            self.watch_until, self.aimed_at = now + WALKER_WAIT, now
        if now >= self.watch_until - 1e-9:
            return False
        if now - self.aimed_at >= RETARGET - 1e-9:
            self.aimed_at = now
            self._look(quiet=True)
        return True

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        person = self.get_input("person")
        if self.step is not None and self.to_view:
            if self.step.pending:
                return Status.RUNNING
            self.step, self.to_view = None, False  # there (or as near as it got): look again
            self._look()
        if self.step is None:
            if not self.candidates and self.views:
                self.step, self.to_view = robot.navigator.go_to(self.views.pop(0)), True
                return Status.RUNNING
            if not self.candidates and self._watching(person):
                return Status.RUNNING
            if not self.candidates:
                not_here(self, person)
                self.feedback_message = f"{person} is not here"
                return Status.FAILURE
            target = self.candidates.pop(0)
            self.target = (target.x, target.y)
            self.step = robot.navigator.go_to(greeting_pose(self.target, robot.navigator.pose()))
            self.asking, self.aimed_at = False, self.context.clock.now()
        if self.step.pending and (self.asking or not self._caught_up()):
            return Status.RUNNING
        if not self.asking:
            self.asking = True
            self.asked.append(self.target)
            self.step = robot.voice.ask(Question(f"Excuse me, are you {person}?", kind="identity", about=person),
                                        self.get_input("timeout"))
            return Status.RUNNING
        heard = self.step
        self.step = None
        room = self.context.knowledge.location() if self.context.knowledge is not None else None
        if heard.status == DONE and heard.result and heard.result[0].text.strip().lower() == "yes" and room:
            self.context.observe(atom("inside", term(person), term(room)))
            return Status.SUCCESS
        return Status.RUNNING  # not them: the next one, if any

    def _caught_up(self) -> bool:
        """Driving up to someone: whether it is near enough to ask now (the drive cancelled). Every
        RETARGET seconds it looks where they went and drives on after them."""
        now = self.context.clock.now()
        if now - self.aimed_at < RETARGET - 1e-9:
            return False
        self.aimed_at = now
        navigator = self.context.require_robot(self.TAG).navigator
        here = navigator.pose()
        near = min(self._in_room(), key=lambda d: math.hypot(d.x - self.target[0], d.y - self.target[1]), default=None)
        moved = math.inf if near is None else math.hypot(near.x - self.target[0], near.y - self.target[1])
        if near is None or moved > FOLLOW:
            return False  # out of sight: on to where they were
        self.target = (near.x, near.y)
        if math.hypot(near.x - here.x, near.y - here.y) <= GREETING_DISTANCE + 0.3:
            navigator.cancel()
            return True
        if moved > 0.5:
            assert self.step is not None
            self.step = navigator.go_to(greeting_pose(self.target, here))
        return False

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "step", None) is not None and (self.to_view
                                                                                          or not self.asking):
            self.context.require_robot(self.TAG).navigator.cancel()


class DetectPerson(Skill, tag="detect_person"):
    """Look for people around the robot in its lidar scan (perception/people.py); SUCCESS if any is seen."""

    INPUT_PORTS = {"within": PortInformation(float, default_value=8.0, description="metres from the robot")}
    OUTPUT_PORTS = {
        "count": PortInformation(int, default_value=0, description="people seen"),
        "people": PortInformation(list, default_value=[], description="[x, y] of each, map frame"),
    }

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        pose = robot.navigator.pose()
        grid = self.context.building.floors[pose.floor].grid
        seen = detect_people(robot.lidar.scan(), pose, grid, max_range=self.get_input("within"))
        where = [[round(d.x, 2), round(d.y, 2)] for d in seen]
        self._set_output("count", len(seen))
        self._set_output("people", where)
        self.emit("detected", people=where)
        if not seen:
            self.feedback_message = "nobody in sight"
            return Status.FAILURE
        return Status.SUCCESS
