"""The building: floors with occupancy grids and semantic layers, and the questions asked of it.

Everything here is the building as designed and mapped (what a robot can be told). What is
true right now in a simulation (which doors are open, where people are) lives in the
simulation, and what the robot believes lives in the knowledge base.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np

from world.connectivity import groups
from world.diagnostics import Diagnostic
from world.geometry import Point, Pose
from world.occupancy import OccupancyGrid

NO_LOCATION = -1
# What a room is for, as a building says it (and people name rooms by): every kind but the last two is a room.
ROOM_KINDS = ("room", "office", "lab", "lounge", "conference room", "kitchen", "printer room", "pod")
KINDS = ROOM_KINDS + ("corridor", "elevator")


@dataclass
class Location:
    """A room, corridor or elevator cab on one floor."""

    name: str
    floor: str
    kind: str = "room"  # one of KINDS: a room's use (office, lab, ...), corridor or elevator
    polygon: list[Point] = field(default_factory=list)  # metres, may be empty for label-only maps
    centre: Point = (0.0, 0.0)  # a free point inside, for symbolic -> metric
    names: list[str] = field(default_factory=list)  # what people call it besides ("the robotics lab", "3414")

    @property
    def is_room(self) -> bool:
        """A room of any kind, not a corridor or an elevator cab."""
        return self.kind in ROOM_KINDS


@dataclass
class Door:
    """A door between two locations, with a pose from which to approach it from each side."""

    name: str
    floor: str
    corners: tuple[Point, Point]
    approach: dict[str, Pose]  # location name -> approach pose from that side
    open_by_default: bool = True

    @property
    def locations(self) -> tuple[str, ...]:
        return tuple(self.approach)

    @property
    def centre(self) -> Point:
        (x1, y1), (x2, y2) = self.corners
        return (x1 + x2) / 2, (y1 + y2) / 2

    @property
    def width(self) -> float:
        (x1, y1), (x2, y2) = self.corners
        return float(np.hypot(x2 - x1, y2 - y1))


@dataclass
class Thing:
    """A named object at a pose (a printer, a couch, a coffee machine)."""

    name: str
    floor: str
    pose: Pose


@dataclass
class ElevatorStop:
    location: str  # the cab's location on this floor
    door: str


@dataclass
class Elevator:
    """One shaft: the floors it serves, each with the cab location and its door there."""

    name: str
    stops: dict[str, ElevatorStop]  # floor name -> stop

    @property
    def floors(self) -> list[str]:
        return list(self.stops)


@dataclass
class Person:
    """Someone who works in the building: their office, and where they usually are."""

    name: str
    office: str
    location: str = ""  # where they are at the start (default: their office)
    route: list[str] = field(default_factory=list)  # locations they walk between, if any
    full_name: str = ""  # "Robert Brown"
    nicknames: list[str] = field(default_factory=list)  # ["Bob"]
    title: str = ""  # "the secretary"


@dataclass
class Item:
    """Something the robot can bring, and the other words people use for it."""

    name: str
    aliases: list[str] = field(default_factory=list)  # coffee: ["java"]


@dataclass
class Floor:
    name: str
    grid: OccupancyGrid
    labels: np.ndarray  # int16 per cell: index into `location_names`, NO_LOCATION elsewhere
    location_names: list[str]
    elevation: float = 0.0  # metres, for stacking floors in the simulation


@dataclass
class Building:
    name: str
    floors: dict[str, Floor]
    locations: dict[str, Location]
    doors: dict[str, Door]
    objects: dict[str, Thing] = field(default_factory=dict)
    elevators: dict[str, Elevator] = field(default_factory=dict)
    people: dict[str, Person] = field(default_factory=dict)
    items: dict[str, Item] = field(default_factory=dict)  # what the robot can bring (the building says)
    charger: Thing | None = None
    north: float = 90.0  # the map heading (degrees counterclockwise from +x) the building calls north
    connectivity: dict[str, set[str]] = field(default_factory=dict)  # adjacency without a door
    source: str = ""
    warnings: list[Diagnostic] = field(default_factory=list)  # odd but usable in its files, found while reading
    # What the planner's facts ask of the map again and again, worked out once: a building's rooms, doors and
    # connectivity do not change once it is loaded (doors open and jam in the world, not in the map).
    _groups: dict[str, frozenset[str]] = field(default_factory=dict, init=False, repr=False, compare=False)
    _between: dict[frozenset[str], Door] | None = field(default=None, init=False, repr=False, compare=False)
    _doors_of: dict[str, list[Door]] | None = field(default=None, init=False, repr=False, compare=False)

    def owners_of(self, room: str) -> list[str]:
        """The people whose office `room` is, in the building's order."""
        return [p.name for p in self.people.values() if p.office == room]

    # -- metric -> symbolic ------------------------------------------------------------

    def location_at(self, x: float, y: float, floor: str) -> str | None:
        f = self.floors[floor]
        row, col = f.grid.cell_of(x, y)
        if not (0 <= row < f.grid.rows and 0 <= col < f.grid.cols):
            return None
        index = int(f.labels[row, col])
        return f.location_names[index] if index != NO_LOCATION else None

    def nearest_location(self, pose: Pose) -> str:
        """The location a pose is in, else the one whose centre is nearest on its floor (a doorway, a wall's edge)."""
        here = self.location_at(pose.x, pose.y, pose.floor)
        if here is not None:
            return here
        on_floor = [loc for loc in self.locations.values() if loc.floor == pose.floor] or list(self.locations.values())
        return min(on_floor, key=lambda loc: math.hypot(loc.centre[0] - pose.x, loc.centre[1] - pose.y)).name

    # -- symbolic -> metric ------------------------------------------------------------

    def pose_of(self, name: str) -> tuple[str, Pose]:
        """(floor, pose) for a location (its centre), a door (its centre) or an object."""
        if name in self.locations:
            loc = self.locations[name]
            return loc.floor, Pose(*loc.centre)
        if name in self.doors:
            return self.doors[name].floor, Pose(*self.doors[name].centre)
        if name in self.objects:
            return self.objects[name].floor, self.objects[name].pose
        raise KeyError(f"'{name}' is not a location, door or object of {self.name}")

    def approach_pose(self, door: str, side: str) -> Pose:
        return self.doors[door].approach[side]

    # -- topology ----------------------------------------------------------------------

    def doors_of(self, location: str) -> list[Door]:
        if self._doors_of is None:
            self._doors_of = {}
            for d in self.doors.values():
                for side in d.approach:
                    self._doors_of.setdefault(side, []).append(d)
        return list(self._doors_of.get(location, ()))

    def door_between(self, a: str, b: str) -> Door | None:
        if self._between is None:
            self._between = {}
            for d in self.doors.values():
                for x in d.approach:
                    for y in d.approach:
                        if x != y:
                            self._between.setdefault(frozenset((x, y)), d)
        if a == b:
            return None
        return self._between.get(frozenset((a, b)))

    def location_graph(self) -> dict[str, dict[str, str]]:
        """location -> {neighbour: how} where how is a door name, 'open' (connectivity) or an elevator."""
        graph: dict[str, dict[str, str]] = defaultdict(dict)
        for name in self.locations:
            graph[name]
        for door in self.doors.values():
            sides = door.locations
            for a in sides:
                for b in sides:
                    if a != b:
                        graph[a][b] = door.name
        for a, neighbours in self.connectivity.items():
            for b in neighbours:
                graph[a].setdefault(b, "open")
                graph[b].setdefault(a, "open")
        for elevator in self.elevators.values():
            cabs = [s.location for s in elevator.stops.values()]
            for a in cabs:
                for b in cabs:
                    if a != b:
                        graph[a][b] = elevator.name
        return dict(graph)

    def open_neighbours(self, location: str) -> set[str]:
        """Locations joined to this one without a door (connectivity between rooms that share no door)."""
        around = set(self.connectivity.get(location, ())) | {a for a, bs in self.connectivity.items() if location in bs}
        return {b for b in around if b in self.locations and b != location and self.door_between(location, b) is None}

    def open_group(self, location: str) -> set[str]:
        """Every location the robot can drive to from `location` without going through a door."""
        if location not in self._groups:
            seen, todo = {location}, [location]
            while todo:
                for b in self.open_neighbours(todo.pop()):
                    if b not in seen:
                        seen.add(b)
                        todo.append(b)
            self._groups[location] = frozenset(seen)
        return set(self._groups[location])

    def approach_side(self, door: str, location: str) -> str | None:
        """The side of `door` a robot in `location` approaches it from: `location` itself, else the side
        it can drive to without a door (the nearer, if both); None when neither."""
        d = self.doors[door]
        if location in d.approach:
            return location
        group = self.open_group(location)
        sides = [s for s in d.approach if s in group]
        if not sides:
            return None
        cx, cy = self.locations[location].centre
        return min(sides, key=lambda s: (math.hypot(d.approach[s].x - cx, d.approach[s].y - cy), s))

    def elevator_doors(self) -> set[str]:
        """The doors of every elevator's stops."""
        return {s.door for e in self.elevators.values() for s in e.stops.values()}

    def elevator_cabs(self) -> set[str]:
        """The cab locations of every elevator's stops."""
        return {s.location for e in self.elevators.values() for s in e.stops.values()}

    def reachable_from(self, start: str) -> set[str]:
        """Locations joined to `start` by doors, open connections or elevators (some map labels have no door)."""
        graph, seen, todo = self.location_graph(), {start}, [start]
        while todo:
            for neighbour in graph.get(todo.pop(), {}):
                if neighbour not in seen:
                    seen.add(neighbour)
                    todo.append(neighbour)
        return seen

    def joining_links(self) -> dict[str, set[str]]:
        """location -> the locations a robot drives to from it without anyone opening a door: open
        connections, doors open by default, and elevators (their doors open when the cab comes)."""
        links: dict[str, set[str]] = {name: set() for name in self.locations}
        elevator_doors = self.elevator_doors()
        # A pair the connectivity joins that also has a door is joined through the door (open_neighbours).
        joined = [(a, b) for a, bs in self.connectivity.items() for b in bs if self.door_between(a, b) is None]
        for door in self.doors.values():
            if door.open_by_default or door.name in elevator_doors:
                joined += [(a, b) for a in door.locations for b in door.locations]
        for elevator in self.elevators.values():
            cabs = [s.location for s in elevator.stops.values()]
            joined += [(a, b) for a in cabs for b in cabs]
        for a, b in joined:
            if a != b and a in links and b in links:
                links[a].add(b)
                links[b].add(a)
        return links

    def joined_groups(self) -> list[list[str]]:
        """The locations split into groups that `joining_links` joins (a closed door splits them), largest
        first, each in the building's order."""
        return groups(list(self.locations), self.joining_links())

    def main_location(self) -> str:
        """Where to put a robot nobody placed: in the largest group of locations joined without closed
        doors, its best-connected corridor (most open connections and doors that join); the best-connected
        location that is not an elevator cab if the group has no corridor."""
        links = self.joining_links()
        largest = set(self.joined_groups()[0])
        ordered = [n for n in self.locations if n in largest]
        corridors = [n for n in ordered if self.locations[n].kind == "corridor"]
        candidates = corridors or [n for n in ordered if self.locations[n].kind != "elevator"] or ordered
        return max(candidates, key=lambda n: (len(links[n]), -ordered.index(n)))

    def rooms_on(self, floor: str) -> list[str]:
        """The rooms (not corridors, elevators) of one floor, in the building's order."""
        return [n for n, loc in self.locations.items() if loc.is_room and loc.floor == floor]

    def floor_of(self, location: str) -> str:
        return self.locations[location].floor

    def counts(self) -> dict[str, int]:
        return {"floors": len(self.floors), "locations": len(self.locations), "doors": len(self.doors),
                "objects": len(self.objects), "elevators": len(self.elevators), "people": len(self.people)}
