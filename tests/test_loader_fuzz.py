"""Random and mutated YAML never makes the loaders raise anything but the project's LoadError."""

from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.run.mission import load_mission
from app.trees.loader import load_tree_text
from app.trees.nodes import CONTROL_NODES
from skills.base import skill_types
from world.diagnostics import LoadError

REPO = Path(__file__).resolve().parents[1]
SHIPPED = [p.read_text() for p in sorted((REPO / "trees").glob("*.yaml"))]
MISSION_TEXT = (REPO / "missions" / "square.yaml").read_text() + (  # with faults, for their reader too
    "world:\n  faults:\n    - lidar_dropout@3:2\n    - {kind: door_jam, at: 0, door: d1_lab}\n"
    "    - {kind: kidnap, at: 5, location: l1_101, robot: bwibot}\n")
TREE_PATH = str(REPO / "trees" / "fuzzed.yaml")

WORDS = sorted({*CONTROL_NODES, *skill_types(), "subtree", "children", "child", "name", "memory", "times",
                "seconds", "policy", "selected", "condition", "input", "op", "value", "file", "params", "root",
                "tree", "doc", "statuses", "distance", "degrees", "message", "output", "type", "default"})
SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True),
                    st.sampled_from(["${side}", "{key}", "${nope}", "{/abs/key}", "drive_side.yaml", "all",
                                     "==", "success", "x", "", "${", "{bad key}"]),
                    st.text(max_size=8))
DATA = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.one_of(st.sampled_from(WORDS), st.text(max_size=5), st.integers()), inner, max_size=4),
), max_leaves=25)


def load_quietly(text: str) -> None:
    try:
        load_tree_text(text, TREE_PATH)
    except LoadError as exc:
        assert exc.diagnostics and all(d.line >= 1 and d.col >= 1 for d in exc.diagnostics)


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_random_text(text):
    load_quietly(text)


@settings(max_examples=400, deadline=None)
@given(DATA)
def test_random_structures(data):
    load_quietly(yaml.safe_dump({"root": data}, allow_unicode=True))
    load_quietly(yaml.safe_dump(data, allow_unicode=True))


@st.composite
def mutated(draw, sources=SHIPPED + [MISSION_TEXT]):
    text = draw(st.sampled_from(sources))
    for _ in range(draw(st.integers(1, 6))):
        pos = draw(st.integers(0, max(len(text) - 1, 0)))
        op = draw(st.sampled_from(["delete", "insert", "replace", "duplicate"]))
        chunk = draw(st.sampled_from([":", "-", " ", "\n", "{", "}", "[", "]", "'", '"', "&a", "*a", "!!",
                                      "${side}", "0", "x", "\t", "  "]))
        if op == "delete":
            text = text[:pos] + text[pos + draw(st.integers(1, 10)):]
        elif op == "insert":
            text = text[:pos] + chunk + text[pos:]
        elif op == "replace":
            text = text[:pos] + chunk + text[pos + 1:]
        else:
            line_start = text.rfind("\n", 0, pos) + 1
            line_end = text.find("\n", pos)
            line = text[line_start:line_end if line_end >= 0 else len(text)]
            text = text[:line_start] + line + "\n" + text[line_start:]
    return text


@settings(max_examples=400, deadline=None)
@given(mutated())
def test_mutated_trees(text):
    load_quietly(text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=mutated(sources=[MISSION_TEXT]))
def test_mutated_missions(text, tmp_path):
    path = tmp_path / "m.yaml"
    (tmp_path / "trees").mkdir(exist_ok=True)
    for tree in (REPO / "trees").glob("*.yaml"):
        (tmp_path / "trees" / tree.name).write_text(tree.read_text())
    path.write_text(text.replace("../trees/", "trees/"))
    try:
        load_mission(path)
    except LoadError as exc:
        assert exc.diagnostics
