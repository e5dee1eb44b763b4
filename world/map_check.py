"""What a robot cannot do on a building's map, and why, found from the map alone (`bwi world check`; what
its navigation cannot drive to is checked on hal's costmap, in app/cli/world_check.py).

Each problem names the file it comes from, and the line where there is one. What is an error and what a
warning:

- **error**: the files contradict themselves, so something they name cannot be as they put it, and every
  mission that names it fails: a file the loader refuses (its diagnostics, exit 2 before any check; a
  person whose office is no location is one: the readers of compact buildings and people files refuse it
  with its line, so it is not checked again here), a location with no free cell (a place with no floor
  in it), a door with no wall near either corner (it stands in open space: its corners are not where
  the map has its doorway; the compact reader refuses a door off its rooms' shared wall for the same reason).
- **warning**: the map is usable and the robot works on the rest of it: a group of locations joined to
  the rest only through closed doors (someone must open one) or by nothing at all (an island: no door,
  corridor or elevator joins it), a door closed by default (drawn closed on a BWI map), a door side or a
  location the robot's navigation cannot drive to, an office in a corridor or an elevator cab, and what the
  readers found odd but usable (`Building.warnings`, such as a connectivity.yaml that disagrees with the
  polygons), as they are.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from shapely.geometry import Polygon

from world.building import Building
from world.connectivity import groups
from world.diagnostics import Diagnostic
from world.map_sources import MapSources, Where

WALL_NEAR = 1.0  # metres: a door with no wall this near either corner stands in open space
LISTED = 8  # names listed in a message before "... (N in all)"


@dataclass(frozen=True)
class Problem:
    """One thing the robot cannot do on this map, where it comes from, and the names involved."""

    kind: str  # closed_off, island, door_closed, door_off_wall, no_free_cell, office, file_warning, ...
    severity: str  # "error" or "warning"
    where: Where
    message: str
    names: tuple[str, ...] = ()

    def __str__(self) -> str:
        at = f"{self.where.file}:{self.where.line}:{self.where.col}" if self.where.line else self.where.file
        return f"{at}: {self.severity}: {self.message}"

    def as_json(self) -> dict:
        return {"kind": self.kind, "severity": self.severity, "file": self.where.file, "line": self.where.line,
                "col": self.where.col, "message": self.message, "names": list(self.names)}


@dataclass
class Group:
    """Locations joined without anyone opening a door, and the closed doors that lead out of them."""

    locations: list[str]
    through: list[str] = field(default_factory=list)  # closed doors to other groups


def listing(names: list[str]) -> str:
    shown = ", ".join(names[:LISTED])
    return shown + (f", ... ({len(names)} in all)" if len(names) > LISTED else "")


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def joined_groups(building: Building) -> list[Group]:
    """The building's groups (Building.joined_groups), each with the closed doors that join it to another."""
    out = [Group(g) for g in building.joined_groups()]
    group_of = {name: i for i, g in enumerate(out) for name in g.locations}
    for door in building.doors.values():
        sides = {group_of[s] for s in door.locations if s in group_of}
        if len(sides) > 1:
            for i in sorted(sides):
                out[i].through.append(door.name)
    return out


def closed_because(sources: MapSources) -> str:
    """Why a door is closed, as its file says it."""
    return "closed by default (open: false)" if sources.compact else "drawn closed on the map"


def group_problems(building: Building, sources: MapSources) -> list[Problem]:
    """The groups but the largest: joined to the rest only through closed doors, or by nothing (islands)."""
    found = joined_groups(building)
    if len(found) < 2:
        return []
    # What joins through any door at all: the groups one of them joins are one part of the building.
    parts = groups(list(building.locations), {a: set(bs) for a, bs in building.location_graph().items()})
    part_of = {name: i for i, p in enumerate(parts) for name in p}
    largest_in_part = {}
    for group in found:  # largest first
        largest_in_part.setdefault(part_of[group.locations[0]], group)
    out = []
    for part in parts[1:]:
        out.append(_island(building, sources, part))
    for group in found:
        if largest_in_part[part_of[group.locations[0]]] is group or not group.through:
            continue
        doors = [building.doors[d] for d in group.through]
        names = group.locations
        verb = "is" if len(names) == 1 else "are"
        out.append(Problem("closed_off", "warning", sources.door(doors[0].name, doors[0].floor),
                           f"{listing(_owned(building, names))} {verb} joined to the rest only through "
                           f"{_and(group.through)}, {closed_because(sources)}",
                           (*names, *group.through)))
    return out


def _owned(building: Building, names: list[str]) -> list[str]:
    """Location names, each with whose office it is."""
    offices: dict[str, list[str]] = {}
    for person in building.people.values():
        offices.setdefault(person.office, []).append(person.name)
    return [n + (f" ({_and(offices[n])}'s office)" if n in offices else "") for n in names]


def _island(building: Building, sources: MapSources, names: list[str]) -> Problem:
    first = building.locations[names[0]]
    whole_floors = sorted({building.locations[n].floor for n in names})
    it = "it" if len(names) == 1 else "them"
    message = f"{listing(_owned(building, names))}: no door, corridor or elevator joins {it} to the rest"
    on_floors = [f for f in whole_floors if all(loc.floor != f or loc.name in names
                                                 for loc in building.locations.values())]
    if len(building.floors) > 1 and on_floors:
        how = ("an elevator is listed under elevators: in the building file" if sources.compact else
               "an elevator is a cab l<F>_elev_<side> with its door d<F>_elev_<side> on each floor it serves")
        message += f"; no elevator stops on floor {_and(on_floors)} ({how})"
    else:
        message += _nearest(building, names)
    return Problem("island", "warning", sources.location(first.name, first.floor), message, tuple(names))


