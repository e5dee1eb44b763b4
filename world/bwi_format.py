"""Readers for the BWI map files as they are: a floor's map YAML with doors.yaml, locations.yaml
(+ label image), objects.yaml and connectivity.yaml beside it, and the multimap that lists floors.

Elevators are not in these files; BWI named them by convention: location `l<F>_elev_<side>` is
the cab at floor F, its door `d<F>_elev_<side>`, and the same side on different floors is one shaft.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any, NamedTuple

import cv2
import numpy as np

from world import connectivity as derive
from world.building import NO_LOCATION, Building, Door, Elevator, ElevatorStop, Floor, Location, Thing
from world.diagnostics import Diagnostic, Diagnostics, LoadError, nearest
from world.doorways import open_drawn_doors
from world.geometry import Pose
from world.occupancy import OccupancyGrid, read_image, read_map_yaml
from world.rooms import centre_of_mask, pixel_polygon_to_metres
from world.yaml_source import YList, YMap, load_yaml

ELEVATOR_CAB = re.compile(r"l(\d+)_elev_(\w+)$")


class FloorParts(NamedTuple):
    """One floor as its files give it, before the floors are put together into a building."""

    floor: Floor
    locations: list[Location]
    doors: list[Door]
    objects: list[Thing]
    connectivity: dict[str, set[str]]
    warnings: list[Diagnostic]


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _point(value: Any, n: int) -> bool:
    return isinstance(value, list) and len(value) == n and all(_number(v) for v in value)


class FloorReader:
    """Reads one floor's semantic files, collecting every problem before raising."""

    def __init__(self, name: str, grid: OccupancyGrid, folder: Path, d: Diagnostics):
        self.name, self.grid, self.folder, self.d = name, grid, folder, d
        self.polygons: dict[str, list[float]] = {}  # pixel polygons of the locations that have one
        self.warnings: list[Diagnostic] = []  # what is odd but usable (connectivity.yaml against the polygons)

    def _load(self, file: str) -> tuple[Any, str] | None:
        path = self.folder / file
        if not path.is_file():
            return None
        try:
            return load_yaml(path), str(path)
        except LoadError as exc:
            self.d.items.extend(exc.diagnostics)
            return None

    def locations(self) -> tuple[list[Location], np.ndarray, list[str]]:
        """The locations, the label grid, and the names in label-index order."""
        labels = np.full(self.grid.cells.shape, NO_LOCATION, dtype=np.int16)
        loaded = self._load("locations.yaml")
        if loaded is None:
            return [], labels, []
        data, file = loaded
        if not isinstance(data, YMap) or not isinstance(data.get("locations"), YList):
            self.d.add(file, *getattr(data, "pos", (1, 1)), "locations.yaml needs 'locations: [names]'")
            return [], labels, []
        names = list(data["locations"])
        for i, n in enumerate(names):
            if not isinstance(n, str):
                self.d.add(file, *data["locations"].where(i), f"location name must be text, got {n!r}")
        image_labels = None
        if "data" in data:
            if not isinstance(data["data"], str):
                self.d.add(file, *data.where("data"), "data must be the label image's file name")
            else:
                image = read_image(self.folder / data["data"], file, data.where("data"))
                if image.shape != self.grid.cells.shape:
                    self.d.add(file, *data.where("data"), f"label image is {image.shape[1]}x{image.shape[0]}, "
                               f"the map {self.grid.cols}x{self.grid.rows}")
                else:
                    image_labels = image
        polygons = data.get("polygons") or []
        if not isinstance(polygons, list) or (polygons and len(polygons) != len(names)):
            self.d.add(file, *data.where("polygons"), "polygons must list one polygon per location")
            polygons = []
        if image_labels is not None:
            order = label_order(image_labels, polygons) if polygons else list(range(len(names)))
            lookup = np.full(256, NO_LOCATION, dtype=np.int16)
            for index, value in enumerate(order):
                if value is not None and 0 <= value < 255:
                    lookup[value] = index
            labels = np.ascontiguousarray(np.flipud(lookup[image_labels]))
        out = []
        for i, name in enumerate(names):
            if not isinstance(name, str):
                continue
            poly: list = []
            if polygons:
                raw = polygons[i]
                if isinstance(raw, list) and len(raw) >= 6 and len(raw) % 2 == 0 and all(_number(v) for v in raw):
                    poly = pixel_polygon_to_metres(raw, self.grid)
                    self.polygons[name] = [float(v) for v in raw]
                else:
                    self.d.add(file, *polygons.where(i), f"location '{name}': polygon must be [x0, y0, x1, y1, ...]")
            mask = labels == i
            if not mask.any():
                self.d.add(file, *data["locations"].where(i), f"location '{name}' has no cells in the label image")
                continue
            kind = "elevator" if ELEVATOR_CAB.match(name) else "room"
            out.append(Location(name, self.name, kind, poly, centre_of_mask(mask, self.grid)))
        return out, labels, [n if isinstance(n, str) else "" for n in names]

    def _inside(self, point: list, file: str, pos: tuple[int, int], what: str) -> bool:
        if not self.grid.contains(point[0], point[1]):
            self.d.add(file, *pos, f"{what} ({point[0]:.2f}, {point[1]:.2f}) is outside the map")
            return False
        return True

    def doors(self, known: set[str]) -> list[Door]:
        loaded = self._load("doors.yaml")
        if loaded is None:
            return []
        data, file = loaded
        if not isinstance(data, YList):
            self.d.add(file, *getattr(data, "pos", (1, 1)), "doors.yaml is a list of doors")
            return []
        out = []
        for i, entry in enumerate(data):
            pos = data.where(i)
            if not isinstance(entry, YMap) or not isinstance(entry.get("name"), str):
                self.d.add(file, *pos, "each door needs a name, door_corner_pt_1/2 and approach")
                continue
            name = entry["name"]
            for key in entry:
                if key not in ("name", "door_corner_pt_1", "door_corner_pt_2", "approach"):
                    self.d.add(file, *entry.key_pos[key], f"door '{name}': unknown key '{key}'"
                               f"{nearest(str(key), ('door_corner_pt_1', 'door_corner_pt_2', 'approach'))}")
            corners = []
            for key in ("door_corner_pt_1", "door_corner_pt_2"):
                value = entry.get(key)
                if not _point(value, 2):
                    self.d.add(file, *entry.where(key), f"door '{name}': {key} must be [x, y]")
                elif self._inside(value, file, entry.where(key), f"door '{name}': {key}"):
                    corners.append((float(value[0]), float(value[1])))
            approach = {}
            raw = entry.get("approach")
            if not isinstance(raw, YList) or not raw:
                self.d.add(file, *entry.where("approach"), f"door '{name}': approach must list {{from, point}}")
                raw = YList()
            for j, side in enumerate(raw):
                where = raw.where(j)
                well_formed = isinstance(side, YMap) and isinstance(side.get("from"), str)
                if not well_formed or not _point(side.get("point"), 3):
                    self.d.add(file, *where, f"door '{name}': each approach is {{from: location, point: [x, y, yaw]}}")
                    continue
                if side["from"] not in known:
                    self.d.add(file, *side.where("from"),
                               f"door '{name}': unknown location '{side['from']}'{nearest(side['from'], known)}")
                    continue
                if self._inside(side["point"], file, side.where("point"), f"door '{name}': approach point"):
                    approach[side["from"]] = Pose(*map(float, side["point"]))
            if len(corners) == 2 and approach:
                out.append(Door(name, self.name, (corners[0], corners[1]), approach))
        return out

    def objects(self) -> list[Thing]:
        loaded = self._load("objects.yaml")
        if loaded is None:
            return []
        data, file = loaded
        if data is None:
            return []
        if not isinstance(data, YList):
            self.d.add(file, *getattr(data, "pos", (1, 1)), "objects.yaml is a list of {name, point}")
            return []
        out = []
        for i, entry in enumerate(data):
            named = isinstance(entry, YMap) and isinstance(entry.get("name"), str)
            if not named or not _point(entry.get("point"), 3):
                self.d.add(file, *data.where(i), "each object is {name, point: [x, y, yaw]}")
                continue
            if self._inside(entry["point"], file, entry.where("point"), f"object '{entry['name']}'"):
                out.append(Thing(entry["name"], self.name, Pose(*map(float, entry["point"]))))
        return out

    def connectivity(self, known: set[str], labels: np.ndarray, names: list[str]) -> dict[str, set[str]]:
        """connectivity.yaml where the floor has one (with a warning wherever it disagrees with the
        polygons), else derived as BWI derives it (world/connectivity.py)."""
        derived = self._derived(known, labels, names)
        loaded = self._load("connectivity.yaml")
        if loaded is None:
            return derived
        data, file = loaded
        if not isinstance(data, YMap):
            self.d.add(file, *getattr(data, "pos", (1, 1)), "connectivity.yaml maps a location to its neighbours")
            return {}
        out: dict[str, set[str]] = {}
        where: dict[frozenset[str], tuple[int, int]] = {}
        for loc, neighbours in data.items():
            if loc not in known:
                self.d.add(file, *data.key_pos[loc], f"unknown location '{loc}'{nearest(str(loc), known)}")
                continue
            if not isinstance(neighbours, YList):
                self.d.add(file, *data.where(loc), f"'{loc}': neighbours must be a list")
                continue
            for j, other in enumerate(neighbours):
                if other not in known:
                    self.d.add(file, *neighbours.where(j),
                               f"'{loc}': unknown location '{other}'{nearest(str(other), known)}")
                else:
                    out.setdefault(loc, set()).add(other)
                    where.setdefault(frozenset((loc, other)), neighbours.where(j))
        self._compare(file, data, out, derived, where)
        return out

    def _derived(self, known: set[str], labels: np.ndarray, names: list[str]) -> dict[str, set[str]]:
        with_polygon = {n: p for n, p in self.polygons.items() if n in known}
        links = derive.from_polygons(with_polygon)
        if len(with_polygon) < len(known):  # the label image stands in for the polygons a floor lacks
            for a, bs in derive.from_labels(labels, names, NO_LOCATION).items():
                if a in known and a not in with_polygon:
                    for b in bs & known:
                        links.setdefault(a, set()).add(b)
                        links.setdefault(b, set()).add(a)
        return links

    def _compare(self, file: str, data: YMap, listed: dict[str, set[str]], derived: dict[str, set[str]],
                 where: dict[frozenset[str], tuple[int, int]]) -> None:
        """A warning for each pair the file and the polygons disagree on (the file is what is used)."""
        have, touch = derive.pairs(listed), derive.pairs(derived)
        for pair in sorted(have - touch, key=sorted):
            a, b = sorted(pair)
            self.warnings.append(Diagnostic(file, *where[pair], f"warning: {a} and {b} are listed as joined, "
                                            "but their polygons in locations.yaml do not touch"))
        for pair in sorted(touch - have, key=sorted):
            a, b = sorted(pair)
            pos = data.key_pos.get(a) or data.key_pos.get(b) or (1, 1)
            self.warnings.append(Diagnostic(file, *pos, f"warning: {a} and {b} touch in locations.yaml, "
                                            "but are not listed as joined (they are taken as not joined)"))
        for a, bs in sorted(listed.items()):
            for b in sorted(bs):
                if a not in listed.get(b, set()) and b in data:
                    self.warnings.append(Diagnostic(file, *where[frozenset((a, b))],
                                                    f"warning: {a} lists {b}, but {b} does not list {a}"))


