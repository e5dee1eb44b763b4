"""Tick-by-tick semantics of the decorators; timeout runs on the simulated clock."""

from app.testing import run_tree

S, F, R, I = "SUCCESS", "FAILURE", "RUNNING", "INVALID"


def test_retry_reruns_after_failure_up_to_its_count():
    tree = """
root:
  retry:
    times: ${n}
    child: {scripted: {statuses: [failure, failure, success]}}
params: {n: 3}
"""
    assert run_tree(tree).history("retry") == [R, R, S]
    assert run_tree(tree, params={"n": 2}).history("retry") == [R, F]


def test_repeat_needs_the_given_number_of_successes_and_fails_at_once():
    ok = run_tree("root:\n  repeat: {times: 3, child: {succeed: }}\n")
    assert ok.history("repeat") == [R, R, S]
    bad = run_tree("root:\n  repeat: {times: 3, child: {scripted: {statuses: [success, failure]}}}\n")
    assert bad.history("repeat") == [R, F]


def test_repeat_forever_never_finishes_by_itself():
    trace = run_tree("root:\n  repeat: {times: -1, child: {succeed: }}\n", ticks=50)
    assert set(trace.history("repeat")) == {R}
    assert trace.outcome == "running"


def test_timeout_fires_on_simulated_time_not_ticks():
    tree = "root:\n  timeout: {seconds: 0.3, child: {running: }}\n"
    at_10hz = run_tree(tree, rate=10)
    assert at_10hz.history("timeout") == [R, R, R, F]  # entered at t=0.1, fails at t=0.4
    assert at_10hz.history("timeout/running") == [R, R, R, I]
    at_100hz = run_tree(tree, rate=100)
    assert at_100hz.last_tick == 31
    assert at_100hz.at(31)["time"] == 0.31


def test_timeout_passes_the_child_result_when_in_time():
    trace = run_tree("root:\n  timeout: {seconds: 1.0, child: {wait: {seconds: 0.5}}}\n")
    # the wait starts at t=0.1 (tick 1) and ends 0.5 s later, at tick 6
    assert trace.history("timeout") == [R, R, R, R, R, S]


def test_inverter_and_forcing():
    assert run_tree("root:\n  inverter: {child: {succeed: }}\n").history("inverter") == [F]
    assert run_tree("root:\n  inverter: {child: {fail: }}\n").history("inverter") == [S]
    running = "{scripted: {statuses: [running, failure]}}"
    assert run_tree(f"root:\n  force_success: {{child: {running}}}\n").history("force_success") == [R, S]
    assert run_tree("root:\n  force_failure: {child: {succeed: }}\n").history("force_failure") == [F]
    assert run_tree("root:\n  inverter: {child: {running: }}\n", ticks=2).history("inverter") == [R, R]


def test_guard_stops_the_child_as_soon_as_its_condition_fails():
    trace = run_tree("""
root:
  parallel:
    policy: selected
    selected: [guard]
    children:
      - guard:
          condition: {input: "{door_open}", op: "==", value: true}
          child: {wait: {seconds: 1.0}}
      - sequence:
          children:
            - wait: {seconds: 0.3}
            - set: {value: false, output: "{door_open}"}
            - running: {}
""", blackboard={"door_open": True})
    # the door closes during tick 4 (after the guard's check); tick 5's check stops the child
    assert trace.blackboard("/door_open", 3) is True
    assert trace.blackboard("/door_open", 4) is False
    assert trace.history("parallel/guard") == [R, R, R, R, F]
    assert trace.history("parallel/guard/wait") == [R, R, R, R, I]


def test_guard_on_a_missing_key_does_not_hold():
    trace = run_tree("""
root:
  guard:
    condition: {input: "{battery}", op: ">", value: 0.2}
    child: {succeed: }
""")
    assert trace.history("guard") == [F]
