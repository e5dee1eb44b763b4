"""Bad BT.CPP XML: every mistake is an error at the file, line and column, exit 2, never a traceback;
and generated or mutated XML never makes the reader raise anything but LoadError."""

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from app.trees.btcpp.writer import tree_to_xml
from app.trees.loader import load_tree
from skills.base import skill_types
from world.diagnostics import LoadError

REPO = Path(__file__).resolve().parents[1]


def errors(tmp_path: Path, text: str, name: str = "t.xml") -> list[str]:
    (tmp_path / name).write_text(text)
    with pytest.raises(LoadError) as caught:
        load_tree(tmp_path / name)
    return [f"{Path(d.path).name}:{d.line}:{d.col}: {d.message}" for d in caught.value.diagnostics]


def tree(body: str, *, head: str = 'BTCPP_format="4"', more: str = "") -> str:
    return f'<root {head}>\n  <BehaviorTree ID="t">\n    {body}\n  </BehaviorTree>\n{more}</root>\n'


def test_malformed_xml_is_reported_where_the_parser_stopped(tmp_path):
    assert errors(tmp_path, tree("<Sequence><Say text='hi'></Sequence>")) == [
        "t.xml:3:32: XML syntax error: mismatched tag"]
    assert errors(tmp_path, "") == ["t.xml:1:1: XML syntax error: no element found"]
    (found,) = errors(tmp_path, '<!DOCTYPE r [<!ENTITY x "y">]><root BTCPP_format="4"/>')
    assert "document type declaration" in found


def test_the_root_must_say_which_tree_runs_when_it_has_several(tmp_path):
    assert errors(tmp_path, '<Root BTCPP_format="4"/>') == ["t.xml:1:1: The XML must have a root node called <root>"]
    two = tree("<AlwaysSuccess/>", more='  <BehaviorTree ID="u">\n    <AlwaysFailure/>\n  </BehaviorTree>\n')
    assert errors(tmp_path, two) == ["t.xml:1:1: t.xml has 2 trees and no main_tree_to_execute: pick one with "
                                     "t.xml#ID or --tree ID (t, u)"]
    assert errors(tmp_path, tree("<AlwaysSuccess/>", head='BTCPP_format="4" main_tree_to_execute="T"')) == [
        "t.xml:1:24: main_tree_to_execute names no tree: 'T'"]


def test_unknown_ids_and_ports_name_the_nearest_known_ones(tmp_path):
    (found,) = errors(tmp_path, tree('<Sequence>\n      <GoToLocaton location="l1_lab"/>\n    </Sequence>'))
    assert found.startswith("t.xml:4:7: unknown node ID 'GoToLocaton' (did you mean 'GoToLocation'")
    assert errors(tmp_path, tree('<Say txt="hello"/>')) == [
        "t.xml:3:5: skill 'say' needs port 'text' (what to say)",
        "t.xml:3:10: skill 'say' has no port 'txt' (did you mean 'text'?)"]
    assert errors(tmp_path, tree('<Drive distance="far"/>')) == [
        "t.xml:3:12: port 'distance' of 'drive' expects float, got str 'far'"]
    assert errors(tmp_path, tree('<Timeout seconds="2"><AlwaysSuccess/></Timeout>')) == [
        "t.xml:3:5: Timeout needs msec=\"...\"", "t.xml:3:14: Timeout has no port 'seconds' (did you mean 'msec'?)"]


def test_what_has_no_meaning_here_is_refused_with_the_reason(tmp_path):
    (script,) = errors(tmp_path, tree('<Script code="x := "/>'))
    assert script == "t.xml:3:13: 'code' of 'script' is not a script: expected an operand at the end (column 6) " \
                     "in 'x := '"
    (other,) = errors(tmp_path, tree('<ManualSelector><AlwaysSuccess/></ManualSelector>'))
    assert other.startswith("t.xml:3:5: unknown node ID 'ManualSelector': it asks an operator at a terminal")
    (parallel,) = errors(tmp_path, tree('<Parallel success_count="3"><AlwaysSuccess/><AlwaysSuccess/></Parallel>'))
    assert parallel == "t.xml:3:5: success_count 3 does not fit a parallel of 2 children (1 to 2, or -1 for all, " \
                       "-2 for all but one, ...)"
    (keyed,) = errors(tmp_path, tree('<Timeout msec="{t}"><AlwaysSuccess/></Timeout>'))
    assert "msec of Timeout must be a number of milliseconds here" in keyed
    (cond,) = errors(tmp_path, tree('<AlwaysSuccess _while="a &amp;&amp;"/>'))
    assert cond.startswith("t.xml:3:20: 'while' of 'conditions' is not a script: expected an operand")


