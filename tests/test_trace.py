"""The trace file format and the Trace query API."""

import json

import pytest

from app.run.runner import Runner
from app.run.trace import Trace
from app.testing import run_tree, tree_mission

TREE = """
root:
  sequence:
    - set: {value: 1, output: "{x}"}
    - scripted: {name: work, statuses: [running, running, success]}
    - set: {name: again, value: 2, output: "{x}"}
"""


def test_records_hold_only_what_changed(tmp_path):
    path = tmp_path / "t.jsonl"
    with open(path, "w") as f:
        Runner(tree_mission(TREE, robot=False), trace_stream=f, keep_trace=False).run()
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r["tick"] for r in lines] == [0, 1, 2, 3]
    assert lines[0]["tree"][0] == {"path": "sequence", "kind": "sequence",
                                   "args": {"memory": True, "restart_on_failure": True}}
    assert lines[0]["format"] == "bwi-trace/1"
    assert lines[1]["status"]["sequence/set"] == "SUCCESS" and lines[1]["blackboard"]["/x"] == 1
    walking = lines[2].pop("people")  # dan walks his route: only he is recorded, as he moved
    assert list(walking) == ["dan"] and "people" not in lines[3] or list(lines[3]["people"]) == ["dan"]
    assert lines[2] == {"tick": 2, "time": 0.2, "blackboard": {"/_nodes/sequence/work/ticks": 2}}
    assert lines[3]["blackboard"]["/x"] == 2 and lines[3]["time"] == 0.3
    assert Trace.load(path).records[3] == lines[3]


def test_query_api():
    trace = run_tree(TREE, robot=False)
    assert trace.status("sequence/work", 0) == "INVALID"
    assert trace.status("sequence/work", 2) == "RUNNING"
    assert trace.history("sequence/work") == ["RUNNING", "RUNNING", "SUCCESS"]
    assert trace.statuses(3)["sequence/again"] == "SUCCESS"
    assert trace.first_tick(path="sequence/again", status="SUCCESS") == 3
    assert trace.first_tick(lambda r: r.get("blackboard", {}).get("/x") == 2) == 3
    assert trace.blackboard("/x", 2) == 1 and trace.blackboard("/x", 3) == 2
    assert [e["to"] for _, e in trace.events("lifecycle")] == ["running", "succeeded"]
    assert trace.outcome == "succeeded" and trace.plans() == []
    with pytest.raises(KeyError):
        trace.status("sequence/nope", 1)
    with pytest.raises(IndexError):
        trace.at(99)
