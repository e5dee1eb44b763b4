"""What in a building several robots must take turns at: its shared resources.

- every elevator (one car: robots ride it in turn);
- every elevator's landing on each floor, named after the car's door there: the spot in front of the
  door a robot calls the car from and waits on (one robot at a time; the robot on it gives it up as
  it goes into the cab, so the next can come up and call while the car is carrying the one before);
- every door a robot must ask someone to open (closed by default, not an elevator's);
- every doorway and every corridor too narrow for two robots to pass.

Nothing in the building's files says a corridor is one robot wide, so it is measured on the
occupancy grid: the corridor's free cells' clearance (distance to the nearest wall), in sections
across its long side; its width is twice the clearance at its narrow sections (the 10th percentile
of the sections', so that a doorway's jamb or a junction at one end does not count). A doorway's
width is its door's. Two robots pass where the width is at least two robot widths and a margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from world.building import Building

ROBOT_WIDTH = 0.6  # metres: a BWIBot's footprint (hal.nav's robot_radius 0.3, twice)
MARGIN = 0.3  # metres between two robots passing, and to the walls
NARROW_SECTIONS = 10  # percentile of a corridor's sections that makes its width (its narrow part)
KINDS = ("elevator", "landing", "door", "doorway", "corridor")


@dataclass(frozen=True)
class Resource:
    """One thing robots take turns at: its name (the elevator's, door's or corridor's own; a landing's is
    the car's door there), its kind (one of KINDS), its floor (None for an elevator) and, for doorways
    and corridors, its width."""

    name: str
    kind: str
    floor: str | None = None
    width: float | None = None


def passing_width(robot_width: float = ROBOT_WIDTH) -> float:
    """Metres two robots need to pass each other."""
    return 2 * robot_width + MARGIN


def corridor_width(building: Building, location: str) -> float:
    """Metres across `location` at its narrow part, measured on its floor's occupancy grid (see above)."""
    place = building.locations[location]
    floor = building.floors[place.floor]
    index = floor.location_names.index(location) if location in floor.location_names else -1
    cells = floor.labels == index
    if index < 0 or not cells.any():
        raise ValueError(f"{location} has no cells on floor {place.floor}'s map")
    free = (~floor.grid.blocked).astype(np.uint8)
    clearance = cv2.distanceTransform(free, cv2.DIST_L2, 5) * floor.grid.resolution
    rows, cols = np.nonzero(cells)
    along_cols = np.ptp(cols) >= np.ptp(rows)  # sections across the long side
    keys, values = (cols, rows) if along_cols else (rows, cols)
    halves = []
    for key in np.unique(keys):
        section = keys == key
        halves.append(float(clearance[rows[section], cols[section]].max()))
    return 2 * float(np.percentile(halves, NARROW_SECTIONS))


def shared_resources(building: Building, robot_width: float = ROBOT_WIDTH) -> dict[str, Resource]:
    """Every resource of `building`, by name."""
    found: dict[str, Resource] = {name: Resource(name, "elevator") for name in building.elevators}
    for elevator in building.elevators.values():
        for floor, stop in elevator.stops.items():
            found[stop.door] = Resource(stop.door, "landing", floor)
    elevator_doors = building.elevator_doors()
    wide = passing_width(robot_width)
    for door in building.doors.values():
        if door.name in elevator_doors:
            continue  # the elevator's: its landing (above), and whoever rides holds the car
        if not door.open_by_default:
            found[door.name] = Resource(door.name, "door", door.floor, round(door.width, 2))
        elif door.width < wide:
            found[door.name] = Resource(door.name, "doorway", door.floor, round(door.width, 2))
    for name, place in building.locations.items():
        if place.kind == "corridor":
            width = corridor_width(building, name)
            if width < wide:
                found[name] = Resource(name, "corridor", place.floor, round(width, 2))
    return found


def resource_of_elevator_door(building: Building, door: str) -> str | None:
    """The elevator whose door `door` is (None if it is no elevator's)."""
    for elevator in building.elevators.values():
        if any(stop.door == door for stop in elevator.stops.values()):
            return elevator.name
    return None


def _argument(state: frozenset[str], name: str) -> str | None:
    """The argument of `state`'s fluent `name(X)` (loc, facing), if it holds one."""
    for fluent in state:
        if fluent.startswith(name + "("):
            return fluent[len(name) + 1:-1].strip('"')
    return None


def _loc(state: frozenset[str]) -> str | None:
    return _argument(state, "loc")


def used_by(building: Building, action: str, resources: dict[str, Resource],
            state: frozenset[str] = frozenset()) -> list[str]:
    """The resources an ASP action itself uses, from `state` (before it): the door it approaches, goes
    through or has opened; for an elevator's door, its landing (coming up to it, and going into the cab
    from it) and the car (going through it either way); the landing a call is made from; the elevator
    it rides. A call is not a use of the car: the next robot calls while the car carries the one before
    (the car comes for it once that one is out), and waits for its turn at the car on the landing."""
    name, _, rest = action.partition("(")
    args = [a.strip().strip('"') for a in rest.rstrip(")").split(",")] if rest else []
    found: list[str] = []
    if name in ("gothrough", "opendoor", "approach") and args:
        # Approaching a door is queueing at it: a robot that waits for its turn waits before it comes
        # up to the door, never on the spot where the robot inside comes out.
        lift = resource_of_elevator_door(building, args[0])
        if lift is None:
            found.append(args[0])
        else:
            if _cab_of(building, _loc(state)) != lift:  # from the landing, not out of the cab
                found.append(args[0])
            if name == "gothrough":
                found.append(lift)
    elif name == "callelevator" and args:
        found.append(_argument(state, "facing") or _landing(building, args[0], _loc(state)) or "")
    elif name == "changefloor" and args:
        found += [lift for lift in (_cab_of(building, args[0]),) if lift]
    return [r for r in found if r in resources]


def _landing(building: Building, elevator: str, location: str | None) -> str | None:
    """The landing (door) of `elevator` on the floor of `location` (None if it has none there)."""
    place = building.locations.get(location or "")
    lift = building.elevators.get(elevator)
    stop = lift.stops.get(place.floor) if place is not None and lift is not None else None
    return stop.door if stop is not None else None


def _cab_of(building: Building, location: str | None) -> str | None:
    """The elevator whose cab `location` is (None if it is none's)."""
    for elevator in building.elevators.values():
        if any(stop.location == location for stop in elevator.stops.values()):
            return elevator.name
    return None


def plan_uses(building: Building, actions: list[str], states: list[frozenset[str]],
              resources: dict[str, Resource]) -> list[tuple[str, int, int]]:
    """(resource, first step, last step) of each resource a plan uses: a door, landing or elevator for
    its actions (used_by) and an elevator while the robot is in its cab, a narrow corridor from the action
    that brings the robot in to the one that takes it out. Uses of one resource one after another are one."""
    uses: list[list] = []
    for i, action in enumerate(actions):
        here = used_by(building, action, resources, states[i] if i < len(states) else frozenset())
        before = _loc(states[i]) if i < len(states) else None
        after = _loc(states[i + 1]) if i + 1 < len(states) else None
        here += [r for r in (before, after) if r in resources and resources[r].kind == "corridor"]
        here += [lift for lift in map(lambda place: _cab_of(building, place), (before, after)) if lift in resources]
        for resource in dict.fromkeys(here):
            ongoing = [u for u in uses if u[0] == resource and u[2] >= i - 1]
            if ongoing:
                ongoing[-1][2] = i
            else:
                uses.append([resource, i, i])
    return [(r, first, last) for r, first, last in uses]


def step_starts(step_costs: list[float], steps: int) -> list[float]:
    """Seconds from a plan's start to the start of each of its `steps` steps and to its end, by the
    steps' estimated costs (a step without one takes none)."""
    starts = [0.0]
    for cost in step_costs:
        starts.append(starts[-1] + cost)
    return starts + [starts[-1]] * (steps + 1 - len(starts))


def plan_windows(building: Building, actions: list[str], step_costs: list[float], states: list[frozenset[str]],
                 resources: dict[str, Resource], lead: float | None = None) -> list[tuple[str, float, float]]:
    """The windows (resource, start, end: seconds from the plan's start) a plan holds each resource it
    uses for (plan_uses), by its actions' estimated costs (learned durations first). With `lead`, a use
    that begins with an approach drive longer than `lead` seconds holds the resource from `lead` seconds
    before the drive ends: the robot drives up to the door or lobby while another is still in it, and
    arrives as its turn begins (held from the drive's start, a door was another's for the whole of a
    long drive across a floor)."""
    starts = step_starts(step_costs, len(actions))
    windows = []
    for r, first, last in plan_uses(building, actions, states, resources):
        start = starts[first]
        if lead is not None and actions[first].startswith("approach(") and starts[first + 1] - start > lead:
            start = starts[first + 1] - lead
        windows.append((r, round(start, 2), round(starts[last + 1], 2)))
    return windows
