"""The compact building format: rooms, doors, elevators, people, objects and a charger in YAML,
rasterised into the same `Building` model the BWI map readers produce.

    building: my_lab
    resolution: 0.05           # metres per cell (default 0.05)
    wall: 0.2                  # wall thickness, metres
    floors:
      "1":
        rooms:
          l1_cor: {rect: [0, 5, 32, 8], kind: corridor}   # x0, y0, x1, y1
          l1_101: {rect: [0, 8, 8, 14], kind: office, names: ["101"]}   # kind: one of building.KINDS
          l1_odd: {polygon: [[0, 0], [4, 0], [4, 3]]}
        doors:
          d1_101: {between: [l1_101, l1_cor], at: [4, 8], width: 0.9, open: true}
          d1_arch: {between: [l1_cor, l1_odd], at: [2, 5], leaf: false}   # a doorway, always open
        objects:
          o1_printer: {at: [10, 6.5, 0.0]}
    elevators:
      elev_east: {"1": {room: l1_elev_east, door: d1_elev_east}, "2": {room: l2_elev_east, door: d2_elev_east}}
    people:
      alice: {office: l1_101, full_name: Alice Adams, title: the secretary}
      dan: {office: l2_210, at: l2_cor, route: [l2_cor, l2_lab], nicknames: [Danny]}
    items:                     # what the robot can bring, and other words for it
      coffee: {aliases: [java]}
      tea:
    charger: {room: l1_lab, at: [30, 12, 0.0]}
    north: 90                  # the map heading people call north, degrees counterclockwise from +x (default 90: +y)

A door must sit on a wall that its two rooms share. Approach poses are put 0.7 m from the
door on each side, facing it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from world.building import (
    KINDS,
    NO_LOCATION,
    Building,
    Door,
    Elevator,
    ElevatorStop,
    Floor,
    Item,
    Location,
    Person,
    Thing,
)
from world.diagnostics import Diagnostic, Diagnostics, LoadError, nearest
from world.geometry import Point, Pose, polygon_area, segment_distance
from world.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from world.rooms import centre_of_mask, fill_polygon
from world.yaml_source import YMap, load_yaml

TOP_KEYS = ("building", "resolution", "wall", "floor_height", "north", "floors", "elevators", "people", "items",
            "charger")
ROOM_KEYS, DOOR_KEYS = ("rect", "polygon", "kind", "names"), ("between", "at", "width", "open", "leaf")
PERSON_KEYS = ("office", "at", "route", "full_name", "nicknames", "title")
APPROACH_DISTANCE = 0.7
MARGIN = 1.0


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _inside(point: Point, polygon: list[Point]) -> bool:
    contour = np.array(polygon, dtype=np.float32).reshape(-1, 1, 2)
    return cv2.pointPolygonTest(contour, (float(point[0]), float(point[1])), False) > 0


def _edges(polygon: list[Point]) -> list[tuple[Point, Point]]:
    return [(polygon[i], polygon[(i + 1) % len(polygon)]) for i in range(len(polygon))]


class CompactReader:
    def __init__(self, path: Path):
        self.path, self.file = path, str(path)
        self.d = Diagnostics()

    def problem(self, where: tuple[int, int], message: str) -> None:
        self.d.add(self.file, where[0], where[1], message)

    def mapping(self, parent: YMap, key: str, required: bool = False) -> YMap:
        value = parent.get(key)
        if value is None:
            if required:
                self.problem(parent.pos, f"needs '{key}:'")
            return YMap()
        if not isinstance(value, YMap):
            self.problem(parent.where(key), f"'{key}' must be a mapping of name: entry")
            return YMap()
        return value

    def check_keys(self, entry: YMap, allowed: tuple[str, ...], what: str) -> None:
        for key in entry:
            if key not in allowed:
                self.problem(entry.key_pos[key], f"{what}: unknown key '{key}'{nearest(str(key), allowed)}")

    # -- rooms -------------------------------------------------------------------------

    def room_polygon(self, name: str, entry: Any, where: tuple[int, int]) -> list[Point] | None:
        if not isinstance(entry, YMap):
            self.problem(where, f"room '{name}' must be {{rect: [x0, y0, x1, y1]}} or {{polygon: [[x, y], ...]}}")
            return None
        self.check_keys(entry, ROOM_KEYS, f"room '{name}'")
        if "rect" in entry:
            r = entry["rect"]
            if not (isinstance(r, list) and len(r) == 4 and all(_num(v) for v in r)) or r[2] <= r[0] or r[3] <= r[1]:
                self.problem(entry.where("rect"), f"room '{name}': rect must be [x0, y0, x1, y1] with x1 > x0, y1 > y0")
                return None
            x0, y0, x1, y1 = map(float, r)
            return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        poly = entry.get("polygon")
        if not (isinstance(poly, list) and len(poly) >= 3 and all(
                isinstance(p, list) and len(p) == 2 and all(_num(v) for v in p) for p in poly)):
            self.problem(entry.where("polygon") if "polygon" in entry else where,
                         f"room '{name}' needs rect: [x0, y0, x1, y1] or polygon: [[x, y], ...] (3 points or more)")
            return None
        points = [(float(p[0]), float(p[1])) for p in poly]
        if polygon_area(points) < 0.25:
            self.problem(entry.where("polygon"), f"room '{name}': polygon is too small (under 0.25 m²)")
            return None
        return points

    # -- doors -------------------------------------------------------------------------

    def door(self, name: str, entry: Any, where: tuple[int, int], floor: str,
             rooms: dict[str, list[Point]]) -> tuple[Door, Point, float] | None:
        if not isinstance(entry, YMap):
            self.problem(where, f"door '{name}' must be {{between: [room, room], at: [x, y]}}")
            return None
        self.check_keys(entry, DOOR_KEYS, f"door '{name}'")
        between, at = entry.get("between"), entry.get("at")
        ok = True
        if not (isinstance(between, list) and len(between) == 2 and all(isinstance(b, str) for b in between)
                and between[0] != between[1]):
            self.problem(entry.where("between"), f"door '{name}': between must name two rooms")
            ok = False
        else:
            for b in between:
                if b not in rooms:
                    self.problem(entry.where("between"),
                                 f"door '{name}': unknown room '{b}' on floor {floor}{nearest(b, rooms)}")
                    ok = False
        if not (isinstance(at, list) and len(at) == 2 and all(_num(v) for v in at)):
            self.problem(entry.where("at") if "at" in entry else where, f"door '{name}': at must be [x, y]")
            ok = False
        width = entry.get("width", 0.9)
        if not _num(width) or not 0.5 <= width <= 4.0:
            self.problem(entry.where("width"), f"door '{name}': width must be between 0.5 and 4 metres")
            ok = False
        if not ok:
            return None
        point = (float(at[0]), float(at[1]))
        best = []
        for room in between:
            dist, edge = min((segment_distance(point, a, b)[0], (a, b)) for a, b in _edges(rooms[room]))
            best.append((dist, edge))
        if max(b[0] for b in best) > self.wall:
            self.problem(entry.where("at"), f"door '{name}': ({point[0]}, {point[1]}) is not on a wall shared by "
                         f"{between[0]} and {between[1]}")
            return None
        (ax, ay), (bx, by) = best[0][1]
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        half = float(width) / 2
        corners = ((point[0] - ux * half, point[1] - uy * half), (point[0] + ux * half, point[1] + uy * half))
        approach = {}
        for room in between:
            for sign in (1, -1):
                nx, ny = -uy * sign, ux * sign
                p = (point[0] + nx * APPROACH_DISTANCE, point[1] + ny * APPROACH_DISTANCE)
                if _inside(p, rooms[room]):
                    approach[room] = Pose(p[0], p[1], math.atan2(-ny, -nx))
                    break
            else:
                self.problem(entry.where("at"), f"door '{name}': no room for an approach pose in {room}")
                return None
        is_open = entry.get("open", True)
        leaf = entry.get("leaf", True)
        if not isinstance(is_open, bool) or not isinstance(leaf, bool):
            self.problem(where, f"door '{name}': open and leaf are true or false")
        return Door(name, floor, corners, approach, open_by_default=bool(is_open) or not leaf), point, half

    # -- whole file ----------------------------------------------------------------------

    def read(self) -> Building:
        data = load_yaml(self.path)
        if not isinstance(data, YMap):
            raise LoadError([Diagnostic(self.file, 1, 1, "a compact building is a mapping with building: and floors:")])
        self.check_keys(data, TOP_KEYS, "building")
        self.resolution = data.get("resolution", 0.05)
        self.wall = data.get("wall", 0.2)
        floor_height = data.get("floor_height", 5.0)
        north = data.get("north", 90.0)
        for key, value, lo, hi in (("resolution", self.resolution, 0.01, 0.5), ("wall", self.wall, 0.05, 1.0),
                                   ("floor_height", floor_height, 2.0, 20.0), ("north", north, -360.0, 360.0)):
            if not _num(value) or not lo <= value <= hi:
                self.problem(data.where(key), f"{key} must be a number from {lo} to {hi}")
        self.d.raise_if_any()
        floors_raw = self.mapping(data, "floors", required=True)
        rooms: dict[str, dict[str, list[Point]]] = {}
        kinds: dict[str, str] = {}
        names: dict[str, list[str]] = {}
        for floor, entry in floors_raw.items():
            floor = str(floor)
            if not isinstance(entry, YMap):
                self.problem(floors_raw.where(floor), f"floor {floor} must be {{rooms: ..., doors: ...}}")
                continue
            self.check_keys(entry, ("rooms", "doors", "objects"), f"floor {floor}")
            rooms[floor] = {}
            for name, room in self.mapping(entry, "rooms", required=True).items():
                if any(name in r for r in rooms.values()):
                    self.problem(entry["rooms"].key_pos[name], f"room '{name}' is defined twice")
                    continue
                poly = self.room_polygon(str(name), room, entry["rooms"].where(name))
                if poly is not None:
                    rooms[floor][str(name)] = poly
                    kind = room.get("kind", "room")
                    if kind not in KINDS:
                        self.problem(room.where("kind"), f"room '{name}': kind is one of {', '.join(KINDS)}"
                                     f"{nearest(str(kind), KINDS)}")
                    kinds[str(name)] = str(kind)
                    names[str(name)] = self.words(room, "names", f"room '{name}'")
        all_points = [p for fr in rooms.values() for poly in fr.values() for p in poly]
        if not all_points:
            self.problem(data.pos, "the building has no rooms")
            self.d.raise_if_any()
        res = float(self.resolution)
        x0 = min(p[0] for p in all_points) - MARGIN
        y0 = min(p[1] for p in all_points) - MARGIN
        cols = int(math.ceil((max(p[0] for p in all_points) + MARGIN - x0) / res))
        rows = int(math.ceil((max(p[1] for p in all_points) + MARGIN - y0) / res))
        floors, locations, doors, objects = {}, {}, {}, {}
        for index, (floor, entry) in enumerate(floors_raw.items()):
            floor = str(floor)
            grid = OccupancyGrid(np.full((rows, cols), UNKNOWN, dtype=np.int8), res, (x0, y0, 0.0))
            floor_doors = self.floor_doors(entry, floor, rooms[floor])
            floors[floor] = self.rasterise(floor, grid, rooms[floor], floor_doors, float(floor_height) * index)
            for i, (name, poly) in enumerate(rooms[floor].items()):
                mask = floors[floor].labels == i
                centre = centre_of_mask(mask, grid) if mask.any() else poly[0]
                locations[name] = Location(name, floor, kinds[name], poly, centre, names[name])
            doors.update({door.name: door for door, _, _ in floor_doors})
            for name, obj in self.mapping(entry, "objects").items():
                at = obj.get("at") if isinstance(obj, YMap) else None
                if not (isinstance(at, list) and len(at) == 3 and all(_num(v) for v in at)):
                    self.problem(entry["objects"].where(name), f"object '{name}': at must be [x, y, theta]")
                elif not grid.is_free(at[0], at[1]):
                    self.problem(obj.where("at"), f"object '{name}' is not inside a room of floor {floor}")
                else:
                    objects[str(name)] = Thing(str(name), floor, Pose(*map(float, at)))
        building = Building(str(data.get("building", self.path.stem)), floors, locations, doors, objects,
                            source=self.file)
        building.elevators = self.elevators(data, building)
        building.people = self.people(data, building)
        building.items = self.items(data)
        building.charger = self.charger(data, building)
        building.north = float(north)
        self.d.raise_if_any()
        return building

    def floor_doors(self, entry: YMap, floor: str, rooms: dict[str, list[Point]]) -> list[tuple[Door, Point, float]]:
        out = []
        raw = self.mapping(entry, "doors")
        for name, door in raw.items():
            made = self.door(str(name), door, raw.where(name), floor, rooms)
            if made is not None:
                out.append(made)
        return out

    def rasterise(self, floor: str, grid: OccupancyGrid, rooms: dict[str, list[Point]],
                  doors: list[tuple[Door, Point, float]], elevation: float) -> Floor:
        labels = np.full(grid.cells.shape, NO_LOCATION, dtype=np.int16)
        for i, poly in enumerate(rooms.values()):
            fill_polygon(grid.cells, poly, grid, FREE)
            fill_polygon(labels, poly, grid, i)
        walls = np.zeros(grid.cells.shape, np.uint8)
        thickness = max(1, int(round(self.wall / grid.resolution)))
        res, (ox, oy, _) = grid.resolution, grid.origin
        for poly in rooms.values():
            pts = np.array([[(x - ox) / res - 0.5, (y - oy) / res - 0.5] for x, y in poly])
            cv2.polylines(walls, [np.round(pts * 16).astype(np.int32)], True, 1, thickness, cv2.LINE_8, shift=4)
        before = labels.copy()
        grid.cells[walls == 1] = OCCUPIED
        labels[walls == 1] = NO_LOCATION
        for door, centre, half in doors:
            (x1, y1), (x2, y2) = door.corners
            ux, uy = (x2 - x1) / (2 * half), (y2 - y1) / (2 * half)
            depth = self.wall
            quad = [(x1 - uy * depth, y1 + ux * depth), (x2 - uy * depth, y2 + ux * depth),
                    (x2 + uy * depth, y2 - ux * depth), (x1 + uy * depth, y1 - ux * depth)]
            opening = np.zeros(grid.cells.shape, np.uint8)
            fill_polygon(opening, quad, grid, 1)
            carve = (opening == 1) & (walls == 1)
            grid.cells[carve] = FREE
            labels[carve] = before[carve]
        return Floor(floor, grid, labels, list(rooms), elevation)

    def elevators(self, data: YMap, b: Building) -> dict[str, Elevator]:
        out = {}
        raw = self.mapping(data, "elevators")
        for name, stops in raw.items():
            if not isinstance(stops, YMap) or len(stops) < 2:
                self.problem(raw.where(name), f"elevator '{name}' needs a stop on two floors or more")
                continue
            made = {}
            for floor, stop in stops.items():
                floor = str(floor)
                where = stops.where(floor)
                if floor not in b.floors:
                    self.problem(where, f"elevator '{name}': unknown floor {floor}{nearest(floor, b.floors)}")
                elif not isinstance(stop, YMap) or stop.get("room") not in b.locations or \
                        stop.get("door") not in b.doors:
                    self.problem(where, f"elevator '{name}': each stop is {{room: cab, door: its door}} of that floor")
                elif b.locations[stop["room"]].floor != floor or stop["room"] not in b.doors[stop["door"]].approach:
                    self.problem(where, f"elevator '{name}': {stop['room']} and {stop['door']} must be on floor "
                                 f"{floor} and the door must open into the cab")
                else:
                    b.locations[stop["room"]].kind = "elevator"
                    made[floor] = ElevatorStop(stop["room"], stop["door"])
            out[str(name)] = Elevator(str(name), made)
        return out

    def people(self, data: YMap, b: Building) -> dict[str, Person]:
        out = {}
        raw = self.mapping(data, "people")
        for name, entry in raw.items():
            if not isinstance(entry, YMap) or entry.get("office") not in b.locations:
                office = entry.get("office") if isinstance(entry, YMap) else None
                self.problem(raw.where(name), f"person '{name}': office must be a room"
                             f"{nearest(str(office), b.locations) if office else ''}")
                continue
            self.check_keys(entry, PERSON_KEYS, f"person '{name}'")
            at = entry.get("at", entry["office"])
            route = entry.get("route", [])
            bad = [r for r in [at, *(route if isinstance(route, list) else [None])] if r not in b.locations]
            if bad:
                self.problem(raw.where(name), f"person '{name}': unknown location {bad[0]!r}"
                             f"{nearest(str(bad[0]), b.locations)}")
                continue
            full_name, title = (self.word(entry, key, f"person '{name}'") for key in ("full_name", "title"))
            out[str(name)] = Person(str(name), entry["office"], at, list(route), full_name,
                                    self.words(entry, "nicknames", f"person '{name}'"), title)
        return out

    def items(self, data: YMap) -> dict[str, Item]:
        """`items: {coffee: {aliases: [java]}, tea: }`: what the robot can bring, and its other words."""
        out = {}
        raw = self.mapping(data, "items")
        for name, entry in raw.items():
            if entry is None:
                out[str(name)] = Item(str(name))
                continue
            if not isinstance(entry, YMap):
                self.problem(raw.where(name), f"item '{name}' must be {{aliases: [WORD, ...]}} or nothing")
                continue
            self.check_keys(entry, ("aliases",), f"item '{name}'")
            out[str(name)] = Item(str(name), self.words(entry, "aliases", f"item '{name}'"))
        return out

    # -- words -------------------------------------------------------------------------

    def word(self, entry: YMap, key: str, what: str) -> str:
        """A non-empty text under `key` ("" when there is none)."""
        value = entry.get(key)
        if value is None:
            return ""
        if not isinstance(value, str) or not value.strip():
            self.problem(entry.where(key), f"{what}: {key} must be a non-empty text")
            return ""
        return value.strip()

    def words(self, entry: YMap, key: str, what: str) -> list[str]:
        """A list of non-empty texts under `key` (empty when there is none)."""
        value = entry.get(key)
        if value is None:
            return []
        if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
            self.problem(entry.where(key), f"{what}: {key} must be a list of non-empty texts, as [\"one\", \"two\"]")
            return []
        return [v.strip() for v in value]

    def charger(self, data: YMap, b: Building) -> Thing | None:
        entry = data.get("charger")
        if entry is None:
            return None
        at = entry.get("at") if isinstance(entry, YMap) else None
        room = entry.get("room") if isinstance(entry, YMap) else None
        if room not in b.locations or not (isinstance(at, list) and len(at) == 3 and all(_num(v) for v in at)):
            self.problem(data.where("charger"), "charger must be {room: a room, at: [x, y, theta]}")
            return None
        floor = b.locations[room].floor
        if b.location_at(at[0], at[1], floor) != room:
            self.problem(entry.where("at"), f"charger: ({at[0]}, {at[1]}) is not inside {room}")
            return None
        return Thing("charger", floor, Pose(*map(float, at)))


def read_compact(path: Path) -> Building:
    return CompactReader(path).read()
