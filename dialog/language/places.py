"""Where things are, as ASP facts the grounding queries: kinds, owners, floors, positions in the
building's own frame (its north), and the relations people describe places by, measured on the
building's geometry (dialog.language.layout) and completed by the rules of dialog.language.relations.
Coordinates are decimetres (clingo's numbers are integers).
"""

from __future__ import annotations

import math

from dialog.language import layout
from dialog.language.layout import Box, Corridor, Frame
from dialog.language.names import titles_of
from dialog.language.relations import RULES
from dialog.language.words import Symbols, building_words, phrase, thing_kind
from world.building import ROOM_KINDS, Building
from world.facts import floor_order
from world.geometry import polygon_area

NEAR = 6.0  # metres between centres of places called near each other
BESIDE = 2.0  # metres from a room's outline to a thing beside it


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
    frame = Frame(building.north)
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
        facts += _position(k, *location.centre, frame)
        if len(location.polygon) >= 3:
            facts.append(f"area({k},{round(polygon_area(location.polygon) * 100)}).")
        boxes[name] = Box.of(location.polygon, location.centre)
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
        facts += [f"thing({t}).", f"is_thing({t},{thing_kind(thing.name)}).", f"on({t},{c[thing.floor]})."]
        facts += _position(t, thing.pose.x, thing.pose.y, frame)
        room = building.location_at(thing.pose.x, thing.pose.y, thing.floor)
        if room is not None:
            facts.append(f"in({t},{c[room]}).")
        for name, location in building.locations.items():  # a printer in the corridor is beside the rooms by it
            if location.floor == thing.floor and location.kind in ROOM_KINDS and \
                    boxes[name].distance(thing.pose.x, thing.pose.y) <= BESIDE:
                facts.append(f"beside({c[name]},{t}).")
    facts += _pairs(building, boxes, c)
    facts += _corridor_ends(building, boxes, c)
    facts += _corners(building, c)
    facts.append(RULES)
    return "\n".join(facts), symbols


def _position(constant: str, x: float, y: float, frame: Frame) -> list[str]:
    east, north = frame.east_north(x, y)
    return [f"east({constant},{round(east * 10)}).", f"north({constant},{round(north * 10)})."]


def _pairs(building: Building, boxes: dict[str, Box], c: dict[str, str]) -> list[str]:
    """wall, joined, across_from, across_near and near, both ways, for each two rooms of a floor."""
    facts: list[str] = []
    names = [n for n, loc in building.locations.items() if loc.is_room]
    corridor_doors = {n: {(side, d.name) for d in building.doors_of(n) for side in d.locations
                          if side != n and building.locations[side].kind == "corridor"} for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            la, lb = building.locations[a], building.locations[b]
            if la.floor != lb.floor:
                continue
            found = []
            if boxes[a].gap(boxes[b]) <= layout.WALL and \
                    layout.shared_wall(la.polygon, lb.polygon) >= layout.OVERLAP:
                found.append("wall")
            if building.door_between(a, b) is not None or b in building.open_neighbours(a):
                found.append("joined")
            if _across(building, a, b, boxes, corridor_doors):
                found.append("across_from")
            elif layout.across(building, boxes[a], boxes[b], la.floor, -layout.ASKEW):
                found.append("across_near")
            if math.dist(la.centre, lb.centre) <= NEAR:
                found.append("near")
            facts += [f"{r}({c[x]},{c[y]})." for r in found for x, y in ((a, b), (b, a))]
    return facts


def _across(building: Building, a: str, b: str, boxes: dict[str, Box],
            corridor_doors: dict[str, set[tuple[str, str]]]) -> bool:
    """Facing doors on a corridor both open onto; without such doors, outlines across a corridor."""
    common = {s for s, _ in corridor_doors[a]} & {s for s, _ in corridor_doors[b]}
    if common:
        return any(layout.facing(building.doors[da], building.doors[db])
                   for sa, da in corridor_doors[a] for sb, db in corridor_doors[b] if sa == sb and sa in common)
    return layout.across(building, boxes[a], boxes[b], building.locations[a].floor)


def _corridor_ends(building: Building, boxes: dict[str, Box], c: dict[str, str]) -> list[str]:
    """end_of(room, corridor): the rooms opening onto a corridor (a door, an open connection or a
    shared edge) at either end of its long axis."""
    facts = []
    for name, corridor in building.locations.items():
        if corridor.kind != "corridor" or len(corridor.polygon) < 3:
            continue
        axis = Corridor.of(corridor.polygon)
        for room, location in building.locations.items():
            if not location.is_room or location.floor != corridor.floor:
                continue
            door = building.door_between(room, name)
            if door is not None:
                at = door.centre
            elif room in building.open_neighbours(name) or boxes[room].gap(boxes[name]) <= layout.WALL:
                at = location.centre
            else:
                continue
            if axis.at_end(*at):
                facts.append(f"end_of({c[room]},{c[name]}).")
    return facts


def _corners(building: Building, c: dict[str, str]) -> list[str]:
    """corner(room): the rooms in a corner of their floor's outline."""
    facts = []
    for floor in building.floors:
        on_floor = [loc for loc in building.locations.values() if loc.floor == floor]
        points = layout.corners([loc.polygon for loc in on_floor if loc.polygon])
        facts += [f"corner({c[loc.name]})." for loc in on_floor
                  if loc.is_room and layout.near_corner(loc.polygon, loc.centre, points)]
    return facts
