"""A people and items file, for a building that cannot say them itself (a BWI map folder): who
works where, their full names, nicknames and titles, and what the robot can bring, in the words
of the compact format (`world/compact.py`):

    people:
      peter: {office: l3_508, full_name: Peter Stone, title: the professor}
    items:
      coffee: {aliases: [java]}
    charger: {room: l3_414b, at: [-35.9, -8.0, 0.0]}   # where the robot docks, if the map has none

Its people and items are added to the building's (a name in both: the file's wins); a charger given
replaces the building's. Mistakes are located in the file, offices checked against the building's rooms.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from world.building import Building
from world.compact import CompactReader
from world.diagnostics import Diagnostic, LoadError
from world.yaml_source import YMap, load_yaml


def with_people(building: Building, path: str | Path) -> Building:
    """`building` with the people and items of the file at `path` (a new Building: loaded ones are shared)."""
    path = Path(path)
    data = load_yaml(path)
    if not isinstance(data, YMap):
        raise LoadError([Diagnostic(str(path), 1, 1, "a people file is a mapping with people: and items:")])
    reader = CompactReader(path)
    reader.check_keys(data, ("people", "items", "charger"), "people file")
    people, items, charger = reader.people(data, building), reader.items(data), reader.charger(data, building)
    reader.d.raise_if_any()
    return replace(building, people={**building.people, **people}, items={**building.items, **items},
                   charger=charger or building.charger)
