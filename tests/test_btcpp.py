"""BehaviorTree.CPP v4 XML: our trees written as it, loaded and ticked by the real BT.CPP and read
back, missions run from it with the traces of their YAML twins, and trees written the way BT.CPP
users write them, ticked one by one."""

import io
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from app.run.mission import load_mission
from app.run.runner import Runner
from app.testing import run_tree
from app.trees.btcpp.to_yaml import xml_to_yaml
from app.trees.btcpp.writer import skills_model, tree_to_xml
from app.trees.loader import load_tree
from skills.base import skill_types
from tests.real_btcpp import run_btcpp
from world.diagnostics import LoadError

REPO = Path(__file__).parents[1]
TREES = sorted((REPO / "trees").glob("*.yaml"))


def mission_values() -> dict[str, dict]:
    """Each tree's parameter values where BT.CPP runs it alone: those of the mission that runs it, and
    for the two trees only other trees call, a value for their one required parameter."""
    values = {"go_to_location": {"location": "l3_414b"}, "plan_and_execute": {"goal": "loc(l3_414b)"}}
    for mission in (REPO / "missions").glob("*.yaml"):
        data = yaml.safe_load(mission.read_text())
        values[Path(data["tree"]).stem] = data.get("params") or {}
    return values


def shape(tree):
    """What the builder reads: every node's path, type, namespace and arguments, and the parameters."""
    nodes = [(n.path, n.kind, n.namespace, {k: repr(v) for k, v in n.args.items()}) for n in tree.root.walk()]
    return nodes, tree.params


@pytest.mark.parametrize("source", TREES, ids=[t.stem for t in TREES])
def test_every_tree_goes_to_xml_and_back_to_yaml_unchanged(source, tmp_path):
    xml = tmp_path / f"{source.stem}.xml"
    xml.write_text(tree_to_xml(source))
    original = shape(load_tree(source, placeholders=True))
    assert shape(load_tree(xml, placeholders=True)) == original
    files = xml_to_yaml(xml)
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    assert shape(load_tree(tmp_path / next(iter(files)), placeholders=True)) == original


def test_the_xml_declares_every_skill_with_its_ports(repo):
    text = tree_to_xml(repo / "trees/deliver.yaml")
    model = re.search(r'<Action ID="ExecutePlan">(.*?)</Action>', text, re.S).group(1)
    assert '<input_port name="goal" type="std::string">what the plan is for</input_port>' in model
    assert '<input_port name="max_failures" type="int" default="3">' in model
    assert '<output_port name="done" type="std::vector&lt;std::string&gt;">' in model
    assert '<SubTree ID="mind_people" model="{activity_model}" />' in text  # a parameter remapped to the caller's
    assert '<MissionTimeout seconds="{time_allowed}">' in text  # seconds from a parameter: ours, declared
    assert '<input_port name="person" type="person">whom to bring the item to</input_port>' in text
    palette = skills_model()
    assert palette.count("<Action ID=") + palette.count("<Condition ID=") == len(skill_types()) - 2  # Always*
    assert '<Condition ID="Check">' in palette and '<Decorator ID="Guard">' in palette


@pytest.mark.needs("btcpp")
@pytest.mark.parametrize("source", TREES, ids=[t.stem for t in TREES])
def test_the_real_btcpp_loads_and_ticks_every_tree_from_its_main_tree(source, tmp_path):
    """Each skill registered from the model we write (ports, types, defaults), every leaf RUNNING then
    SUCCESS: the tree loads, each node finds every input it reads, and the tree ends in SUCCESS."""
    xml = tmp_path / f"{source.stem}.xml"
    xml.write_text(tree_to_xml(source, mission_values().get(source.stem)))
    run = run_btcpp(xml, ticks=400)
    assert run.refused == "" and run.error == ""
    assert run.read_errors == []
    assert run.statuses[-1] == "SUCCESS" and set(run.statuses[:-1]) <= {"RUNNING"}


