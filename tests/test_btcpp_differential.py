"""The differential test: hypothesis builds random trees of BT.CPP's built-in control nodes and decorators over
scripted leaves, with pre- and post-conditions here and there, and both engines tick each one: ours (every
control node as BT.CPP's, `btcpp=True`) and the real BehaviorTree.CPP 4.8 through its harness. Per tick, the
root's status and every tick of every leaf must be the same (tests/btcpp_ticks.py; the trees:
tests/btcpp_trees.py)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from tests.btcpp_ticks import disagreement, document
from tests.btcpp_trees import TREES, named

pytestmark = pytest.mark.needs("btcpp")

@settings(max_examples=10, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(TREES)
def test_bt_cpp_and_we_tick_random_trees_alike(tmp_path, body):
    path = tmp_path / "t.xml"
    path.write_text(document('<Sequence><Script code="k := 0"/>' + named(body) + "</Sequence>"))
    assert disagreement(path, 6) == ""
