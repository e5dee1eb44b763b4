"""The tick loop: lifecycle in the trace, limits, determinism, and stopping the robot on errors."""

import pytest
from py_trees.common import Status

from app.run.mission import Limits
from app.run.runner import MissionAborted, Runner
from app.testing import run_mission, tree_mission
from skills.base import Skill
from skills.ports import PortInformation


class Explode(Skill, tag="test_explode"):
    """Drive forward, then raise on the third tick (test skill)."""

    INPUT_PORTS: dict = {}
    OUTPUT_PORTS: dict = {}

    def initialise(self) -> None:
        self.count = 0

    def update(self) -> Status:
        from hal.interfaces import Velocity

        self.count += 1
        self.context.robot.base.set_velocity(Velocity(0.5, 0.0))
        if self.count == 3:
            raise RuntimeError("sensor cable cut")
        return Status.RUNNING


class Interrupt(Skill, tag="test_interrupt"):
    """Drive forward, then act as if Ctrl-C was pressed (test skill)."""

    INPUT_PORTS = {"at": PortInformation(int, default_value=2)}
    OUTPUT_PORTS: dict = {}

    def update(self) -> Status:
        from hal.interfaces import Velocity

        self.context.robot.base.set_velocity(Velocity(0.5, 0.0))
        if self.context.clock.now() >= self.get_input("at") / 10 - 1e-9:
            raise KeyboardInterrupt
        return Status.RUNNING


def test_lifecycle_transitions_are_in_the_trace():
    result = Runner(tree_mission("root:\n  wait: {seconds: 0.2}\n")).run()
    assert result.outcome == "succeeded" and result.exit_code == 0
    lifecycle = [(tick, e["trigger"], e["to"]) for tick, e in result.trace.events("lifecycle")]
    # the first tick is at t=0.1, so a 0.2 s wait that starts there ends at tick 3
    assert lifecycle == [(0, "start", "running"), (3, "succeed", "succeeded")]


def test_failure_and_limits():
    failed = Runner(tree_mission("root:\n  fail: {}\n")).run()
    assert (failed.outcome, failed.reason, failed.exit_code) == ("failed", "tree failed", 1)
    by_ticks = Runner(tree_mission("root:\n  running: {}\n", limits=Limits(ticks=5))).run()
    assert (by_ticks.outcome, by_ticks.reason, by_ticks.ticks) == ("failed", "limit reached: ticks", 5)
    by_time = Runner(tree_mission("root:\n  running: {}\n", limits=Limits(seconds=2.0))).run()
    assert (by_time.reason, by_time.ticks, by_time.time) == ("limit reached: seconds", 20, 2.0)
    assert by_time.trace.status("running", 20) == "INVALID"  # the running node was stopped


def test_an_exception_stops_the_robot_before_it_propagates():
    runner = Runner(tree_mission("root:\n  test_explode: {}\n"))
    with pytest.raises(MissionAborted) as err:
        runner.run()
    assert "sensor cable cut" in str(err.value)
    assert err.value.result.outcome == "aborted"
    trace = err.value.result.trace
    commands = [(tick, e["linear"]) for tick, e in trace.events("hal")]
    assert commands == [(1, 0.5), (3, 0.0)]  # the stop is sent in the tick that failed
    (abort,) = [e for _, e in trace.events("lifecycle") if e["trigger"] == "abort"]
    assert abort["reason"] == "RuntimeError: sensor cable cut"


def test_interrupt_stops_the_robot_and_aborts():
    runner = Runner(tree_mission("root:\n  test_interrupt: {at: 3}\n"))
    with pytest.raises(KeyboardInterrupt):
        runner.run()
    assert runner.lifecycle.state == "aborted" and runner.lifecycle.reason == "interrupted"
    assert runner.robots[0].base.odometry().velocity.linear > 0  # still moving: the command is what stops it
    assert [e["linear"] for _, e in runner.result().trace.events("hal")] == [0.5, 0.0]


def test_pause_holds_the_tree_and_the_robot():
    runner = Runner(tree_mission("root:\n  wait: {seconds: 1.0}\n"))
    runner.tick()
    runner.pause()
    for _ in range(5):
        runner.tick()
    assert runner.root.status == Status.RUNNING
    runner.resume()
    result = runner.run()
    assert result.outcome == "succeeded" and result.ticks == 11  # time went on while paused
    triggers = [e["trigger"] for _, e in result.trace.events("lifecycle")]
    assert triggers == ["start", "pause", "resume", "succeed"]


def test_same_mission_and_seed_give_the_same_trace(repo, tmp_path):
    traces = []
    for i in range(2):
        path = tmp_path / f"{i}.jsonl"
        with open(path, "w") as f:
            from app.run.mission import load_mission

            Runner(load_mission(repo / "missions/square.yaml", seed=7), trace_stream=f).run()
        traces.append(path.read_bytes())
    assert traces[0] == traces[1] and len(traces[0]) > 1000


def test_time_is_exact_on_the_simulated_clock():
    result = run_mission_like("root:\n  wait: {seconds: 100.0}\n")
    assert result.ticks == 1001 and result.time == 100.1  # started at t=0.1
    assert result.trace.at(1000)["time"] == 100.0


def run_mission_like(tree: str):
    return Runner(tree_mission(tree)).run()


def test_run_mission_helper_ticks_a_given_number(repo):
    result = run_mission(repo / "missions/square.yaml", ticks=10)
    assert result.outcome == "running" and result.ticks == 10


def test_two_runs_ticked_in_turn_in_one_process_each_give_the_trace_they_give_alone(repo):
    """py_trees' blackboard is one per process: each runner keeps its own keys (a fleet's robots)."""
    import io

    from app.run.mission import load_mission

    def run(*runners):
        while not all(r.lifecycle.finished for r in runners):
            for r in runners:
                if not r.lifecycle.finished:
                    r.tick()

    def make(mission: str, **overrides):
        stream = io.StringIO()
        runner = Runner(load_mission(repo / "missions" / mission, overrides), trace_stream=stream, keep_trace=False)
        return runner, stream

    alone = []
    for mission, overrides in (("square.yaml", {}), ("square.yaml", {"side": 1.0, "laps": 1})):
        runner, stream = make(mission, **overrides)
        run(runner)
        runner.backend.close()
        alone.append(stream.getvalue())
    assert all('"/side_a/travelled":' in trace for trace in alone)  # both write the same keys
    big, big_trace = make("square.yaml")
    small, small_trace = make("square.yaml", side=1.0, laps=1)  # the same keys, other values
    run(big, small)  # one tick of each in turn, on one thread
    for r in (big, small):
        r.backend.close()
    assert big_trace.getvalue() == alone[0] and small_trace.getvalue() == alone[1]
