"""The order of a round's stops: the shortest way from the robot through one place of each stop (a
door faced from either side: a stop is a group of nodes, one of which is visited), to where the
round ends, on a matrix of travel costs (world/travel.py). This is the generalised travelling
salesman problem, solved here two ways:

- `nearest_neighbour` then `two_opt`: from where it is, the nearest place of a stop not yet visited;
  then segments of the order reversed while that makes the round shorter (costs may be asymmetric:
  a reversed segment is costed the way it is then driven), and each stop's side chosen anew for the
  order (`best_sides`, exact for a given order), until neither helps. Deterministic, no dependency:
  the baseline, and the fallback where OR-Tools is not installed.
- `or_tools`: OR-Tools' routing library (a disjunction per stop: one node of each), started from
  the baseline's round, improved by guided local search for a fixed number of solutions. A time
  limit would make the result depend on the machine's speed; a solution limit does not (same
  problem, same round, on any machine).

`brute_force` tries every order and side: for a round of up to `EXACT_UP_TO` stops it is what
`shortest_round` drives, and it is the tests' yardstick.

Measured by bench/patrol.py (planned seconds of one round of every door from where the mission starts
the robot; solve time on 2 loaded cores):

    floor                 map order   nearest neighbour   + 2-opt        OR-Tools (from + 2-opt)
    GDC real/3              1270.6        491.1           426.7 (2 ms)   402.3 (-5.7 %, 1.5 s)
    GDC real/3ne             285.1        235.0           204.4 (1 ms)   188.9 (-7.6 %, 0.7 s)
    GDC simulation/3ne       311.5        245.0           207.3 (1 ms)   207.3 (same,   1.3 s)
    GDC multimap (2 floors)  784.8        505.1           443.3 (3 ms)   439.1 (-0.9 %, 1.9 s)
    default building         358.9        337.1           315.4 (2 ms)   315.4 (same,   1.2 s)

OR-Tools is never worse (it starts from the baseline's round) and up to 8 % shorter, for a second or
two once per patrol: `shortest_round` keeps it, and the baseline where OR-Tools is not installed.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass

OR_TOOLS_SOLUTIONS = 500  # guided local search stops after this many solutions (deterministic, unlike a time limit)
# A fuse, not a limit: the solution limit stops every round of bench/patrol.py within 3 s on a loaded
# machine. Guided local search with nothing left to try (a round of one or two stops) never reaches a
# solution limit, so rounds that small are solved exactly, and should the fuse ever burn, the baseline's
# round is driven, which is the same on every machine.
OR_TOOLS_FUSE_SECONDS = 120.0
EXACT_UP_TO = 7  # stops: every order is tried (7! orders, each with its best sides, take ~0.1 s)


@dataclass(frozen=True)
class Problem:
    """Visit one node of each group, from `start`, ending at `end` (None: at the last stop)."""

    cost: Sequence[Sequence[int]]  # cost[a][b], from node a to node b (deciseconds)
    groups: Sequence[Sequence[int]]  # each stop's nodes
    start: int
    end: int | None = None

    def __post_init__(self) -> None:
        members = [n for g in self.groups for n in g]
        if len(set(members)) != len(members) or self.start in members or self.end in members:
            raise ValueError("every node belongs to one stop, and the start and end to none")
        if any(not g for g in self.groups):
            raise ValueError("a stop with no node to visit")


@dataclass(frozen=True)
class Tour:
    """Stops (indices of the problem's groups) in the order visited, the node of each, and the cost."""

    stops: list[int]
    nodes: list[int]
    cost: int
    solver: str


def tour_cost(problem: Problem, nodes: Sequence[int]) -> int:
    path = [problem.start, *nodes, *([] if problem.end is None else [problem.end])]
    return sum(problem.cost[a][b] for a, b in zip(path, path[1:]))


def best_sides(problem: Problem, order: Sequence[int]) -> tuple[list[int], int]:
    """The cheapest node of each stop for this order of stops (dynamic programming over the sides)."""
    c = problem.cost
    layer: dict[int, tuple[int, list[int]]] = {problem.start: (0, [])}
    for stop in order:
        layer = {v: min(((cost + c[u][v], [*way, v]) for u, (cost, way) in layer.items()), key=lambda t: t[0])
                 for v in problem.groups[stop]}
    if problem.end is not None:
        layer = {problem.end: min(((cost + c[u][problem.end], way) for u, (cost, way) in layer.items()),
                                  key=lambda t: t[0])}
    cost, way = min(layer.values(), key=lambda t: (t[0], t[1]))
    return way, cost


def nearest_neighbour(problem: Problem) -> Tour:
    """From the start, always to the nearest node of a stop not yet visited (ties: the lower stop, node)."""
    c, here = problem.cost, problem.start
    left = set(range(len(problem.groups)))
    stops, nodes = [], []
    while left:
        _, stop, node = min((c[here][v], g, v) for g in left for v in problem.groups[g])
        stops.append(stop)
        nodes.append(node)
        left.remove(stop)
        here = node
    return Tour(stops, nodes, tour_cost(problem, nodes), "nearest neighbour")


def two_opt(problem: Problem, tour: Tour) -> Tour:
    """Reverse segments of the order while the round gets shorter, re-choosing sides, until neither helps."""
    c = problem.cost
    stops, nodes = list(tour.stops), list(tour.nodes)
    cost = tour_cost(problem, nodes)
    while True:
        while (move := _best_reversal(c, problem, nodes)) is not None:
            i, j = move
            stops[i:j + 1], nodes[i:j + 1] = stops[i:j + 1][::-1], nodes[i:j + 1][::-1]
        sides, by_sides = best_sides(problem, stops)
        if by_sides < tour_cost(problem, nodes):
            nodes = sides
        if tour_cost(problem, nodes) >= cost:
            break
        cost = tour_cost(problem, nodes)
    return Tour(stops, nodes, tour_cost(problem, nodes), "nearest neighbour + 2-opt")


def _best_reversal(c: Sequence[Sequence[int]], problem: Problem, nodes: list[int]) -> tuple[int, int] | None:
    """The reversal of nodes[i..j] that shortens the round most (None: none does). Prefix sums of the
    legs driven forwards and backwards give each candidate's cost in constant time."""
    path = [problem.start, *nodes, *([] if problem.end is None else [problem.end])]
    forward, backward = [0], [0]
    for a, b in zip(path, path[1:]):
        forward.append(forward[-1] + c[a][b])
        backward.append(backward[-1] + c[b][a])
    best, move = 0, None
    m = len(nodes)
    for i in range(1, m + 1):
        for j in range(i + 1, m + 1):
            after = path[j + 1] if j + 1 < len(path) else None
            old = c[path[i - 1]][path[i]] + forward[j] - forward[i] + (c[path[j]][after] if after is not None else 0)
            new = c[path[i - 1]][path[j]] + backward[j] - backward[i] + (c[path[i]][after] if after is not None else 0)
            if new - old < best:
                best, move = new - old, (i - 1, j - 1)
    return move


def nearest_neighbour_two_opt(problem: Problem) -> Tour:
    return two_opt(problem, nearest_neighbour(problem))


def or_tools(problem: Problem, solutions: int = OR_TOOLS_SOLUTIONS, first: Tour | None = None) -> Tour:
    """OR-Tools' routing solver: from `first` (default: the baseline's round), guided local search for
    `solutions` solutions."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2

    if len(problem.groups) < 3:  # nothing for a local search to try: it would never reach its solution limit
        return brute_force(problem)
    first = first or nearest_neighbour_two_opt(problem)
    n = len(problem.cost)
    end = n if problem.end is None else problem.end  # an open round ends at a node costing nothing to get to
    matrix = [[0 if a == n or b == n else int(problem.cost[a][b]) for b in range(n + (problem.end is None))]
              for a in range(n + (problem.end is None))]
    manager = pywrapcp.RoutingIndexManager(len(matrix), 1, [problem.start], [end])
    routing = pywrapcp.RoutingModel(manager)
    transit = routing.RegisterTransitMatrix(matrix)
    routing.SetArcCostEvaluatorOfAllVehicles(transit)
    penalty = 1 + sum(max(row) for row in matrix) * 2  # more than any round: every stop is visited
    for group in problem.groups:
        routing.AddDisjunction([manager.NodeToIndex(v) for v in group], penalty, 1)
    # every node not chosen for its stop is left out through its disjunction; the rest are start and end
    params = pywrapcp.DefaultRoutingSearchParameters()
    params.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    params.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.GUIDED_LOCAL_SEARCH
    params.solution_limit = solutions
    params.time_limit.FromSeconds(int(OR_TOOLS_FUSE_SECONDS))
    routing.CloseModelWithParameters(params)
    initial = routing.ReadAssignmentFromRoutes([[manager.NodeToIndex(v) for v in first.nodes]], True)
    started = time.perf_counter()
    solution = routing.SolveFromAssignmentWithParameters(initial, params) if initial is not None else None
    if solution is None or time.perf_counter() - started >= OR_TOOLS_FUSE_SECONDS * 0.99:
        return first
    index, nodes = routing.Start(0), []
    while not routing.IsEnd(index := solution.Value(routing.NextVar(index))):
        nodes.append(manager.IndexToNode(index))
    group_of = {v: g for g, members in enumerate(problem.groups) for v in members}
    tour = Tour([group_of[v] for v in nodes], nodes, tour_cost(problem, nodes), "OR-Tools")
    return tour if tour.cost <= first.cost else first


def brute_force(problem: Problem) -> Tour:
    """Every order of the stops with its best sides: exact, for a few stops only."""
    best: Tour | None = None
    for order in itertools.permutations(range(len(problem.groups))):
        nodes, cost = best_sides(problem, order)
        if best is None or cost < best.cost:
            best = Tour(list(order), nodes, cost, "every order")
    return best or Tour([], [], tour_cost(problem, []), "every order")


def shortest_round(problem: Problem) -> Tour:
    """The round to drive: the best of every order for a few stops; else OR-Tools' where it is
    installed, else the baseline's."""
    if len(problem.groups) <= EXACT_UP_TO:
        return brute_force(problem)
    try:
        import ortools  # noqa: F401
    except ImportError:
        return nearest_neighbour_two_opt(problem)
    return or_tools(problem)