def label_order(image: np.ndarray, polygons: list) -> list[int | None]:
    """The label value used for each location, read off the image inside its polygon.

    The README of the BWI maps says the value is the location's index in the list, and for
    most floors it is; GDC 3 (maps/real/3) was re-sorted after its image was drawn, so the
    polygons decide which value is which location.
    """
    order: list[int | None] = []
    for raw in polygons:
        if not (isinstance(raw, list) and len(raw) >= 6 and all(_number(v) for v in raw)):
            order.append(None)
            continue
        mask = np.zeros(image.shape, np.uint8)
        cv2.fillPoly(mask, [np.array(raw, dtype=np.float64).reshape(-1, 2).round().astype(np.int32)], 1)
        values, counts = np.unique(image[mask == 1], return_counts=True)
        keep = values != 255
        order.append(int(values[keep][np.argmax(counts[keep])]) if keep.any() else None)
    return order


def read_floor(map_yaml: Path, name: str, d: Diagnostics, data_directory: Path | None = None,
               elevation: float = 0.0) -> FloorParts:
    grid, _ = read_map_yaml(map_yaml)
    reader = FloorReader(name, grid, data_directory or map_yaml.parent, d)
    locations, labels, names = reader.locations()
    known = {loc.name for loc in locations}
    doors = reader.doors(known)
    grid, doors = open_drawn_doors(grid, doors)  # doors mapped shut are doors, closed, not walls
    objects = reader.objects()
    connectivity = reader.connectivity(known, labels, names)
    return FloorParts(Floor(name, grid, labels, names, elevation), locations, doors, objects, connectivity,
                      reader.warnings)


