"""A patrol's round: which of the places asked for can be stops, why each of the others cannot, and
the order of the stops that makes the round short.

A place is a stop when the map (world/travel.py, every door passable) has a way to it from where the
robot is. The others are left out, each with its reason: nothing joins its location to the robot's
(no door, corridor or elevator), none of a door's sides can be driven to, or every way there passes
a door side the navigation cannot reach. What the robot believes of doors (closed, locked) does not
leave a place out: beliefs change while it patrols, and the planner says at the stop why it found no
way (the patrol then skips it, saying so).

The order (`order="route"`) is the shortest round by the planner's own costs (world/route.py): from
the robot, through one side of each door (a door faced from either side counts), to `end` if given
(the charger), else back to the start when the round is driven more than once (`closed`), else ending
at the last stop. Stops the robot believes it cannot get to now (behind a door it believes locked) go
last, in the order asked. `order="listed"` keeps the order asked (the map's order for every door).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, field

from world.building import Building
from world.facts import things
from world.knowledge import KnowledgeBase
from world.route import Problem, best_sides, shortest_round
from world.travel import Node, TravelGraph, locations_of, place_nodes, robot_node, travel_graph

ORDERS = ("route", "listed")
NO_WAY = 10**7  # deciseconds between two stops the graph does not join (never a leg of a round it can plan)


@dataclass(frozen=True)
class LeftOut:
    place: str
    reason: str


@dataclass
class Round:
    """The stops in the order to visit, those left out and why, and the round's planned length."""

    stops: list[str]
    left_out: list[LeftOut] = field(default_factory=list)
    planned_seconds: float = 0.0  # by the planner's costs: from the robot through the stops to where it ends
    planned_metres: float = 0.0
    solver: str = ""  # what ordered it ("listed": nobody)
    unrouted: list[str] = field(default_factory=list)  # stops with no way the robot believes open: last


def every_door(building: Building) -> list[str]:
    """Every door but the elevators', floor by floor, along each floor from left to right."""
    elevator_doors = building.elevator_doors()
    doors = [d for d in building.doors.values() if d.name not in elevator_doors]
    return [d.name for d in sorted(doors, key=lambda d: (d.floor, d.centre[0], d.centre[1], d.name))]


def split(building: Building, places: Sequence[str], start: Node,
          out_of_reach: Collection[tuple[str, str]] = ()) -> tuple[list[str], list[LeftOut]]:
    """The places the map has a way to from `start` (in the order given), and the others with the reason."""
    graph = travel_graph(building, out_of_reach)
    reached = graph.distances(start)
    here = start[1] if start[0] == "at" else start[2]
    joined = building.reachable_from(here)
    stops, left_out = [], []
    for place in places:
        nodes = place_nodes(building, graph, place)
        if any(n in reached for n in nodes) or _doorless_but_joined(building, place, joined):
            stops.append(place)
        else:
            left_out.append(LeftOut(place, _why(building, place, here, joined, set(out_of_reach), reached)))
    return stops, left_out


def _doorless_but_joined(building: Building, place: str, joined: set[str]) -> bool:
    """A location with no door of its own, joined to the robot's by open connections: whether the planner
    can arrive there is its domain's to say (with an action that drives into a location), not the map's."""
    return place in building.locations and place in joined and not building.doors_of(place)


def _why(building: Building, place: str, here: str, joined: set[str], out_of_reach: set[tuple[str, str]],
         reached: Collection[Node]) -> str:
    if place in building.doors:
        sides = [s for s in building.doors[place].locations if s in joined]
    elif place in building.locations:
        sides = [place] if place in joined else []
    else:
        thing = next(t for t in things(building) if t.name == place)
        room = building.location_at(thing.pose.x, thing.pose.y, thing.floor)
        sides = [room] if room in joined else []
    if not sides:
        return f"not reachable from {here}: no door, corridor or elevator joins them"
    if place in building.doors and all((place, s) in out_of_reach for s in sides):
        return "no side the robot can drive to"
    inside = locations_of(reached)
    walls = sorted(f"{door} into {side}" for door, side in out_of_reach
                   if side not in inside and any(s in inside for s in building.doors[door].locations))
    return "every way there passes a door side the robot cannot drive to" + (f" ({', '.join(walls)})" if walls else "")


