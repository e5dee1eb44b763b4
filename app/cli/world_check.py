"""`bwi world check B [--json] [--people FILE]`: what a robot cannot do on this map and why, before any
mission runs. What the map alone says is world/map_check.py (its docstring says what is an error and what
a warning); what the robot's navigation cannot drive to, on hal's static costmap as a mission's robot
has it, is here. Exit 0 with warnings only, 2 on errors (a file the loader refuses is one)."""

from __future__ import annotations

import argparse
import json
import sys

from hal.nav.costmap import static_costs
from hal.nav.floor_maps import NavigationConfig
from hal.nav.reach import driveable_cells, why_not_driveable
from world.building import Building
from world.diagnostics import LoadError
from world.map_check import Problem, as_problem, map_problems
from world.map_sources import MapSources, sources_of

EXIT_OK, EXIT_INVALID = 0, 2


def reach_problems(building: Building, sources: MapSources, config: NavigationConfig) -> list[Problem]:
    """Door sides and locations the robot's navigation cannot drive to, with the cell where it fails."""
    out = []
    radius = config.costmap.robot_radius
    for door in building.doors.values():
        grid = building.floors[door.floor].grid
        costs = static_costs(grid, config.costmap)
        for side, at in door.approach.items():
            why = why_not_driveable(grid, costs, at.x, at.y, radius)
            if why:
                where = sources.approaches.get((door.name, side)) or sources.door(door.name, door.floor)
                out.append(Problem("door_side", "warning", where,
                                   f"{door.name}: the robot cannot drive to its side in {side}: at its approach point "
                                   f"({at.x:.2f}, {at.y:.2f}), {why}", (door.name, side)))
    for floor in building.floors.values():
        driveable = driveable_cells(floor.grid, static_costs(floor.grid, config.costmap))
        free = floor.grid.cells == 0
        for index, name in enumerate(floor.location_names):
            cells = floor.labels == index
            if name in building.locations and (cells & free).any() and not (cells & driveable).any():
                out.append(Problem("location_out_of_reach", "warning", sources.location(name, floor.name),
                                   f"{name}: none of its {int((cells & free).sum())} free cells is one the robot can "
                                   "drive to (every way in is too narrow for it, or there is none)", (name,)))
    return out


def problems_of(building: Building, people: str | None = None) -> list[Problem]:
    """Everything `bwi world check` finds on a loaded building (errors first, then in the order found)."""
    sources = sources_of(building, people)
    found = map_problems(building, sources) + reach_problems(building, sources, NavigationConfig())
    return sorted(found, key=lambda p: p.severity != "error")


def _load(args: argparse.Namespace) -> Building:
    from world.loader import load_building
    from world.people_file import with_people

    building = load_building(args.building)
    return with_people(building, args.people) if args.people else building


def check_command(args: argparse.Namespace) -> int:
    try:
        building = _load(args)
    except LoadError as exc:  # printed as every command prints it, and in the list too with --json
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        if args.json:
            print(json.dumps([as_problem(d).as_json() for d in exc.diagnostics], indent=2))
        return EXIT_INVALID
    found = problems_of(building, args.people)
    errors = sum(p.severity == "error" for p in found)
    if args.json:
        print(json.dumps([p.as_json() for p in found], indent=2))
    else:
        for problem in found:
            print(problem)
        warnings = len(found) - errors
        print(f"{building.name}: {errors} error(s), {warnings} warning(s)" if found else
              f"{building.name}: no problems found: every location is joined to the rest, every door open and "
              "every door side one the robot can drive to")
    return EXIT_INVALID if errors else EXIT_OK

