"""The reference data sets (the BWI building maps, the I Spy data): where each comes from, and where
it is found on this machine.

They are too big to ship and not ours to change, so the package ships only what identifies them: the
public repository, commit and licence of each, and a manifest of its files (path, size, sha256 in
`datasets.json`, made by `scripts/data_manifest.py`). A data set NAME is found, in this order, in
`../shared/data/NAME` beside the project's checkout (where the developers and CI keep a copy), in
`$BWI_DATA/NAME`, and in the user's data folder (`world.storage.data_dir`), where `bwi data get`
puts it. Files name one portably as `data://NAME/path/inside` (a building, the I Spy folder).
"""

from __future__ import annotations

import functools
import json
import os
from dataclasses import dataclass
from pathlib import Path

from world.diagnostics import nearest
from world.storage import DATA_ENV, data_dir, user_data_folder

SCHEME = "data://"
PROJECT = Path(__file__).resolve().parents[1]  # the checkout (or site-packages, once installed)
SHARED = PROJECT.parent / "shared" / "data"
MANIFEST = Path(__file__).resolve().parent / "datasets.json"


@dataclass(frozen=True)
class DataSet:
    """A data set as its repository holds it: `sources` maps a path inside the data set's folder (a
    prefix; "" for all) to where it is in the repository, the longest prefix first."""

    name: str
    repository: str  # owner/name on GitHub
    commit: str
    licence: str
    what: str
    sources: tuple[tuple[str, str], ...]

    def source_of(self, path: str) -> str:
        """Where the data set's file `path` is in the repository."""
        for prefix, there in self.sources:
            if path == prefix or path.startswith(prefix) and (not prefix or prefix.endswith("/")):
                return there + path[len(prefix):]
        raise KeyError(f"{self.name}: no source in {self.repository} for {path}")

    @property
    def origin(self) -> str:
        return f"https://github.com/{self.repository}, commit {self.commit} ({self.licence} licence)"


DATASETS: dict[str, DataSet] = {d.name: d for d in (
    DataSet("utexas_gdc", "utexas-bwi/bwi_common", "8c69b1966b9dce939f3d768622515251416c8a72", "BSD",
            "the BWI maps of the Gates Dell Complex (floors 2 and 3, real and simulated)",
            (("LICENSE", "LICENSE"), ("", "utexas_gdc/"))),
    DataSet("ispy", "thomason-jesse/perception_classifiers", "15321f73b571daf5fb1d6091870116f04d3ccb08", "BSD",
            "the I Spy data set (Thomason et al., IJCAI 2016): 32 objects' features, 155 games",
            (("images/", "www/images/"), ("", ""))),
)}


class DataSetError(Exception):
    """A data set named that cannot be used here: `absent` (a known one not on this machine: the file
    naming it is right) or unknown (a mistake in the file)."""

    absent = False


class UnknownDataSet(DataSetError):
    def __init__(self, name: str):
        super().__init__(f"no data set '{name}'{nearest(name, DATASETS)} (data sets: {', '.join(DATASETS)})")


class DataSetMissing(DataSetError):
    """A data set that is on none of the places it is looked for; the message says how to get it."""

    absent = True

    def __init__(self, name: str, looked: list[Path]):
        self.name, self.looked = name, looked
        super().__init__(f"data set {name} not found (looked in {', '.join(map(str, looked))}): "
                         f"get it with `bwi data get {name}`, or put its folder in ../shared/data or ${DATA_ENV}")


def places(name: str, given: str | Path | None = None) -> list[Path]:
    """Where data set `name` is looked for, in order (`given`: a data folder instead of $BWI_DATA)."""
    found = [SHARED / name]
    if given or os.environ.get(DATA_ENV):
        found.append(data_dir(given) / name)
    found.append(user_data_folder() / name)
    return list(dict.fromkeys(found))


def find(name: str, given: str | Path | None = None) -> Path | None:
    """The folder of data set `name`, or None where it is on none of its places."""
    return next((p for p in places(name, given) if p.is_dir()), None) if name in DATASETS else None


def locate(name: str, given: str | Path | None = None) -> Path:
    """The folder of data set `name`; DataSetMissing says where it was looked for and how to get it."""
    if name not in DATASETS:
        raise UnknownDataSet(name)
    folder = find(name, given)
    if folder is None:
        raise DataSetMissing(name, places(name, given))
    return folder


def is_data_path(text: str | Path) -> bool:
    return str(text).startswith(SCHEME)


def data_path(text: str) -> Path:
    """`data://NAME/inside` as a path on this machine (DataSetError when NAME is absent or unknown)."""
    name, _, inside = text[len(SCHEME):].partition("/")
    folder = locate(name)
    return folder / inside if inside else folder


def resolve(text: str, base: Path) -> Path:
    """A path a file gives: `data://...` (see data_path), else relative to `base`."""
    return data_path(text) if is_data_path(text) else base / text


@functools.cache
def manifest() -> dict[str, dict[str, dict]]:
    """Every data set's files: {name: {path: {"size", "sha256", "source"}}}, as shipped."""
    return json.loads(MANIFEST.read_text(encoding="utf-8"))
