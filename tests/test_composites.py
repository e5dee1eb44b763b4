"""Tick-by-tick semantics of the composites, checked against py_trees' documented behaviour."""

from app.testing import run_tree

S, F, R, I = "SUCCESS", "FAILURE", "RUNNING", "INVALID"


def test_memory_sequence_resumes_the_running_child():
    trace = run_tree("""
root:
  sequence:
    memory: true
    children:
      - scripted: {name: first, statuses: [success, failure]}
      - scripted: {name: second, statuses: [running, success]}
""")
    assert trace.history("sequence") == [R, S]
    assert trace.history("sequence/first") == [S, S]  # not ticked again on tick 2
    assert trace.blackboard("/_nodes/sequence/first/ticks", 2) == 1
    assert trace.history("sequence/second") == [R, S]


def test_reactive_sequence_reticks_earlier_children():
    trace = run_tree("""
root:
  sequence:
    memory: false
    children:
      - scripted: {name: first, statuses: [success, failure]}
      - scripted: {name: second, statuses: [running, success]}
""")
    assert trace.history("sequence") == [R, F]
    assert trace.history("sequence/first") == [S, F]
    assert trace.history("sequence/second") == [R, I]  # the running child is stopped


def test_sequence_fails_at_the_first_failure_without_ticking_the_rest():
    trace = run_tree("""
root:
  sequence: [{succeed: }, {fail: }, {succeed: {name: never}}]
""")
    assert trace.history("sequence") == [F]
    assert trace.history("sequence/never") == [I]


def test_reactive_selector_lets_a_higher_priority_child_interrupt():
    trace = run_tree("""
root:
  selector:
    children:
      - scripted: {name: urgent, statuses: [failure, success]}
      - scripted: {name: routine, statuses: [running, running]}
""")
    assert trace.history("selector") == [R, S]
    assert trace.history("selector/urgent") == [F, S]
    assert trace.history("selector/routine") == [R, I]


def test_memory_selector_keeps_ticking_the_running_child():
    trace = run_tree("""
root:
  selector:
    memory: true
    children:
      - scripted: {name: urgent, statuses: [failure, success]}
      - scripted: {name: routine, statuses: [running, success]}
""")
    assert trace.history("selector") == [R, S]
    # not re-ticked (py_trees resets the earlier child to INVALID when the selector finishes)
    assert trace.blackboard("/_nodes/selector/urgent/ticks", 2) == 1
    assert trace.history("selector/urgent") == [F, I]
    assert trace.history("selector/routine") == [R, S]


def test_selector_fails_when_every_child_fails():
    trace = run_tree("root:\n  selector: [{fail: }, {fail: {name: fail_b}}]\n")
    assert trace.history("selector") == [F]


def test_parallel_all_succeeds_when_every_child_has():
    trace = run_tree("""
root:
  parallel:
    policy: all
    children:
      - scripted: {name: slow, statuses: [running, running, success]}
      - scripted: {name: quick, statuses: [success, failure]}
""")
    assert trace.history("parallel") == [R, R, S]
    # synchronise: the child that already succeeded is not ticked again
    assert trace.blackboard("/_nodes/parallel/quick/ticks", 3) == 1


def test_parallel_all_without_synchronise_reticks_finished_children():
    trace = run_tree("""
root:
  parallel:
    policy: all
    synchronise: false
    children:
      - scripted: {name: slow, statuses: [running, running, success]}
      - scripted: {name: quick, statuses: [success, failure]}
""")
    assert trace.history("parallel") == [R, F]


def test_parallel_one_succeeds_with_the_first_success_and_stops_the_rest():
    trace = run_tree("""
root:
  parallel:
    policy: one
    children:
      - running: {}
      - scripted: {statuses: [running, success]}
""")
    assert trace.history("parallel") == [R, S]
    assert trace.history("parallel/running") == [R, I]


def test_parallel_selected_waits_for_the_named_children_only():
    trace = run_tree("""
root:
  parallel:
    policy: selected
    selected: [goal]
    children:
      - running: {name: background}
      - scripted: {name: goal, statuses: [running, running, success]}
""")
    assert trace.history("parallel") == [R, R, S]
    assert trace.history("parallel/background") == [R, R, I]


def test_parallel_fails_when_any_child_fails():
    trace = run_tree("""
root:
  parallel:
    children:
      - running: {}
      - scripted: {statuses: [running, failure]}
""")
    assert trace.history("parallel") == [R, F]
    assert trace.history("parallel/running") == [R, I]
