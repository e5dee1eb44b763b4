"""BT.CPP 4.8's node set and semantics, tick by tick: SKIPPED and the pre/post conditions, the script nodes,
the control nodes and decorators. Each tree is written as BT.CPP XML; per tick we check the root's status
and which scripted leaves were ticked (as many times as they were), and (when the real BT.CPP harness is
built, see tests/btcpp_ticks.py) that BT.CPP ticks the same tree the same way. One tick of ours is BT.CPP's
tickOnce: the root again at once while a node asked to be woken (app/trees/wake_up.py)."""

from __future__ import annotations

import pytest

from app.testing import run_tree
from app.trees.loader import load_tree
from tests.btcpp_ticks import SMALL, both, disagreement, document, ours

R, S, F, K = "RUNNING", "SUCCESS", "FAILURE", "SKIPPED"


def leaf(name: str, statuses: str, extra: str = "") -> str:
    return f'<Scripted name="{name}" statuses="{statuses}"{extra}/>'


def on(**conditions: str) -> str:
    """Pre/post-condition attributes: on(_skipIf="x == 1")."""
    return "".join(f' {attr}="{script}"' for attr, script in conditions.items())


SKIP = on(_skipIf="true")
WHILE_GO = on(_while="go")
SUCCESS_IF = on(_successIf="n == 0", _onSuccess="n += 1", _post="m := n")
FAILURE_IF = on(_failureIf="m == 1")
SKIP_LATER = on(_skipIf="k &gt; 0")
NEVER = on(_skipIf="false")  # no effect, but makes the ancestors BT.CPP's nodes (a child might be SKIPPED)
CASES = {
    "a Sequence goes on past a skipped child":
        (f"<Sequence>{leaf('a', 'success', SKIP)}{leaf('b', 'running;success')}</Sequence>",
         [(R, ["b"]), (S, ["b"])]),
    "a Sequence whose children were all skipped is SKIPPED, and its Fallback goes on":
        (f"<Fallback><Sequence>{leaf('a', 'success', SKIP)}{leaf('b', 'success', SKIP)}</Sequence>"
         f"{leaf('c', 'failure')}</Fallback>", [(F, ["c"])]),
    "a false _while halts a running node, which is SKIPPED, and the Parallel does not count it":
        ('<Sequence><Script code="go := true"/><Parallel success_count="1" failure_count="2">'
         f'{leaf("a", "running", WHILE_GO)}'
         f'<Sequence>{leaf("b", "success")}<Script code="go := false"/>{leaf("c", "running")}</Sequence>'
         '</Parallel></Sequence>', [(R, ["a", "b", "c"])] + [(R, ["c"])] * 3),
    "_successIf and _failureIf answer without ticking the node; _onSuccess and _post run":
        ('<Sequence><Script code="n := 0"/>'
         f'{leaf("a", "failure", SUCCESS_IF)}{leaf("b", "failure", FAILURE_IF)}</Sequence>', [(F, [])]),
    "a ReactiveSequence tries a child's _skipIf again every tick":
        ('<Sequence><Script code="k := 0"/><ReactiveSequence>'
         f'{leaf("a", "success", SKIP_LATER)}<Script code="k += 1"/>'
         f'{leaf("b", "running;running;success")}</ReactiveSequence></Sequence>',
         [(R, ["a", "b"]), (R, ["b"]), (S, ["b"])]),
    "a ReactiveFallback ticks its first child every tick":
        (f"<ReactiveFallback>{leaf('a', 'failure;failure;success')}{leaf('b', 'running')}</ReactiveFallback>",
         [(R, ["a", "b"]), (R, ["a", "b"]), (S, ["a"])]),
    "a Parallel of -1 counts a skipped child as done":
        (f'<Parallel success_count="-1">{leaf("a", "success", SKIP)}{leaf("b", "running;success")}'
         f'{leaf("c", "success")}</Parallel>', [(R, ["b", "c"]), (S, ["b"])]),
    "ParallelAll runs every child to its end, then counts the failures":
        (f'<ParallelAll max_failures="1">{leaf("a", "running;failure")}{leaf("b", "success")}'
         f'{leaf("c", "running;running;success")}</ParallelAll>', [(R, ["a", "b", "c"]), (R, ["a", "c"]), (F, ["c"])]),
    "AsyncSequence yields after each child that started and succeeded, and tickOnce ticks again at once":
        (f"<AsyncSequence>{leaf('a', 'success')}{leaf('b', 'success')}{leaf('c', 'running;success')}</AsyncSequence>",
         [(R, ["a", "b", "c"]), (S, ["c"])]),
    "AsyncFallback yields after each child that started and failed, and tickOnce ticks again at once":
        (f"<AsyncFallback>{leaf('a', 'failure')}{leaf('b', 'failure')}{leaf('c', 'success')}</AsyncFallback>",
         [(S, ["a", "b", "c"])]),
    "IfThenElse decides once, then runs the branch to its end":
        (f"<IfThenElse>{leaf('c', 'running;failure')}{leaf('a', 'success')}{leaf('b', 'running;success')}"
         "</IfThenElse>", [(R, ["c"]), (R, ["b", "c"]), (S, ["b"])]),
    "WhileDoElse asks its condition every tick and switches branch":
        (f"<WhileDoElse>{leaf('c', 'success;success;failure')}{leaf('a', 'running')}{leaf('b', 'running;success')}"
         "</WhileDoElse>", [(R, ["a", "c"]), (R, ["a", "c"]), (R, ["b", "c"]), (S, ["b", "c"])]),
    "Switch3 ticks the child of the case equal to the variable":
        ('<Sequence><Script code="mode := &apos;b&apos;"/><Switch3 variable="{mode}" case_1="a" case_2="b" '
         f'case_3="c">{leaf("x", "success")}{leaf("y", "running;success")}{leaf("z", "success")}'
         f'{leaf("d", "success")}</Switch3></Sequence>', [(R, ["y"]), (S, ["y"])]),
    "LoopInt runs its child once per item, RUNNING in between":
        (f'<Sequence><LoopInt queue="1;2;3" value="{{n}}">{leaf("a", "running;success")}</LoopInt>'
         f'{leaf("b", "success")}</Sequence>', [(R, ["a"])] * 4 + [(S, ["b"])]),
    "RunOnce is SKIPPED once its child has finished (the Repeat goes round in the same tick)":
        (f'<Repeat num_cycles="3"><Sequence><RunOnce>{leaf("a", "running;success")}</RunOnce>'
         f'{leaf("b", "success")}</Sequence></Repeat>', [(R, ["a"]), (S, ["a", "b", "b", "b"])]),
    "Precondition returns its else while the script does not hold":
        ('<Sequence><Script code="ok := false"/><Precondition if="ok" else="SUCCESS">'
         f'{leaf("a", "success")}</Precondition><Script code="ok := true"/><Precondition if="ok" else="FAILURE">'
         f'{leaf("b", "running;success")}</Precondition></Sequence>', [(R, ["b"]), (S, ["b"])]),
    "KeepRunningUntilFailure is RUNNING until its child fails":
        (f'<KeepRunningUntilFailure>{leaf("a", "success;running;success;failure")}</KeepRunningUntilFailure>',
         [(R, ["a"])] * 3 + [(F, ["a"])]),
    "SequenceWithMemory resumes at the child that failed":
        (f'<KeepRunningUntilFailure><ForceSuccess><SequenceWithMemory>{leaf("a", "success")}'
         f'{leaf("b", "failure;success")}</SequenceWithMemory></ForceSuccess></KeepRunningUntilFailure>',
         [(R, ["a", "b"]), (R, ["b"]), (R, ["a", "b"]), (R, ["a", "b"])]),
    "RetryUntilSuccessful tries again in the same tick after a child fails":
        (f'<RetryUntilSuccessful num_attempts="3">{leaf("a", "running;failure;failure;success", NEVER)}'
         '</RetryUntilSuccessful>',
         [(R, ["a"]), (S, ["a", "a", "a"])]),
    "a Parallel of success_count 1 does not count a skipped child as a success (only a negative count does)":
        (f'<Fallback><Parallel success_count="1" failure_count="1"><Inverter{SKIP}>{leaf("a", "success")}</Inverter>'
         f'</Parallel>{leaf("b", "failure")}</Fallback>', [(F, ["b"])]),
    "an Inverter passes SKIPPED on":
        (f"<Fallback><Inverter>{leaf('a', 'success', SKIP)}</Inverter>{leaf('b', 'success')}</Fallback>",
         [(S, ["b"])]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_ticks_as_bt_cpp_does(case, tmp_path):
    body, expected = CASES[case]
    ticks = both(tmp_path, body, len(expected))
    assert ticks == expected


@pytest.mark.parametrize("node", ["IfThenElse", "WhileDoElse"])
def test_a_wrong_number_of_children_loads_and_fails_at_the_first_tick(node, tmp_path, capsys):
    path = tmp_path / "t.xml"
    path.write_text(document(f"<{node}>{leaf('a', 'success')}</{node}>"))
    load_tree(path, placeholders=True)  # BT.CPP loads it too
    said = capsys.readouterr().err
    assert f"{node} takes 2 or 3 children, found 1: BT.CPP loads it, and its first tick fails" in said
    with pytest.raises(RuntimeError, match=f"{node}Node must have either 2 or 3 children \\(it has 1\\)"):
        ours(path, 2, btcpp=True)
    assert disagreement(path, 2) == ""  # BT.CPP throws at its first tick: both refuse to tick it


def _trace(tmp_path, body: str, ticks: int, blackboard: dict | None = None):
    (tmp_path / "t.xml").write_text(document(body))
    return run_tree(tmp_path / "t.xml", ticks, blackboard=blackboard, robot=False, building=SMALL)


def test_the_trace_says_skipped_and_the_halted_node_ran_its_on_halted_script(tmp_path):
    trace = _trace(tmp_path, '<Sequence><Script code="go := true; halted := 0"/>'
                   '<Parallel success_count="1" failure_count="2">'
                   '<Scripted name="a" statuses="running" _while="go" _onHalted="halted += 1"/>'
                   '<Sequence><Script code="go := false"/><Scripted name="c" statuses="running"/></Sequence>'
                   '</Parallel></Sequence>', 2)
    wrapper = "t/parallel/conditions"
    assert trace.history(wrapper) == [R, K]
    assert trace.history(f"{wrapper}/a") == [R, "INVALID"]  # halted by the false _while
    assert trace.blackboard("/halted", 1) == 0 and trace.blackboard("/halted", 2) == 1
    first = trace.records[0]["tree"]
    assert {"path": wrapper, "kind": "conditions", "args": {"while": "go", "on_halted": "halted += 1"}} in first


def test_a_subtree_port_in_a_script_is_the_callers_key(tmp_path):
    body = '<SubTree ID="count" hits="{visits}"/>'
    more = ('<BehaviorTree ID="count"><Sequence><Script code="hits += 1"/>'
            '<ScriptCondition code="hits &gt;= 2 &amp;&amp; @total == 5"/></Sequence></BehaviorTree>')
    (tmp_path / "t.xml").write_text(document(body).replace("</root>", more + "</root>"))
    trace = run_tree(tmp_path / "t.xml", 1, blackboard={"/visits": 1, "/total": 5}, building=SMALL)
    assert trace.blackboard("/visits", 1) == 2 and trace.status("count", 1) == S


@pytest.mark.parametrize("autoremap", [False, True])
def test_a_subtree_model_default_written_as_a_key_remaps_to_the_callers_key(tmp_path, autoremap):
    call = f'<SubTree ID="count" _autoremap="{str(autoremap).lower()}"/>'
    body = (f'<Sequence><Script code="visits := 1; hits := 10"/>{call}'
            '<ScriptCondition code="visits == 2 &amp;&amp; hits == 10"/></Sequence>')
    more = ('<BehaviorTree ID="count"><Script code="hits += 1"/></BehaviorTree><TreeNodesModel><SubTree ID="count">'
            '<inout_port name="hits" type="int" default="{visits}"/></SubTree></TreeNodesModel>')
    # the model's default applies to a call without _autoremap; with it, hits is the caller's own hits
    assert both(tmp_path, body, 1, more) == [(F if autoremap else S, [])]


def test_conditions_in_yaml(tmp_path):
    trace = run_tree("""
root:
  sequence:
    - script: {code: "tries := 0"}
    - conditions:
        skip_if: "tries > 0"
        child: {scripted: {statuses: [success]}}
    - retry:
        times: 3
        child:
          conditions:
            on_failure: "tries += 1"
            child: {scripted: {statuses: [failure, failure, success]}}
""", 5, robot=False, building=SMALL)
    # the retry's child has conditions, so it is BT.CPP's: it tries again in the same tick (tickOnce)
    assert trace.history("sequence") == [S] and trace.history("sequence/conditions") == [S]
    assert trace.blackboard("/tries", 1) == 2


def test_scripts_with_mistakes_are_refused_where_they_are_written(tmp_path):
    from app.trees.loader import load_tree_text
    from world.diagnostics import LoadError

    with pytest.raises(LoadError) as err:
        load_tree_text("root:\n  conditions:\n    skip_if: 'a &&'\n    child: {succeed: }\n", "c.yaml")
    (problem,) = [str(d) for d in err.value.diagnostics]
    assert problem == "c.yaml:3:14: 'skip_if' of 'conditions' is not a script: expected an operand at the end " \
                      "(column 5) in 'a &&'"


MORE = {
    "LoopString takes its queue from the blackboard and uses it up there":
        ('<Sequence><Script code="done := 0"/><LoopString queue="{rooms}" value="{room}" if_empty="FAILURE">'
         f'{leaf("a", "success")}</LoopString></Sequence>', [(R, ["a"]), (R, ["a"]), (F, [])]),
    "a Precondition whose else is SKIPPED lets its Sequence go on":
        (f'<Sequence><Precondition if="false" else="SKIPPED">{leaf("a", "success")}</Precondition>'
         f'{leaf("b", "success")}</Sequence>', [(S, ["b"])]),
    "a WhileDoElse without a third child fails when its condition does":
        (f"<WhileDoElse>{leaf('c', 'success;failure')}{leaf('a', 'running')}</WhileDoElse>",
         [(R, ["a", "c"]), (F, ["c"])]),
    "a Switch2 takes its default child when no case matches":
        (f'<Switch2 variable="{{nothing}}" case_1="a" case_2="b">{leaf("x", "success")}{leaf("y", "success")}'
         f'{leaf("d", "running;failure")}</Switch2>', [(R, ["d"]), (F, ["d"])]),
}


TRY_CATCH = {  # BT.CPP 4.10's node, which the 4.8.2 harness has not: as 4.10's gtest_try_catch.cpp ticks it
    "a TryCatch whose try block succeeds never ticks its catch":
        (f"<TryCatch>{leaf('a', 'success')}{leaf('b', 'running;success')}{leaf('c', 'success')}</TryCatch>",
         [(R, ["a", "b"]), (S, ["b"])]),
    "a failure in the try block runs the catch at once, and the TryCatch fails though the catch succeeds":
        (f"<TryCatch>{leaf('a', 'success')}{leaf('b', 'failure')}{leaf('c', 'success')}</TryCatch>",
         [(F, ["a", "b", "c"])]),
    "a running catch is ticked to its end, then the TryCatch fails":
        (f"<TryCatch>{leaf('a', 'failure')}{leaf('c', 'running;running;success')}</TryCatch>",
         [(R, ["a", "c"]), (R, ["c"]), (F, ["c"])]),
    "halted in its try block with catch_on_halt, it runs its catch once":
        (f"<ReactiveSequence>{leaf('go', 'success;failure')}<TryCatch catch_on_halt=\"true\">"
         f"{leaf('a', 'running')}{leaf('c', 'success')}</TryCatch></ReactiveSequence>",
         [(R, ["a", "go"]), (F, ["c", "go"])]),
    "halted without catch_on_halt, it does not":
        (f"<ReactiveSequence>{leaf('go', 'success;failure')}<TryCatch>"
         f"{leaf('a', 'running')}{leaf('c', 'success')}</TryCatch></ReactiveSequence>",
         [(R, ["a", "go"]), (F, ["go"])]),
}


@pytest.mark.parametrize("case", [*MORE, *TRY_CATCH])
def test_more_nodes_tick_as_bt_cpp_does(case, tmp_path):
    body, expected = {**MORE, **TRY_CATCH}[case]
    (tmp_path / "t.xml").write_text(document(body))
    got = ours(tmp_path / "t.xml", len(expected), blackboard={"/rooms": ["kitchen", "lab"]})
    assert got == expected  # the queue is a list on our blackboard: BT.CPP's would need a typed port
    trace = run_tree(tmp_path / "t.xml", len(expected), blackboard={"/rooms": ["kitchen", "lab"]}, robot=False,
                     building=SMALL)
    if "LoopString" in body:
        assert trace.blackboard("/rooms", 2) == [] and trace.blackboard("/room", 2) == "lab"


def test_switch_cases_may_name_enums(tmp_path):
    from app.trees.scripts import ENUMS, register_enums

    register_enums(PATROL=1, DELIVER=2)
    try:
        trace = _trace(tmp_path, '<Sequence><Script code="mode := DELIVER"/><Switch2 variable="{mode}" case_1="PATROL"'
                       f' case_2="DELIVER">{leaf("p", "success")}{leaf("d", "success")}{leaf("x", "success")}'
                       '</Switch2></Sequence>', 1)
    finally:
        ENUMS.pop("PATROL"), ENUMS.pop("DELIVER")
    assert trace.blackboard("/mode", 1) == 2 and trace.status("t/switch/d", 1) == S
    assert trace.status("t/switch/p", 1) == "INVALID"


def test_delay_and_timeout_count_the_mission_clock_between_ticks(tmp_path):
    # 0.1 s a tick; as BT.CPP's timers, a delay is not over on its first tick and a timeout acts before a tick
    trace = _trace(tmp_path, f'<Sequence><Delay delay_msec="250">{leaf("a", "success", NEVER)}</Delay>'
                   f'<Timeout msec="200">{leaf("b", "running", NEVER)}</Timeout></Sequence>', 8)
    assert trace.history("t/delay") == [R, R, R, S, S, S]
    assert trace.history("t/timeout") == ["INVALID"] * 3 + [R, R, F]
    assert trace.blackboard("/_nodes/t/timeout/conditions/b/ticks", 6) == 2  # not ticked once timed out


def test_a_guard_passes_a_skipped_child_on(tmp_path):
    tree = """
root:
  sequence:
    - guard:
        condition: {input: "{x}", op: "==", value: 1}
        child: {conditions: {skip_if: "y", child: {succeed: }}}
    - succeed:
"""
    skipped = run_tree(tree, 1, blackboard={"/x": 1, "/y": True}, robot=False, building=SMALL)
    assert skipped.status("sequence/guard", 1) == K and skipped.status("sequence", 1) == S
    refused = run_tree(tree, 1, blackboard={"/x": 2, "/y": True}, robot=False, building=SMALL)
    assert refused.status("sequence/guard", 1) == F and refused.status("sequence/succeed", 1) == "INVALID"


def test_unset_blackboard_removes_the_entry(tmp_path):
    from skills.script_language import ScriptRuntimeError

    trace = _trace(tmp_path, '<UnsetBlackboard key="seen"/>', 1, blackboard={"/seen": 1})
    assert trace.records[1].get("blackboard_deleted") == ["/seen"] and trace.status("t", 1) == S
    # as BT.CPP's script fails too; the error says where the script is written
    with pytest.raises(ScriptRuntimeError, match=r"t\.xml:3:\d+: error in script \[again := seen\]: variable not "
                                                 "found: seen"):
        _trace(tmp_path, '<Sequence><UnsetBlackboard key="{seen}"/><Script code="again := seen"/></Sequence>', 1,
               blackboard={"/seen": 1})