def elevators_by_convention(locations: dict[str, Location], doors: dict[str, Door]) -> dict[str, Elevator]:
    shafts: dict[str, dict[str, ElevatorStop]] = {}
    for loc in locations.values():
        match = ELEVATOR_CAB.match(loc.name)
        if not match:
            continue
        number, side = match.groups()
        door = f"d{number}_elev_{side}"
        if door in doors:
            shafts.setdefault(f"elev_{side}", {})[loc.floor] = ElevatorStop(loc.name, door)
    return {name: Elevator(name, stops) for name, stops in sorted(shafts.items())}


def assemble(name: str, parts: list[FloorParts], source: str) -> Building:
    floors, locations, doors, objects, connectivity = {}, {}, {}, {}, {}
    warnings: list[Diagnostic] = []
    for floor, locs, floor_doors, things, links, odd in parts:
        warnings += odd
        floors[floor.name] = floor
        locations.update({loc.name: loc for loc in locs})
        doors.update({door.name: door for door in floor_doors})
        objects.update({t.name: t for t in things})
        for k, v in links.items():
            connectivity.setdefault(k, set()).update(v)
    return Building(name, floors, locations, doors, objects, elevators_by_convention(locations, doors),
                    connectivity=connectivity, source=source, warnings=warnings)


def resolve_package(url: str, near: Path) -> Path:
    """`package://pkg/rest` -> the folder above `near` that holds `rest` (preferring one named pkg)."""
    pkg, _, rest = url[len("package://"):].partition("/")
    candidates = [p for p in [near.parent, *near.parents] if (p / rest).exists()]
    for p in candidates:
        if p.name == pkg:
            return p / rest
    if candidates:
        return candidates[0] / rest
    return near.parent / rest


