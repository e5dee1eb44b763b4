"""Load a building from whatever a user points at: the default building, a BWI multimap, one
floor's map YAML (with its semantic files beside it), or a compact-format building file.
"""

from __future__ import annotations

import functools
from pathlib import Path

from world.building import Building
from world.bwi_format import read_multimap, read_single_floor
from world.compact import read_compact
from world.datasets import DataSetError, data_path, is_data_path
from world.diagnostics import Diagnostic, LoadError, MissingDataError
from world.yaml_source import YMap, load_yaml

DEFAULT = "default"
DEFAULT_BUILDING = Path(__file__).resolve().parent / "buildings" / "default.yaml"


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
    """The building at `source` ('default' for the one bwibots ships, `data://NAME/...` for one in a
    reference data set: world/datasets.py). Raises LoadError (MissingDataError: the data set is absent).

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
        path = DEFAULT_BUILDING if str(source) == DEFAULT else Path(source)
    if not path.exists():
        raise LoadError([Diagnostic(str(path), 1, 1, "building file not found")])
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
