"""What a fleet's page shows of the coordinator's retained messages (the contract's `fleet/reservations`
and `fleet/guidance`): the reservation table and the visitors being guided, each placed on the map.

The coordinator's messages name places (a resource, a location); the page draws points, so each
name is turned into where it is on which floor, from the building:

- a reservation's resource: an elevator is drawn at its cab on every floor it stops at, a door at
  its middle, a narrow corridor at its centre; its window is also given in seconds from the
  table's time (`starts_in`, `ends_in`: negative once begun), as the coordinator's clock is not the
  page's;
- a visitor: where they are and their goal (locations' centres), their way (the centres in order),
  and the robots standing for them, each with the point it stands at and the way it shows.

A name the building does not have is kept and listed, without a place on the map: the page shows
what the coordinator said, and draws what it can.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from world.building import Building

KINDS = ("reservations", "guidance")


def _spot(floor: str, at: tuple[float, float]) -> dict[str, Any]:
    return {"floor": floor, "at": [round(at[0], 2), round(at[1], 2)]}


def resource_places(building: Building, resource: str) -> tuple[str, list[dict[str, Any]]]:
    """(kind, places) of a shared resource: elevator, door or corridor, and where it is drawn."""
    if resource in building.elevators:
        stops = building.elevators[resource].stops
        return "elevator", [_spot(floor, building.locations[stop.location].centre)
                            for floor, stop in sorted(stops.items()) if stop.location in building.locations]
    if resource in building.doors:
        door = building.doors[resource]
        return "door", [_spot(door.floor, door.centre)]
    if resource in building.locations:
        place = building.locations[resource]
        return place.kind, [_spot(place.floor, place.centre)]
    return "unknown", []


def location_place(building: Building, name: str | None) -> dict[str, Any] | None:
    if name is None or name not in building.locations:
        return None
    place = building.locations[name]
    return _spot(place.floor, place.centre)


def reservations_shown(building: Building, body: dict[str, Any]) -> list[dict[str, Any]]:
    """The table's reservations, by start, each with its resource's kind and places (see above)."""
    now = float(body["time"])
    shown = []
    for held in sorted(body["reservations"], key=lambda r: (r["start"], r["resource"], r["robot"])):
        kind, places = resource_places(building, held["resource"])
        shown.append({"resource": held["resource"], "kind": kind, "robot": held["robot"],
                      "start": held["start"], "end": held["end"],
                      "starts_in": round(held["start"] - now, 1), "ends_in": round(held["end"] - now, 1),
                      "inside": bool(held.get("inside", False)), "task": held.get("task"), "places": places})
    return shown


def visitors_shown(building: Building, body: dict[str, Any]) -> list[dict[str, Any]]:
    """The visitors of the guidance message, each placed: where they are, their goal, their way, and
    the robots standing for them (and the escort)."""
    shown = []
    for visit in body["visitors"]:
        way = [p for p in (location_place(building, name) for name in visit["way"]) if p is not None]
        stands = [{"robot": s["robot"], "at": s["at"], "toward": s["toward"], "task": s["task"],
                   "place": location_place(building, s["at"]), "toward_place": location_place(building, s["toward"])}
                  for s in visit["stands"]]
        shown.append({"visitor": visit["visitor"], "task": visit["task"], "status": visit["status"],
                      "at": visit["at"], "goal": visit["goal"], "place": location_place(building, visit["at"]),
                      "goal_place": location_place(building, visit["goal"]), "way": visit["way"], "way_places": way,
                      "stands": stands, "escort": visit.get("escort"), "hold": visit.get("hold", 0)})
    return shown


@dataclass
class FleetLayer:
    """The latest of each retained message, as the page gets it (`message`); `version` counts changes."""

    building: Building
    bodies: dict[str, dict[str, Any]] = field(default_factory=dict)
    version: int = 0

    def heard(self, kind: str, body: dict[str, Any]) -> None:
        if kind not in KINDS:
            raise ValueError(f"a fleet page shows {' and '.join(KINDS)}, not {kind}")
        self.bodies[kind] = body
        self.version += 1

    def message(self) -> dict[str, Any]:
        table, guidance = self.bodies.get("reservations"), self.bodies.get("guidance")
        return {"type": "fleet",
                "reservations": reservations_shown(self.building, table) if table else [],
                "reservations_time": table["time"] if table else None,
                "visitors": visitors_shown(self.building, guidance) if guidance else [],
                "guidance_time": guidance["time"] if guidance else None}
