"""Scenario: missions/square.yaml run headless in simulation from the YAML file, checked tick by tick."""

import math

from app.run.mission import load_mission
from app.run.runner import Runner

ROOT = "square/sequence"
LAP = f"{ROOT}/laps/lap"


def test_square_mission_tick_by_tick(repo):
    runner = Runner(load_mission(repo / "missions/square.yaml"))
    result = runner.run()
    trace = result.trace
    assert result.outcome == "succeeded" and trace.header["seed"] == 7

    # tick 1: the announcement, then the first side starts driving at cruise speed
    assert trace.status(f"{ROOT}/log", 1) == "SUCCESS"
    assert trace.status(f"{LAP}/side_a/sequence/drive", 1) == "RUNNING"
    first_tick, first = next(trace.events("hal"))
    assert first_tick == 1 and (first["linear"], first["angular"]) == (0.5, 0.0)
    assert [e["message"] for _, e in trace.events("log")] == ["driving 2 lap(s) of a 1.5 m square",
                                                              "back at the start"]

    # each side: drive 1.5 m, then turn; the sides follow one another, twice round
    done = [t for t in range(1, trace.last_tick + 1)
            for side in "abcd" if trace.at(t).get("status", {}).get(f"{LAP}/side_{side}/sequence/turn") == "SUCCESS"]
    assert len(done) == 8 and done == sorted(done)
    drive_done = trace.first_tick(path=f"{LAP}/side_a/sequence/drive", status="SUCCESS")
    assert abs(trace.blackboard("/side_a/travelled", drive_done) - 1.5) <= 0.01
    turn_start = drive_done
    assert trace.status(f"{LAP}/side_a/sequence/turn", turn_start) == "RUNNING"
    # while turning, the base is asked to rotate in place
    turning = [e for t, e in trace.events("hal") if drive_done <= t < done[0]]
    assert turning and all(e["linear"] == 0.0 for e in turning) and any(e["angular"] > 0 for e in turning)

    # the repeat succeeds with the eighth corner; then the stop waits for the base to stand still
    laps_done = trace.first_tick(path=f"{ROOT}/laps", status="SUCCESS")
    assert laps_done == done[-1]
    assert set(trace.history(f"{ROOT}/laps")[: laps_done - 1]) == {"RUNNING"}
    assert trace.first_tick(path=f"{ROOT}/stop", status="SUCCESS") == trace.last_tick
    final = trace.at(trace.last_tick)
    assert final["status"]["square"] == "SUCCESS"
    assert [e["to"] for e in final["events"] if e["kind"] == "lifecycle"] == ["succeeded"]

    # and the robot is back near where it started, standing still. It measures its sides and
    # corners by odometry, which drifts, so the true square closes only to within a few cm.
    truth = runner.backend.world.robot_poses["bwibot"]
    assert math.hypot(truth.x - 23.0, truth.y - 10.5) < 0.3
    odom = runner.robots[0].base.odometry()
    assert abs(odom.velocity.linear) < 1e-6 and abs(odom.velocity.angular) < 1e-6

    # the trace alone tells where the robot believed it was: it left the start 1.5 m east, then
    # north, west and south, and came back near where it set off
    poses = [(t, record["poses"]["bwibot"]) for t in range(1, trace.last_tick + 1)
             if "bwibot" in (record := trace.at(t)).get("poses", {})]
    assert poses[0][0] == 1 and all(p[3] == "1" for _, p in poses)
    xs, ys = [p[0] for _, p in poses], [p[1] for _, p in poses]
    assert 24.3 < max(xs) < 24.7 and 11.8 < max(ys) < 12.2 and min(xs) > 22.7 and min(ys) > 10.2
    assert math.hypot(xs[-1] - 23.0, ys[-1] - 10.5) < 0.3
    believed = runner.robots[0].navigator.pose()
    assert poses[-1][1][:2] == [round(believed.x, 3), round(believed.y, 3)]
