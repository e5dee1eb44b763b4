"""Locations joined without a door, as BWI derives them from a floor's polygons (world/connectivity.py)."""

import shutil

import numpy as np
import pytest
import yaml

from tests.conftest import data_set
from world import connectivity
from world.loader import load_building

MAPS = data_set("utexas_gdc") / "maps"
needs_data = pytest.mark.data("utexas_gdc")


def _floor_without_connectivity(tmp_path, folder: str):
    copy = tmp_path / folder.replace("/", "_")
    shutil.copytree(MAPS / folder, copy)
    (copy / "connectivity.yaml").unlink()
    return copy


@needs_data
def test_gdc_3_without_its_connectivity_file_derives_the_same_open_neighbours(tmp_path):
    listed = yaml.safe_load((MAPS / "real/3/connectivity.yaml").read_text())
    derived = load_building(_floor_without_connectivity(tmp_path, "real/3") / "3.yaml")
    assert connectivity.pairs(derived.connectivity) == connectivity.pairs({a: set(b) for a, b in listed.items()})
    assert len(connectivity.pairs(derived.connectivity)) == 77 and not derived.warnings
    # with the file, nothing to warn about: the file is what BWI's tool wrote from these polygons
    assert not load_building(MAPS / "real/3/3.yaml").warnings


@needs_data
def test_a_file_that_disagrees_with_the_polygons_is_used_and_each_disagreement_is_located():
    b = load_building(MAPS / "simulation/3ne/3ne.yaml")
    assert "l3_432" in b.connectivity["l3_436"]  # what the file says is what is used
    text = [str(w) for w in b.warnings]
    assert any("connectivity.yaml:22:18: warning: l3_432 and l3_436 are listed as joined, but their polygons"
               in t for t in text), text
    assert any("l3_436 lists l3_434, but l3_434 does not list l3_436" in t for t in text)


@needs_data
def test_floors_shipped_without_the_file_are_joined_by_their_touching_corridors():
    b = load_building(MAPS / "real/3ne/3ne.yaml")
    assert len(connectivity.pairs(b.connectivity)) == 49
    corridors = [n for n, loc in b.locations.items() if not b.doors_of(n)]
    alone = [n for n in corridors if not b.open_neighbours(n)]
    assert len(corridors) == 16 and alone == ["l3_518"]  # drawn apart from everything: an island of the map


def _square(x: float, y: float, side: float = 10) -> list[float]:
    return [x, y, x + side, y, x + side, y + side, x, y + side]


def test_polygons_that_share_an_edge_touch_and_a_gap_of_a_pixel_splits_them():
    links = connectivity.from_polygons({"a": _square(0, 0), "b": _square(10, 0), "c": _square(21, 0),
                                        "d": _square(0, 10.5)})
    assert connectivity.pairs(links) == {frozenset("ab"), frozenset("ad")}
    assert connectivity.groups(["a", "b", "c", "d"], links) == [["a", "b", "d"], ["c"]]


def test_a_label_image_alone_gives_the_same_neighbours():
    labels = np.full((30, 40), -1, dtype=np.int16)
    labels[0:10, 0:10], labels[0:10, 10:20], labels[0:10, 21:31], labels[10:20, 0:10] = 0, 1, 2, 3
    links = connectivity.from_labels(labels, ["a", "b", "c", "d"], -1)
    assert connectivity.pairs(links) == {frozenset("ab"), frozenset("ad")}
