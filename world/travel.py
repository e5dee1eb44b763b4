"""How far apart the places a patrol stops at are, counted as the planner counts them: a graph over
where the robot can stand, with the planner's own costs on its edges, and Dijkstra across it.

The costs are the facts world/facts.py writes for the planner, read back from them (`move_cost`,
`fixed`, `learned_fixed`, `approach_side`): a move's straight-line distance at the nominal speed plus
its overhead, or the seconds learned for it; fixed seconds for going through a door, asking for it to
be opened and riding the elevator. A round ordered by this graph is short by the measure each of its
legs is then planned with. Costs are the facts' deciseconds (integers, for the route solvers).

Nodes, as the domain's `point/2` says where the robot stands:
- ("at", L, P): in location L at point P (`centre(L)`, `door(D)`, `obj(O)`);
- ("facing", D, S): facing door D on its side S, where the goal `facing(D)` holds.
Edges: approach(D) and goto(O) from every point of a location (approach lands in the door's side,
across open connections too), facing a door -> beside it (nothing: facing is being beside),
gothrough(D) from facing D to beside it on its far side (with opendoor when it is believed closed, and
callelevator from a landing), changefloor between the cabs of one elevator. Door sides out of the
navigation's reach are no nodes, as the domain plans no way to or through them. Metres are straight
lines between the points (a ride in the cab: none).

Without a knowledge base it is the map's graph: every door passable, whatever the robot believes of
it (what can be reached at all, as opposed to what the robot believes it can reach now).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field

import clingo

from world.building import Building
from world.facts import atom, building_facts, name_of, points_in, term, things
from world.geometry import Point
from world.knowledge import KnowledgeBase

Node = tuple[str, str, str]  # ("at", location, point) or ("facing", door, side)
UNREACHABLE = math.inf


@dataclass(frozen=True)
class Edge:
    to: Node
    cost: int  # deciseconds
    metres: float


@dataclass
class Costs:
    """The planner's costs as its facts give them (deciseconds)."""

    move: dict[tuple[str, str, str], int] = field(default_factory=dict)  # (action, location, point)
    fixed: dict[str, int] = field(default_factory=dict)  # kind of action
    learned_fixed: dict[str, int] = field(default_factory=dict)  # one action, e.g. opendoor(d1)
    across: dict[tuple[str, str], str] = field(default_factory=dict)  # (door, location) -> the side it lands in

    def of(self, action: str, kind: str) -> int:
        return self.learned_fixed.get(action, self.fixed.get(kind, 0))


def planner_costs(building: Building, learned: Mapping[str, float]) -> Costs:
    """The cost facts the planner is given for `building` with these learned seconds, read back."""
    costs = Costs()
    for fact in building_facts(building, learned):
        head = fact.split("(", 1)[0]
        if head not in ("move_cost", "fixed", "learned_fixed", "approach_side"):
            continue
        args = clingo.parse_term(fact).arguments
        if head == "move_cost":
            costs.move[(str(args[0]), name_of(args[1]), str(args[2]))] = args[3].number
        elif head == "fixed":
            costs.fixed[str(args[0])] = args[1].number
        elif head == "learned_fixed":
            costs.learned_fixed[str(args[0])] = args[1].number
        else:
            costs.across[(name_of(args[0]), name_of(args[1]))] = name_of(args[2])
    return costs


@dataclass
class TravelGraph:
    edges: dict[Node, list[Edge]]

    @property
    def nodes(self) -> list[Node]:
        return list(self.edges)

    def distances(self, source: Node) -> dict[Node, tuple[int, float]]:
        """(deciseconds, metres) of the cheapest way from `source` to every node it reaches (Dijkstra;
        ties broken by the nodes' order, so the same graph gives the same ways)."""
        best: dict[Node, tuple[int, float]] = {source: (0, 0.0)}
        todo: list[tuple[int, Node, float]] = [(0, source, 0.0)]
        done: set[Node] = set()
        while todo:
            cost, node, metres = heapq.heappop(todo)
            if node in done:
                continue
            done.add(node)
            for edge in self.edges.get(node, ()):
                there = (cost + edge.cost, metres + edge.metres)
                if edge.to not in best or there < best[edge.to]:
                    best[edge.to] = there
                    heapq.heappush(todo, (there[0], edge.to, there[1]))
        return best


