"""The building as ASP facts for the planning domain (world/asp/domain.lp), and default action costs.

Nothing here is written by hand per building: rooms, doors, elevators, objects and people come
from the Building; what the robot believes right now comes from the knowledge base. Costs are
deciseconds. A move's default cost is the straight-line distance between where the robot stands
(a door's approach point on this side, an object, or the location's centre) and where it goes,
at a nominal speed, plus a fixed overhead for turning and settling. A location's centre, as a place
to stand and to go (`enter`), is where the robot arrives in it: `arrivals` (world/arrival.py) gives
it where the robot's navigation cannot reach the centre itself.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping

import clingo

from world.building import Building
from world.geometry import Point

Arrivals = Mapping[str, Point | None]  # location -> where the robot arrives in it, if not its centre

NOMINAL_SPEED = 0.6  # m/s, door to door on average (the BWIBots drove at up to 0.75 m/s)
MOVE_OVERHEAD = 2.0  # seconds per move: turning, accelerating, settling at the goal
FIXED_SECONDS = {  # actions whose duration does not depend on where the robot stands
    "gothrough": 4.0, "opendoor": 20.0, "callelevator": 30.0, "changefloor": 20.0, "askploc": 15.0,
    "searchroom": 60.0, "collectmail": 10.0, "pickup": 10.0, "deliver": 10.0, "putdown": 10.0, "recharge": 120.0,
    "noop": 0.0,
}
_CONSTANT = re.compile(r"^[a-z][A-Za-z0-9_]*$")


def term(name: str) -> str:
    """An ASP term for a building name: a constant where it can be, else a quoted string."""
    return name if _CONSTANT.match(name) else '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def name_of(symbol: clingo.Symbol) -> str:
    """The building name (or nested term, as text) an ASP symbol stands for."""
    if symbol.type == clingo.SymbolType.String:
        return symbol.string
    if symbol.type == clingo.SymbolType.Function and not symbol.arguments:
        return symbol.name
    return str(symbol)


def atom(predicate: str, *args: str) -> str:
    return f"{predicate}({','.join(args)})" if args else predicate


def deciseconds(seconds: float) -> int:
    return max(0, int(round(seconds * 10)))


def floor_order(building: Building) -> list[str]:
    """Floors bottom to top: by elevation, then by name."""
    return sorted(building.floors, key=lambda f: (building.floors[f].elevation, _natural(f)))


def _natural(name: str) -> tuple:
    return tuple(int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name))


def points_in(building: Building, location: str, arrivals: Arrivals | None = None) -> dict[str, Point]:
    """Where the robot can stand in a location, as cost points: door(D), obj(O) and centre(R) (where
    it arrives in the location)."""
    points = {atom("centre", term(location)): arrival_in(building, location, arrivals)}
    for door in building.doors_of(location):
        pose = door.approach[location]
        points[atom("door", term(door.name))] = (pose.x, pose.y)
    for thing in things(building):
        if building.location_at(thing.pose.x, thing.pose.y, thing.floor) == location:
            points[atom("obj", term(thing.name))] = (thing.pose.x, thing.pose.y)
    return points


def arrival_in(building: Building, location: str, arrivals: Arrivals | None) -> Point:
    """Where the robot stands after entering `location`: its arrival point, else its centre."""
    return (arrivals or {}).get(location) or building.locations[location].centre


def unreachable(location: str, arrivals: Arrivals) -> bool:
    """Whether the robot's navigation can reach no cell of `location` (it is not entered)."""
    return location in arrivals and arrivals[location] is None


def enter_targets(building: Building, location: str) -> list[str]:
    """The locations `enter` drives to from `location`: the others of its open group, not elevator cabs."""
    return sorted(other for other in building.open_group(location) - {location}
                  if building.locations[other].kind != "elevator")


def things(building: Building) -> list:
    return [*building.objects.values(), *([building.charger] if building.charger else [])]


def move_key(action: str, location: str, point: str) -> str:
    """How learned costs are filed: the move, the location it starts in and the point it starts from."""
    return f"{action}@{location}@{point}"


def building_facts(building: Building, learned: Mapping[str, float] | None = None,
                   arrivals: Arrivals | None = None) -> list[str]:
    """Static facts of `building`, with move costs (learned seconds override the defaults); `arrivals`:
    where the robot arrives in the locations whose centre its navigation cannot reach (None: nowhere)."""
    learned = learned or {}
    facts: list[str] = []
    for name, loc in building.locations.items():
        facts.append(atom("room", term(name)))
        if loc.kind != "elevator":
            facts.append(atom("person_place", term(name)))
    for door in building.doors.values():
        facts.append(atom("door", term(door.name)))
        facts.extend(atom("hasdoor", term(side), term(door.name)) for side in door.locations)
    for a, neighbours in building.connectivity.items():
        facts.extend(atom("connected", term(a), term(b)) for b in neighbours if a in building.locations
                     and b in building.locations and building.door_between(a, b) is None)
    for rank, floor in enumerate(floor_order(building)):
        facts.append(atom("floor_rank", term(floor), str(rank)))
    for elevator in building.elevators.values():
        for floor, stop in elevator.stops.items():
            facts.append(atom("elevator_stop", term(elevator.name), term(floor), term(stop.location),
                              term(stop.door)))
    for thing in things(building):
        room = building.location_at(thing.pose.x, thing.pose.y, thing.floor)
        if room is not None:
            facts.extend([atom("object", term(thing.name)), atom("object_in", term(thing.name), term(room))])
    facts.extend(atom("person", term(p)) for p in building.people)
    across = {location: _doors_across(building, location) for location in building.locations}
    for location, doors in across.items():
        for door, side in doors.items():
            facts.append(atom("approach_side", term(door), term(location), term(side)))
    facts.extend(_move_costs(building, learned, across, arrivals or {}))
    for kind, seconds in FIXED_SECONDS.items():
        facts.append(atom("fixed", kind, str(deciseconds(learned.get(kind, seconds)))))
    for key, seconds in learned.items():
        if "@" not in key and "(" in key:  # one action's own measured duration, e.g. opendoor(d1)
            facts.append(atom("learned_fixed", key, str(deciseconds(seconds))))
    return facts


def _doors_across(building: Building, location: str) -> dict[str, str]:
    """Doors of the locations joined to `location` without a door, and the side each is approached from."""
    group = building.open_group(location) - {location}
    if not group:
        return {}
    own = {d.name for d in building.doors_of(location)}
    doors = {d.name for other in group for d in building.doors_of(other)} - own
    return {d: side for d in sorted(doors) if (side := building.approach_side(d, location)) is not None}


def _move_costs(building: Building, learned: Mapping[str, float],
                across: Mapping[str, dict[str, str]], arrivals: Arrivals) -> Iterable[str]:
    for location in building.locations:
        points = points_in(building, location, arrivals)
        sides = {d.name: location for d in building.doors_of(location)} | across[location]
        targets: dict[str, Point] = {}
        for door, side in sides.items():
            pose = building.doors[door].approach[side]
            targets[atom("approach", term(door))] = (pose.x, pose.y)
        targets.update({atom("goto", p[4:-1]): at for p, at in points.items() if p.startswith("obj(")})
        targets.update({atom("enter", term(other)): arrival_in(building, other, arrivals)
                        for other in enter_targets(building, location) if not unreachable(other, arrivals)})
        for action, to in targets.items():
            for point, at in points.items():
                key = move_key(action, location, point)
                seconds = learned.get(key, math.dist(at, to) / NOMINAL_SPEED + MOVE_OVERHEAD)
                yield atom("move_cost", action, term(location), point, str(deciseconds(seconds)))
