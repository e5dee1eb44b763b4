"""Which locations of a BWI floor join without a door, derived as BWI's own labelling tool derives it.

BWI's `bwi_planning_common/location_function.py` (`makeConnectivityMap`) writes `connectivity.yaml`
when a floor's locations are saved: a location's polygon, inflated by taking its union with itself
moved one pixel diagonally each way ((-1, -1) and (+1, +1)), is a neighbour of every other polygon
it then overlaps with some area. Most BWI floors were shipped without that file, so it is derived
here by the same rule from `locations.yaml`'s polygons (exact geometry, with shapely), or, where a
floor has no polygons, from its label image by the same diagonal shift, one cell each way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from shapely import make_valid
from shapely.affinity import translate
from shapely.errors import GEOSException
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

Links = dict[str, set[str]]


def from_polygons(polygons: Mapping[str, Sequence[float]]) -> Links:
    """Neighbours by BWI's rule from pixel polygons `[x0, y0, x1, y1, ...]` (each pair listed both ways)."""
    shapes = {name: _shape(raw) for name, raw in polygons.items()}
    links: Links = {}
    names = list(shapes)
    for i, a in enumerate(names):
        inflated = unary_union([translate(shapes[a], k, k) for k in (-1, 0, 1)])
        for b in names[i + 1:]:
            if inflated.intersects(shapes[b]) and inflated.intersection(shapes[b]).area > 0:
                links.setdefault(a, set()).add(b)
                links.setdefault(b, set()).add(a)
    return links


def _shape(raw: Sequence[float]) -> BaseGeometry:
    """The region a polygon covers (a self-crossing one made valid; one with no area touches nothing)."""
    try:
        return make_valid(Polygon(list(zip(raw[::2], raw[1::2]))))
    except (GEOSException, ValueError):
        return Polygon()


def from_labels(labels: np.ndarray, names: Sequence[str], no_location: int) -> Links:
    """Neighbours by the same rule on a label grid (index into `names` per cell): two locations whose
    cells meet when one is shifted a cell diagonally."""
    here, there = labels[:-1, :-1].ravel(), labels[1:, 1:].ravel()
    meet = (here != there) & (here != no_location) & (there != no_location)
    links: Links = {}
    for a, b in set(zip(here[meet].tolist(), there[meet].tolist())):
        if names[a] and names[b]:
            links.setdefault(names[a], set()).add(names[b])
            links.setdefault(names[b], set()).add(names[a])
    return links


def pairs(links: Mapping[str, set[str]]) -> set[frozenset[str]]:
    """The unordered pairs a connectivity map joins (a pair listed one way only counts)."""
    return {frozenset((a, b)) for a, bs in links.items() for b in bs if a != b}


def groups(names: Sequence[str], links: Mapping[str, set[str]]) -> list[list[str]]:
    """The locations split into groups joined by `links`, largest first (names in their given order)."""
    neighbours: dict[str, set[str]] = {n: set() for n in names}
    for pair in pairs(links):
        a, b = tuple(pair)
        if a in neighbours and b in neighbours:
            neighbours[a].add(b)
            neighbours[b].add(a)
    seen: set[str] = set()
    out = []
    for name in names:
        if name in seen:
            continue
        group, todo = {name}, [name]
        while todo:
            for other in neighbours[todo.pop()] - group:
                group.add(other)
                todo.append(other)
        seen |= group
        out.append([n for n in names if n in group])
    return sorted(out, key=len, reverse=True)
