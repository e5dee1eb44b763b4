"""Where things are, as ASP facts the grounding queries: kinds, owners, floors, and the relations
people describe places by, derived from the building's geometry.

Map frame: +y is north, +x is east (a BWI map is drawn so; a building can be turned to fit). Two
rooms are `next_to` each other when their outlines share a wall: they face each other across at
most WALL metres and overlap along it by OVERLAP metres or more. They are `across_from` each other
when a corridor lies between them (gap of up to CORRIDOR metres, its middle in a corridor) and they
overlap along it. A thing is `beside` the rooms within BESIDE metres of it and those next to the room
it is in. Coordinates
are in decimetres (clingo's numbers are integers).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from dialog.language.names import titles_of
from dialog.language.words import Symbols, building_words, phrase, thing_kind
from world.building import ROOM_KINDS, Building
from world.facts import floor_order

WALL = 0.6  # metres between two outlines that share a wall
OVERLAP = 1.0  # metres two neighbours' outlines run side by side
CORRIDOR = 6.0  # metres, at most, across a corridor
NEAR = 6.0  # metres between centres of places called near each other
BESIDE = 2.0  # metres from a room's outline to a thing beside it


@dataclass(frozen=True)
class Box:
    x0: float
    y0: float
    x1: float
    y1: float


_made: dict[int, tuple[Building, tuple[str, Symbols]]] = {}


def place_facts(building: Building) -> tuple[str, Symbols]:
    """The building's facts as one ASP program (made once per building) and its constants."""
    if id(building) not in _made or _made[id(building)][0] is not building:
        if len(_made) > 8:
            _made.clear()
        _made[id(building)] = (building, _facts(building))
    return _made[id(building)][1]


def _facts(building: Building) -> tuple[str, Symbols]:
    _, symbols = building_words(building)
    c = symbols.to_constant
    facts: list[str] = []
    floors = floor_order(building)
    for rank, floor in enumerate(floors, start=1):
        facts += [f"floor({c[floor]}).", f"ordinal_{rank}({c[floor]})."]
    boxes: dict[str, Box] = {}
    for name, location in building.locations.items():
        k = c[name]
        facts += [f"place({k}).", f"{phrase(location.kind)}({k}).", f"on({k},{c[location.floor]})."]
        if location.kind in ROOM_KINDS:
            facts.append(f"room({k}).")
        if location.kind != "room":  # a plain room someone owns is their office (BWI maps say no kinds)
            facts.append(f"kind_given({k}).")
        x, y = location.centre
        facts += [f"east({k},{round(x * 10)}).", f"north({k},{round(y * 10)})."]
        boxes[name] = _box(location.polygon, location.centre)
    for person in building.people.values():
        p = c[person.name]
        facts.append(f"person({p}).")
        if person.office in c:
            facts.append(f"owns({p},{c[person.office]}).")
        if titles_of(person):  # "Walter Ward, Supervisor" has one, as "Dr. Smalt" has
            facts.append(f"titled({p},{p}).")
    for item in building.items.values():
        facts.append(f"item({c[item.name]}).")
    for thing in building.objects.values():
        t = c[thing.name]
        facts += [f"thing({t}).", f"is_thing({t},{thing_kind(thing.name)}).", f"on({t},{c[thing.floor]}).",
                  f"east({t},{round(thing.pose.x * 10)}).", f"north({t},{round(thing.pose.y * 10)})."]
        room = building.location_at(thing.pose.x, thing.pose.y, thing.floor)
        if room is not None:
            facts.append(f"in({t},{c[room]}).")
        for name, location in building.locations.items():  # a printer in the corridor is beside the rooms by it
            if location.floor == thing.floor and location.kind in ROOM_KINDS and \
                    _distance(boxes[name], thing.pose.x, thing.pose.y) <= BESIDE:
                facts.append(f"beside({c[name]},{t}).")
    names = [n for n, loc in building.locations.items() if loc.kind in ROOM_KINDS]
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            la, lb = building.locations[a], building.locations[b]
            if la.floor != lb.floor:
                continue
            relation = _relation(building, boxes[a], boxes[b], la.floor)
            if relation:
                facts += [f"{relation}({c[a]},{c[b]}).", f"{relation}({c[b]},{c[a]})."]
            if math.dist(la.centre, lb.centre) <= NEAR:
                facts += [f"near({c[a]},{c[b]}).", f"near({c[b]},{c[a]})."]
    facts.append(RULES)
    return "\n".join(facts), symbols


RULES = """
office(L) :- owns(P,L), person(P), room(L), not kind_given(L).
beside(R,T) :- in(T,S), next_to(R,S), thing(T).
beside(A,B) :- next_to(A,B).
of(X,F) :- on(X,F), floor(F).
on(P,F) :- owns(P,L), on(L,F), person(P).
between(X,A,B) :- next_to(X,A), next_to(X,B), A != B.
"""


def _box(polygon: list[tuple[float, float]], centre: tuple[float, float]) -> Box:
    if not polygon:
        x, y = centre
        return Box(x - 0.5, y - 0.5, x + 0.5, y + 0.5)
    xs, ys = [p[0] for p in polygon], [p[1] for p in polygon]
    return Box(min(xs), min(ys), max(xs), max(ys))


def _distance(box: Box, x: float, y: float) -> float:
    return math.hypot(max(box.x0 - x, 0.0, x - box.x1), max(box.y0 - y, 0.0, y - box.y1))


def _relation(building: Building, a: Box, b: Box, floor: str) -> str | None:
    """next_to, across_from or nothing, for two rooms' outlines on one floor."""
    along_x = min(a.x1, b.x1) - max(a.x0, b.x0)  # how far they run side by side east-west
    along_y = min(a.y1, b.y1) - max(a.y0, b.y0)
    gap_y = max(b.y0 - a.y1, a.y0 - b.y1)  # how far apart north-south
    gap_x = max(b.x0 - a.x1, a.x0 - b.x1)
    if along_y >= OVERLAP and -WALL <= gap_x <= WALL:
        return "next_to"
    if along_x >= OVERLAP and -WALL <= gap_y <= WALL:
        return "next_to"
    for along, gap, middle in ((along_x, gap_y, lambda: ((max(a.x0, b.x0) + min(a.x1, b.x1)) / 2,
                                                         (min(a.y1, b.y1) + max(a.y0, b.y0)) / 2)),
                               (along_y, gap_x, lambda: ((min(a.x1, b.x1) + max(a.x0, b.x0)) / 2,
                                                         (max(a.y0, b.y0) + min(a.y1, b.y1)) / 2))):
        if along >= OVERLAP and WALL < gap <= CORRIDOR:
            there = building.location_at(*middle(), floor)
            if there is not None and building.locations[there].kind == "corridor":
                return "across_from"
    return None
