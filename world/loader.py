"""Load a building from whatever a user points at: a building bwibots ships, by name (`default`,
and each file of world/buildings/ by its stem), a BWI multimap, one floor's map YAML (with its
semantic files beside it), or a compact-format building file.
"""

from __future__ import annotations

import functools
from pathlib import Path

from world.building import Building
from world.bwi_format import read_multimap, read_single_floor
from world.compact import read_compact
from world.datasets import DataSetError, data_path, is_data_path
from world.diagnostics import Diagnostic, LoadError, MissingDataError, nearest
from world.yaml_source import YMap, load_yaml

DEFAULT = "default"
SHIPPED = Path(__file__).resolve().parent / "buildings"
DEFAULT_BUILDING = SHIPPED / "default.yaml"


def shipped_buildings() -> dict[str, Path]:
    """The buildings bwibots ships, by the name that loads each (default, figure5, ...)."""
    return {path.stem: path for path in sorted(SHIPPED.glob("*.yaml"))}


def not_found(given: str, path: Path | str) -> str:
    """Why no building is at `given` (looked for at `path`), with the nearest shipped names and what a
    building may be."""
    names = shipped_buildings()
    near = nearest(Path(given).stem, names)
    return (f"building not found: '{given}' is neither a shipped building{near} nor a file ({path}); a building "
            f"is one of {', '.join(names)}, or the path of a BWI multimap, a floor's map YAML or a compact building "
            "file")


def building_kind(path: Path) -> str:
    """'multimap', 'map' or 'compact', from the file's top-level keys."""
    data = load_yaml(path)
    if isinstance(data, YMap):
        if "maps" in data:
            return "multimap"
        if "image" in data:
            return "map"
        if "floors" in data:
            return "compact"
    raise LoadError([Diagnostic(str(path), 1, 1, "not a building: expected a multimap (maps:), a map YAML "
                                                 "(image:) or a compact building (floors:)")])


def load_building(source: str | Path = DEFAULT) -> Building:
    """The building at `source` (a shipped building's name, such as 'default', `data://NAME/...` for one
    in a reference data set: world/datasets.py, or a path). Raises LoadError (MissingDataError: the data
    set is absent).

    Buildings are read once per file version and shared: treat them as read-only (what changes
    during a run, like doors opening, belongs to the simulation or the knowledge base).
    """
    if is_data_path(source):
        try:
            path = data_path(str(source))
        except DataSetError as error:
            problem = [Diagnostic(str(source), 1, 1, str(error))]
            raise (MissingDataError(problem) if error.absent else LoadError(problem)) from None
    else:
        path = shipped_buildings().get(str(source), Path(source))
    if not path.exists():
        raise LoadError([Diagnostic("<command line>", 1, 1, not_found(str(source), path.resolve()))])
    if path.is_dir():
        raise LoadError([Diagnostic(str(path), 1, 1, "expected a building file, found a folder")])
    return _load(path.resolve(), path.stat().st_mtime_ns, str(path))


@functools.lru_cache(maxsize=8)
def _load(path: Path, mtime_ns: int, shown: str) -> Building:
    kind = building_kind(path)
    if kind == "multimap":
        return read_multimap(path)
    if kind == "map":
        return read_single_floor(path)
    return read_compact(path)
