"""Doors drawn closed on a map are doors, not walls: their doorway is cleared and they start closed."""

import numpy as np
import pytest

from app.run.runner import PLANNER_CONFLICTS
from world.building import Door
from world.doorways import drawn_closed, open_drawn_doors
from world.geometry import Pose
from world.loader import load_building
from world.occupancy import OccupancyGrid

from .conftest import data_set

REAL3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"
RES = 0.05


def wall_with_two_doors() -> tuple[OccupancyGrid, Door, Door]:
    """A wall 3 cells thick along y = 2.0 m, with a doorway at x 1-2 m left open and one at x 3-4 m
    drawn shut."""
    cells = np.zeros((80, 100), dtype=np.int8)
    cells[40:43, :] = 100
    cells[40:43, 20:40] = 0  # the open doorway
    approach = {"a": Pose(1.5, 1.5), "b": Pose(1.5, 2.6)}
    opened = Door("open", "1", ((1.0, 2.07), (2.0, 2.07)), approach)
    shut = Door("shut", "1", ((3.0, 2.07), (4.0, 2.07)), {"a": Pose(3.5, 1.5), "b": Pose(3.5, 2.6)})
    return OccupancyGrid(cells, RES, (0.0, 0.0, 0.0)), opened, shut


def test_a_door_drawn_shut_gets_its_doorway_back_and_starts_closed():
    grid, opened, shut = wall_with_two_doors()
    assert not drawn_closed(grid, opened) and drawn_closed(grid, shut)
    cleared, doors = open_drawn_doors(grid, [opened, shut])
    assert [d.open_by_default for d in doors] == [True, False]
    assert not cleared.blocked[40:43, 62:78].any()  # through the whole thickness of the wall
    assert cleared.blocked[40:43, 45:58].all() and cleared.blocked[40:43, 82:].all()  # the wall beside it stays
    assert np.array_equal(cleared.blocked[:, :58], grid.blocked[:, :58])  # the open door's side untouched


@pytest.mark.data("utexas_gdc")
def test_on_gdc_floor_3_the_doors_mapped_shut_are_closed_doors_the_robot_can_have_opened():
    building = load_building(REAL3)
    shut = sorted(n for n, d in building.doors.items() if not d.open_by_default)
    assert shut == ["d3_400", "d3_402", "d3_404"]
    grid = building.floors["3"].grid
    for name in shut:
        assert not drawn_closed(grid, building.doors[name])  # its doorway is free in the static map
    from world.knowledge import KnowledgeBase
    from world.planner import Planner

    door = building.doors["d3_404"]
    inside, outside = door.locations
    planner = Planner(building, KnowledgeBase.from_building(building, outside), conflicts=PLANNER_CONFLICTS)
    plan = planner.plan(f"loc({inside})")
    assert plan.found and "opendoor(d3_404)" in plan.actions