@pytest.mark.needs("btcpp")
def test_in_the_real_btcpp_a_mission_s_parameters_reach_the_nodes_and_the_defaults_the_rest(repo, tmp_path):
    xml = tmp_path / "square.xml"
    xml.write_text(tree_to_xml(repo / "trees/square.yaml", {"side": 1.5, "laps": 2}))
    run = run_btcpp(xml, ticks=400)
    reads = [(r["node"].split("/")[-1].split("::")[0], r["port"], r.get("value")) for t in run.ticks for r in t.reads]
    drives = [value for node, port, value in reads if node == "Drive" and port == "distance"]
    assert drives == ["1.500000"] * 16  # 2 laps of 4 sides, read as it starts and as it ends: the mission's side
    assert {value for node, port, value in reads if node == "Turn" and port == "degrees"} == {"90.000000"}
    assert ("MissionTimeout", "seconds", "120.000000") in reads  # the tree's default
    assert run.statuses[-1] == "SUCCESS"


@pytest.mark.needs("btcpp")
def test_what_the_real_btcpp_refuses_our_reader_refuses_too(tmp_path):
    bad = {"a decorator without its port": '<Timeout seconds="3"><AlwaysSuccess/></Timeout>',
           "an unknown node": "<Mystery/>",
           "a decorator without a child": "<Inverter/>"}
    for what, body in bad.items():
        xml = tmp_path / "bad.xml"
        xml.write_text(f'<root BTCPP_format="4" main_tree_to_execute="m"><BehaviorTree ID="m"><Sequence>{body}'
                       "<AlwaysSuccess/></Sequence></BehaviorTree></root>")
        assert run_btcpp(xml).refused, what
        with pytest.raises(LoadError):
            load_tree(xml)


def _trace_text(mission_path, btcpp=None):
    stream = io.StringIO()
    result = Runner(load_mission(mission_path), trace_stream=stream, btcpp=btcpp).run()
    return stream.getvalue(), result.outcome


@pytest.mark.parametrize("name", ["square", "delivery"])
def test_a_mission_runs_from_its_xml_tree_with_the_trace_of_its_yaml_twin(repo, tmp_path, name):
    mission = repo / "missions" / f"{name}.yaml"
    text = mission.read_text()
    tree = re.search(r"^tree: (.*)$", text, re.M).group(1)
    xml = tmp_path / f"{Path(tree).stem}.xml"
    xml.write_text(tree_to_xml(mission.parent / tree))
    twin = tmp_path / "missions" / mission.name
    twin.parent.mkdir()
    twin.write_text(text.replace(f"tree: {tree}", f"tree: {xml}"))
    ours, outcome = _trace_text(mission, btcpp=True)  # a tree read from XML ticks as BT.CPP's
    theirs, twin_outcome = _trace_text(twin)
    assert outcome == twin_outcome == "succeeded"
    assert theirs == ours  # byte for byte


def test_the_square_ticks_as_long_under_btcpp_s_rules_as_under_py_trees(repo):
    """The one difference: BT.CPP's Repeat starts the next lap in the tick the last one ended in."""
    py_trees_trace, _ = _trace_text(repo / "missions/square.yaml", btcpp=False)
    btcpp_trace, _ = _trace_text(repo / "missions/square.yaml", btcpp=True)
    assert len(py_trees_trace.splitlines()) == len(btcpp_trace.splitlines())
    # the last pose each recorded (a record carries poses only when something moved)
    ends = [next(r["poses"]["bwibot"] for r in map(json.loads, reversed(t.splitlines())) if "poses" in r)
            for t in (py_trees_trace, btcpp_trace)]
    assert abs(ends[0][0] - ends[1][0]) < 0.02 and abs(ends[0][1] - ends[1][1]) < 0.02


