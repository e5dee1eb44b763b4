"""The building model read from the real BWI maps, the compact format and the default building."""

import math

import pytest

from tests.conftest import data_set
from world.loader import load_building

MAPS = data_set("utexas_gdc") / "maps"
needs_data = pytest.mark.data("utexas_gdc")


@needs_data
def test_gdc_floor_3_as_the_real_robots_mapped_it():
    b = load_building(MAPS / "real/3/3.yaml")
    assert b.counts() == {"floors": 1, "locations": 60, "doors": 35, "objects": 22, "elevators": 3, "people": 0}
    floor = b.floors["3"]
    assert (floor.grid.cols, floor.grid.rows, floor.grid.resolution) == (1857, 1255, 0.05)
    # every door's approach points lie in the locations they approach from, and every
    # location's centre lies in that location (the label image agrees with the names)
    for door in b.doors.values():
        for side, pose in door.approach.items():
            assert b.location_at(pose.x, pose.y, "3") == side, (door.name, side)
    for loc in b.locations.values():
        assert b.location_at(*loc.centre, "3") == loc.name
    assert b.door_between("l3_303", "l3_100").name == "d3_303"
    assert {d.name for d in b.doors_of("l3_414b")} == {"d3_414b1", "d3_414b2", "d3_414b3"}
    graph = b.location_graph()
    assert graph["l3_303"]["l3_100"] == "d3_303"
    open_only = [(a, b2) for a, ns in b.connectivity.items() for b2 in ns if b.door_between(a, b2) is None]
    assert open_only and all(graph[a][b2] == "open" for a, b2 in open_only)
    assert b.pose_of("o3_302_printer")[0] == "3"


@needs_data
def test_gdc_multimap_has_two_floors_joined_by_elevators():
    b = load_building(MAPS / "simulation/multimap/combined.yaml")
    assert set(b.floors) == {"2ndFloor", "3rdFloor"} and b.counts()["elevators"] == 2
    east = b.elevators["elev_east"]
    assert {f: s.location for f, s in east.stops.items()} == {"2ndFloor": "l2_elev_east", "3rdFloor": "l3_elev_east"}
    graph = b.location_graph()
    assert graph["l2_elev_east"]["l3_elev_east"] == "elev_east"
    assert b.floor_of("l3_elev_west") == "3rdFloor"


@needs_data
def test_other_gdc_floors_load():
    assert load_building(MAPS / "real/3ne/3ne.yaml").counts()["doors"] == 24
    assert load_building(MAPS / "simulation/3ne/3ne.yaml").counts()["locations"] == 32


def test_the_default_building_is_big_enough():
    b = load_building("default")
    rooms = [loc for loc in b.locations.values() if loc.is_room]
    assert len(b.floors) >= 2 and len(rooms) >= 12 and len(b.doors) >= 14
    assert len(b.elevators) >= 1 and len(b.people) >= 4 and b.charger is not None and b.objects
    for person in b.people.values():
        assert person.office in b.locations
    for door in b.doors.values():
        assert len(door.approach) == 2
        for side, pose in door.approach.items():
            assert b.location_at(pose.x, pose.y, door.floor) == side
    # symbolic <-> metric both ways
    floor, pose = b.pose_of("l1_lab")
    assert b.location_at(pose.x, pose.y, floor) == "l1_lab"
    assert b.location_at(b.charger.pose.x, b.charger.pose.y, b.charger.floor) == "l1_lab"
    assert b.location_at(-5.0, -5.0, "1") is None
    # the closed door is closed, the kitchen is an open doorway
    assert not b.doors["d1_103_lab"].open_by_default and b.doors["d1_kitchen"].open_by_default
    lift = b.elevators["elev_east"]
    assert lift.floors == ["1", "2"] and b.location_graph()["l1_elev_east"]["l2_elev_east"] == "elev_east"
    width = b.doors["d1_101"].width
    assert math.isclose(width, 0.9)
