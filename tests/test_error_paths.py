"""The error paths a user can meet, each with its exit code and a message, never a traceback:
an exception in a tick (exit 1, the robot stopped), --gui without a display (exit 2), a missing or
corrupt trace for replay (exit 2), a planner out of time (its reason), and the summary's figures by value."""

import json

import pytest
from py_trees.common import Status

from app.cli import main
from skills.base import Skill
from world.knowledge import KnowledgeBase
from world.loader import load_building
from world.planner import Planner


class RaiseOnThird(Skill, tag="test_raise_on_third"):
    """Drive, then raise on the third tick (a bug in a skill)."""

    INPUT_PORTS: dict = {}
    OUTPUT_PORTS: dict = {}

    def initialise(self) -> None:
        self.ticks = 0

    def update(self) -> Status:
        from hal.interfaces import Velocity

        self.ticks += 1
        self.context.require_robot(self.TAG).base.set_velocity(Velocity(0.3, 0.0))
        if self.ticks == 3:
            raise RuntimeError("the gripper driver fell over")
        return Status.RUNNING


def test_an_exception_in_a_tick_stops_the_robot_and_exits_1(write, capsys):
    write("t.yaml", "root:\n  test_raise_on_third: {}\n")
    mission = write("m.yaml", "tree: t.yaml\n")
    trace = mission.parent / "t.jsonl"
    assert main(["run", str(mission), "--trace", str(trace)]) == 1
    err = capsys.readouterr().err
    assert "mission aborted at tick 3: RuntimeError: the gripper driver fell over (the robot was stopped)" in err
    assert "Traceback" not in err
    last = json.loads(trace.read_text().splitlines()[-1])
    assert {"kind": "hal", "robot": "bwibot", "command": "velocity", "linear": 0.0, "angular": 0.0} in last["events"]


def test_gui_without_a_display_is_bad_input(repo, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["run", str(repo / "missions" / "square.yaml"), "--gui"]) == 2
    assert "--gui needs a display (DISPLAY is not set); run without --gui" in capsys.readouterr().err


def test_replay_of_a_missing_or_corrupt_trace(tmp_path, capsys):
    assert main(["replay", str(tmp_path / "none.jsonl")]) == 2
    assert "none.jsonl:1:1: file not found" in capsys.readouterr().err
    (tmp_path / "bad.jsonl").write_text('{"tick": 0}\nnot json at all\n')
    assert main(["replay", str(tmp_path / "bad.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "bad.jsonl:1:1: not a bwibots trace" in err and "Traceback" not in err


def test_a_planner_out_of_time_says_so():
    building = load_building("default")
    planner = Planner(building, KnowledgeBase.from_building(building, "l1_lab"), time_limit=0.0)
    plan = planner.plan("mailcollected(carol)")
    assert not plan.found and plan.reason.startswith("no plan found within the planner's budget (0 s, ")


def test_the_summary_figures_by_value(repo, capsys):
    assert main(["run", str(repo / "missions" / "delivery.yaml"), "--summary", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["ticks"] == 488 and data["mission_seconds"] == pytest.approx(48.8)
    assert data["distance_m"] == pytest.approx(27.0, abs=0.5)  # lab to alice's office along the corridor
    assert len(data["actions"]) == 5 and data["replans"] == 0 and len(data["questions"]) == 1


NOBODY_AT_THE_DOOR = """mission: door_nobody_opens
knowledge: {{holding: [coffee]}}
world: {{closed: [d1_101], people: {{alice: l2_201}}}}   # her door is shut, and she is upstairs
tree: {tree}
params: {{person: alice, item: coffee, max_failures: 2}}
limits: {{seconds: 600}}
"""


def test_a_closed_door_nobody_opens_fails_the_delivery_with_the_reason(repo, write, capsys):
    mission = write("m.yaml", NOBODY_AT_THE_DOOR.format(tree=repo / "trees" / "deliver.yaml"))
    assert main(["run", str(mission), "--summary", "json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["outcome"] == "failed"
    # bob, across the corridor, hears the robot ask but his door is too far from d1_101 to go over.
    assert data["reason"] == "tree failed: 2 failures in a row, the last: nobody could open d1_101"
    assert data["actions"] == ["approach(d1_lab)", "gothrough(d1_lab)", "approach(d1_101)"]
    assert [f["what"] for f in data["failed"]] == ["opendoor(d1_101)", "opendoor(d1_101)", "goal served(alice,coffee)"]
    assert data["questions"] and all(q["answer"] == "no" and q["by"] == "bob" for q in data["questions"])
