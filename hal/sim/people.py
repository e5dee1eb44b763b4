"""Simulated people: at their office or walking a scripted route, answering the robot's questions.

A person answers through a scripted responder with a configurable error rate. What they know is
partial and can be stale: asked where someone is, they say where that person is now if they can
see them (same room), else where their acquaintances (office neighbours, colleagues) usually
are, which need not be where they are today; about anyone else they say they do not know. With
the error rate they name some other room of that floor. Asked to open a door near them, they
walk over and open it; other questions get their scripted answers. Routes go room to room
through the doors that join consecutive rooms.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hal.interfaces import Question
from hal.sim.tabletop.things import load_things, make_for
from world.building import Building, Person
from world.diagnostics import Diagnostic, LoadError

WALK_SPEED = 0.8  # m/s
HURRIED_SPEED = (1.0, 1.4)  # m/s: the range a person who does not yield walks at (world: non_yielding)
GIVE_WAY_AFTER = 5.0  # seconds a walker waits for a robot in their way before turning back


@dataclass
class PeopleConfig:
    """How simulated people behave. `answers[person][key]` scripts answers (key: question text or `about`)."""

    error_rate: float = 0.03  # a few percent of answers are wrong (a room, yes for no, another choice)
    misheard: float = 0.05  # chance the robot's recognizer mishears a spoken answer (hal/sim/hearing.py)
    response_delay: float = 2.0
    hearing_range: float = 6.0  # across a room, or through an open door; not through walls (hal/sim/hearing.py)
    door_reach: float = 4.0
    neighbour_range: float = 12.0  # metres between office centres on a floor: they know each other
    colleagues: dict[str, list[str]] = field(default_factory=dict)  # who else knows whom (both ways)
    answers: dict[str, dict[str, str]] = field(default_factory=dict)
    misplaced: float = 0.0  # chance that a person starts in some other room than the building says
    # person -> {item, room, person} they ask for (with `from`: the item moved from there to the room),
    # and `says`: what they say to a dialog, in order
    wants: dict[str, dict[str, Any]] = field(default_factory=dict)
    # the share of the people walking a route who do not yield to robots: they walk their line at
    # HURRIED_SPEED, through a robot's way, and never stop for one (the soak: 0.3; else none)
    non_yielding: float = 0.0
    interactive: bool = False  # the person at this computer plays whoever is asked (hal/sim/playing.py)
    # what the I Spy players said of each of its objects (world.ispy; dialog.grounding.games.what_players_said)
    ispy: dict[str, Any] = field(default_factory=dict)


def route_waypoints(building: Building, person: Person) -> list[tuple[float, float]]:
    """Centre of each room on the route, through the approach points of the doors between them."""
    stops = person.route or []
    if len(stops) < 2:
        return []
    points = [building.locations[stops[0]].centre]
    for a, b in zip(stops, [*stops[1:], stops[0]]):
        door = building.door_between(a, b)
        if door is None:
            raise LoadError([Diagnostic(building.source, 1, 1, f"person '{person.name}': no door between {a} and {b} "
                                                               "on the route")])
        points += [(door.approach[a].x, door.approach[a].y), (door.approach[b].x, door.approach[b].y),
                   building.locations[b].centre]
    return points


class SimPerson:
    """One person's ground truth: where they are, where they walk."""

    def __init__(self, person: Person, building: Building, body: int):
        self.name = person.name
        self.body = body
        start = person.location or person.office
        self.floor = building.locations[start].floor
        self.x, self.y = building.locations[start].centre
        self.heading = 0.0
        self.waypoints = route_waypoints(building, person)
        self.next = 1 if self.waypoints else 0
        self.busy_until = 0.0  # walking to a door stops the route for a while
        self.last_said = ""  # their last answer to a robot, for "did you say ...?"
        self.one_way = False  # walking off (walk_to): stop at the end instead of going round again
        self.waiting_since: float | None = None  # when a robot in their way stopped them
        self.yields = True  # False: walks on into a robot's way (PeopleConfig.non_yielding)
        self.speed = WALK_SPEED

    def walk_to(self, x: float, y: float) -> None:
        """Leave their route: walk straight to (x, y) and stay there."""
        self.waypoints, self.next, self.one_way, self.busy_until = [(self.x, self.y), (x, y)], 1, True, 0.0

    def step(self, dt: float, now: float, room: Callable[[float, float, str], float] = lambda x, y, floor: math.inf
             ) -> None:
        """Walk on along the route, but not into a robot: `room(x, y, floor)` is the space between a
        person standing there and the nearest robot. A step that leaves none, and less than there was,
        is not taken: people wait for a robot to pass. One that has not passed after GIVE_WAY_AFTER
        seconds (it waits for them, or is stuck) they give up on: they walk their route the other way.
        Otherwise a robot waiting in a corridor for the people waiting for it would wait for ever.
        Someone who does not yield walks on whatever is in their way."""
        if not self.waypoints or now < self.busy_until:
            return
        if not self.yields:
            self._walk(dt)
            return
        before = (self.x, self.y, self.heading, self.next, self.waypoints)
        had = room(self.x, self.y, self.floor)
        self._walk(dt)
        left = room(self.x, self.y, self.floor)
        if not (left < 0 and left < had):
            self.waiting_since = None
            return
        self.x, self.y, self.heading, self.next, self.waypoints = before
        if self.waiting_since is None:
            self.waiting_since = now
        elif now - self.waiting_since >= GIVE_WAY_AFTER - 1e-9 and not self.one_way:
            self.waiting_since = None
            self._turn_back()

    def _turn_back(self) -> None:
        """Walk the route the other way, first back to the waypoint they came from."""
        n = len(self.waypoints)
        self.waypoints, self.next = self.waypoints[::-1], (n - self.next) % n

    def _walk(self, dt: float) -> None:
        left = self.speed * dt
        while left > 1e-9:
            tx, ty = self.waypoints[self.next]
            dx, dy = tx - self.x, ty - self.y
            dist = math.hypot(dx, dy)
            if dist <= left:
                self.x, self.y = tx, ty
                left -= dist
                self.next = (self.next + 1) % len(self.waypoints)
                if self.one_way and self.next == 0:
                    self.waypoints = []
                    return
            else:
                self.heading = math.atan2(dy, dx)
                self.x, self.y = self.x + dx / dist * left, self.y + dy / dist * left
                left = 0.0


