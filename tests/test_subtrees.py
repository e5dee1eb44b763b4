"""Subtrees: parameters, their own blackboard namespace per instance, and keys passed in from outside."""

from app.testing import run_tree


def test_each_instance_writes_in_its_own_namespace(write):
    write("count.yaml", """
params: {value: 0}
root:
  set: {value: "${value}", output: "{result}"}
""")
    top = write("top.yaml", """
root:
  sequence:
    - subtree: {file: count.yaml, name: first, params: {value: 1}}
    - subtree: {file: count.yaml, name: second, params: {value: 2}}
    - subtree: {file: count.yaml, params: {value: 3}}
    - subtree: {file: count.yaml, params: {value: 4}}
""")
    trace = run_tree(top)
    assert trace.outcome == "succeeded"
    assert trace.blackboard("/first/result", 1) == 1
    assert trace.blackboard("/second/result", 1) == 2
    assert trace.blackboard("/count/result", 1) == 3
    assert trace.blackboard("/count_2/result", 1) == 4
    assert "top/first/set" in trace.paths and "top/count_2/set" in trace.paths  # root named after the file


def test_a_key_passed_as_parameter_is_the_callers_key(write):
    write("store.yaml", """
params:
  into: {doc: where to write}
root:
  set: {value: 42, output: "${into}"}
""")
    top = write("top.yaml", """
root:
  sequence:
    - subtree: {file: store.yaml, params: {into: "{answer}"}}
    - check: {input: "{answer}", value: 42}
    - subtree: {file: store.yaml, name: absolute, params: {into: "{/elsewhere/answer}"}}
""")
    trace = run_tree(top)
    assert trace.outcome == "succeeded"
    assert trace.blackboard("/answer", 1) == 42
    assert trace.blackboard("/elsewhere/answer", 1) == 42


def test_nested_subtrees_nest_namespaces(write):
    write("inner.yaml", "root:\n  set: {value: inner, output: '{where}'}\n")
    write("middle.yaml", "root:\n  subtree: {file: inner.yaml}\n")
    top = write("top.yaml", "root:\n  subtree: {file: middle.yaml}\n")
    trace = run_tree(top)
    assert trace.blackboard("/middle/inner/where", 1) == "inner"
    assert trace.paths == ["middle", "middle/inner", "middle/inner/set"]  # a subtree node is named by its file


def test_text_parameters_are_interpolated(write):
    tree = write("t.yaml", "params: {who: alice}\nroot:\n  log: {message: 'hello ${who}, ${who}'}\n")
    trace = run_tree(tree, params={"who": "bob"})
    assert [e["message"] for _, e in trace.events("log")] == ["hello bob, bob"]