def _nearest(building: Building, names: list[str]) -> str:
    """How far the island's polygons are from the nearest other location's on its floor ('' without polygons)."""
    mine = [building.locations[n] for n in names if len(building.locations[n].polygon) >= 3]
    if not mine:
        return ""
    floor = mine[0].floor
    others = [loc for loc in building.locations.values()
              if loc.floor == floor and loc.name not in names and len(loc.polygon) >= 3]
    if not others:
        return ""
    shapes = {loc.name: Polygon(loc.polygon).buffer(0) for loc in mine + others}
    gap, a, b = min((shapes[m.name].distance(shapes[o.name]), m.name, o.name) for m in mine for o in others)
    return f"; the nearest other location, {b}, is {gap:.2f} m from {a}: their polygons do not touch"


def closed_doors(building: Building, sources: MapSources) -> list[Problem]:
    """Doors that start closed (an elevator's doors open when the cab comes: not listed)."""
    elevator_doors = building.elevator_doors()
    return [Problem("door_closed", "warning", sources.door(d.name, d.floor),
                    f"{d.name} (between {_and(list(d.locations))}) is {closed_because(sources)}: the robot "
                    "asks for it to be opened, or goes round", (d.name, *d.locations))
            for d in building.doors.values() if not d.open_by_default and d.name not in elevator_doors]


def doors_off_walls(building: Building, sources: MapSources) -> list[Problem]:
    """Doors with no wall within WALL_NEAR of either corner."""
    out = []
    for floor in building.floors.values():
        grid = floor.grid
        metres = cv2.distanceTransform((~grid.blocked).view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
        metres = metres * grid.resolution
        for door in (d for d in building.doors.values() if d.floor == floor.name):
            gaps = []
            for x, y in door.corners:
                row, col = grid.cell_of(x, y)
                gaps.append(float(metres[row, col]) if 0 <= row < grid.rows and 0 <= col < grid.cols else 0.0)
            if min(gaps) > WALL_NEAR:
                (x1, y1), (x2, y2) = door.corners
                out.append(Problem("door_off_wall", "error", sources.corners.get(door.name) or
                                   sources.door(door.name, door.floor),
                                   f"{door.name}: its corners ({x1:.2f}, {y1:.2f}) and ({x2:.2f}, {y2:.2f}) lie in "
                                   f"open space, {gaps[0]:.1f} m and {gaps[1]:.1f} m from the nearest wall (a door "
                                   "belongs in a doorway of the map's walls)", (door.name,)))
    return out


def locations_without_floor(building: Building, sources: MapSources) -> list[Problem]:
    """Locations none of whose cells is free on the map."""
    out = []
    for name, loc in building.locations.items():
        floor = building.floors[loc.floor]
        if name not in floor.location_names:
            continue
        cells = floor.labels == floor.location_names.index(name)
        if not (cells & (floor.grid.cells == 0)).any():
            out.append(Problem("no_free_cell", "error", sources.location(name, loc.floor),
                               f"{_owned(building, [name])[0]} has no free cell on the map of floor {loc.floor} "
                               f"({int(cells.sum())} cells, all wall or unknown): the robot can never be in it",
                               (name,)))
    return out


def offices(building: Building, sources: MapSources) -> list[Problem]:
    """People whose office is a corridor or an elevator cab (a location, so the readers take it)."""
    out = []
    for person in building.people.values():
        kind = building.locations[person.office].kind
        if kind in ("corridor", "elevator"):
            what = "a corridor" if kind == "corridor" else "an elevator cab"
            out.append(Problem("office", "warning", sources.people.get(person.name, Where(sources.building_file)),
                               f"{person.name}'s office {person.office} is {what}, not a room",
                               (person.name, person.office)))
    return out


def file_warnings(building: Building) -> list[Problem]:
    """The readers' warnings (Building.warnings), as they are."""
    out = []
    for d in building.warnings:
        message = d.message.removeprefix("warning: ")
        out.append(Problem("file_warning", "warning", Where(d.path, d.line, d.col), message,
                           tuple(w for w in _words(message) if w in building.locations)))
    return out


def _words(message: str) -> list[str]:
    return [w.strip(".,:;()'") for w in message.split()]


def as_problem(diagnostic: Diagnostic) -> Problem:
    """A loader's diagnostic (the file cannot be used) as an error."""
    if diagnostic.path.startswith("<"):  # not a file: the command line, say
        return Problem("file", "error", Where(diagnostic.path.strip("<>")), diagnostic.message)
    return Problem("file", "error", Where(diagnostic.path, diagnostic.line, diagnostic.col), diagnostic.message)


def map_problems(building: Building, sources: MapSources) -> list[Problem]:
    """Everything this module finds, in the order `bwi world check` prints it."""
    return [*group_problems(building, sources), *closed_doors(building, sources),
            *doors_off_walls(building, sources), *locations_without_floor(building, sources),
            *offices(building, sources), *file_warnings(building)]