def test_a_subtree_cycle_and_a_missing_subtree_are_located(tmp_path):
    cyclic = tree('<SubTree ID="u"/>', head='BTCPP_format="4" main_tree_to_execute="t"',
                  more='  <BehaviorTree ID="u">\n    <SubTree ID="t"/>\n  </BehaviorTree>\n')
    (found,) = errors(tmp_path, cyclic)
    assert found.startswith("t.xml:3:14: include cycle: t.xml#u -> t.xml#t -> t.xml#u")
    assert errors(tmp_path, tree('<SubTree ID="nowhere"/>')) == ["t.xml:3:14: SubTree ID 'nowhere' names no tree"]
    (missing,) = errors(tmp_path, tree("<AlwaysSuccess/>", more='  <include path="gone.xml"/>\n'))
    assert missing.startswith("t.xml:5:12: file not found:")


def test_a_mandatory_subtree_port_must_be_remapped(tmp_path):
    model = ('  <BehaviorTree ID="u">\n    <Say text="{words}"/>\n  </BehaviorTree>\n'
             '  <TreeNodesModel>\n    <SubTree ID="u"><input_port name="words"/></SubTree>\n  </TreeNodesModel>\n')
    text = tree('<SubTree ID="u"/>', head='BTCPP_format="4" main_tree_to_execute="t"', more=model)
    assert errors(tmp_path, text) == ["t.xml:3:14: tree 'u' needs parameter 'words'"]


def test_bwi_validate_and_run_exit_2_with_the_located_errors(tmp_path):
    (tmp_path / "t.xml").write_text(tree('<Say txt="hello"/>'))
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nbuilding: default\ntree: t.xml\n")
    for command in (["validate", str(tmp_path / "t.xml")], ["run", str(mission), "--quiet"],
                    ["convert", str(tmp_path / "t.xml"), "--to", "yaml"]):
        done = subprocess.run([sys.executable, "-m", "app", *command], capture_output=True, text=True, cwd=REPO)
        assert done.returncode == 2, command
        assert "t.xml:3:10: skill 'say' has no port 'txt'" in done.stderr and "Traceback" not in done.stderr


IDS = sorted({"Sequence", "ReactiveSequence", "SequenceWithMemory", "Fallback", "ReactiveFallback", "Parallel",
              "Inverter", "ForceSuccess", "ForceFailure", "RetryUntilSuccessful", "Repeat", "Timeout", "Delay",
              "KeepRunningUntilFailure", "MissionTimeout", "Guard", "SubTree", "AlwaysSuccess", "Sleep",
              "SetBlackboard", "Script", "Action", "Nope", "BehaviorTree", "root", "include", "TreeNodesModel",
              "Say", "Drive", "Scripted", "Check", "wait"})
ATTRS = ["ID", "name", "text", "msec", "num_attempts", "num_cycles", "success_count", "seconds", "distance",
         "statuses", "input", "op", "value", "_while", "_autoremap", "_skipIf", "path", "main_tree_to_execute",
         "BTCPP_format", "output_key", "x"]
VALUES = st.one_of(st.sampled_from(["4", "t", "u", "1", "-1", "0.5", "{k}", "{=}", "{@k}", "true", "a;b", "",
                                    "success;failure", "==", "k > 2", "!k", "t.xml", "[1, 2]"]), st.text(max_size=6))
WORK = Path(tempfile.mkdtemp(prefix="bwi-xml-fuzz-"))


@st.composite
def element(draw, depth=0):
    tag = draw(st.sampled_from(IDS))
    attrs = draw(st.dictionaries(st.sampled_from(ATTRS), VALUES, max_size=3))
    body = "".join(draw(st.lists(element(depth + 1), max_size=3 if depth < 3 else 0)))
    quoted = "".join(f' {k}="{v.replace("&", "&amp;").replace(chr(34), "&quot;").replace("<", "&lt;")}"'
                     for k, v in attrs.items())
    return f"<{tag}{quoted}>{body}</{tag}>"


def load_quietly(text: str) -> None:
    path = WORK / "t.xml"
    path.write_text(text, encoding="utf-8")
    try:
        load_tree(path)
    except LoadError as exc:
        assert exc.diagnostics and all(d.line >= 1 and d.col >= 1 for d in exc.diagnostics)


@settings(max_examples=300, deadline=None)
@given(st.lists(element(), min_size=1, max_size=3), st.sampled_from(['BTCPP_format="4"', 'BTCPP_format="4" '
                                                                     'main_tree_to_execute="t"', ""]))
def test_generated_xml_gives_a_tree_or_located_errors(trees, head):
    body = "".join(f'<BehaviorTree ID="{"tu"[i % 2]}">{t}</BehaviorTree>' for i, t in enumerate(trees))
    load_quietly(f"<root {head}>{body}</root>")


SHIPPED = [tree_to_xml(p) for p in sorted((REPO / "trees").glob("*.yaml"))[:6]]


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(SHIPPED), st.lists(st.tuples(st.integers(0, 10_000), st.sampled_from(
    ["", "<", ">", '"', "{", "}", "/", "x", "&", "Sequence", "\n"])), min_size=1, max_size=5))
def test_mutated_xml_gives_a_tree_or_located_errors(text, edits):
    for at, put in edits:
        at %= len(text)
        text = text[:at] + put + text[at + 1:]
    load_quietly(text)


def test_the_fuzzers_reach_real_trees():
    assert len(skill_types()) > 40 and all("<BehaviorTree" in t for t in SHIPPED)
