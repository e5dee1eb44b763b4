"""The soak's kidnaps (hal/sim/faults.py) set the robot down only where its map lets it drive on from.

The seed-0 8-hour soak ended at 6.0 h: a kidnap carried the robot to the centre of l3_516, a room of GDC
floor 3 whose one doorway the real map leaves 0.6 m wide, too narrow to plan through. Its filter cannot
believe it is where it could not have driven (it settled in l3_728, 24 m off), and from the truth no plan
leaves the room either: "none of the 31 stops could be reached"."""

import pytest

from hal.interfaces import Pose2D
from hal.sim import SimBackend, SimConfig
from hal.sim.faults import parse_fault
from tests.conftest import data_set
from world.loader import load_building

GDC3 = data_set("utexas_gdc") / "maps" / "real" / "3" / "3.yaml"


@pytest.mark.data("utexas_gdc")
def test_a_kidnapped_robot_is_set_down_only_where_its_map_lets_it_drive_on_tick_by_tick():
    events: list[dict] = []
    faults = [parse_fault("kidnap@0.5:l3_516")] + [parse_fault(f"kidnap@{1 + 0.2 * i:g}") for i in range(25)]
    backend = SimBackend(load_building(str(GDC3)), [("r", Pose2D(-40.45, -4.2, 1.57, "3"))], 0, events.append,
                         SimConfig(faults=faults))
    robot, world = backend.robots[0], backend.world
    landed = []
    for _ in range(60):
        before = world.robot_poses["r"]
        seen = len(events)
        backend.step(0.1)
        for event in events[seen:]:
            if event.get("kind") == "fault" and event["fault"] == "kidnap":
                now = world.robot_poses["r"]
                assert [round(now.x, 2), round(now.y, 2), now.floor] == event["to"]
                landed.append((event, before, now))
    assert len(landed) == 26
    (into_516, before, now), *drawn = landed
    # l3_516 has no spot it could drive on from: it stays where it was, and the trace says why
    assert (now.x, now.y) == (before.x, before.y) and "its map lets it drive on from" in into_516["stayed"]
    rooms = {world.building.location_at(now.x, now.y, "3") for _, _, now in drawn}
    assert len(rooms) >= 10  # drawn among the floor's rooms
    for event, _, now in drawn:
        assert "stayed" not in event and robot.navigator.can_reach("3", now.x, now.y), event