@dataclass
class RoundProblem:
    """The stops of a round and the route problem they make (world/route.py): the robot's node first,
    then the nodes of the stops it believes it can get to (`routed`, group by group), then the end."""

    stops: list[str]
    left_out: list[LeftOut]
    routed: list[str]
    unrouted: list[str]
    problem: Problem
    metres: list[list[float]]  # along the cheapest way between each two nodes

    def length(self, nodes: Sequence[int]) -> tuple[float, float]:
        """(seconds, metres) of the round through these nodes, by the planner's costs."""
        path = [self.problem.start, *nodes, *([] if self.problem.end is None else [self.problem.end])]
        legs = list(zip(path, path[1:]))
        return sum(self.problem.cost[a][b] for a, b in legs) / 10, round(sum(self.metres[a][b] for a, b in legs), 2)


def round_problem(building: Building, knowledge: KnowledgeBase, places: Sequence[str],
                  out_of_reach: Collection[tuple[str, str]] = (), end: str = "", closed: bool = False) -> RoundProblem:
    """The stops among `places` for a robot with this knowledge, those left out, and their route problem."""
    start = robot_node(building, knowledge)
    stops, left_out = split(building, places, start, out_of_reach)
    graph = travel_graph(building, out_of_reach, knowledge)
    from_start = graph.distances(start)
    candidates = {s: [n for n in place_nodes(building, graph, s) if n in from_start] for s in stops}
    routed = [s for s in stops if candidates[s]]
    # a round driven again ends where it began, anywhere in the robot's location (nothing leads back to
    # the middle of a location, where the planner puts a robot that stands at nothing in particular)
    back = end or (locations_of([start]).pop() if closed else "")
    ends = [n for n in place_nodes(building, graph, back) if n in from_start] if back else []
    problem, metres = _problem(graph, start, [candidates[s] for s in routed], ends)
    return RoundProblem(stops, left_out, routed, [s for s in stops if not candidates[s]], problem, metres)


def plan_round(building: Building, knowledge: KnowledgeBase, places: Sequence[str],
               out_of_reach: Collection[tuple[str, str]] = (), order: str = "route", end: str = "",
               closed: bool = False) -> Round:
    """The round through `places` for a robot with this knowledge (see the module's docstring)."""
    if order not in ORDERS:
        raise ValueError(f"order must be one of {', '.join(ORDERS)}, not {order!r}")
    made = round_problem(building, knowledge, places, out_of_reach, end, closed)
    if order == "listed":
        nodes, _ = best_sides(made.problem, range(len(made.routed)))
        stops, solver = list(made.stops), "listed"
    else:
        tour = shortest_round(made.problem)
        nodes, solver = tour.nodes, tour.solver
        stops = [made.routed[i] for i in tour.stops] + made.unrouted
    seconds, metres = made.length(nodes)
    return Round(stops, made.left_out, seconds, metres, solver, made.unrouted)


def _problem(graph: TravelGraph, start: Node, groups: list[list[Node]],
             ends: list[Node]) -> tuple[Problem, list[list[float]]]:
    """The route problem over the robot's node (0), the stops' nodes, and where the round ends (last):
    costs and metres of the cheapest way between each two. An end with several nodes (a location, a
    door's sides) is reached at whichever is cheapest from each stop."""
    nodes = [start, *(n for g in groups for n in g)]  # by position: a node may stand for two places
    rows = {n: graph.distances(n) for n in nodes}
    cost = [[rows[a].get(b, (NO_WAY, 0.0))[0] for b in nodes] for a in nodes]
    metres = [[rows[a].get(b, (NO_WAY, 0.0))[1] for b in nodes] for a in nodes]
    end: int | None = None
    if ends:
        for a in range(len(nodes)):
            best = min((rows[nodes[a]][e] for e in ends if e in rows[nodes[a]]), default=(NO_WAY, 0.0))
            cost[a].append(best[0])
            metres[a].append(best[1])
        cost.append([NO_WAY] * (len(nodes) + 1))
        metres.append([0.0] * (len(nodes) + 1))
        end = len(nodes)
    positions = iter(range(1, len(nodes)))
    return Problem(cost, [[next(positions) for _ in g] for g in groups], 0, end), metres
