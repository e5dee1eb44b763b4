"""The ways people walk on one floor: the building's location graph (world.building.location_graph)
with a point for each link between two locations (a door's centre, or the middle of the border two
open-connected locations share on the map), and metres between them.

A person crosses a room or corridor in a straight line from the link they came in by to the one they
leave by (as people walk, not as the occupancy grid goes round a corner); they start and end at a
location's centre. Ways are the shortest by those metres (Dijkstra over the links, ties broken by
name, so the same building gives the same way every time).

A *decision point* of a way is a location on it where a walker chooses among three or more ways on
(a location of degree >= 3 in the graph: a corridor junction, a hall), or an elevator lobby (a
location next to an elevator's cab), but not the way's goal. Elevator cabs are not taken as ways on
by someone walking the floor (riding off is not a wrong turn this graph models).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from world.building import NO_LOCATION, Building

Point = tuple[float, float]


@dataclass(frozen=True)
class Walkways:
    """One floor's locations, their links' points and the ways between them."""

    floor: str
    centres: dict[str, Point]  # location -> its centre (where a walk starts or ends)
    links: dict[str, dict[str, Point]]  # location -> {neighbour on this floor: the link's point}
    cabs: frozenset[str]  # elevator cabs on this floor

    def ways_on(self, location: str) -> list[str]:
        """The neighbours a walker in `location` may walk on to (no cab), by name."""
        return sorted(n for n in self.links[location] if n not in self.cabs)

    def degree(self, location: str) -> int:
        return len(self.links[location])

    def is_lobby(self, location: str) -> bool:
        return location not in self.cabs and any(n in self.cabs for n in self.links[location])

    def link(self, a: str, b: str) -> Point:
        return self.links[a][b]

    def way(self, start: str, goal: str, came_from: str | None = None) -> list[str]:
        """The shortest way from `start` (entered from `came_from`, at that link's point; else from its
        centre) to `goal`'s centre: the locations in order, `start` first. Raises ValueError if none."""
        if start == goal:
            return [start]
        here = self.link(start, came_from) if came_from else self.centres[start]
        # Nodes are (location, the link it was entered by); the start is entered by `came_from`.
        best: dict[tuple[str, str | None], float] = {(start, came_from): 0.0}
        before: dict[tuple[str, str | None], tuple[str, str | None]] = {}
        queue: list[tuple[float, str, str]] = [(0.0, start, came_from or "")]
        while queue:
            metres, location, entered = heapq.heappop(queue)
            node = (location, entered or None)
            if metres > best.get(node, math.inf):
                continue
            if location == goal:
                out = [location]
                while node in before:
                    node = before[node]
                    out.append(node[0])
                return out[::-1]
            at = here if node == (start, came_from) else self.link(location, entered)
            for nxt in self._onward(location, entered or None, goal):
                step = math.dist(at, self.link(location, nxt)) + (math.dist(self.link(nxt, location),
                                                                             self.centres[nxt]) if nxt == goal else 0)
                key = (nxt, location)
                if metres + step < best.get(key, math.inf) - 1e-9:
                    best[key] = metres + step
                    before[key] = node
                    heapq.heappush(queue, (metres + step, nxt, location))
        raise ValueError(f"no way from {start} to {goal} on floor {self.floor}")

    def _onward(self, location: str, entered: str | None, goal: str) -> list[str]:
        """Where a walker who came into `location` from `entered` goes on to: never straight back out
        the way they came in, but at a dead end; a cab only when it is the goal."""
        on = self.ways_on(location) + ([goal] if goal in self.cabs and goal in self.links[location] else [])
        ahead = [n for n in on if n != entered]
        return ahead or ([entered] if entered else [])

    def points(self, way: list[str], came_from: str | None = None) -> list[Point]:
        """The points a walker passes along `way`: where it is, each link, the goal's centre."""
        first = self.link(way[0], came_from) if came_from else self.centres[way[0]]
        return [first, *(self.link(a, b) for a, b in zip(way, way[1:])), self.centres[way[-1]]]

    def length(self, way: list[str], came_from: str | None = None) -> float:
        pts = self.points(way, came_from)
        return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))

    def decision_points(self, way: list[str]) -> list[str]:
        """The locations of `way` where a walker chooses (see above), in order."""
        return [loc for loc in way[:-1] if len(self.ways_on(loc)) >= 3 or self.is_lobby(loc)]


def entrance(walkways: Walkways) -> str:
    """Where visitors come onto the floor: the first elevator cab by name (they come up by elevator;
    its lobby is then their first decision point)."""
    if not walkways.cabs:
        raise ValueError(f"floor {walkways.floor} has no elevator for visitors to come by")
    return sorted(walkways.cabs)[0]


def walkways(building: Building, floor: str) -> Walkways:
    """`floor`'s walkways: its locations, each link's point (a door's centre, else the middle of the
    border the two share on the map, else halfway between their centres)."""
    if floor not in building.floors:
        raise ValueError(f"{building.name} has no floor '{floor}' (it has {', '.join(building.floors)})")
    graph = building.location_graph()
    here = {name for name, loc in building.locations.items() if loc.floor == floor}
    borders = _borders(building, floor)
    links: dict[str, dict[str, Point]] = {name: {} for name in sorted(here)}
    for a in sorted(here):
        for b, how in sorted(graph.get(a, {}).items()):
            if b not in here:
                continue
            if how in building.doors:
                point = building.doors[how].centre
            elif frozenset((a, b)) in borders:
                point = borders[frozenset((a, b))]
            else:
                (ax, ay), (bx, by) = building.locations[a].centre, building.locations[b].centre
                point = ((ax + bx) / 2, (ay + by) / 2)
            links[a][b] = (float(point[0]), float(point[1]))
    cabs = frozenset(n for n in here if building.locations[n].kind == "elevator")
    centres = {n: (float(building.locations[n].centre[0]), float(building.locations[n].centre[1])) for n in here}
    return Walkways(floor, centres, links, cabs)


def _borders(building: Building, floor: str) -> dict[frozenset[str], Point]:
    """For each pair of locations whose labelled cells touch on the map, the middle of where they touch."""
    f = building.floors[floor]
    labels = f.labels
    sums: dict[frozenset[str], list[float]] = {}
    for da, db in ((labels[:, :-1], labels[:, 1:]), (labels[:-1, :], labels[1:, :])):
        touch = (da != db) & (da != NO_LOCATION) & (db != NO_LOCATION)
        rows, cols = np.nonzero(touch)
        for row, col in zip(rows.tolist(), cols.tolist()):
            pair = frozenset((f.location_names[int(da[row, col])], f.location_names[int(db[row, col])]))
            total = sums.setdefault(pair, [0.0, 0.0, 0.0])
            total[0] += f.grid.origin[0] + (col + 0.5) * f.grid.resolution
            total[1] += f.grid.origin[1] + (row + 0.5) * f.grid.resolution
            total[2] += 1
    return {pair: (x / n, y / n) for pair, (x, y, n) in sums.items()}