def read_multimap(path: Path) -> Building:
    data = load_yaml(path)
    file = str(path)
    if not isinstance(data, YMap) or not isinstance(data.get("maps"), YMap) or not data["maps"]:
        raise LoadError([Diagnostic(file, 1, 1,
                                    "a multimap is {maps: {floor_name: {yaml: ..., data_directory: ...}}}")])
    d = Diagnostics()
    parts = []
    for index, (floor_name, entry) in enumerate(data["maps"].items()):
        pos = data["maps"].where(floor_name)
        if not isinstance(entry, YMap) or not isinstance(entry.get("yaml"), str):
            d.add(file, *pos, f"floor '{floor_name}' needs yaml: (its map file)")
            continue

        def where(value: str) -> Path:
            return resolve_package(value, path) if value.startswith("package://") else path.parent / value

        map_yaml = where(entry["yaml"])
        if not map_yaml.is_file():
            d.add(file, *entry.where("yaml"), f"floor '{floor_name}': map file not found: {map_yaml}")
            continue
        data_dir = where(entry["data_directory"]) if isinstance(entry.get("data_directory"), str) else None
        try:
            parts.append(read_floor(map_yaml, str(floor_name), d, data_dir, elevation=5.0 * index))
        except LoadError as exc:
            d.items.extend(exc.diagnostics)
    d.raise_if_any()
    return assemble(path.stem, parts, file)


def read_single_floor(map_yaml: Path) -> Building:
    d = Diagnostics()
    part = read_floor(map_yaml, map_yaml.stem, d)
    d.raise_if_any()
    return assemble(map_yaml.stem, [part], str(map_yaml))