class Responder:
    """The scripted answers of the simulated people."""

    def __init__(self, building: Building, config: PeopleConfig, rng: np.random.Generator):
        self.building, self.config, self.rng = building, config, rng
        self.acquainted = acquaintances(building, config)
        self.turns: dict[str, int] = {}  # lines of `says` each person has said
        self.player = IspyPlayer(config.ispy, rng)
        self.liars: set[str] = set()  # who answers wrongly whenever they can (a fault, hal/sim/faults.py)

    def answer(self, person: SimPerson, question: Question, truth: dict[str, str | None]) -> str | None:
        """What `person` answers; `truth[name]` is where each person really is. None: no answer."""
        scripted = self.config.answers.get(person.name, {})
        for key in (question.text, question.about):
            if key and key in scripted:
                return self._maybe_wrong(scripted[key], list(question.choices), person.name)
        if question.kind == "where_is":
            where = self.believed_place(person.name, question.about, truth)
            if where is None:
                return "I don't know"
            return self._maybe_wrong(where, self.building.rooms_on(self.building.floor_of(where)), person.name)
        if question.kind == "where_am_i":  # a lost robot, in the room they are in
            return truth.get(person.name) or "I don't know"
        if question.kind == "heard_right":  # "did you say X?"
            return "yes" if question.about.strip().lower() == person.last_said.strip().lower() else "no"
        if question.kind == "favour":
            return "yes"  # the simulated people are obliging
        if question.kind == "identity":
            return "yes" if question.about == person.name else "no"
        if question.kind.startswith("ispy_") and self.config.ispy:
            return self.player.answer(person.name, question)
        wish = self.config.wants.get(person.name)
        if question.kind == "request" and wish is not None:  # which item / room / person?
            return self._maybe_wrong(wish.get(question.about, ""), list(question.choices), person.name)
        if question.kind == "command" and wish is not None:  # a dialog in natural language (skills/language.py)
            return self._in_words(person, question, wish)
        if question.kind == "confirm" and wish is not None:  # about "attribute=value"
            attribute, _, value = question.about.partition("=")
            right = "yes" if wish.get(attribute) == value else "no"
            return self._maybe_wrong(right, ["yes", "no"], person.name)
        if question.kind == "choice" and question.choices:
            return None  # nobody guesses for the robot: choices need a scripted answer
        return None

    def _in_words(self, person: SimPerson, question: Question, wish: dict[str, Any]) -> str:
        """What someone who wants `wish` says to a dialog: its `says` lines in turn, then plain words
        for what was asked; yes to the goal they want and no to any other."""
        kind, _, goal = question.about.partition(":")
        if kind in ("confirm", "done"):
            asked = dict(pair.split("=", 1) for pair in goal.split(",") if "=" in pair)
            wanted = {"item": wish.get("item"), "person": wish.get("person")} if wish.get("item") else \
                {"location": wish.get("room")}
            if wish.get("from"):
                wanted = {"action": "move", "item": wish.get("item"), "source": wish["from"],
                          "location": wish.get("room")}
            return "yes" if all(asked.get(k) == v for k, v in wanted.items()) else "no"
        says = list(wish.get("says", []))
        turn = self.turns.get(person.name, 0)
        self.turns[person.name] = turn + 1
        if turn < len(says):
            return str(says[turn])
        plain = {"item": wish.get("item"), "recipient": wish.get("person"), "location": wish.get("room"),
                 "person": wish.get("person"), "source": wish.get("from"), "destination": wish.get("room")}
        if kind == "which":
            meant = next((wish[k] for k in ("from", "room", "person") if wish.get(k) in question.choices), None)
            return str(meant) if meant is not None else "neither"
        if kind in plain and plain[kind]:
            return str(plain[kind])
        if wish.get("from"):
            return f"take the {wish['item']} from {wish['from']} to {wish.get('room', '')}".strip()
        if wish.get("item"):
            return f"bring the {wish['item']} to {wish.get('person', '')}".strip()
        return f"go to {wish.get('room', '')}".strip()

    def believed_place(self, person: str, about: str, truth: dict[str, str | None]) -> str | None:
        """Where `person` thinks `about` is: where they see them now (in the same location), else where
        an acquaintance usually is (stale when they are elsewhere today), else None."""
        here, there = truth.get(person), truth.get(about)
        if there is not None and (there == here or about == person):
            return there
        if about in self.acquainted.get(person, set()):
            usual = self.building.people[about]
            return usual.location or usual.office
        return None

    def _maybe_wrong(self, right: str, others: list[str], who: str) -> str:
        others = [o for o in others if o != right]
        if others and (who in self.liars or self.rng.random() < self.config.error_rate):
            return str(others[int(self.rng.integers(len(others)))])
        return right


