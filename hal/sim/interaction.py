"""Talking to simulated people: the robot's voice and screen, answered by the people's responder.

The nearest person who hears the robot (hal/sim/hearing.py: in range, in the same room or behind
an open door; or, for a question to someone, that person if they hear it) answers after their
response delay. Asked to open a door they are near, a person walks to it and opens it; the
answer is "yes" (or "no" when nobody near can). Nobody hears: the request fails when its
timeout runs out. Spoken answers reach the robot through its recognizer, which sometimes
mishears; typed ones on the screen arrive as typed. With --interactive the person at this computer
answers instead, as one of those who hear (hal/sim/playing.py), and what they type is taken as typed.
"""

from __future__ import annotations

import math

from hal.interfaces import Hypothesis, Pose2D, Question
from hal.request import Request
from hal.sim.hearing import hears, hears_knock, recognize, vocabulary
from hal.sim.people import WALK_SPEED, SimPerson
from hal.sim.playing import play
from hal.sim.world import SimWorld


def converse(world: SimWorld, robot: str, question: Question, timeout: float, channel: str) -> Request[str]:
    """Ask the nearest person; the request finishes with their answer or fails."""
    request: Request[str] = Request(f"{channel}: {question.text}")
    pose = world.robot_poses[robot]
    near = hearers(world, pose, question)
    world.emit({"kind": "hal", "robot": robot, "command": channel, "text": question.text,
                "question": question.kind, **({"about": question.about} if question.about else {}),
                **({"to": question.to} if question.to else {}),
                **({"near": [p.name for p in near]} if world.keyboard is not None else {})})
    if world.keyboard is not None:
        return _played(world, robot, question, timeout, channel, near, request)
    person = next((p for p in near if not question.to or p.name == question.to), None)
    if person is None:
        world.at(timeout, lambda: request.fail("nobody answered"))
        return request
    if person.name in world.leaving or "" in world.leaving:  # a fault: they walk away mid-question
        world.leaving.remove(person.name if person.name in world.leaving else "")
        walk_away(world, person, pose)
        world.at(timeout, lambda: request.fail(f"{person.name} walked away"))
        return request
    if question.kind == "open_door":
        answer: str | None = _open_door(world, person, question.about)
    else:
        truth = {name: world.person_location(name) for name in world.people}
        answer = world.responder.answer(person, question, truth)
    if answer is None or world.config.people.response_delay > timeout:
        world.at(timeout, lambda: request.fail(f"{person.name} did not answer"))
        return request
    _reply(world, robot, person, answer, request)
    return request


def _played(world: SimWorld, robot: str, question: Question, timeout: float, channel: str, near: list[SimPerson],
            request: Request[str]) -> Request[str]:
    """--interactive: the person at this computer answers as one of those near (hal/sim/playing.py).
    A door they agree to open, the person they play walks to and opens."""
    if not near:
        print(f"\n[nobody near {robot} hears] {question.text}", flush=True)
        world.at(timeout, lambda: request.fail("nobody answered"))
        return request
    played = play(world.keyboard, robot, question, channel, [p.name for p in near], sorted(world.people))
    if played is None:
        world.at(timeout, lambda: request.fail("nobody answered"))
        return request
    person = world.people[played.person]
    if not played.text:
        world.at(timeout, lambda: request.fail(f"{person.name} did not answer"))
        return request
    if question.kind == "open_door" and played.text.lower() == "yes":
        _go_open(world, person, question.about)
    request.feedback["typed"] = True  # taken as typed: no simulated recognizer hears it
    _reply(world, robot, person, played.text, request)
    return request


def _reply(world: SimWorld, robot: str, person: SimPerson, answer: str, request: Request[str]) -> None:
    """`person` says `answer` after their response delay, and the request finishes with it."""
    def reply() -> None:
        person.last_said = answer
        world.emit({"kind": "person", "person": person.name, "robot": robot, "says": answer})
        request.feedback["person"] = person.name
        request.finish(answer)

    world.at(world.config.people.response_delay, reply)


def hearers(world: SimWorld, pose: Pose2D, question: Question) -> list[SimPerson]:
    """Who hears the question, nearest first (by name, on ties): within hearing of the robot, or,
    asked to open a door, within reach of a knock on it (then nearest the door)."""
    cfg, building = world.config.people, world.building

    def heard_by(p: SimPerson) -> bool:
        if question.kind == "open_door" and hears_knock(building, question.about, p.floor, p.x, p.y, cfg.door_reach):
            return True
        return hears(building, world.door_open, pose, p.floor, p.x, p.y, cfg.hearing_range)

    x, y = pose.x, pose.y
    if question.kind == "open_door" and question.about in building.doors:
        x, y = building.doors[question.about].centre
    return sorted((p for p in world.people.values() if heard_by(p)),
                  key=lambda p: (math.hypot(p.x - x, p.y - y), p.name))


