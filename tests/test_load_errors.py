"""Every input mistake is a LoadError with file:line:col, all of a file's problems in one pass."""

import pytest

from app.run.mission import load_mission
from app.trees.loader import load_tree, load_tree_text
from world.diagnostics import LoadError


def messages(exc: LoadError) -> list[str]:
    return [str(d) for d in exc.diagnostics]


def test_yaml_syntax_error_names_file_and_line(write):
    path = write("broken.yaml", "root:\n  sequence:\n    - [unclosed\n")
    with pytest.raises(LoadError) as err:
        load_tree(path)
    (d,) = err.value.diagnostics
    assert d.path == str(path) and d.line == 4 and "YAML syntax error" in d.message


def test_all_problems_are_reported_at_once_with_positions():
    with pytest.raises(LoadError) as err:
        load_tree_text("""root:
  sequnce:
    - succeed:
""", "a.yaml")
    assert messages(err.value) == [
        "a.yaml:2:3: unknown node type 'sequnce' (did you mean 'sequence', 'succeed', 'run_once'?)"]

    with pytest.raises(LoadError) as err:
        load_tree_text("""root:
  sequence:
    - drve: {distance: 1}
    - wait: {secnds: 2}
    - wait: {seconds: soon}
    - drive: {distance: true}
""", "b.yaml")
    assert messages(err.value) == [
        "b.yaml:3:7: unknown node type 'drve' (did you mean 'drive'?)",
        "b.yaml:4:7: skill 'wait' needs port 'seconds' (how long to wait)",
        "b.yaml:4:14: skill 'wait' has no port 'secnds' (did you mean 'seconds'?)",
        "b.yaml:5:23: port 'seconds' of 'wait' expects float, got str 'soon'",
        "b.yaml:6:25: port 'distance' of 'drive' expects float, got bool True",
    ]


def test_unresolved_parameter_and_bad_arguments():
    with pytest.raises(LoadError) as err:
        load_tree_text("""params: {side: 1.0}
root:
  retry:
    times: 0
    tries: 2
    child: {drive: {distance: "${sde}"}}
""", "c.yaml")
    assert messages(err.value) == [
        "c.yaml:4:12: 'times' must be at least 1",
        "c.yaml:5:5: 'retry' has no argument 'tries' (did you mean 'times'?)",
        "c.yaml:6:31: unresolved parameter '${sde}' (did you mean 'side'?)",
    ]


def test_output_ports_must_be_blackboard_keys():
    with pytest.raises(LoadError) as err:
        load_tree_text("root:\n  set: {value: 1, output: x}\n", "d.yaml")
    assert "output port 'output' of 'set' must be wired to a blackboard key" in messages(err.value)[0]


def test_a_node_is_a_mapping_with_one_key():
    with pytest.raises(LoadError) as err:
        load_tree_text("root:\n  sequence: [succeed, {fail: , succeed: }]\n", "e.yaml")
    assert [d.message.split(";")[0] for d in err.value.diagnostics] == [
        "a node is a mapping with one key, its type (e.g. 'sequence:' or 'wait:')"] * 2


def test_include_cycle_and_missing_file(write):
    write("a.yaml", "root:\n  subtree: {file: b.yaml}\n")
    b = write("b.yaml", "root:\n  sequence:\n    - subtree: {file: a.yaml}\n    - subtree: {file: gone.yaml}\n")
    with pytest.raises(LoadError) as err:
        load_tree(b.parent / "a.yaml")
    text = "\n".join(messages(err.value))
    assert "b.yaml:3:23: include cycle: a.yaml -> b.yaml -> a.yaml" in text
    assert "b.yaml:4:23: file not found:" in text and "gone.yaml" in text


def test_subtree_parameters_are_checked_at_the_call(write):
    write("leaf.yaml", "params:\n  seconds: {type: float}\nroot:\n  wait: {seconds: '${seconds}'}\n")
    top = write("top.yaml", "root:\n  sequence:\n    - subtree: {file: leaf.yaml}\n"
                            "    - subtree: {file: leaf.yaml, params: {secs: 1, seconds: x}}\n")
    with pytest.raises(LoadError) as err:
        load_tree(top)
    text = messages(err.value)
    assert any(m.endswith("top.yaml:3:23: tree 'leaf' needs parameter 'seconds'") for m in text)
    assert any("top.yaml:4:49: tree 'leaf' has no parameter 'secs' (did you mean 'seconds'?)" in m for m in text)
    assert any("top.yaml:4:61: parameter 'seconds' expects float, got str 'x'" in m for m in text)
    assert len(text) == 3  # no follow-on errors inside leaf.yaml


