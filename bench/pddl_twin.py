"""The navigation problems of bench/planning.py as PDDL (bench/pddl/navigation.pddl), solved by
Fast Downward through unified-planning, for a side-by-side comparison with the ASP planner.

Facts and costs come from the same place the ASP planner's do (world.facts.building_facts and
the knowledge base), so both planners see the same building, doors and action costs.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import clingo

from world.building import Building
from world.facts import building_facts, name_of
from world.knowledge import KnowledgeBase

DOMAIN = Path(__file__).parent / "pddl" / "navigation.pddl"


@dataclass
class Solved:
    plan: list[str]  # in the ASP domain's spelling, e.g. approach(d1)
    cost: float  # seconds
    seconds: float  # Fast Downward's time (unified-planning's solve call)
    parse_seconds: float


class Twin:
    """One building's PDDL objects and facts; `solve(start, goal_room)` writes and solves a problem."""

    def __init__(self, building: Building, knowledge: KnowledgeBase):
        self.building, self.knowledge = building, knowledge
        facts = [clingo.parse_term(f) for f in building_facts(building, knowledge.learned)]
        self.ids: dict[tuple[str, str], str] = {}
        self.names: dict[str, str] = {}
        for kind, group in (("room", building.locations), ("door", building.doors), ("elevator", building.elevators),
                            ("floor", building.floors)):
            for i, name in enumerate(group):
                self.ids[(kind, name)] = f"{kind[0]}{i}"
                self.names[f"{kind[0]}{i}"] = name
        self.fixed = {str(f.arguments[0]): f.arguments[1].number for f in facts if f.name == "fixed"}
        self.move_costs = [f for f in facts if f.name == "move_cost" and f.arguments[0].name == "approach"]
        self.enter_costs = [f for f in facts if f.name == "move_cost" and f.arguments[0].name == "enter"]
        self.stops = [f for f in facts if f.name == "elevator_stop"]
        self.sides = [f for f in facts if f.name == "approach_side"]
        self.ranks = {name_of(f.arguments[0]): f.arguments[1].number for f in facts if f.name == "floor_rank"}

    def _id(self, kind: str, symbol: clingo.Symbol | str) -> str:
        return self.ids[(kind, symbol if isinstance(symbol, str) else name_of(symbol))]

    def _point(self, room: str, point: clingo.Symbol) -> list[str]:
        """PDDL points for an ASP cost point: centre(R), or door(D) (facing it, or beside it)."""
        arg = point.arguments[0]
        if point.name == "centre":
            return [f"c_{self._id('room', arg)}"]
        if point.name == "door":
            d = self._id("door", arg)
            return [f"f_{d}", f"b_{d}"]
        return []  # objects: goto is not part of the twin

    def problem(self, start: str, goal_room: str) -> str:
        b, kb = self.building, self.knowledge
        rooms = [self._id("room", r) for r in b.locations]
        doors = [self._id("door", d) for d in b.doors]
        points = [f"c_{r}" for r in rooms] + [f"{k}_{d}" for d in doors for k in ("f", "b")]
        elevator_doors = {name_of(s.arguments[3]) for s in self.stops}
        cabs = {name_of(s.arguments[2]) for s in self.stops}
        init = [f"(at {self._id('room', start)})", f"(standing c_{self._id('room', start)})", "(= (total-cost) 0)"]
        for door in b.doors.values():
            d = self._id("door", door.name)
            init += [f"(facepoint {d} f_{d})", f"(besidepoint {d} b_{d})"]
            init.append(f"(open {d})" if f"open({door.name})" in kb.state else f"(closed {d})")
            init.append(f"(elevator-door {d})" if door.name in elevator_doors else f"(plain-door {d})")
            if door.name not in elevator_doors and door.name not in kb.locked:
                init.append(f"(openable {d})")
            for side in door.locations:
                init.append(f"(hasdoor {self._id('room', side)} {d})")
                for other in door.locations:
                    if other != side:
                        init.append(f"(dooracc {self._id('room', side)} {d} {self._id('room', other)})")
        for name in b.locations:
            r = self._id("room", name)
            init.append(f"(centre {r} c_{r})")
            if name not in cabs:
                init.append(f"(landing {r})")
        for f in self.sides:
            d, r1, r2 = (self._id(k, a) for k, a in zip(("door", "room", "room"), f.arguments))
            init.append(f"(approach-side {d} {r1} {r2})")
        for s in self.stops:
            e, fl, cab, d = (self._id(k, a) for k, a in zip(("elevator", "floor", "room", "door"), s.arguments))
            init.append(f"(stop {e} {fl} {cab} {d})")
        for e in b.elevators.values():
            for f1 in e.stops:
                for f2 in e.stops:
                    if f1 != f2:
                        way = "up" if self.ranks[f2] > self.ranks[f1] else "down"
                        init += [f"(goes {self._id('elevator', e.name)} {self._id('floor', f1)} {way})",
                                 f"(heading {self._id('floor', f1)} {self._id('floor', f2)} {way})"]
        for f in self.move_costs:
            door, room, point, cost = f.arguments[0].arguments[0], f.arguments[1], f.arguments[2], f.arguments[3]
            for p in self._point(name_of(room), point):
                init.append(f"(= (approach-cost {self._id('door', door)} {self._id('room', room)} {p}) {cost.number})")
        pairs: set[str] = set()
        for f in self.enter_costs:  # every location of an open group from every other (world.facts.enter_targets)
            target, room, point, cost = f.arguments[0].arguments[0], f.arguments[1], f.arguments[2], f.arguments[3]
            if (pair := f"(enterable {self._id('room', room)} {self._id('room', target)})") not in pairs:
                pairs.add(pair)
                init.append(pair)
            for p in self._point(name_of(room), point):
                init.append(f"(= (enter-cost {self._id('room', target)} {self._id('room', room)} {p}) {cost.number})")
        for kind in ("gothrough", "opendoor", "callelevator", "changefloor"):
            init.append(f"(= ({kind}-cost) {self.fixed[kind]})")
        groups = {"room": rooms, "door": doors, "point": points,
                  "elevator": [self._id("elevator", e) for e in b.elevators],
                  "floor": [self._id("floor", f) for f in b.floors], "direction": ["up", "down"]}
        objects = "\n    ".join(f"{' '.join(names)} - {kind}" for kind, names in groups.items() if names)
        return (f"(define (problem to-{self._id('room', goal_room)}) (:domain bwi-navigation)\n"
                f"  (:objects\n    {objects})\n  (:init\n    " + "\n    ".join(init) + ")\n"
                f"  (:goal (at {self._id('room', goal_room)}))\n  (:metric minimize (total-cost)))\n")

    def solve(self, start: str, goal_room: str, folder: Path, timeout: float = 60.0) -> Solved:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import OneshotPlanner, get_environment

        get_environment().credits_stream = None
        warnings.filterwarnings("ignore", message="We cannot establish whether")
        problem_file = folder / f"{goal_room}.pddl"
        problem_file.write_text(self.problem(start, goal_room))
        t = time.perf_counter()
        problem = PDDLReader().parse_problem(str(DOMAIN), str(problem_file))
        parsed = time.perf_counter() - t
        with OneshotPlanner(name="fast-downward-opt") as planner:
            t = time.perf_counter()
            result = planner.solve(problem, timeout=timeout)
            seconds = time.perf_counter() - t
        if result.plan is None:
            raise RuntimeError(f"Fast Downward found no plan to {goal_room}: {result.status}")
        plan, cost = [], 0
        for step in result.plan.actions:
            name, args = step.action.name, [str(a) for a in step.actual_parameters]
            cost += self._cost(name, args)
            plan.append(self._asp(name, args))
        return Solved(plan, cost / 10, seconds, parsed)

    def _cost(self, name: str, args: list[str]) -> int:
        if name == "enter":
            return self._enter_cost(*args[:3])
        if name == "approach-across":
            args = [args[0], args[1], args[3]]
        elif name != "approach":
            return self.fixed["gothrough" if name.startswith("gothrough") else name]
        door, room, point = self.names[args[0]], self.names[args[1]], args[2]
        where = ("centre", self.names[point[2:]]) if point.startswith("c_") else ("door", self.names[point[2:]])
        for f in self.move_costs:
            if (name_of(f.arguments[0].arguments[0]), name_of(f.arguments[1])) == (door, room) and \
                    (f.arguments[2].name, name_of(f.arguments[2].arguments[0])) == where:
                return f.arguments[3].number
        raise KeyError((door, room, point))

    def _enter_cost(self, room: str, target: str, point: str) -> int:
        where = ("centre", self.names[point[2:]]) if point.startswith("c_") else ("door", self.names[point[2:]])
        for f in self.enter_costs:
            move = (name_of(f.arguments[0].arguments[0]), name_of(f.arguments[1]))
            if move == (self.names[target], self.names[room]) and \
                    (f.arguments[2].name, name_of(f.arguments[2].arguments[0])) == where:
                return f.arguments[3].number
        raise KeyError((room, target, point))

    def _asp(self, name: str, args: list[str]) -> str:
        if name == "enter":
            return f"enter({self.names[args[1]]})"
        if name.startswith("approach"):
            return f"approach({self.names[args[0]]})"
        if name.startswith("gothrough"):
            return f"gothrough({self.names[args[0]]})"
        if name == "opendoor":
            return f"opendoor({self.names[args[0]]})"
        if name == "callelevator":
            return f"callelevator({self.names[args[0]]},{args[1]})"
        return f"changefloor({self.names[args[4]]})"
