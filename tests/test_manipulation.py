"""Scenario: the arm's skills in a mission run headless from YAML, checked tick by tick: explore a mug
with every behaviour, grasp, lift and place it; a crate out of reach fails with the reason."""

from __future__ import annotations

from pathlib import Path

from app.run.mission import load_mission
from app.run.runner import Runner

LAB = Path(__file__).parent / "contract" / "lab.yaml"
TREE = """tree: handle
params:
  far: {type: str, doc: an object out of reach}
root:
  sequence:
    children:
      - explore_object: {object: o1_mug, features: "{mug}"}
      - grasp: {object: o1_mug}
      - lift: {}
      - place: {}
      - grasp: {name: crate, object: "${far}"}
"""


def run(tmp_path: Path, far: str):
    (tmp_path / "handle.yaml").write_text(TREE)
    (tmp_path / "mission.yaml").write_text(f"""mission: handle
building: {LAB}
robots:
  - {{name: bwibot, start: {{x: 9.0, y: 5.0, theta: 0.0, floor: "1"}}}}
tree: handle.yaml
params: {{far: {far}}}
seed: 3
limits: {{seconds: 120}}
""")
    return Runner(load_mission(tmp_path / "mission.yaml")).run()


def test_explore_grasp_lift_place_then_a_crate_out_of_reach(tmp_path):
    result = run(tmp_path, "o1_crate")
    trace = result.trace
    commands = [(t, e["command"]) for t, e in trace.events("hal") if e.get("command", "").startswith("arm_")]
    assert [c for _, c in commands] == ["arm_reach", "arm_grasp", "arm_lift", "arm_hold", "arm_lower", "arm_drop",
                                        "arm_push", "arm_press", "arm_reach", "arm_grasp", "arm_lift", "arm_lower",
                                        "arm_release", "arm_reach"]
    assert [t for t, _ in commands] == sorted(t for t, _ in commands)
    # each behaviour takes its simulated time: the exploration runs over many ticks, one request at a time
    explore = "handle/explore_object"
    done = trace.first_tick(path=explore, status="SUCCESS")
    assert done > commands[7][0] > commands[0][0] + 10
    assert set(trace.history(explore)[commands[0][0] - 1:done - 1]) == {"RUNNING"}
    (_, explored), = trace.events("explored")
    assert explored["object"] == "o1_mug" and explored["skipped"] == [] and len(explored["contexts"]) == 17
    assert trace.status("handle/lift", trace.last_tick) == "SUCCESS"
    assert trace.status("handle/place", trace.last_tick) == "SUCCESS"
    failed = [e for _, e in trace.events("failed") if e.get("skill") == "grasp"]
    assert failed and failed[0]["reason"] == "o1_crate is out of reach"
    assert trace.status("handle/crate", trace.last_tick) == "FAILURE"
    assert result.outcome == "failed"
