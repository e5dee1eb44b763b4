"""BT.CPP's own nodes written from YAML: scripts, pre- and post-conditions, IfThenElse, WhileDoElse, Switch,
ParallelAll, RunOnce, Precondition, the loops, the asynchronous sequence, WasEntryUpdated, SkipUnlessUpdated
and WaitValueUpdate. The XML reads back as the same
tree, and the real BT.CPP ticks it as we do, tick by tick."""

from pathlib import Path

import pytest

from app.trees.btcpp.writer import tree_to_xml
from app.trees.loader import load_tree
from tests.btcpp_ticks import disagreement

TREE = """tree: btcpp_nodes
root:
  sequence:
    - script: {code: "k := 0; word := 'go'"}
    - conditions:
        skip_if: "k > 1"
        post: "k += 1"
        child:
          scripted: {name: counted, statuses: [running, success]}
    - if_then_else:
        - script_condition: {code: "k == 1"}
        - scripted: {name: then, statuses: [success]}
        - scripted: {name: otherwise, statuses: [failure]}
    - switch:
        variable: "{word}"
        cases: [stop, go]
        children:
          - scripted: {name: on_stop, statuses: [failure]}
          - scripted: {name: on_go, statuses: [running, success]}
          - scripted: {name: other, statuses: [failure]}
    - parallel_all:
        max_failures: 2
        children:
          - scripted: {name: p1, statuses: [success]}
          - scripted: {name: p2, statuses: [failure]}
    - run_once:
        child:
          scripted: {name: once, statuses: [success]}
    - precondition:
        if: "k >= 1"
        else: skipped
        child:
          scripted: {name: guarded, statuses: [success]}
    - loop:
        queue: [1, 2, 3]
        value: "{item}"
        child:
          scripted: {name: each, statuses: [success]}
    - sequence:
        asynchronous: true
        children:
          - scripted: {name: a1, statuses: [success]}
          - scripted: {name: a2, statuses: [success]}
    - while_do_else:
        - script_condition: {code: "k < 1"}
        - scripted: {name: doing, statuses: [running]}
        - scripted: {name: done, statuses: [success]}
    - skip_unless_updated:
        entry: "{k}"
        child:
          scripted: {name: on_k, statuses: [running, success]}
    - selector:
        - was_entry_updated: {entry: "{item}"}
        - scripted: {name: no_item, statuses: [success]}
    - wait_value_update:
        entry: "{word}"
        child:
          scripted: {name: on_word, statuses: [success]}
"""


def shape(tree):
    return [(n.path, n.kind, {k: repr(v) for k, v in n.args.items()}) for n in tree.root.walk()]


def test_bt_cpp_s_nodes_are_written_and_read_back_unchanged(tmp_path):
    source = tmp_path / "btcpp_nodes.yaml"
    source.write_text(TREE)
    xml = tmp_path / "btcpp_nodes.xml"
    xml.write_text(tree_to_xml(source))
    text = xml.read_text()
    for written in ('<Script code="k := 0; word := \'go\'"', '_skipIf="k &gt; 1"', '_post="k += 1"', "<IfThenElse",
                    '<Switch2 variable="{word}" case_1="stop" case_2="go"', '<ParallelAll max_failures="2"',
                    '<Precondition if="k &gt;= 1" else="SKIPPED"', '<LoopInt queue="1;2;3" value="{item}"',
                    "<AsyncSequence", "<WhileDoElse", "<RunOnce", '<SkipUnlessUpdated entry="{k}"',
                    '<WasEntryUpdated entry="{item}"', '<WaitValueUpdate entry="{word}"'):
        assert written in text, written
    assert shape(load_tree(xml)) == shape(load_tree(source))


@pytest.mark.needs("btcpp")
def test_the_real_bt_cpp_ticks_what_we_write_as_we_do(tmp_path):
    source = tmp_path / "btcpp_nodes.yaml"
    source.write_text(TREE)
    xml = Path(tmp_path / "btcpp_nodes.xml")
    xml.write_text(tree_to_xml(source))
    assert disagreement(xml, 12) == ""


def test_try_catch_is_written_for_bt_cpp_4_10_and_read_back(tmp_path):
    source = tmp_path / "tc.yaml"
    source.write_text("tree: tc\nroot:\n  try_catch:\n    catch_on_halt: true\n    children:\n"
                      "      - scripted: {name: a, statuses: [failure]}\n"
                      "      - scripted: {name: c, statuses: [success]}\n")
    xml = tmp_path / "tc.xml"
    xml.write_text(tree_to_xml(source))
    assert '<TryCatch catch_on_halt="true">' in xml.read_text()
    assert shape(load_tree(xml)) == shape(load_tree(source))
