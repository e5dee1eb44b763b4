"""Missions over ROS as a user runs them: a real rosmaster on a free port (its own for each test),
`bwi sim serve` as the robot, and `bwi run ... --hal ros` as the mission, each its own process.
The delivery upstairs (elevator included) checked tick by tick from its trace; two robots under
two namespaces; and what goes wrong: no master, a robot side or a master that dies mid-mission,
a goal move_base rejects, a required topic that never comes."""

import json
import os
import signal
import subprocess
import sys

import pytest

from app.run.trace import Trace
from tests.conftest import REPO
from tests.ros_support import ros_or_skip, serve, start_master, stop, wait_until

ros_or_skip()

RATE = "4"  # the served simulation's pace: times real time


@pytest.fixture
def master(tmp_path):
    started = start_master(tmp_path)
    yield started
    started.stop()


def bwi(master, *args, timeout=600):
    return subprocess.run([sys.executable, "-m", "app", *args], env=master.env, cwd=REPO, capture_output=True,
                          text=True, timeout=timeout)


def delivery_under_way(master, tmp_path):
    """The robot served, and the delivery to carol running over ROS for a while: (robot, mission, trace)."""
    robot = serve(master, "delivery", "--rate", RATE)
    trace_file = tmp_path / "trace.jsonl"
    mission = subprocess.Popen([sys.executable, "-m", "app", "run", "delivery", "--hal", "ros", "--set", "person=carol",
                                "--trace", str(trace_file), "--quiet"], env=master.env, cwd=REPO,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def under_way() -> bool:  # it has ticked a while (or already ended)
        return mission.poll() is not None or trace_file.exists() and trace_file.read_text().count("\n") > 30

    wait_until(under_way, 120, "the mission to be under way")
    return robot, mission, trace_file


def done(trace):
    return [(t, e["action"]) for t, e in trace.events("action") if e["event"] == "done"]


def test_delivery_over_ros_takes_the_elevator_upstairs_tick_by_tick(master, tmp_path):
    robot = serve(master, "delivery", "--rate", RATE)
    try:
        trace_file = tmp_path / "trace.jsonl"
        run = bwi(master, "run", "delivery", "--hal", "ros", "--set", "person=carol", "--trace", str(trace_file),
                  "--summary", "json")
    finally:
        stop(robot)
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["outcome"] == "succeeded"
    trace = Trace.load(trace_file)
    assert trace.header["hal"] == "ros"
    ticks = [record["tick"] for record in trace.records]
    assert ticks == list(range(len(ticks)))  # every tick recorded, in order
    times = [record["time"] for record in trace.records]
    assert all(b > a for a, b in zip(times[1:], times[2:]))  # ROS time moved on every tick
    actions = [a for _, a in done(trace)]
    (plan,) = trace.plans()
    assert actions == plan
    ride = actions.index("changefloor(l2_elev_east)")
    assert actions[ride - 2:ride] == ["callelevator(elev_east,up)", "gothrough(d1_elev_east)"]
    assert actions[-1] == "deliver(carol,coffee)"
    # the elevator and carol's door were asked for over the dialog topics; carol answered there
    asked = [(t, e) for t, e in trace.events("hal") if str(e.get("command", "")).startswith("ask_")]
    kinds = [e["question"] for _, e in asked]
    assert kinds.count("elevator") == 2 and "open_door" in kinds
    answers = [e for _, e in trace.events("person")]
    assert any(e["person"] == "carol" and e["says"] == "yes" for e in answers)
    at = dict((a, t) for t, a in done(trace))
    first_ride = next(t for t, e in asked if e["question"] == "elevator" and e["about"].startswith("ride"))
    assert at["gothrough(d1_elev_east)"] <= first_ride < at["changefloor(l2_elev_east)"]
    assert summary["questions"] and summary["distance_m"] > 20


def test_two_robots_under_two_namespaces_each_driven_by_its_own_process(master, tmp_path):
    robots = serve(master, "--robot", "r1@l1_lab", "--robot", "r2@l1_cor", "--rate", RATE)
    try:
        runs = [subprocess.Popen([sys.executable, "-m", "app", "run", "delivery", "--hal", "ros", "--ns", f"/{name}",
                                  "--start", start, "--set", f"person={person}", "--summary", "json"],
                                 env=master.env, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                for name, start, person in (("r1", "l1_lab", "alice"), ("r2", "l1_cor", "bob"))]
        results = [run.communicate(timeout=600) for run in runs]
    finally:
        stop(robots)
    for run, (out, err) in zip(runs, results):
        assert run.returncode == 0, err
        summary = json.loads(out)
        assert summary["outcome"] == "succeeded" and summary["distance_m"] > 3
    delivered = [json.loads(out)["actions"][-1] for out, _ in results]
    assert delivered == ["deliver(alice,coffee)", "deliver(bob,coffee)"]


def test_no_master_is_a_clear_error_naming_ros_master_uri(tmp_path):
    from tests.ros_support import free_port

    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{free_port()}/", "ROS_HOSTNAME": "127.0.0.1",
           "ROS_HOME": str(tmp_path)}
    run = subprocess.run([sys.executable, "-m", "app", "run", "delivery", "--hal", "ros"], env=env, cwd=REPO,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert "ROS_MASTER_URI=http://127.0.0.1:" in run.stderr and "Traceback" not in run.stderr


def test_a_robot_side_that_dies_mid_mission_stops_the_mission_with_the_reason(master, tmp_path):
    robot, mission, trace_file = delivery_under_way(master, tmp_path)
    try:
        assert mission.poll() is None, mission.stderr.read() if mission.stderr else ""
        os.kill(robot.pid, signal.SIGKILL)  # the robot's computer loses power
        robot.wait()
        _, err = mission.communicate(timeout=120)
    finally:
        stop(robot)
        stop(mission)
    assert mission.returncode == 1
    assert "/clock" in err or "/odom" in err or "/scan" in err, err
    assert "Traceback" not in err and "the robot was stopped" in err
    trace = Trace.load(trace_file)
    assert trace.records[-1]["events"][-1]["to"] == "aborted"


def test_a_goal_move_base_rejects_fails_with_move_bases_reason(master, tmp_path):
    robot = serve(master, "delivery", "--rate", RATE)
    mission = tmp_path / "odd_frame.yaml"
    odd = "building: default\nhal: {backend: ros, ros: {frames: {map: nowhere}}}"  # goals in a frame tf lacks
    mission.write_text((REPO / "missions" / "delivery.yaml").read_text().replace("building: default", odd)
                       .replace("../trees/deliver.yaml", str(REPO / "trees" / "deliver.yaml")))
    try:
        run = bwi(master, "run", str(mission), "--summary", "json")
    finally:
        stop(robot)
    assert run.returncode == 1, run.stderr
    summary = json.loads(run.stdout)
    assert summary["outcome"] == "failed"
    assert "cannot transform the goal from 'nowhere' to 'map'" in json.dumps(summary)


def test_the_master_gone_mid_mission_stops_the_robot_and_says_so(master, tmp_path):
    robot, mission, trace_file = delivery_under_way(master, tmp_path)
    try:
        os.kill(master.process.pid, signal.SIGKILL)  # topics still flow between the nodes; nothing new can connect
        master.process.wait()
        _, err = mission.communicate(timeout=120)
    finally:
        stop(robot)
        stop(mission)
    assert mission.returncode == 1, err
    assert "the ROS master at ROS_MASTER_URI=" in err and "has not answered" in err and "Traceback" not in err
    commands = [e for record in Trace.load(trace_file).records for e in record.get("events", [])
                if e.get("kind") == "lifecycle"]
    assert commands[-1]["to"] == "aborted"


def test_a_required_topic_that_never_comes_is_named(master, tmp_path):
    robot = serve(master, "delivery", "--rate", RATE)
    mission = tmp_path / "no_odom.yaml"
    remapped = "building: default\nhal: {backend: ros, ros: {topics: {odom: wheel_odom}, start_timeout: 1}}"
    mission.write_text((REPO / "missions" / "delivery.yaml").read_text().replace("building: default", remapped)
                       .replace("../trees/deliver.yaml", str(REPO / "trees" / "deliver.yaml")))
    try:
        run = bwi(master, "run", str(mission))
    finally:
        stop(robot)
    assert run.returncode == 2
    assert "nothing on wheel_odom within 1 s" in run.stderr and "Traceback" not in run.stderr
