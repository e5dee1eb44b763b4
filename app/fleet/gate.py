"""A fleet robot's traffic hook for its plan executor (skills.context.Traffic), over its passage
(app.fleet.passage): each plan's shared resources (world.resources) are asked for, for the windows
the plan's estimated action costs give; an action that begins a use of resources starts only when
the robot's turn at all of those that overlap has come (so that a robot waits before a narrow way,
never inside it nor on the spot where another comes out); the resources are released once the robot
has passed them. An elevator's landing and its car are two turns, though their uses overlap: the
robot comes up to the landing and calls in the landing's, and goes into the cab in the car's, giving
the landing up as it does. A turn missed (the robot got there after its window) is asked for again
from now.

A door's or landing's turn begins APPROACH_LEAD seconds before the robot's drive up to it ends
(world.resources.plan_windows' lead): the robot sets off that much before its turn, so that it drives
while the one before it is still there, and holds the door only for the last of a long drive. Given
where the robot is (`where`), it says it is in a door (or landing) it set off for so early, and in
what it goes on into from there, only once it is within ENTER_NEAR metres of the door, or its drive
up is done. Said at setting off, a robot held up on its way across the floor (giving way to people)
was in the door for the coordinator all along, its turn given more time again and again while a robot
waiting at the door stood by (bench/traffic seed 2: office 210's door held from 107 s to 210 s). Not
said yet, a turn it is late for goes to the robot waiting there (app.fleet.schedule's no-show rule):
the robot, arriving, asks again and waits at the door for its turn before it goes on.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from app.fleet.passage import Passage
from hal.interfaces import Pose2D
from world.building import Building
from world.resources import Resource, plan_uses, plan_windows, shared_resources, step_starts

APPROACH_LEAD = 10.0  # seconds of the drive up to a door or lobby its turn covers (about 4 m)
ENTER_NEAR = 3.0  # metres from a door within which a robot that set off for it early says it is in it


class Gate:
    def __init__(self, building: Building, passage: Passage, resources: dict[str, Resource] | None = None,
                 priority: int = 0, task: str | None = None, emit: Callable[[dict], None] = lambda event: None,
                 where: Callable[[], Pose2D] | None = None):
        self.building, self.passage, self.priority, self.task, self.emit = building, passage, priority, task, emit
        self.where = where  # the robot's own pose (None: it says it is in a resource as it sets off for it)
        # resources set off for early, not yet said to be in -> (where it came from, the door it drives up to)
        self.coming: dict[str, tuple[str, str]] = {}
        # resources whose turn moved or ended while the robot was on its way to them -> where it came from:
        # the next step starts only in a turn at each (it waits at the door)
        self.regaining: dict[str, str] = {}
        self.holders: set[str] = set()  # the robots whose turns the robot last stood waiting for
        self.resources = resources if resources is not None else shared_resources(building)
        # (first step, last step, {resource: seconds}, seconds from the first step's start to the turn's)
        self.groups: list[tuple[int, int, dict[str, float], float]] = []
        self.held: set[str] = set()  # resources the robot is in
        self.waiting = False  # whether the last step asked for waits for the robot's turn (it stands still)
        self.step = 0  # the plan step last asked about
        self.states: list[frozenset[str]] = []

    def planned(self, actions: list[str], step_costs: list[float], states: list[frozenset[str]]) -> None:
        """A new plan: give up the turns of the last one it no longer needs (it keeps those it is in and the
        plan goes on using from its first step, and its place in the queue of those it still needs: given
        up and asked for again, the robot behind would take its place, and they would swap at every
        plan) and ask for this one's."""
        uses = plan_uses(self.building, actions, states, self.resources)
        self.states = list(states)
        still = {resource for resource, first, _ in uses if first == 0} & self.held
        needed = {resource for resource, _, _ in uses}
        queued = {resource for resource, turn in self.passage.turns.items()
                  if resource in needed and turn.status in ("asked", "granted", "wait")}
        for resource in list(self.passage.turns):
            if resource not in still and resource not in queued:
                self.passage.release(resource)
        self.held, self.waiting, self.holders = still, False, set()
        self.coming = {resource: via for resource, via in self.coming.items() if resource in still}
        self.regaining = {}  # the new plan's first group asks for its turns again
        windows = plan_windows(self.building, actions, step_costs, states, self.resources, APPROACH_LEAD)
        # [first step, last step, start, end, resources]: overlapping uses, entered at once (but a car and
        # the landing it is waited for on)
        groups: list[list] = []
        for (resource, first, last), (_, start, end) in zip(uses, windows):
            if groups and first <= groups[-1][1] and not self._boards(resource, first, groups[-1]):
                groups[-1][1], groups[-1][3] = max(groups[-1][1], last), max(groups[-1][3], end)
                groups[-1][2] = min(groups[-1][2], start)
                groups[-1][4].append(resource)
            else:
                groups.append([first, last, start, end, [resource]])
        begins = step_starts(step_costs, len(actions))
        self.groups = [(first, last, {r: max(end - start, 0.1) for r in names}, max(0.0, start - begins[first]))
                       for first, last, start, end, names in groups]
        self.arrived: set[int] = set()
        for _, _, start, end, names in groups:
            for resource in names:
                if resource not in self.held and resource not in queued:  # the group's window: entered together
                    self.passage.ask(resource, start, max(end, start + 0.1), self.priority, self.task)

    def _boards(self, resource: str, first: int, group: list) -> bool:
        """Whether a use of `resource` from step `first` is the car that a landing of `group` (begun at an
        earlier step) is waited on for: its turn is waited for on the landing, which is given up as the
        robot goes into the cab (two groups that share that step), not held with the car until the robot
        is out upstairs. A plan that begins on the landing, going into the cab, needs both at once."""
        return (self.resources[resource].kind == "elevator" and group[0] < first
                and any(self.resources[r].kind == "landing" for r in group[4]))

    def _group_at(self, step: int, edge: int) -> tuple[int, int, dict[str, float], float] | None:
        return next((g for g in self.groups if g[edge] == step), None)

    def may_start(self, step: int) -> bool:
        """Whether plan step `step` may start: when it begins a group, every resource of it is the robot's
        by the time the step has driven it up to the resource (`ahead` seconds from now)."""
        self.step = step
        if self.regaining and not self._regained():
            return False
        group = self._group_at(step, 0)
        if group is None:
            return True
        first, _, lengths, ahead = group
        waiting = [r for r in lengths if r not in self.held and not self.passage.may_enter(r, ahead)]
        early = first not in self.arrived
        self.arrived.add(first)
        for resource in waiting:
            turn = self.passage.turns.get(resource)
            if self.passage.missed(resource, ahead) or (early and turn is not None
                                                        and turn.status in ("granted", "wait")):
                # late for its turn, or early for it: a turn from when it gets there, if free (never later
                # than the one it had)
                self.passage.ask(resource, ahead, ahead + lengths[resource], self.priority, self.task)
        self.waiting, self.holders = bool(waiting), self._holders(waiting)
        if waiting:
            return False
        # the door the drive leads up to (the group's first): what it is near before it is in any of them
        door = next((r for r in lengths if r in self.building.doors), None) if ahead > 0 else None
        for resource in lengths:
            if resource not in self.held:
                self.held.add(resource)
                if door is not None and self.where is not None:
                    self.coming[resource] = (self._via(step), door)
                else:
                    self.passage.enter(resource, via=self._via(step))
        self.during(step)
        return True

    def during(self, step: int) -> None:
        """Plan step `step` is under way: the resources set off for early whose door the robot is near now
        are said to be entered."""
        if not self.coming or self.where is None:
            return
        here = self.where()
        for resource, (_, name) in list(self.coming.items()):
            door = self.building.doors[name]
            if here.floor == door.floor and math.dist((here.x, here.y), door.centre) <= ENTER_NEAR:
                self._come_in(resource)

    def _come_in(self, resource: str) -> None:
        """A resource set off for early is reached: entered in its turn; its turn gone meanwhile (given to a
        robot waiting there while this one was held up, or over), it is asked for again and waited for."""
        via, _ = self.coming.pop(resource)
        if self._ours(resource):
            self.passage.enter(resource, via=via)
            return
        self.held.discard(resource)
        self.regaining[resource] = via
        self._ask_again(resource)

    def _regained(self) -> bool:
        """Whether every turn lost on the way is the robot's again (entered now); else it waits for them."""
        lost = [r for r in self.regaining if not self._ours(r)]
        for resource in lost:
            self._ask_again(resource)
        self.waiting, self.holders = bool(lost), self._holders(lost)
        if lost:
            return False
        for resource, via in self.regaining.items():
            self.held.add(resource)
            self.passage.enter(resource, via=via)
        self.regaining = {}
        return True

    def _ours(self, resource: str) -> bool:
        """Whether the robot's turn at `resource` is on: granted (as it was when the robot set off), or
        the turn it was told to wait for has begun."""
        turn = self.passage.turns.get(resource)
        return turn is not None and (turn.status == "granted" or self.passage.may_enter(resource))

    def _ask_again(self, resource: str) -> None:
        """A turn lost (over, or gone) is asked for again, from now, for as long as the plan holds it."""
        if self.passage.missed(resource):
            length = next((lengths[resource] for _, _, lengths, _ in self.groups if resource in lengths), 10.0)
            self.passage.ask(resource, 0.0, length, self.priority, self.task)

    def _holders(self, resources: list[str]) -> set[str]:
        """The robots holding the turns before the robot's at `resources`."""
        return {turn.holder for r in resources if (turn := self.passage.turns.get(r)) and turn.holder}

    def finished(self, step: int, succeeded: bool = True) -> None:
        """Plan step `step` is over: the resources of the group it ends are passed. Done, the drive up to
        the doors it set off for early is over: they are reached; failed, they are kept for the next plan
        (which keeps those it goes on using) as they are."""
        if succeeded:
            for resource in list(self.coming):
                self._come_in(resource)
        group = self._group_at(step, 1)
        if group is None:
            return
        for resource in group[2]:
            if resource in self.held:
                self.held.discard(resource)
                self.passage.release(resource)

    def reserved(self) -> list[tuple[str, float, float]]:
        """Others' reservations in the way of the next group (seconds from now): each resource it was told
        to wait for, until its own turn there begins."""
        now, out = self.passage.now(), []
        for resource, turn in sorted(self.passage.turns.items()):
            if turn.status == "wait" and turn.start > now and resource not in self.held:
                out.append((resource, 0.0, round(turn.start - now, 1)))
        return out

    def via_now(self) -> str:
        """Where the robot came from into what it is doing now: the location it was in before this step."""
        return self._via(self.step)

    def _via(self, step: int) -> str:
        """Where the robot comes into a resource from: the location it is in before the step."""
        state = self.states[step] if step < len(self.states) else frozenset()
        return next((fluent[4:-1] for fluent in sorted(state) if fluent.startswith("loc(")), "")
