"""An outcome says what happened: a mission that did only part of its job ends `partial` (exit 3)
with what it left undone and why; a robot nobody placed starts somewhere sensible and says where."""

import json

from app.cli import main
from app.run.mission import load_mission
from app.run.runner import Runner
from world.loader import load_building

PATROL_LOCKED = """mission: patrol_locked
knowledge: {{locked: [d1_101]}}
world: {{closed: [d1_101]}}
tree: {tree}
params: {{targets: [d1_102, l1_101, d1_103]}}
limits: {{seconds: 900}}
"""


def test_a_patrol_that_skips_a_stop_ends_partial_naming_it(repo, write, capsys):
    mission = write("patrol.yaml", PATROL_LOCKED.format(tree=repo / "trees" / "patrol.yaml"))
    runner = Runner(load_mission(mission))
    result = runner.run()
    assert result.outcome == "partial" and result.exit_code == 3
    assert result.reason.startswith("visited 2 of 3 stops; skipped l1_101 (")
    (_, done), = result.trace.events("patrol_done")
    assert done["visits"] == 2 and done["stops"] == 3 and done["skipped"] == ["l1_101"]
    assert [e["to"] for _, e in result.trace.events("lifecycle")][-1] == "partial"
    assert main(["run", str(mission), "--summary", "json"]) == 3
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "partial" and summary["patrol"].startswith(
        "visited 2 of 3 stops (skipped l1_101); round planned ")


def test_a_patrol_that_reaches_no_stop_in_a_whole_round_stops_and_fails_saying_why(repo, write):
    mission = write("patrol.yaml", PATROL_LOCKED.format(tree=repo / "trees" / "patrol.yaml").replace(
        "[d1_102, l1_101, d1_103]", "[l1_101]").replace("900", "7200").replace(
        "params: {", "params: {rounds: 0, for_seconds: 3600, "))
    result = Runner(load_mission(mission)).run()
    assert result.outcome == "failed" and result.time < 900  # not round after round for the hour asked
    assert [e["target"] for _, e in result.trace.events("skipped")] == ["l1_101"]
    (_, stopped), = result.trace.events("patrol_stopped")
    assert stopped["reason"].startswith("stopped: none of the 1 stops could be reached, one after another (the last:")


def test_a_patrol_that_visits_everything_succeeds(repo, capsys):
    assert main(["run", str(repo / "missions" / "patrol.yaml"), "--set", "targets=[d1_102, d1_103]"]) == 0
    assert "patrol: visited 2 of 2 stops" in capsys.readouterr().out


def test_without_a_charger_the_robot_starts_in_the_best_connected_corridor_and_says_so(write, capsys):
    building = write("b.yaml", """building: nocharger
floors:
  "1":
    rooms:
      side: {rect: [0, 0, 4, 3], kind: corridor}
      hall: {rect: [4, 0, 16, 3], kind: corridor}
      a: {rect: [4, 3, 8, 7]}
      b: {rect: [8, 3, 12, 7]}
      c: {rect: [12, 3, 16, 7]}
    doors:
      d_side: {between: [side, hall], at: [4, 1.5]}
      d_a: {between: [a, hall], at: [6, 3]}
      d_b: {between: [b, hall], at: [10, 3]}
      d_c: {between: [c, hall], at: [14, 3]}
""")
    assert load_building(building).main_location() == "hall"  # four doors, where 'side' has one
    mission = write("m.yaml", f"building: {building}\ntree: t.yaml\n")
    write("t.yaml", "root:\n  wait: {seconds: 0.5}\n")
    assert main(["run", str(mission)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "start: nocharger has no charger: starting in hall, its best-connected corridor" in out
