"""BT.CPP's nodes on the blackboard's write counts (WasEntryUpdated, SkipUnlessUpdated, WaitValueUpdate, as
4.10's updated_action.cpp and updated_decorator.cpp tick them), the counts themselves (StampedStorage, BT.CPP's
entry sequence_id). Trees are checked tick by tick against the real BT.CPP when its harness is built
(tests/btcpp_ticks.py); where 4.8.2 and 4.10 differ (a halted decorator), against 4.10's when it is built."""

from __future__ import annotations

import copy
import pickle

import pytest

from app.run.blackboard_space import StampedStorage
from app.trees.loader import load_tree
from tests.btcpp_ticks import ROOT, both, disagreement, document, harness, ours, theirs
from tests.real_btcpp import version
from tests.test_btcpp_semantics import leaf, on
from world.diagnostics import LoadError

R, S, F = "RUNNING", "SUCCESS", "FAILURE"
K0 = '<Script code="k := 0"/>'  # k written once: every node's first look sees it updated
BTCPP_410 = ROOT / "build" / "btcpp410" / "bwi-btcpp"  # scripts/build-btcpp.sh BehaviorTree.CPP-4.10-source


def test_every_write_counts_and_a_removed_key_starts_again():
    storage = StampedStorage({"a": 1})
    storage["a"] = 1  # the same value: a write all the same, as BT.CPP's set
    storage.update(b=2)
    storage |= {"b": 3}
    storage.setdefault("c", 0)
    storage.setdefault("c", 5)  # there already: no write
    assert (storage.stamp("a"), storage.stamp("b"), storage.stamp("c"), storage.stamp("none")) == (2, 2, 1, 0)
    storage.pop("a")
    del storage["b"]
    assert storage.stamp("a") == storage.stamp("b") == 0
    storage["a"] = 7
    assert storage.stamp("a") == 1
    for copied in (copy.deepcopy(storage), pickle.loads(pickle.dumps(storage))):
        assert copied == storage and copied.stamps == storage.stamps
    storage.clear()
    assert storage.stamps == {}


CASES = {
    "WasEntryUpdated succeeds at its first look at a written entry, then fails until the next write":
        (f'<Sequence>{K0}<Repeat num_cycles="3"><Sequence><WasEntryUpdated entry="k"/>{leaf("a", "running;success")}'
         '</Sequence></Repeat></Sequence>', [(R, ["a"]), (F, ["a"])]),
    "WaitValueUpdate is RUNNING without its child until the entry is written":
        (f'<Sequence>{K0}<Parallel success_count="-1" failure_count="1">'
         f'{leaf("w", "running;running;success", on(_onSuccess="k := 1"))}<Repeat num_cycles="2">'
         f'<WaitValueUpdate entry="k">{leaf("a", "success")}</WaitValueUpdate></Repeat></Parallel></Sequence>',
         [(R, ["a", "w", "w"]), (S, ["a", "w"])]),
    "SkipUnlessUpdated is SKIPPED, and its Sequence goes on, until the entry is written (the same value too)":
        (f'<Sequence>{K0}<Repeat num_cycles="3"><Sequence><SkipUnlessUpdated entry="{{k}}">{leaf("a", "success")}'
         f'</SkipUnlessUpdated>{leaf("b", "running;success;running;success;running;success", on(_post="k := 1"))}'
         '</Sequence></Repeat></Sequence>',
         [(R, ["a", "b"]), (R, ["a", "b", "b"]), (R, ["a", "b", "b"]), (S, ["b"])]),
    "a running child is ticked to its end though the entry is not written again":
        (f'<Sequence>{K0}<Repeat num_cycles="2"><SkipUnlessUpdated entry="k">{leaf("a", "running;running;success")}'
         '</SkipUnlessUpdated></Repeat></Sequence>', [(R, ["a"]), (R, ["a"]), (S, ["a"])]),
    "an entry that is not there is never updated":
        (f'<Fallback><WasEntryUpdated entry="nothing"/><SkipUnlessUpdated entry="nothing">{leaf("a", "success")}'
         f'</SkipUnlessUpdated>{leaf("b", "success")}</Fallback>', [(S, ["b"])]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_update_nodes_tick_as_bt_cpp_does(case, tmp_path):
    body, expected = CASES[case]
    assert both(tmp_path, body, len(expected)) == expected


HALTED = (f'<Sequence>{K0}<KeepRunningUntilFailure><ForceSuccess><ReactiveSequence>'
          f'{leaf("go", "success;failure;success")}<WaitValueUpdate entry="k">'
          f'{leaf("a", "running", on(_onHalted="k := 1"))}</WaitValueUpdate>'
          '</ReactiveSequence></ForceSuccess></KeepRunningUntilFailure></Sequence>')


def test_a_halted_wait_value_update_halts_its_child_as_4_10_does(tmp_path):
    # the child's _onHalted writes k, so the wait is over at the next tick; 4.8.2 does not halt the child
    path = tmp_path / "t.xml"
    path.write_text(document(HALTED))
    assert ours(path, 3, btcpp=True) == [(R, ["a", "go"]), (R, ["go"]), (R, ["a", "go"])]
    if BTCPP_410.exists() and version(BTCPP_410).startswith("4.10"):
        assert disagreement(path, 6, BTCPP_410) == ""
    if harness() is not None and version().startswith("4.8"):
        assert theirs(path, 3)[2] == (R, ["go"])  # 4.8.2's halt() forgets the child (fixed in 4.10)


def test_the_entry_is_read_bare_or_as_a_key_and_must_be_a_key_in_yaml(tmp_path):
    path = tmp_path / "t.xml"
    path.write_text(document(f'<Sequence><WasEntryUpdated entry="k"/><SkipUnlessUpdated entry="{{@k}}">'
                             f'{leaf("a", "success")}</SkipUnlessUpdated></Sequence>'))
    tree = load_tree(path, placeholders=True)
    entries = [n.args["entry"].key for n in tree.root.walk() if "entry" in n.args]
    assert entries == ["/k", "/k"]
    yaml = tmp_path / "t.yaml"
    yaml.write_text("root:\n  wait_value_update:\n    entry: 3\n    child: {succeed: }\n")
    with pytest.raises(LoadError, match="'entry' of 'wait_value_update' must be a blackboard key"):
        load_tree(yaml)


def test_a_loop_using_up_its_queue_on_the_blackboard_does_not_count_as_a_write(tmp_path):
    # BT.CPP's LoopNode pops the queue in place: the entry's sequence_id stays, so the second look fails
    path = tmp_path / "t.xml"
    path.write_text(document(f'<Repeat num_cycles="2"><Sequence><WasEntryUpdated entry="rooms"/><LoopString '
                             f'queue="{{rooms}}" value="{{room}}">{leaf("a", "success")}</LoopString></Sequence>'
                             '</Repeat>'))
    assert ours(path, 2, blackboard={"/rooms": ["kitchen"]}) == [(R, ["a"]), (F, [])]