def test_mission_errors(write):
    write("t.yaml", "params: {n: 1}\nroot:\n  repeat: {times: '${n}', child: {succeed: }}\n")
    m = write("m.yaml", "mission: x\nhal: simulation\nrate: 0\nrobots:\n  - {name: r, start: {x: a}}\n"
                        "tree: t.yaml\nparams: {m: 2}\nlimit: {ticks: 3}\n")
    with pytest.raises(LoadError) as err:
        load_mission(m)
    text = "\n".join(messages(err.value))
    assert "m.yaml:2:6: unknown HAL backend 'simulation'" in text
    assert "m.yaml:3:7: rate must be positive" in text
    assert "m.yaml:5:26: start.x must be a number" in text
    assert "m.yaml:7:13: tree 't' has no parameter 'm'" in text
    assert "m.yaml:8:1: unknown key 'limit' in mission (did you mean 'limits'?)" in text


def test_mission_overrides_are_reported_as_command_line(repo):
    with pytest.raises(LoadError) as err:
        load_mission(repo / "missions/square.yaml", {"sid": 2})
    assert messages(err.value) == ["command line: tree 'square' has no parameter 'sid' (did you mean 'side'?)"]


def test_duplicate_keys_and_names_are_errors():
    with pytest.raises(LoadError) as err:
        load_tree_text("root:\n  sequence:\n    - succeed: {name: a}\n    - fail: {name: a}\nroot: 1\n", "f.yaml")
    text = messages(err.value)
    assert "f.yaml:5:1: duplicate key 'root'" in text
    with pytest.raises(LoadError) as err:
        load_tree_text("root:\n  sequence:\n    - succeed: {name: a}\n    - fail: {name: a}\n", "f.yaml")
    assert messages(err.value) == ["f.yaml:4:20: two siblings are named 'a'"]


@pytest.mark.parametrize("text, words", [
    ('root: {guard: {condition: {input: "{x}", op: [1], value: 1}, child: {succeed: }}}', "condition op must be"),
    ("params: {side: {type: [1]}}\nroot: {succeed: }", "unknown parameter type [1]"),
    ("root: {timeout: {seconds: .nan, child: {succeed: }}}", "expects float, got float nan"),
    ('root: {sequence: {name: "${x}", children: [{succeed: }]}}', "unresolved parameter '${x}'"),
    ("root: {scripted: {statuses: [sucess]}}", "unknown status 'sucess'"),
    ("root: {wait: {seconds: -1}}", "seconds must not be negative"),
    ("root: {parallel: {policy: selected, children: [{succeed: }]}}", "policy 'selected' needs"),
    ("root: {guard: {condition: {input: 3, value: 1}, child: {succeed: }}}", "wired to a blackboard key"),
    ("root: {retry: {times: '{n}', child: {succeed: }}}", "fixed when the tree loads"),
    ("root: {sequence: []}", "non-empty list of children"),
    ("root: {inverter: {}}", "needs a 'child:' node"),
    ("root: {subtree: {}}", "'subtree' needs 'file:'"),
    ("roots: {succeed: }", "unknown key 'roots' in tree file (did you mean 'root'?)"),
])
def test_odd_inputs_get_one_clear_message(text, words):
    """Cases found by fuzzing and probing: each is a diagnostic, never a Python error."""
    with pytest.raises(LoadError) as err:
        load_tree_text(text, "x.yaml")
    assert words in str(err.value)


def test_a_ros_backend_mistake_names_the_mission_file_and_the_option(write, repo):
    tree = repo / "trees" / "deliver.yaml"
    path = write("m.yaml", f"""mission: m
hal: {{backend: ros, ros: {{topics: {{sacn: base_scan}}, silence: -1, clock_timeout: 0, nmespace: /r1}}}}
tree: {tree}
params: {{person: alice, item: coffee}}
""")
    with pytest.raises(LoadError) as err:
        load_mission(path)
    found = messages(err.value)
    assert all(m.startswith(f"{path}:2:") for m in found), found
    assert any("unknown topic 'sacn'" in m for m in found) and any("silence must be" in m for m in found)
    assert any("unknown ros: key 'nmespace'" in m for m in found)
    assert any("clock_timeout must be" in m for m in found)
    path = write("n.yaml", f"mission: n\nhal: {{backend: rso}}\ntree: {tree}\n"
                           "params: {person: alice, item: coffee}\n")
    with pytest.raises(LoadError) as err:
        load_mission(path)
    assert any("unknown HAL backend 'rso' (did you mean 'ros'?)" in m for m in messages(err.value))


def test_the_ros_timeouts_a_mission_sets_reach_every_robots_config():
    from hal.ros.config import RosConfig

    config = RosConfig.read({"silence": 3, "clock_timeout": 30}).under("/r1")
    assert (config.namespace, config.silence, config.clock_timeout) == ("/r1", 3.0, 30.0)
    assert RosConfig().clock_timeout > RosConfig().silence  # a loaded simulator's stall is not a dead one