def travel_graph(building: Building, out_of_reach: Collection[tuple[str, str]] = (),
                 knowledge: KnowledgeBase | None = None) -> TravelGraph:
    """The graph of where the robot can stand in `building` and what it costs to go between (see above),
    as the robot with this knowledge believes (its learned costs, the doors it believes closed or
    locked); without, the map's: every door passable, the default costs."""
    costs = planner_costs(building, knowledge.learned if knowledge is not None else {})
    blocked = set(out_of_reach)
    cabs = {s.location: (e.name, s.door) for e in building.elevators.values() for s in e.stops.values()}
    elevator_doors = building.elevator_doors()
    edges: dict[Node, list[Edge]] = {}
    places = {loc: points_in(building, loc) for loc in building.locations}
    for location, points in places.items():
        for point in points:
            edges.setdefault(("at", location, point), [])
    for (action, location, point), cost in sorted(costs.move.items()):
        to = _destination(building, costs, action, location)
        if to is None or point not in places[location] or _blocked(to, blocked):
            continue
        edges.setdefault(to, [])
        metres = math.dist(places[location][point], _where(building, places, to))
        if to != ("at", location, point):
            edges[("at", location, point)].append(Edge(to, cost, metres))
    for door in building.doors.values():
        for side in door.locations:
            facing: Node = ("facing", door.name, side)
            if facing not in edges:
                continue
            edges[facing].append(Edge(("at", side, atom("door", term(door.name))), 0, 0.0))
            for far in door.locations:
                if far == side or (door.name, far) in blocked:
                    continue
                cost = _passage(door.name, side, knowledge, costs, cabs, elevator_doors)
                if cost is not None:
                    metres = door.approach[side].distance_to(door.approach[far])
                    edges[facing].append(Edge(("at", far, atom("door", term(door.name))), cost, metres))
    for cab, (elevator, _) in cabs.items():
        for other, (same, _) in cabs.items():
            if same == elevator and other != cab:
                ride = Edge(("at", other, atom("centre", term(other))),
                            costs.of(atom("changefloor", term(other)), "changefloor"), 0.0)
                for point in places[cab]:
                    edges[("at", cab, point)].append(ride)
    return TravelGraph(edges)


def _destination(building: Building, costs: Costs, action: str, location: str) -> Node | None:
    """Where a move ends: approach(D) facing D (on this side, or the side it lands in across open
    connections); goto(O) at O; a move into a location L (as `enter(L)` would be) at L's centre."""
    symbol = clingo.parse_term(action)
    if len(symbol.arguments) != 1:
        return None
    name = name_of(symbol.arguments[0])
    if symbol.name == "approach" and name in building.doors:
        side = location if location in building.doors[name].approach else costs.across.get((name, location))
        return ("facing", name, side) if side is not None else None
    if symbol.name == "goto":
        return ("at", location, atom("obj", term(name)))
    if name in building.locations:
        return ("at", name, atom("centre", term(name)))
    return None


def _blocked(node: Node, blocked: set[tuple[str, str]]) -> bool:
    return node[0] == "facing" and (node[1], node[2]) in blocked


def _where(building: Building, places: dict[str, dict[str, Point]], node: Node) -> Point:
    if node[0] == "facing":
        pose = building.doors[node[1]].approach[node[2]]
        return pose.x, pose.y
    return places[node[1]][node[2]]


def _passage(door: str, side: str, knowledge: KnowledgeBase | None, costs: Costs,
             cabs: dict[str, tuple[str, str]], elevator_doors: set[str]) -> int | None:
    """What going through `door` from `side` costs: gothrough, after opendoor when the robot believes
    it closed (none when it is locked), after callelevator from an elevator's landing."""
    through = costs.of(atom("gothrough", term(door)), "gothrough")
    if door in elevator_doors:
        if side in cabs:  # the cab's door opens at its stop
            return through
        elevator = next(name for name, d in cabs.values() if d == door)
        calls = [costs.of(atom("callelevator", term(elevator), way), "callelevator") for way in ("up", "down")]
        return min(calls) + through
    if knowledge is None or knowledge.holds(atom("open", term(door))):
        return through
    if door in knowledge.locked:
        return None
    return costs.of(atom("opendoor", term(door)), "opendoor") + through


def robot_node(building: Building, knowledge: KnowledgeBase) -> Node:
    """Where the robot stands, as the planner's next move counts it: facing or beside a door, near an
    object, else in the middle of its location."""
    here = knowledge.location()
    if here is None:
        raise ValueError("the knowledge base does not say where the robot is")
    for door in building.doors_of(here):
        if knowledge.holds(atom("facing", term(door.name))):
            return ("facing", door.name, here)
    for door in building.doors_of(here):
        if knowledge.holds(atom("beside", term(door.name))):
            return ("at", here, atom("door", term(door.name)))
    for thing in things(building):
        if knowledge.holds(atom("near", term(thing.name))):
            return ("at", here, atom("obj", term(thing.name)))
    return ("at", here, atom("centre", term(here)))


def place_nodes(building: Building, graph: TravelGraph, place: str) -> list[Node]:
    """The nodes where the robot has got to `place`: facing a door from either side; in a location
    anywhere; near an object (or the charger)."""
    if place in building.doors:
        return [n for n in (("facing", place, side) for side in building.doors[place].locations) if n in graph.edges]
    if place in building.locations:
        return [n for n in graph.edges if (n[1] if n[0] == "at" else n[2]) == place]
    thing = next((t for t in things(building) if t.name == place), None)
    if thing is None:
        raise KeyError(f"'{place}' is no door, location or object of {building.name}")
    point = atom("obj", term(place))
    return [n for n in graph.edges if n[0] == "at" and n[2] == point]


def locations_of(nodes: Iterable[Node]) -> set[str]:
    return {n[1] if n[0] == "at" else n[2] for n in nodes}