def acquaintances(building: Building, config: PeopleConfig) -> dict[str, set[str]]:
    """Who knows where whom usually is: office neighbours (offices on one floor within
    `neighbour_range` of each other, or the same office) and the configured colleagues."""
    known: dict[str, set[str]] = {name: set() for name in building.people}
    people = sorted(building.people.values(), key=lambda p: p.name)
    for a in people:
        for b in people:
            if a.name == b.name:
                continue
            oa, ob = building.locations[a.office], building.locations[b.office]
            near = math.hypot(oa.centre[0] - ob.centre[0], oa.centre[1] - ob.centre[1]) <= config.neighbour_range
            if a.office == b.office or (oa.floor == ob.floor and near):
                known[a.name].add(b.name)
    for name, others in config.colleagues.items():
        for other in others:
            if name in known and other in known and other != name:
                known[name].add(other)
                known[other].add(name)
    return known


def hurry(people: dict[str, SimPerson], share: float, rng: np.random.Generator) -> dict[str, float]:
    """Make `share` of the people who walk a route (rounded, drawn with `rng`) not yield to robots,
    each at a speed drawn from HURRIED_SPEED; who, and how fast (m/s)."""
    walkers = sorted(name for name, p in people.items() if p.waypoints)
    chosen = sorted(rng.choice(walkers, size=min(len(walkers), round(share * len(walkers))), replace=False)) \
        if walkers and share > 0 else []
    fast = {}
    for name in chosen:
        person = people[str(name)]
        person.yields, person.speed = False, float(rng.uniform(*HURRIED_SPEED))
        fast[person.name] = round(person.speed, 3)
    return fast


