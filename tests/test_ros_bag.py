"""A rosbag of a mission replays into `bwi view --replay` with the mission's poses: a real rosmaster,
`bwi sim serve` as the robot, `bwi run square --hal ros --trace` as the mission, and ROS's own
`rosbag record` (its own process, stopped by SIGINT to its pid so that it closes the bag) recording
the robot's topics. The bag's replay is checked against the trace; broken bags are refused by name."""

import math
import signal
import subprocess
import sys

import numpy as np
import pytest

import hal.ros  # noqa: F401
from app.run.trace import Trace
from app.view.replay import read_recording
from hal.interfaces import wrap_angle
from tests.conftest import REPO
from tests.ros_support import ros_or_skip, serve, start_master, stop, wait_until

ros_or_skip()

import rosbag  # noqa: E402  (from Debian's ROS python packages: hal.ros puts them on the path)

RECORD = "/usr/lib/rosbag/record"  # what `rosbag record` runs (the wrapper exits on SIGINT before the bag is closed)
RATE = "4"  # the served simulation's pace: times real time
TOPICS = ["/amcl_pose", "/tf", "/tf_static", "/scan", "/map", "/floor", "/initialpose"]
# The pose a tick records is the newest amcl_pose the mission has received: stamped before the tick,
# by up to a scan period plus the estimate's way to the mission and the mission's own clock (its
# /clock, by which it stamps initialpose and times its ticks) lagging the served one. Measured here at
# RATE 4 on two shared cores: 0.05 s for the first pose, 0.65 s median, 0.7 s at most, in simulated time
# (about 0.16 s of wall time). 2 s of simulated time (half a second of wall time) bounds it: older than
# that, a pose would be queued, not late.
STALE = 2.0
ROUNDING = 1.5e-3  # the trace keeps poses to the millimetre / milliradian, the replay to a tenth of that


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """(trace, bag) of a lap of the square over ROS, the bag recorded by `rosbag record`."""
    home = tmp_path_factory.mktemp("ros")
    master = start_master(home)
    robot = recorder = None
    try:
        robot = serve(master, "square", "--rate", RATE)
        bag = home / "run.bag"
        with open(home / "rosbag.log", "w") as log:
            recorder = subprocess.Popen([RECORD, "-O", str(bag), *TOPICS, "__name:=bwi_bag"],
                                        env=master.env, stdout=log, stderr=subprocess.STDOUT)
        active = bag.with_name("run.bag.active")
        wait_until(lambda: active.exists(), why="rosbag record to open the bag")  # it has its first message
        trace = home / "trace.jsonl"
        run = subprocess.run([sys.executable, "-m", "app", "run", "square", "--hal", "ros", "--set", "laps=1",
                              "--trace", str(trace), "--quiet"], env=master.env, cwd=REPO, capture_output=True,
                             text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        recorder.send_signal(signal.SIGINT)  # as Ctrl-C: record writes the index and renames the bag
        assert recorder.wait(30) == 0, (home / "rosbag.log").read_text()
        assert bag.is_file() and not active.exists()
    finally:
        for process in (recorder, robot):
            if process is not None:
                stop(process)
        master.stop()
    return Trace.load(trace), bag


def bag_poses(recording):
    """(ROS time, x, y, theta, floor) of each record's pose."""
    start = recording.records[0]["ros_time"]
    return [(r["time"] + start, *r["poses"]["bwibot"]) for r in recording.records[1:]]


def test_a_rosbag_of_a_mission_replays_with_the_poses_of_its_trace(recorded):
    trace, bag = recorded
    recording = read_recording(bag)
    assert recording.problems == []
    assert recording.records[0]["robots"] == ["bwibot"]
    assert [r["tick"] for r in recording.records] == list(range(len(recording.records)))
    poses = bag_poses(recording)
    stamps = np.array([p[0] for p in poses])
    # the trace's time is ROS time since the mission's start; it said where the robot starts at its time 0
    with rosbag.Bag(str(bag)) as b:
        (said,) = [m for _, m, _ in b.read_messages(topics=["/initialpose"])]
    epoch = said.header.stamp.to_sec()
    given = [(r["time"] + epoch, r["poses"]["bwibot"]) for r in trace.records[1:] if "poses" in r]
    assert len(given) > 100 and stamps[0] < given[0][0]  # the bag began before the mission
    lags, last = [], 0
    for t, (x, y, theta, floor) in given:
        # `epoch` is the mission's clock when it said so, at or after its time 0: no pose is stamped after t.
        # The mission saw the estimates in the bag's order: a match is sought from the last one on.
        near = [i for i, p in enumerate(poses) if i >= last and t - STALE <= p[0] <= t + 1e-6
                and abs(p[1] - x) <= ROUNDING and abs(p[2] - y) <= ROUNDING and abs(p[3] - theta) <= ROUNDING]
        assert near, f"no amcl_pose in the bag like the trace's {x, y, theta} at {t:.2f} s, in the bag's order"
        last = near[0]  # estimates alike to the rounding (a robot standing) are one told twice: the first
        assert poses[last][4] == floor == "1"
        lags.append(t - poses[last][0])
    assert -1e-6 <= min(lags) and max(lags) <= STALE  # a stamp equal to the tick's time, to rounding
    # the robot went round the square and back: the replay saw it move as the trace did
    travelled = sum(np.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(poses, poses[1:]))
    assert 5.0 < travelled < 8.0  # one lap of a 1.5 m square, and the turns' wobble
    assert list(recording.scene.floors) == ["1"] and recording.scene.maps["1"].startswith(b"\x89PNG")


def test_the_replays_scans_lie_on_the_maps_walls(recorded):
    from world.loader import load_building

    _, bag = recorded
    recording = read_recording(bag)
    grid = load_building("default").floors["1"].grid
    blocked = grid.cells >= 50
    near_wall = blocked.copy()  # within two cells of something occupied
    for dr in range(-2, 3):
        for dc in range(-2, 3):
            near_wall |= np.roll(np.roll(blocked, dr, axis=0), dc, axis=1)
    assert len(recording.scans) > 100
    hits = total = 0
    for scans in recording.scans.values():
        for x, y in scans["bwibot"]["points"]:
            row, col = grid.cell_of(x, y)
            total += 1
            hits += 0 <= row < grid.rows and 0 <= col < grid.cols and bool(near_wall[row, col])
    assert hits / total > 0.9, f"{hits} of {total} scan points near a wall"


def test_without_amcl_pose_the_poses_come_from_tf(recorded, tmp_path):
    _, bag = recorded
    by_amcl = {round(p[0], 3): p[1:4] for p in bag_poses(read_recording(bag))}
    copy = tmp_path / "tf_only.bag"
    with rosbag.Bag(str(bag)) as source, rosbag.Bag(str(copy), "w") as out:
        for topic, message, t in source.read_messages():
            if topic != "/amcl_pose":
                out.write(topic, message, t)
    recording = read_recording(copy)
    assert recording.records[0]["events"][0]["poses_from"] == "tf"
    same = [(p[1:4], by_amcl[round(p[0], 3)]) for p in bag_poses(recording) if round(p[0], 3) in by_amcl]
    assert len(same) > 100  # map -> odom -> base_link and amcl_pose published in the same step
    for (x, y, theta), (ax, ay, atheta) in same:
        assert abs(x - ax) <= 2e-4 and abs(y - ay) <= 2e-4 and abs(wrap_angle(theta - atheta)) <= 2e-4


def test_a_bag_cut_short_is_read_as_far_as_it_goes(recorded, tmp_path):
    _, bag = recorded
    whole = read_recording(bag)
    cut = tmp_path / "cut.bag"
    size = bag.stat().st_size
    assert size > 1_000_000  # more than a chunk of rosbag record's (768 KiB): reindexing keeps the whole ones
    cut.write_bytes(bag.read_bytes()[:size * 9 // 10])
    recording = read_recording(cut)
    assert any("cut short" in p.message and p.path == str(cut) for p in recording.problems)
    assert 10 < len(recording.records) < len(whole.records)
    assert recording.records[1:] == whole.records[1:len(recording.records)]


def bwi_view(path):
    return subprocess.run([sys.executable, "-m", "app", "view", "--replay", str(path), "--port", "0"], cwd=REPO,
                          capture_output=True, text=True, timeout=60)


def test_bad_bags_are_refused_naming_the_file(recorded, tmp_path):
    _, bag = recorded
    stub = tmp_path / "stub.bag"  # cut inside its first chunk: no message survives
    stub.write_bytes(bag.read_bytes()[:300_000])
    not_a_bag = tmp_path / "notes.bag"
    not_a_bag.write_text("a shopping list\n")
    no_poses = tmp_path / "quiet.bag"
    from std_msgs.msg import String

    with rosbag.Bag(str(no_poses), "w") as b:
        b.write("/floor", String("1"))
    for path, why in ((not_a_bag, "not a ROS bag"), (no_poses, "no poses: the bag has no amcl_pose"),
                      (stub, "no poses left to read: the bag has no index")):
        run = bwi_view(path)
        assert run.returncode == 2, run.stderr
        assert f"{path}:1:1: " in run.stderr and why in run.stderr and "Traceback" not in run.stderr


def test_two_robots_and_a_ride_upstairs_replay_under_their_namespaces(tmp_path):
    """A bag written with rosbag's API as two served robots' topics are: r1 rides to floor 2 (its map
    and floor switch together, the floor's message first), r2 stays; r1's lidar is mounted ahead."""
    import rospy
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String
    from tf2_msgs.msg import TFMessage

    from hal.interfaces import Pose2D
    from hal.robot_description import Mount
    from hal.ros import messages as m
    from hal.serve.frames import mounted
    from world.loader import load_building

    building = load_building("default")
    path = tmp_path / "two.bag"
    with rosbag.Bag(str(path), "w") as b:
        def at(t):
            return rospy.Time.from_sec(100.0 + t)

        b.write("/tf_static", TFMessage([mounted("r1/base_link", "r1/base_laser", Mount(0.2, 0.0), 0.0, 100.0)]), at(0))
        for robot, floor in (("r1", "1"), ("r2", "1")):
            b.write(f"/{robot}/floor", String(floor), at(0))
            b.write(f"/{robot}/map", m.grid_msg(building.floors[floor].grid, "map", 0.0, 100.0), at(0))
        for i in range(20):
            t = 0.1 * i
            if i == 10:  # r1 arrives upstairs: the multimap server switches its floor
                b.write("/r1/floor", String("2"), at(t))
                b.write("/r1/map", m.grid_msg(building.floors["2"].grid, "map", t, 100.0), at(t))
            b.write("/r1/amcl_pose", m.pose_msg(Pose2D(20.0 + t, 10.0, 0.0), "map", t, 100.0), at(t))
            b.write("/r2/amcl_pose", m.pose_msg(Pose2D(5.0, 5.0 + t, math.pi / 2), "map", t + 0.05, 100.0),
                    at(t + 0.05))
            scan = LaserScan(angle_min=0.0, angle_increment=0.1, range_min=0.05, range_max=10.0, ranges=[2.0, 11.0])
            scan.header.stamp, scan.header.frame_id = at(t), "r1/base_laser"
            b.write("/r1/scan", scan, at(t))
    recording = read_recording(path)
    assert recording.problems == [] and recording.records[0]["robots"] == ["r1", "r2"]
    assert [r["tick"] for r in recording.records] == list(range(41))
    assert [r["time"] for r in recording.records[1:5]] == [0.0, 0.05, 0.1, 0.15]  # by stamp, both robots
    r1 = [r["poses"]["r1"] for r in recording.records[1:] if "r1" in r["poses"]]
    assert [p[3] for p in r1] == ["1"] * 10 + ["2"] * 10 and r1[-1][:2] == [21.9, 10.0]
    assert {r["poses"]["r2"][3] for r in recording.records[1:] if "r2" in r["poses"]} == {"1"}
    floors = recording.scene.floors
    assert set(floors) == {"1", "2"}
    upstairs = building.floors["2"].grid
    assert (floors["2"]["cols"], floors["2"]["rows"]) == (upstairs.cols, upstairs.rows)
    (tick, scans), *_ = sorted(recording.scans.items())
    assert tick == 1 and scans["r1"] == {"floor": "1", "points": [[22.2, 10.0]]}  # 0.2 ahead, 2 m on; 11 m: no return
    assert recording.scans[max(recording.scans)]["r1"]["floor"] == "2"
