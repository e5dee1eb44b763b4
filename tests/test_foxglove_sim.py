"""`bwi sim serve --foxglove`: the served world live in Foxglove's protocol, read by the plain websocket
client of tests/test_foxglove_live.py against the real rosmaster and `bwi sim serve` (two robots, so
frames are namespaced as the ROS side names them): each floor's map, tf and the description's mounts,
each robot's pose and scan, the scene (footprints, doors, elevators, people, a robot's goal and path
after a goal sent to its move_base); a Host that is not the server's is refused."""

import math
import time

import pytest
import websocket

from tests.ros_support import process_master, ros_or_skip, serve, stop, wait_until

ros_or_skip()

import rospy  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402

from hal.robot_description import RobotDescription  # noqa: E402
from hal.ros.config import RosConfig  # noqa: E402
from hal.ros.node import node  # noqa: E402
from tests.test_foxglove_live import PROTOCOL, Viewer  # noqa: E402

A, B = (5.0, 7.5, 0.0), (9.0, 3.0, math.pi / 2)  # on floor 1 of the default building (as tests/test_ros_tf.py)
GOAL = (9.0, 6.0)  # for b, a few metres ahead of it
LIMIT = 30.0  # wall seconds to wait for what the served world sends


@pytest.fixture(scope="module")
def served():
    master = process_master()
    process = serve(master, "--robot", "a@{},{},{},1".format(*A), "--robot", "b@{},{},{},1".format(*B),
                    "--seed", "1", "--rate", "2", "--foxglove", "0")
    try:
        line = process.stdout.readline()
        assert line.startswith("foxglove: ws://127.0.0.1:"), line
        yield process, line.split()[1]
    finally:
        stop(process)


def test_the_served_world_reaches_a_plain_websocket_client_in_foxglove_s_protocol(served):
    _, url = served
    started = time.time_ns()
    viewer = Viewer(url)
    try:
        assert viewer.info["op"] == "serverInfo" and viewer.info["name"] == "bwi sim bwi_default"
        floors = {topic for topic in viewer.topics() if topic.startswith("/map/")}
        assert floors and viewer.topics() == {
            **{floor: "foxglove.Grid" for floor in floors}, "/tf_static": "foxglove.FrameTransforms",
            "/tf": "foxglove.FrameTransforms", "/scene": "foxglove.SceneUpdate",
            **{f"/{r}/pose": "foxglove.PoseInFrame" for r in "ab"},
            **{f"/{r}/scan": "foxglove.LaserScan" for r in "ab"}}
        assert viewer.wait_for(*floors, "/tf_static", "/tf", "/scene", "/a/pose", "/a/scan", "/b/scan")
        node(RosConfig())
        goal = rospy.Publisher("/b/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        message = PoseStamped()
        message.header.frame_id = "map"
        message.pose.position.x, message.pose.position.y = GOAL
        message.pose.orientation.w = 1.0
        goal.publish(message)

        def drawn() -> set[str]:
            return {e.id for update in viewer.decoded("/scene") for e in update.entities if e.lines or e.spheres}

        wait_until(lambda: {"goal/b", "path/b"} <= drawn(), LIMIT, "b's goal and path in the scene")
        goal.unregister()
    finally:
        viewer.close()
    static = [t for m in viewer.decoded("/tf_static") for t in m.transforms]
    laser = {(t.parent_frame_id, t.child_frame_id): t for t in static}[("a/base_link", "a/base_laser")]
    assert laser.translation.z == pytest.approx(RobotDescription().laser.z)  # the description's whole mount
    edges = {(t.parent_frame_id, t.child_frame_id) for topic in ("/tf", "/tf_static")
             for m in viewer.decoded(topic) for t in m.transforms}
    assert edges == {edge for r in "ab" for edge in [
        ("map", f"{r}/odom"), (f"{r}/odom", f"{r}/base_link"), (f"{r}/base_link", f"{r}/base_laser"),
        (f"{r}/base_link", f"{r}/camera_link"), (f"{r}/camera_link", f"{r}/camera_optical")]}
    pose = viewer.decoded("/a/pose")[-1]
    assert pose.frame_id == "map" and (pose.pose.position.x, pose.pose.position.y) == pytest.approx(A[:2], abs=0.3)
    scan = viewer.decoded("/b/scan")[-1]
    assert scan.frame_id == "b/base_laser" and len(scan.ranges) > 100 and max(scan.ranges) > 0
    grid = viewer.decoded("/map/1")[0]
    assert grid.frame_id == "map" and {f.name for f in grid.fields} == {"occupancy", "red", "green", "blue", "alpha"}
    entities = {e.id: e for update in viewer.decoded("/scene") for e in update.entities}
    assert {"footprint/a", "footprint/b"} <= entities.keys()
    assert any(i.startswith("door/") for i in entities) and any(i.startswith("elevator/") for i in entities)
    assert any(i.startswith("person/") for i in entities)
    (sphere,) = entities["goal/b"].spheres
    assert (sphere.pose.position.x, sphere.pose.position.y) == pytest.approx(GOAL, abs=0.05)
    log_times = [t for _, t, _ in viewer.received]
    assert all(abs(t - started) < 120e9 for t in log_times)  # the wall clock's, not 1970's


def test_a_host_that_is_not_the_server_s_is_refused(served):
    _, url = served
    port = url.split(":")[2].rstrip("/")
    with pytest.raises(websocket.WebSocketBadStatusException) as refused:
        websocket.create_connection(url, host=f"evil.test:{port}", subprotocols=[PROTOCOL], timeout=30)
    assert refused.value.status_code == 421
    ws = websocket.create_connection(url, host=f"localhost:{port}", subprotocols=[PROTOCOL], timeout=30)
    ws.close()


def test_the_foxglove_server_s_options_without_it_are_refused(capsys):
    from app.cli import main

    assert main(["sim", "serve", "--host", "robot.test", "--bind", "127.0.0.1"]) == 2
    assert "--host, --bind: the Foxglove server's options, and there is no --foxglove" in capsys.readouterr().err
