"""Turn a checked `NodeSpec` into a live py_trees tree for one run.

The built tree uses py_trees' own composites and decorators wherever their semantics fit,
so a tree from YAML ticks as fast as the same tree written by hand; BehaviorTree.CPP's nodes (and
py_trees' counterparts where a child may be SKIPPED, or everywhere with `btcpp=True`) come from
`build_btcpp`. Every node keeps its `path`; `Built.nodes` lists (path, behaviour) in tick order for the trace.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import ParallelPolicy
from py_trees.ports_utils import sanitize_name_for_blackboard_use

from app.trees import nav2_controls
from app.trees.build_btcpp import guard_condition, make_btcpp, wants_btcpp
from app.trees.decorators import CountingParallel, Delay, Timeout
from app.trees.nav2_nodes import NAV2_CONTROLS
from app.trees.nodes import SUBTREE_TAG
from app.trees.spec import KeyRef, NodeSpec
from app.trees.wake_up import WakeUp, WakingNode, tick_while_woken
from skills.base import skill_types
from skills.context import Context

Behaviour = py_trees.behaviour.Behaviour


@dataclass
class Built:
    """A built tree: its root and every node by path, in depth-first tick order."""

    root: Behaviour
    nodes: list[tuple[str, Behaviour]]
    specs: dict[str, NodeSpec]


def node_storage_key(spec: NodeSpec, port: str) -> str:
    """Where an unwired output port writes: a key under `/_nodes/` named by the node's path."""
    parts = [sanitize_name_for_blackboard_use(p) for p in spec.path.split("/")]
    return "/_nodes/" + "/".join(parts) + "/" + port


def build(spec: NodeSpec, context: Context, btcpp: bool = False) -> Built:
    """Instantiate the tree. Building cannot fail on input: the loader has checked it. With `btcpp`, every
    control node ticks as BT.CPP 4.8's (see `build_btcpp`)."""
    skills = skill_types()
    nodes: list[tuple[str, Behaviour]] = []
    specs: dict[str, NodeSpec] = {}

    def make(s: NodeSpec) -> Behaviour:
        kids = [make(c) for c in s.children]
        a = s.args
        if wants_btcpp(s, btcpp):
            node: Behaviour = make_btcpp(s, kids, context)
        elif s.kind == "sequence":
            node = py_trees.composites.Sequence(s.name, memory=a["memory"], children=kids)
        elif s.kind == "selector":
            node = py_trees.composites.Selector(s.name, memory=a["memory"], children=kids)
        elif s.kind == "parallel" and a["policy"] == "count":
            node = CountingParallel(s.name, kids, success_count=a["success_count"], failure_count=a["failure_count"])
        elif s.kind == "parallel":
            policy: ParallelPolicy.Base
            if a["policy"] == "all":
                policy = ParallelPolicy.SuccessOnAll(synchronise=a["synchronise"])
            elif a["policy"] == "one":
                policy = ParallelPolicy.SuccessOnOne()
            else:
                chosen = [k for k, c in zip(kids, s.children) if c.name in a["selected"]]
                policy = ParallelPolicy.SuccessOnSelected(chosen, synchronise=a["synchronise"])
            node = py_trees.composites.Parallel(s.name, policy=policy, children=kids)
        elif s.kind == "retry":
            node = py_trees.decorators.Retry(s.name, kids[0], num_failures=a["times"])
        elif s.kind == "repeat":
            node = py_trees.decorators.Repeat(s.name, kids[0], num_success=a["times"])
        elif s.kind == "timeout":
            node = Timeout(s.name, kids[0], duration=a["seconds"], clock=context.clock)
        elif s.kind == "delay":
            node = Delay(s.name, kids[0], duration=a["seconds"], clock=context.clock)
        elif s.kind == "inverter":
            node = py_trees.decorators.Inverter(s.name, kids[0])
        elif s.kind == "force_success":
            node = py_trees.decorators.FailureIsSuccess(s.name, kids[0])
        elif s.kind == "force_failure":
            node = py_trees.decorators.SuccessIsFailure(s.name, kids[0])
        elif s.kind == "guard":
            node = py_trees.decorators.EternalGuard(s.name, kids[0], condition=guard_condition(a["condition"]))
        elif s.kind in NAV2_CONTROLS:
            node = nav2_controls.build(s.kind, s.name, kids, a, context)
        elif s.kind == SUBTREE_TAG:
            node = py_trees.decorators.PassThrough(s.name, kids[0])
        else:
            node = _make_skill(skills[s.kind], s, context)
        made[s.path] = node
        return node

    made: dict[str, Behaviour] = {}
    wake = WakeUp()
    root = make(spec)
    for behaviour in made.values():
        if isinstance(behaviour, WakingNode):
            behaviour.wake_up = wake
            wake.used = True
    if wake.used:
        tick_while_woken(root, wake)
    for s_node in spec.walk():
        nodes.append((s_node.path, made[s_node.path]))
        specs[s_node.path] = s_node
    return Built(root, nodes, specs)


def _make_skill(cls: type, s: NodeSpec, context: Context) -> Behaviour:
    node = cls(name=s.name, context=context)
    remappings: dict[str, str] = {}
    literals: dict[str, Any] = {}
    for port in [*cls.input_ports(), *cls.output_ports()]:
        value = s.args.get(port)
        if isinstance(value, KeyRef):
            remappings[port] = value.key
        elif port in s.args:
            literals[port] = value
            remappings[port] = node_storage_key(s, port)
        else:
            remappings[port] = node_storage_key(s, port)
    node.wire(remappings, literals, s.namespace)
    return node
