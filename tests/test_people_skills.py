"""Finding people with the lidar (never the simulator's ground truth), and the skills that talk to
them: detect_person, search_room, ask."""

from pathlib import Path

from app.testing import run_tree
from hal.interfaces import LidarScan, Pose2D
from perception.people import detect_people
from world.loader import load_building

FIGURE4 = str(Path(__file__).parent / "buildings" / "figure4.yaml")


def test_a_person_is_a_person_wide_cluster_the_map_does_not_explain():
    import numpy as np

    grid = load_building(FIGURE4).floors["1"].grid
    angles = np.linspace(-np.pi, np.pi, 720, endpoint=False)
    robot = Pose2D(2.5, 4.5, 0.0, "1")
    # A body of radius 0.25 at (2.5, 6.0), 1.5 m ahead of the robot (left of it: +y), walls elsewhere.
    ranges = np.full(720, np.inf)
    for i, a in enumerate(angles):
        dx, dy = np.cos(a), np.sin(a)
        b = dx * 0.0 + dy * 1.5  # ray-circle intersection with the body
        disc = b * b - (1.5 ** 2 - 0.25 ** 2)
        if disc >= 0 and b > 0:
            ranges[i] = b - np.sqrt(disc)
    (found,) = detect_people(LidarScan(angles, ranges, 20.0, 0.0), robot, grid)
    assert abs(found.x - 2.5) < 0.08 and abs(found.y - 6.0) < 0.08 and 0.3 < found.width < 0.55
    # A wall of the map, seen as a return, is no person.
    wall = np.where(np.abs(angles + np.pi / 2) < 0.05, 1.5, np.inf)  # the wall at y = 3
    assert detect_people(LidarScan(angles, wall, 20.0, 0.0), robot, grid) == []


def test_the_distance_map_of_a_building_no_longer_loaded_is_let_go():
    import gc

    import numpy as np

    from perception import people

    angles = np.linspace(-np.pi, np.pi, 36, endpoint=False)
    scan = LidarScan(angles, np.full(36, np.inf), 20.0, 0.0)
    before = len(people._DISTANCES)
    for _ in range(3):  # a sweep's worker loading building after building
        grid = load_building(FIGURE4).floors["1"].grid
        detect_people(scan, Pose2D(2.5, 4.5, 0.0, "1"), grid)
        assert id(grid) in people._DISTANCES
        del grid
        gc.collect()
    assert len(people._DISTANCES) == before


def test_detect_person_sees_alice_in_her_office():
    trace = run_tree("root:\n  detect_person: {count: \"{count}\", people: \"{people}\"}\n", building=FIGURE4,
                     start=Pose2D(2.5, 4.2, 0.0, "1"), ticks=2)
    (_, seen), = trace.events("detected")
    ((x, y),) = seen["people"]
    assert abs(x - 2.5) < 0.1 and abs(y - 5.5) < 0.1  # alice stands in the middle of o1 (5 m x 5 m)
    assert trace.blackboard("/count", 1) == 1


def test_search_room_finds_the_person_and_asks_who_they_are():
    tree = "root:\n  search_room: {person: alice, location: o1}\n"
    trace = run_tree(tree, building=FIGURE4, start=Pose2D(1.0, 4.0, 0.0, "1"))
    assert trace.outcome == "succeeded"
    asked = [e for _, e in trace.events("hal") if e.get("command") == "ask_voice"]
    assert asked[0]["question"] == "identity" and asked[0]["about"] == "alice"
    assert [e["says"] for _, e in trace.events("person")] == ["yes"]
    assert [f for _, e in trace.events("observe") for f in e["fluents"]] == ["inside(alice,o1)"]


def test_search_room_for_someone_else_finds_they_are_not_there():
    trace = run_tree("root:\n  search_room: {person: bob, location: o1}\n", building=FIGURE4,
                     start=Pose2D(1.0, 4.0, 0.0, "1"))
    assert trace.outcome == "failed"
    assert [e["says"] for _, e in trace.events("person")] == ["no"]  # alice says she is not bob
    assert [f for _, e in trace.events("observe") for f in e["fluents"]] == ["-inside(bob,o1)"]


def test_ask_takes_one_of_the_choices_from_a_scripted_answer():
    tree = """
root:
  ask: {question: "Coffee or tea?", choices: [coffee, tea], answer: "{answer}"}
"""
    from app.run.runner import Runner
    from app.testing import tree_mission

    runner = Runner(tree_mission(tree, building=FIGURE4, start=Pose2D(2.5, 4.5, 0.0, "1")))
    runner.backend.world.config.people.answers["alice"] = {"Coffee or tea?": "Tea"}
    result = runner.run()
    assert result.outcome == "succeeded" and result.trace.blackboard("/answer", result.ticks) == "tea"


def test_a_corridor_longer_than_the_detector_sees_is_searched_from_along_it_and_an_office_from_the_door():
    from skills.people import viewpoints

    building = load_building("default")
    views = viewpoints(building, "l2_cor", Pose2D(3.5, 7.5, 0.0, "2"))  # 36 m long, seen 8 m from each point
    assert [round(v.x) for v in views] == [18, 30] and all(round(v.y, 1) == 7.5 for v in views)
    assert all(building.location_at(v.x, v.y, "2") == "l2_cor" for v in views)
    assert [round(v.x) for v in viewpoints(building, "l2_cor", Pose2D(33.0, 7.5, 0.0, "2"))] == [18, 6]
    assert viewpoints(building, "l2_210", Pose2D(3.5, 5.5, 0.0, "2")) == []  # 7 m x 6 m: seen whole
    assert viewpoints(building, "l2_cor", Pose2D(3.5, 7.5, 0.0, "2"), reach=30.0) == []  # a detector seeing far