def misplace(building: Building, chance: float, rng: np.random.Generator) -> dict[str, str]:
    """Where people are who are not where the building says (each with `chance`): person -> location."""
    rooms = sorted(n for n, loc in building.locations.items() if loc.is_room)
    moved = {}
    for name, person in sorted(building.people.items()):
        if person.route or rng.random() >= chance:
            continue
        usual = person.location or person.office
        home = building.locations[usual].floor
        elsewhere = [r for r in rooms if r != usual and building.locations[r].floor == home]
        if elsewhere:
            moved[name] = elsewhere[int(rng.integers(len(elsewhere)))]
    return moved


class IspyPlayer:
    """A person playing I Spy with the robot, in the words the real players used for each thing's
    I Spy twin (hal/sim/tabletop/things.yaml `ispy`): they describe the objects on the table one
    after another as real players described the twin, say yes when the robot points at the one
    they meant, guess the object the robot's words fit best, and say whether a word fits."""

    def __init__(self, said: dict[str, Any], rng: np.random.Generator):
        self.descriptions = {int(k): v for k, v in said.get("descriptions", {}).items()}
        self.words = {int(k): v for k, v in said.get("words", {}).items()}
        self.rng = rng
        self.meant: dict[str, str] = {}  # person -> the object they described
        self.described: dict[str, list[str]] = {}
        self.things: dict | None = None

    def twin(self, obj: str) -> int | None:
        if self.things is None:
            self.things = load_things()
        make = make_for(obj, self.things)
        return make.ispy if make is not None else None

    def fits(self, word: str, obj: str) -> bool:
        return bool(self.words.get(self.twin(obj) or 0, {}).get(word))

    def answer(self, person: str, question: Question) -> str | None:
        if question.kind == "ispy_describe":
            done = self.described.setdefault(person, [])
            left = [o for o in question.choices if o not in done] or list(question.choices)
            meant = left[int(self.rng.integers(len(left)))]
            done.append(meant)
            self.meant[person] = meant
            said = self.descriptions.get(self.twin(meant) or 0) or ["an object"]
            return str(said[int(self.rng.integers(len(said)))])
        if question.kind == "ispy_is_it":
            return "yes" if self.meant.get(person) == question.about else "no"
        if question.kind == "ispy_guess":
            words = question.about.split(",")
            fit = {o: sum(1 if self.fits(w, o) else 0 for w in words) for o in question.choices}
            best = max(fit.values(), default=0)
            tied = [o for o in question.choices if fit[o] == best]
            return tied[int(self.rng.integers(len(tied)))] if tied else None
        if question.kind == "ispy_word":
            word, _, obj = question.about.partition("=")
            return "yes" if self.fits(word, obj) else "no"
        return None
