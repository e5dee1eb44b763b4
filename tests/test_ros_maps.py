"""The robot side's maps (hal/serve/maps.py) as a ROS user sees them: plain rospy subscribers and
service calls on this process's rosmaster, against `bwi sim serve` (three robots of the contract's
lab on two floors, each under its own namespace) and `bwi map serve` (the GDC multimap, whose floors
differ in size and origin). The map arrives latched and as the building has it; it switches when
change_floor is called and when the robot rides the elevator; the doors and locations layers are
the floor's; and the client (`bwi run --hal ros`) reads the robot's map, naming a missing one."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import REPO
from tests.ros_support import process_master, ros_or_skip, serve, stop, wait_until

ros_or_skip()

LAB = REPO / "tests" / "contract" / "lab.yaml"
GDC = "data://utexas_gdc/maps/simulation/multimap/combined.yaml"
LIMIT = 30.0  # seconds for another process to do something (a slow machine's start)
TAG = f"maps{os.getpid()}"
UP, DOWN, CAB = f"{TAG}a", f"{TAG}b", f"{TAG}c"  # on floor 1, on floor 2, in the elevator's cab on floor 1


class Heard:
    """Everything a plain rospy subscriber receives on `topic`."""

    def __init__(self, topic: str, kind: type):
        import rospy

        self.messages: list = []
        self._lock = threading.Lock()
        self.subscriber = rospy.Subscriber(topic, kind, self._on)

    def _on(self, message) -> None:
        with self._lock:
            self.messages.append(message)

    def last(self):
        with self._lock:
            return self.messages[-1] if self.messages else None

    def wait(self, until=lambda message: True, why: str = ""):
        wait_until(lambda: self.last() is not None and until(self.last()), LIMIT,
                   why or f"a message on {self.subscriber.resolved_name}")
        return self.last()

    def close(self) -> None:
        self.subscriber.unregister()


@pytest.fixture(scope="module")
def master():
    from hal.ros.config import RosConfig
    from hal.ros.node import node

    started = process_master()
    node(RosConfig())  # this process's node, for the subscribers
    return started


@pytest.fixture(scope="module")
def lab(master):
    from world.loader import load_building

    server = serve(master, "--building", str(LAB), "--robot", f"{UP}@l1_cor", "--robot", f"{DOWN}@l2_cor",
                   "--robot", f"{CAB}@l1_elev", "--seed", "1", "--rate", "4")
    yield load_building(LAB)
    stop(server)


def shows(message, grid) -> bool:
    """Whether `message` (nav_msgs/OccupancyGrid) is `grid` as map_server sends it."""
    info, origin = message.info, message.info.origin.position
    return (info.width, info.height) == (grid.cols, grid.rows) and abs(info.resolution - grid.resolution) < 1e-6 \
        and abs(origin.x - grid.origin[0]) < 1e-6 and abs(origin.y - grid.origin[1]) < 1e-6 \
        and np.array_equal(np.asarray(message.data, dtype=np.int8), grid.cells.ravel())


def change_floor(namespace: str, floor: str):
    import rospy
    from nav_msgs.srv import LoadMap

    rospy.wait_for_service(f"{namespace}/change_floor", LIMIT)
    return rospy.ServiceProxy(f"{namespace}/change_floor", LoadMap)(map_url=floor)


def test_each_robot_has_its_floors_map_latched_under_its_namespace(lab):
    from nav_msgs.msg import MapMetaData, OccupancyGrid
    from std_msgs.msg import String

    for name, floor in ((UP, "1"), (DOWN, "2")):
        grid = lab.floors[floor].grid
        heard = [Heard(f"/{name}/{topic}", kind) for topic, kind in
                 (("map", OccupancyGrid), ("map_metadata", MapMetaData), ("floor", String))]
        try:  # subscribed after the map was sent: it is latched
            served, metadata, said = (h.wait() for h in heard)
        finally:
            for h in heard:
                h.close()
        assert shows(served, grid), f"/{name}/map is not floor {floor}"
        assert served.header.frame_id == "map" and set(np.unique(served.data)) <= {-1, 0, 100}
        assert metadata == served.info and said.data == floor
    assert not np.array_equal(lab.floors["1"].grid.cells, lab.floors["2"].grid.cells)  # so the two are told apart


def test_change_floor_switches_the_map_a_subscriber_sees(lab):
    import rospy
    from nav_msgs.msg import OccupancyGrid
    from nav_msgs.srv import GetMap, LoadMapResponse
    from std_msgs.msg import String

    maps, floors = Heard(f"/{UP}/map", OccupancyGrid), Heard(f"/{UP}/floor", String)
    try:
        assert shows(maps.wait(), lab.floors["1"].grid)
        answer = change_floor(f"/{UP}", "2")
        assert answer.result == LoadMapResponse.RESULT_SUCCESS and shows(answer.map, lab.floors["2"].grid)
        maps.wait(lambda message: shows(message, lab.floors["2"].grid), "floor 2's map on the subscriber")
        assert floors.wait(lambda message: message.data == "2").data == "2"
        rospy.wait_for_service(f"/{UP}/static_map", LIMIT)
        assert shows(rospy.ServiceProxy(f"/{UP}/static_map", GetMap)().map, lab.floors["2"].grid)
        count = len(maps.messages)
        assert change_floor(f"/{UP}", "9").result == LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST
        assert change_floor(f"/{UP}", "2").result == LoadMapResponse.RESULT_SUCCESS  # already there: nothing sent
        assert len(maps.messages) == count and floors.last().data == "2"
    finally:
        change_floor(f"/{UP}", "1")
        maps.close()
        floors.close()


def test_an_elevator_ride_switches_the_map_and_the_layers(lab):
    import rospy
    from nav_msgs.msg import OccupancyGrid
    from std_msgs.msg import String
    from visualization_msgs.msg import MarkerArray

    from hal.ros.node import wait_connected

    maps, floors, doors = Heard(f"/{CAB}/map", OccupancyGrid), Heard(f"/{CAB}/floor", String), \
        Heard(f"/{CAB}/doors", MarkerArray)
    answers = Heard(f"/{CAB}/dialog/answer", String)
    ask = rospy.Publisher(f"/{CAB}/dialog/ask", String, queue_size=1)
    try:
        assert floors.wait().data == "1" and shows(maps.wait(), lab.floors["1"].grid)
        assert wait_connected(ask, LIMIT)
        # someone presses the button for floor 2 for the robot in the cab (hal/serve/dialog.py)
        ask.publish(String(json.dumps({"v": 1, "id": 1, "channel": "voice", "timeout": 60, "question": {
            "text": "Could you press 2?", "kind": "elevator", "about": "ride elev 2"}})))
        answer = json.loads(answers.wait(why="the ride's answer").data)
        assert answer["status"] == "done", answer
        assert floors.wait(lambda message: message.data == "2").data == "2"
        maps.wait(lambda message: shows(message, lab.floors["2"].grid), "floor 2's map after the ride")
        names = doors.wait(lambda message: any(m.text == "d2_elev" for m in message.markers)).markers
        assert {m.text for m in names if m.ns == "door_names"} == {"d2_elev"}
    finally:
        for heard in (maps, floors, doors, answers):
            heard.close()
        ask.unregister()


def test_doors_and_locations_are_the_floors_markers(lab):
    from visualization_msgs.msg import Marker, MarkerArray

    doors, places = Heard(f"/{UP}/doors", MarkerArray), Heard(f"/{UP}/locations", MarkerArray)
    try:
        door_markers, place_markers = doors.wait().markers, places.wait().markers
    finally:
        doors.close()
        places.close()
    assert door_markers[0].action == place_markers[0].action == Marker.DELETEALL  # another floor's are forgotten
    slabs = {m.id: m for m in door_markers if m.ns == "doors"}
    named = {m.text: m for m in door_markers if m.ns == "door_names"}
    assert set(named) == {d.name for d in lab.doors.values() if d.floor == "1"}
    lab_door = slabs[named["d1_lab"].id]  # closed by default: red
    assert lab_door.type == Marker.CUBE and lab_door.color.r > 0.5 > lab_door.color.g
    assert abs(lab_door.pose.position.x - lab.doors["d1_lab"].centre[0]) < 1e-6
    assert slabs[named["d1_office"].id].color.g > 0.5  # open
    outlines = {m.id: m for m in place_markers if m.ns == "locations"}
    names = {m.text: m for m in place_markers if m.ns == "location_names"}
    assert set(names) == {n for n, loc in lab.locations.items() if loc.floor == "1"}
    corridor = outlines[names["l1_cor"].id]
    assert corridor.type == Marker.LINE_STRIP and corridor.points[0] == corridor.points[-1]
    assert [(p.x, p.y) for p in corridor.points[:-1]] == [tuple(p) for p in lab.locations["l1_cor"].polygon]
    assert all(m.header.frame_id == "map" for m in door_markers + place_markers)


def map_serve(master, *args: str) -> subprocess.Popen:
    """`bwi map serve ARGS`, returned once it says it is serving."""
    log = Path(master.env["ROS_HOME"]) / f"map-serve-{TAG}.log"
    with open(log, "w") as errors:
        process = subprocess.Popen([sys.executable, "-m", "app", "map", "serve", *args], env=master.env, cwd=REPO,
                                   stdout=subprocess.PIPE, stderr=errors, text=True)
    line = process.stdout.readline()
    if not line.startswith("serving"):
        stop(process)
        raise AssertionError(f"bwi map serve did not start: {line}{log.read_text()}")
    return process


@pytest.mark.data("utexas_gdc")
def test_bwi_map_serve_serves_a_multimap_and_switches_its_floors(master):
    from nav_msgs.msg import OccupancyGrid
    from nav_msgs.srv import LoadMapResponse

    from hal.ros.config import RosConfig
    from hal.ros.maps import NoRobotMap, RobotMap
    from world.loader import load_building

    gdc = load_building(GDC)
    ns = f"/{TAG}gdc"
    server = map_serve(master, GDC, "--ns", ns, "--floor", "3rdFloor")
    maps = Heard(f"{ns}/map", OccupancyGrid)
    robot_map = None
    try:
        assert shows(maps.wait(), gdc.floors["3rdFloor"].grid)  # 1698 x 532 cells, origin (-25.7, 94.7)
        assert change_floor(ns, "2ndFloor").result == LoadMapResponse.RESULT_SUCCESS
        maps.wait(lambda message: shows(message, gdc.floors["2ndFloor"].grid), "the 2nd floor's map")
        # the client of a mission starting upstairs makes that the robot's floor, and rides down again
        robot_map = RobotMap(RosConfig(ns), gdc, "3rdFloor")
        maps.wait(lambda message: shows(message, gdc.floors["3rdFloor"].grid), "the 3rd floor's map again")
        assert shows(robot_map.change_floor("2ndFloor"), gdc.floors["2ndFloor"].grid)
        maps.wait(lambda message: shows(message, gdc.floors["2ndFloor"].grid), "the 2nd floor's map after the ride")
        with pytest.raises(NoRobotMap, match="did not change to floor 4th: it has no map of that floor"):
            robot_map.change_floor("4th")
    finally:
        if robot_map is not None:
            robot_map.close()
        maps.close()
        stop(server)
    assert server.returncode == 0


def test_bwi_map_serve_of_a_building_that_is_not_there_prints_usage_and_exits_2(tmp_path):
    run = subprocess.run([sys.executable, "-m", "app", "map", "serve", str(tmp_path / "nowhere.yaml")], cwd=REPO,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert run.stderr.startswith("usage: bwi map serve") and "nowhere.yaml" in run.stderr
    assert "Traceback" not in run.stderr


def client(building, **config):
    """The ROS backend (what `bwi run --hal ros` drives) for the robot on floor 2, in this process."""
    from hal.interfaces import Pose2D
    from hal.ros.backend import RosBackend
    from hal.ros.config import TOPICS, RosConfig

    x, y = building.locations["l2_cor"].centre
    topics = {**TOPICS, **config.pop("topics", {})}
    return RosBackend(building, [(DOWN, Pose2D(x, y, 0.0, "2"))], RosConfig(f"/{DOWN}", topics, **config),
                      lambda event: None)


def test_the_client_reads_the_robots_map_and_publishes_none(lab):
    import rosgraph
    import rospy

    backend = client(lab)
    try:
        robot = backend.robots[0]
        assert robot.map.floor.message.data == "2" and shows(robot.map.map.message, lab.floors["2"].grid)
        publishers = dict(rosgraph.Master(rospy.get_name()).getSystemState()[0])
        assert rospy.get_name() not in publishers[f"/{DOWN}/map"]  # only the robot side sends it
    finally:
        backend.close()


def test_the_client_names_a_map_that_never_comes(lab):
    from hal.ros.maps import NoRobotMap

    with pytest.raises(NoRobotMap, match=f"no map on /{DOWN}/no_map_here within 1 s: .*bwi map serve"):
        client(lab, topics={"map": "no_map_here"}, start_timeout=1.0)


def test_the_client_refuses_a_robot_map_that_puts_the_building_elsewhere(lab, tmp_path):
    from hal.ros.maps import NoRobotMap
    from world.loader import load_building

    coarse = tmp_path / "coarse_lab.yaml"  # the same lab at 0.1 m a cell: its poses land elsewhere on the robot's
    coarse.write_text(LAB.read_text().replace("building: contract_lab", "building: coarse_lab\nresolution: 0.1"))
    with pytest.raises(NoRobotMap, match="0.05 m/cell.* is not the building's floor 2 .0.1 m/cell"):
        client(load_building(coarse))
