"""YAML reading keeps positions and turns every problem into a located diagnostic."""

import pytest

from world.diagnostics import LoadError
from world.yaml_source import YList, YMap, parse_yaml


def test_positions_of_keys_values_and_items():
    data = parse_yaml("a: 1\nb:\n  - x\n  - {c: 2}\n", "f.yaml")
    assert isinstance(data, YMap) and data.pos == (1, 1)
    assert data.key_pos["b"] == (2, 1) and data.value_pos["a"] == (1, 4)
    items = data["b"]
    assert isinstance(items, YList) and items.item_pos == [(3, 5), (4, 5)]
    assert items[1].where("c") == (4, 9)


def test_scalars_keep_their_yaml_types():
    data = parse_yaml("i: 3\nf: 2.5\nb: true\nn: null\ns: '3'\n", "f.yaml")
    assert data == {"i": 3, "f": 2.5, "b": True, "n": None, "s": "3"}


@pytest.mark.parametrize("text, where, words", [
    ("a: [1, 2\n", (2, 1), "YAML syntax error"),
    ("a: 1\na: 2\n", (2, 1), "duplicate key 'a'"),
    ("a: !!int x\n", (1, 4), "cannot read value"),
    ("a: !custom {}\n", (1, 4), "YAML tag '!custom' is not supported"),
    ("--- 1\n--- 2\n", (2, 5), "expected one YAML document"),
    ("a: &x [*x]\n", (1, 4), "recursive YAML alias"),
])
def test_problems_are_located(text, where, words):
    with pytest.raises(LoadError) as err:
        parse_yaml(text, "f.yaml")
    (d,) = err.value.diagnostics
    assert (d.path, d.line, d.col) == ("f.yaml", *where) and words in d.message


def test_merge_keys_and_anchors_work():
    data = parse_yaml("base: &b {x: 1}\nmore:\n  <<: *b\n  y: 2\n", "f.yaml")
    assert data["more"] == {"x": 1, "y": 2}


def test_empty_document_is_none():
    assert parse_yaml("", "f.yaml") is None
    assert parse_yaml("# only a comment\n", "f.yaml") is None