def test_bwi_validate_and_convert_take_xml(repo, tmp_path):
    out = tmp_path / "square.xml"
    bwi = [sys.executable, "-m", "app"]
    done = subprocess.run([*bwi, "convert", "trees/square.yaml", "--to", "xml", "-o", str(out)], cwd=repo,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    back = tmp_path / "yaml" / "square.yaml"
    done = subprocess.run([*bwi, "convert", str(out), "--to", "yaml", "-o", str(back)], capture_output=True,
                          text=True, cwd=repo)
    assert done.returncode == 0 and "drive_side.yaml beside it" in done.stdout
    done = subprocess.run([*bwi, "validate", str(out), str(back.parent)], capture_output=True, text=True, cwd=repo)
    assert done.returncode == 0 and "3 file(s) OK" in done.stdout, done.stderr


MAIN = """<?xml version="1.0"?>
<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="errand.xml"/>
  <BehaviorTree ID="Main">
    <ReactiveFallback name="unless stopped">
      <Check input="{@stop_now}" op="==" value="true"/>
      <Sequence>
        <SetBlackboard value="ready" output_key="word"/>
        <SubTree ID="Errand" name="errand" attempts="3" result="{=}"/>
        <Check name="errand done" input="{result}" value="done"/>
      </Sequence>
    </ReactiveFallback>
  </BehaviorTree>
</root>
"""
ERRAND = """<root BTCPP_format="4">
  <BehaviorTree ID="Errand">
    <RetryUntilSuccessful num_attempts="{attempts}">
      <Sequence>
        <Scripted name="flaky" statuses="failure;success"/>
        <SubTree ID="Step" _autoremap="true"/>
      </Sequence>
    </RetryUntilSuccessful>
  </BehaviorTree>
  <BehaviorTree ID="Step">
    <Timeout msec="1000">
      <Sequence>
        <Sleep msec="300"/>
        <SetBlackboard value="done" output_key="{result}"/>
        <SetBlackboard value="yes" output_key="{note}"/>
      </Sequence>
    </Timeout>
  </BehaviorTree>
  <TreeNodesModel>
    <SubTree ID="Errand">
      <input_port name="attempts" type="int">tries allowed</input_port>
      <output_port name="result" type="std::string"/>
    </SubTree>
  </TreeNodesModel>
</root>
"""


def test_a_bt_cpp_tree_with_included_subtrees_remapping_retries_and_a_timeout_ticks_as_written(tmp_path):
    (tmp_path / "errand.xml").write_text(ERRAND)
    (tmp_path / "main.xml").write_text(MAIN)
    tree = load_tree(tmp_path / "main.xml")
    paths = {n.path: n for n in tree.root.walk()}
    root = "unless_stopped"
    errand = f"{root}/sequence/errand"
    step = f"{errand}/retry/sequence/Step"
    assert paths[root].kind == "selector" and paths[root].args == {"memory": False}
    assert paths[f"{errand}/retry"].args == {"times": 3}  # the literal remapped into the subtree's port
    assert paths[f"{step}/timeout"].args == {"seconds": 1.0}
    assert paths[f"{step}/timeout/sequence/wait"].args == {"seconds": 0.3}
    assert paths[f"{errand}/retry/sequence/Step"].namespace == "/errand/Step"

    trace = run_tree(tmp_path / "main.xml", rate=10.0, blackboard={"/stop_now": False})
    # tick 1: the reactive fallback's check fails (no stop_now), the word is set, the first try fails; BT.CPP's
    # retry asks to be woken, so the tree is ticked again at once (check, then the second try) in the same tick
    assert trace.status(f"{root}/check", 1) == "FAILURE"
    assert trace.blackboard("/word", 1) == "ready"
    assert trace.history(f"{errand}/retry/sequence/flaky")[:2] == ["SUCCESS", "SUCCESS"]
    # the second try reaches the step in tick 1, which sleeps 0.3 s under its 1 s timeout
    assert trace.status(f"{step}/timeout/sequence/wait", 1) == "RUNNING"
    done = trace.first_tick(path=f"{step}/timeout", status="SUCCESS")
    assert done == 4 and trace.status(f"{root}/check", done) == "FAILURE"  # re-checked every tick
    # the step wrote `result` through Errand's remapped port into the main tree's own `result` ...
    assert trace.blackboard("/result", done) == "done"
    # ... and `note`, autoremapped one level only, into Errand's own blackboard: Main does not remap it
    assert trace.blackboard("/errand/note", done) == "yes" and trace.blackboard("/note", done) is None
    assert trace.status(f"{root}/sequence/errand_done", done) == "SUCCESS"
    assert trace.status(root, done) == "SUCCESS" and trace.last_tick == done


def _ticks(xml_body, tmp_path, ticks):
    (tmp_path / "t.xml").write_text(f'<root BTCPP_format="4"><BehaviorTree ID="t">{xml_body}</BehaviorTree></root>')
    return run_tree(tmp_path / "t.xml", ticks)


def test_sequence_with_memory_resumes_at_the_child_that_failed(tmp_path):
    body = ('<KeepRunningUntilFailure><ForceSuccess><SequenceWithMemory>'
            '<Scripted name="a" statuses="success"/><Scripted name="b" statuses="failure;success"/>'
            '</SequenceWithMemory></ForceSuccess></KeepRunningUntilFailure>')
    trace = _ticks(body, tmp_path, 3)
    seq = "t/force_success/sequence"
    assert trace.blackboard("/_nodes/t/force_success/sequence/a/ticks", 3) == 2  # not again after b failed
    assert [trace.status(f"{seq}/b", t) for t in (1, 2)] == ["FAILURE", "SUCCESS"]
    plain = _ticks(body.replace("SequenceWithMemory", "Sequence"), tmp_path, 3)
    assert plain.blackboard("/_nodes/t/force_success/sequence/a/ticks", 3) == 3  # a plain Sequence starts over


def test_delay_waits_on_the_mission_clock_before_its_child(tmp_path):
    trace = _ticks('<Delay delay_msec="250"><AlwaysSuccess/></Delay>', tmp_path, 5)
    # 0.1 s a tick: 0.25 s after the first tick, the fourth ticks the child
    assert trace.history("t")[:4] == ["RUNNING", "RUNNING", "RUNNING", "SUCCESS"]
    assert trace.history("t/succeed")[:4] == ["INVALID", "INVALID", "INVALID", "SUCCESS"]


def test_while_becomes_a_condition_checked_every_tick(tmp_path):
    tree = '<Wait seconds="5" _while="!lost"/>'
    (tmp_path / "t.xml").write_text(f'<root BTCPP_format="4"><BehaviorTree ID="t">{tree}</BehaviorTree></root>')
    spec = load_tree(tmp_path / "t.xml")
    assert spec.root.kind == "conditions" and repr(spec.root.args["while"]) == "!lost"
    assert spec.root.children[0].kind == "wait"
    trace = run_tree(tmp_path / "t.xml", 3, blackboard={"/lost": False})
    assert trace.history("t")[:3] == ["RUNNING"] * 3


def test_a_parallel_that_counts_succeeds_at_its_count_and_stops_the_rest(tmp_path):
    kids = ('<Scripted name="a" statuses="success"/><Scripted name="b" statuses="running"/>'
            '<Scripted name="c" statuses="running;success"/>')
    spec = _ticks(f'<Parallel success_count="2" failure_count="2">{kids}</Parallel>', tmp_path, 0)
    assert spec.header["tree"][0]["args"]["policy"] == "count"
    trace = _ticks(f'<Parallel success_count="2" failure_count="2">{kids}</Parallel>', tmp_path, 3)
    assert trace.history("t")[:2] == ["RUNNING", "SUCCESS"]  # a at tick 1, c at tick 2
    assert trace.status("t/b", 2) == "INVALID"  # still running when the count was reached: stopped
    # the first failure is enough with failure_count 1, and the children after it are not ticked that tick
    failing = _ticks('<Parallel success_count="-1"><Scripted name="a" statuses="failure"/>'
                     '<Scripted name="b" statuses="running"/><Scripted name="c" statuses="running"/></Parallel>',
                     tmp_path, 1)
    assert failing.status("t", 1) == "FAILURE" and failing.history("t/b") == ["INVALID"]
