"""Where a mission's robots and people start: the `robots:` entries (a name and a start pose each), their
starts checked against the building (a known floor, free space; the charger when none is given), and the
command line's `--start LOCATION` and `--person NAME@LOCATION`."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from hal.interfaces import Pose2D
from world.building import Building, Person
from world.diagnostics import Diagnostics, choices, nearest
from world.yaml_source import YList, YMap

COMMAND_LINE = "<command line>"


@dataclass(frozen=True)
class RobotSpec:
    name: str
    start: Pose2D | None = None  # None: at the building's charger
    placed: str = ""  # why it starts where it does, when nobody said (no charger)



def start_pose(building: Building) -> Pose2D:
    """Where a robot starts when the mission does not say: at the charger (else in a corridor of the
    building's largest group of joined locations)."""
    if building.charger is not None:
        p = building.charger.pose
        return Pose2D(p.x, p.y, p.theta, building.charger.floor)
    first = building.locations[building.main_location()]
    return Pose2D(*first.centre, 0.0, first.floor)



def read_pose(value: Any, where: tuple[int, int], file: str, d: Diagnostics) -> Pose2D | None:
    if value is None:
        return None
    if not isinstance(value, YMap):
        d.add(file, *where, "start must be {x, y, theta, floor}")
        return Pose2D()
    numbers = {}
    for key in value:
        if key not in ("x", "y", "theta", "floor"):
            d.add(file, *value.key_pos[key], f"start has no '{key}'{nearest(str(key), ('x', 'y', 'theta', 'floor'))}")
    for key in ("x", "y", "theta"):
        v = value.get(key, 0.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            d.add(file, *value.where(key), f"start.{key} must be a number")
            v = 0.0
        numbers[key] = float(v)
    return Pose2D(numbers["x"], numbers["y"], numbers["theta"], str(value.get("floor", "")))



def place_robots(robots: list[RobotSpec], building: Building, data: YMap, file: str,
                  d: Diagnostics) -> list[RobotSpec]:
    """Check each start pose against the building: a known floor (default: the first), a free cell."""
    placed = []
    for i, robot in enumerate(robots):
        where = data["robots"].where(i) if isinstance(data.get("robots"), YList) else data.pos
        if robot.start is None:
            main = building.main_location()
            kind = "corridor" if building.locations[main].kind == "corridor" else "location"
            why = "" if building.charger is not None else (
                f"{building.name} has no charger: starting in {main}, its best-connected {kind}")
            placed.append(RobotSpec(robot.name, start_pose(building), why))
            continue
        floor = robot.start.floor or next(iter(building.floors))
        if floor not in building.floors:
            d.add(file, *where, f"robot '{robot.name}': unknown floor '{floor}'{nearest(floor, building.floors)}")
            continue
        grid = building.floors[floor].grid
        if not grid.is_free(robot.start.x, robot.start.y):
            d.add(file, *where, f"robot '{robot.name}': start ({robot.start.x}, {robot.start.y}) is not free space "
                  f"on floor {floor} of {building.name}")
        placed.append(RobotSpec(robot.name, Pose2D(robot.start.x, robot.start.y, robot.start.theta, floor)))
    return placed



def read_robots(data: YMap, file: str, d: Diagnostics) -> list[RobotSpec]:
    if "robots" not in data:
        return [RobotSpec("bwibot")]
    raw = data["robots"]
    if not isinstance(raw, YList) or not raw:
        d.add(file, *data.where("robots"), "robots must be a list of {name, start}")
        return []
    robots: list[RobotSpec] = []
    for i, item in enumerate(raw):
        if not isinstance(item, YMap) or not isinstance(item.get("name"), str):
            d.add(file, *raw.where(i), "each robot needs a name: and optionally start: {x, y, theta, floor}")
            continue
        for key in item:
            if key not in ("name", "start"):
                d.add(file, *item.key_pos[key], f"robot has no '{key}'{nearest(str(key), ('name', 'start'))}")
        if any(r.name == item["name"] for r in robots):
            d.add(file, *item.where("name"), f"two robots are named '{item['name']}'")
        robots.append(RobotSpec(item["name"], read_pose(item.get("start"), item.where("start"), file, d)))
    return robots



def with_people(building: Building, people: dict[str, str]) -> Building:
    """A copy of `building` with these people in these locations (their offices, for the knowledge base)."""
    if not people:
        return building
    placed = dict(building.people)
    for name, location in people.items():
        placed[name] = Person(name, office=location)
    return replace(building, people=placed)



def people_at(pairs: list[str], building: Building, d: Diagnostics) -> dict[str, str]:
    out = {}
    for pair in pairs:
        name, sep, location = pair.partition("@")
        if not sep or not name or not location:
            d.add(COMMAND_LINE, 1, 1, f"--person expects NAME@LOCATION, got '{pair}'")
        elif location not in building.locations:
            d.add(COMMAND_LINE, 1, 1, f"--person {pair}: no location '{location}' in {building.name}"
                  f"{choices(location, building.locations, 'locations')}")
        else:
            out[name] = location
    return out



def start_in(location: str, robot: RobotSpec, building: Building, d: Diagnostics) -> RobotSpec:
    """The robot at a free spot of `location` (its centre), or at the charger."""
    if location == "charger" and building.charger is not None:
        return RobotSpec(robot.name, start_pose(building))
    if location not in building.locations:
        places = [*building.locations, *(["charger"] if building.charger is not None else [])]
        d.add(COMMAND_LINE, 1, 1, f"--start: no location '{location}' in {building.name}"
              f"{choices(location, places, 'places to start')}")
        return robot
    loc = building.locations[location]
    return RobotSpec(robot.name, Pose2D(loc.centre[0], loc.centre[1], 0.0, loc.floor))
