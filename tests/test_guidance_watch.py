"""What a guide robot makes of the visitor at its decision point (skills/guiding.py), in the shipped
`guide` mission's simulated world, tick by tick: the person who comes near and walks into the way
shown has passed; into their destination, arrived; into another room, a wrong turn; every one said
as one `visitor` event (the fleet agent publishes it: tests/test_guidance_robot_report.py)."""

from dataclasses import replace

import pytest

from app.fleet.catalogue import Catalogue
from app.run.runner import Runner
from hal.interfaces import Pose2D
from world.loader import load_building

ROOM = "l1_101"  # by the end of the corridor where the robot comes in from l1_110


def watched(toward: str, destination: str) -> list[dict]:
    """The `visitor` events of a guide run where dan, once the way is said, walks up to the robot and into ROOM."""
    building = load_building("default")
    mission = Catalogue.read("r1").load("guide", {"point": "l1_cor", "arrow": "←", "direction": "this way",
                                                  "wait_for": 100, "visitor": "ann", "toward": toward,
                                                  "destination": destination})
    x, y = building.locations["l1_110"].centre
    mission.robots = [replace(mission.robots[0], name="r1", start=Pose2D(x, y, 0.0, "1"))]
    runner = Runner(mission, trace=False)
    seen: list[dict] = []
    runner.watch(lambda event: seen.append(event) if event.get("kind") == "visitor" else None)
    watch = next(node for path, node in runner.built.nodes if path.endswith("watch_visitor"))
    walked = False
    try:
        while not runner.lifecycle.finished:
            runner.tick()
            if not walked and watch.status.name == "RUNNING":
                dan, door = runner.backend.world.people["dan"], building.door_between("l1_cor", ROOM)
                here = runner.robots[0].navigator.pose()
                dan.walk_to(here.x + 1.5, here.y)
                dan.waypoints += [(door.approach["l1_cor"].x, door.approach["l1_cor"].y),
                                  (door.approach[ROOM].x, door.approach[ROOM].y), building.locations[ROOM].centre]
                walked = True
        assert walked and runner.result().outcome == "succeeded"
    finally:
        runner.backend.close()
    return seen


@pytest.mark.parametrize(("toward", "destination", "event"), [
    (ROOM, "l1_lab", "passed"), ("l1_103", ROOM, "arrived"), ("l1_103", "l1_lab", "wrong_turn")])
def test_the_way_the_visitor_went_is_said_once(toward, destination, event):
    assert watched(toward, destination) == [{"kind": "visitor", "skill": "watch_visitor", "visitor": "ann",
                                             "at": "l1_cor", "event": event, "went": ROOM}]


def test_an_escort_says_the_visitor_arrived_once_it_has_brought_them():
    mission = Catalogue.read("r1").load("escort", {"meet": "l1_cor", "to": "l1_lab", "visitor": "ann"})
    runner = Runner(mission, trace=False)
    seen: list[dict] = []
    runner.watch(lambda event: seen.append(event) if event.get("kind") == "visitor" else None)
    try:
        while not runner.lifecycle.finished:
            runner.tick()
        assert runner.result().outcome == "succeeded"
    finally:
        runner.backend.close()
    assert seen == [{"kind": "visitor", "skill": "visitor_arrived", "visitor": "ann", "at": "l1_lab",
                     "event": "arrived", "went": "l1_lab"}]