def walk_away(world: SimWorld, person: SimPerson, robot: Pose2D, reach: float = 8.0) -> None:
    """`person` walks straight away from the robot, as far as `reach` metres of free floor go."""
    grid = world.building.floors[person.floor].grid
    heading = math.atan2(person.y - robot.y, person.x - robot.x) if (person.x, person.y) != (robot.x, robot.y) else 0.0
    x, y = person.x, person.y
    for step in range(1, int(reach / 0.1) + 1):
        nx, ny = person.x + 0.1 * step * math.cos(heading), person.y + 0.1 * step * math.sin(heading)
        if not grid.is_free(nx + 0.3 * math.cos(heading), ny + 0.3 * math.sin(heading)):  # a body's width short
            break
        x, y = nx, ny
    person.walk_to(x, y)
    world.emit({"kind": "person", "person": person.name, "walks_to": [round(x, 2), round(y, 2)]})


def _open_door(world: SimWorld, person: SimPerson, door_name: str) -> str:
    door = world.building.doors.get(door_name)
    if door is None or door.floor != person.floor:
        return "no"
    cx, cy = door.centre
    distance = math.hypot(cx - person.x, cy - person.y)
    if distance > world.config.people.door_reach:
        return "no"
    if door_name in world.jammed:  # a fault: they try, and it does not give
        return "jammed"
    _go_open(world, person, door_name)
    return "yes"


def _go_open(world: SimWorld, person: SimPerson, door_name: str) -> None:
    """`person` walks to the door and opens it (a jammed one does not give; one on another floor they
    cannot reach)."""
    door = world.building.doors.get(door_name)
    if door is None or door.floor != person.floor or door_name in world.jammed or world.door_open[door_name]:
        return
    cx, cy = door.centre
    walk = math.hypot(cx - person.x, cy - person.y) / WALK_SPEED
    person.busy_until = world.now + walk + 5.0
    world.at(world.config.people.response_delay + walk, lambda: world.set_door(door_name, True, by=person.name))


class SimVoice:
    """Speech as text: what the robot says goes into the trace; answers come back as hypotheses."""

    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.rng = world.spawn_rng()
        self.recognizing = True  # False when a real recognizer hears the answers' audio instead

    def say(self, text: str) -> None:
        self.world.emit({"kind": "hal", "robot": self.robot, "command": "say", "text": text})

    def listen(self, timeout: float) -> Request[list[Hypothesis]]:
        request: Request[list[Hypothesis]] = Request("listen")
        self.world.at(timeout, lambda: request.fail("silence"))  # simulated people only answer questions
        return request

    def ask(self, question: Question, timeout: float) -> Request[list[Hypothesis]]:
        spoken = converse(self.world, self.robot, question, timeout, "ask_voice")
        heard: Request[list[Hypothesis]] = Request(spoken.what)

        def relay() -> None:
            if spoken.pending:
                self.world.at(0.05, relay)
            elif spoken.status == "done":
                said = str(spoken.result)
                heard.feedback.update(spoken.feedback)
                if not self.recognizing or spoken.feedback.get("typed"):
                    # another recognizer listens to the audio (dialog/voice.py), or it was typed: taken as typed
                    heard.finish([Hypothesis(said, 1.0)])
                    return
                words = vocabulary(self.world.building, question, said)
                hypotheses = recognize(said, words, self.world.config.people.misheard, self.rng)
                self.world.emit({"kind": "speech", "robot": self.robot, "heard": said,
                                 "recognized": [[h.text, h.score] for h in hypotheses]})
                heard.finish(hypotheses)
            else:
                heard.fail(spoken.reason)

        self.world.at(0.0, relay)
        return heard


class SimScreen:
    """The robot's touch screen: shown text goes into the trace; a nearby person types or taps."""

    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot

    def show(self, text: str, image: str = "") -> None:
        self.world.emit({"kind": "hal", "robot": self.robot, "command": "show", "text": text,
                         **({"image": image} if image else {})})

    def ask(self, question: Question, timeout: float) -> Request[str]:
        return converse(self.world, self.robot, question, timeout, "ask_screen")
