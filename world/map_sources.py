"""Where each door, location and person of a loaded building was written (file, line, column), so a
check of the map (world/map_check.py) can name the line a problem comes from.

A `Building` keeps what its files say, not where they said it; this reads the same files again with
their positions: a BWI floor's doors.yaml and locations.yaml (the floor's folder, from the multimap or
beside the map YAML), a compact building's file, and a people file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from world.building import Building
from world.bwi_format import resolve_package
from world.diagnostics import LoadError
from world.loader import building_kind
from world.yaml_source import YList, YMap, load_yaml


@dataclass(frozen=True)
class Where:
    """A place in a file (line and column 1-based; 0 when the file is named but no line in it)."""

    file: str
    line: int = 0
    col: int = 0


@dataclass
class MapSources:
    """Where the names of one building were written."""

    building_file: str
    compact: bool  # a compact building (doors closed by `open: false`), else BWI map folders
    doors: dict[str, Where] = field(default_factory=dict)  # a door's entry (its name)
    corners: dict[str, Where] = field(default_factory=dict)  # a door's first corner
    approaches: dict[tuple[str, str], Where] = field(default_factory=dict)  # (door, side) -> its point
    locations: dict[str, Where] = field(default_factory=dict)
    people: dict[str, Where] = field(default_factory=dict)  # a person's office
    doors_file: dict[str, str] = field(default_factory=dict)  # floor -> its doors' file
    locations_file: dict[str, str] = field(default_factory=dict)  # floor -> its locations' file

    def door(self, name: str, floor: str) -> Where:
        return self.doors.get(name) or Where(self.doors_file.get(floor, self.building_file))

    def location(self, name: str, floor: str) -> Where:
        return self.locations.get(name) or Where(self.locations_file.get(floor, self.building_file))


def _at(file: str, pos: tuple[int, int]) -> Where:
    return Where(file, pos[0], pos[1])


def _read(path: Path) -> object:
    try:
        return load_yaml(path)
    except LoadError:  # the loader read it a moment ago; a file changed since is only not located
        return None


def _bwi_floor(sources: MapSources, floor: str, folder: Path) -> None:
    doors, locations = folder / "doors.yaml", folder / "locations.yaml"
    sources.doors_file[floor], sources.locations_file[floor] = str(doors), str(locations)
    data = _read(doors) if doors.is_file() else None
    for i, entry in enumerate(data if isinstance(data, YList) else []):
        if not (isinstance(entry, YMap) and isinstance(entry.get("name"), str)):
            continue
        name, file = entry["name"], str(doors)
        sources.doors[name] = _at(file, entry.where("name"))
        sources.corners[name] = _at(file, entry.where("door_corner_pt_1"))
        raw = entry.get("approach")
        for j, side in enumerate(raw if isinstance(raw, YList) else []):
            if isinstance(side, YMap) and isinstance(side.get("from"), str):
                sources.approaches[(name, side["from"])] = _at(file, side.where("point"))
    data = _read(locations) if locations.is_file() else None
    names = data.get("locations") if isinstance(data, YMap) else None
    for i, name in enumerate(names if isinstance(names, YList) else []):
        if isinstance(name, str):
            sources.locations[name] = _at(str(locations), names.where(i))


def _floor_folders(path: Path, kind: str) -> dict[str, Path]:
    """floor name -> the folder of its semantic files, as the BWI readers find it."""
    if kind == "map":
        return {path.stem: path.parent}
    data = _read(path)
    maps = data.get("maps") if isinstance(data, YMap) else None
    folders = {}
    for floor, entry in (maps.items() if isinstance(maps, YMap) else []):
        if not isinstance(entry, YMap) or not isinstance(entry.get("yaml"), str):
            continue
        given = entry["data_directory"] if isinstance(entry.get("data_directory"), str) else None

        def where(value: str) -> Path:
            return resolve_package(value, path) if value.startswith("package://") else path.parent / value

        folders[str(floor)] = where(given) if given else where(entry["yaml"]).parent
    return folders


def _compact(sources: MapSources, path: Path) -> None:
    data, file = _read(path), str(path)
    floors = data.get("floors") if isinstance(data, YMap) else None
    for floor, entry in (floors.items() if isinstance(floors, YMap) else []):
        sources.doors_file[str(floor)] = sources.locations_file[str(floor)] = file
        if not isinstance(entry, YMap):
            continue
        for key, found in (("rooms", sources.locations), ("doors", sources.doors)):
            named = entry.get(key)
            for name in (named if isinstance(named, YMap) else []):
                found[str(name)] = _at(file, named.key_pos[name])
    if isinstance(data, YMap):
        _people(sources, data, file)


def _people(sources: MapSources, data: YMap, file: str) -> None:
    people = data.get("people")
    for name, entry in (people.items() if isinstance(people, YMap) else []):
        where = entry.where("office") if isinstance(entry, YMap) else people.where(name)
        sources.people[str(name)] = _at(file, where)


def sources_of(building: Building, people_file: str | Path | None = None) -> MapSources:
    """Where `building` (as loaded from its `source`) and the people file given with it were written."""
    path = Path(building.source)
    kind = building_kind(path)
    sources = MapSources(str(path), compact=kind == "compact")
    if sources.compact:
        _compact(sources, path)
    else:
        for floor, folder in _floor_folders(path, kind).items():
            _bwi_floor(sources, floor, folder)
    if people_file is not None:
        data = _read(Path(people_file))
        if isinstance(data, YMap):
            _people(sources, data, str(people_file))
    return sources
