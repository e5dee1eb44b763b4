"""The builder's half for BehaviorTree.CPP's semantics: which nodes tick as BT.CPP 4.8 does, and making them.

The control nodes that only BT.CPP has (conditions, if_then_else, switch, run_once, loop, script, ...) are
always BT.CPP's. Those both have (sequence, selector, parallel, retry, repeat, timeout, delay, inverter,
force_success, force_failure, subtree, guard) are py_trees' (fast, and what YAML trees always ticked with) unless a
child may come back SKIPPED, which py_trees' cannot take, or has pre-conditions (tried only after BT.CPP's
resets), or the tree is built with `btcpp=True`; a sequence
or selector that is asynchronous, or a sequence that keeps its place after a failure, is always BT.CPP's
(AsyncSequence, AsyncFallback, SequenceWithMemory: they are BT.CPP's nodes).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import py_trees
from py_trees.common import Status

from app.trees import btcpp_controls as bc
from app.trees import btcpp_decorators as bd
from app.trees import btcpp_updated as bu
from app.trees.conditions import Conditions
from app.trees.scripts import BoundScript
from app.trees.skipped import SKIPPED, STATUS_WORDS
from app.trees.spec import KeyRef, NodeSpec
from skills.basic import COMPARISONS
from skills.context import Context

Behaviour = py_trees.behaviour.Behaviour
BTCPP_ONLY = ("conditions", "if_then_else", "try_catch", "while_do_else", "switch", "parallel_all", "run_once",
              "precondition", "keep_running_until_failure", "loop", "script", "script_condition", "unset",
              "was_entry_updated", "skip_unless_updated", "wait_value_update")
SHARED = ("sequence", "selector", "parallel", "retry", "repeat", "timeout", "delay", "inverter", "force_success",
          "force_failure", "subtree", "guard")


def may_skip(spec: NodeSpec) -> bool:
    """Whether the node or one below it can return SKIPPED."""
    for s in spec.walk():
        a = s.args
        if s.kind == "conditions" and ("skip_if" in a or "while" in a):
            return True
        if (s.kind == "run_once" and a.get("then_skip")) or (s.kind == "precondition" and a.get("else") == "skipped"):
            return True
        if s.kind == "loop" and a.get("if_empty") == "skipped":
            return True
        if s.kind == "skip_unless_updated":
            return True
    return False


def wants_btcpp(spec: NodeSpec, btcpp: bool) -> bool:
    a = spec.args
    if spec.kind in BTCPP_ONLY or (spec.kind == "retry" and a.get("times") == -1):  # py_trees' has no forever
        return True
    if spec.kind in ("sequence", "selector") and (a.get("asynchronous") or a.get("restart_on_failure") is False):
        return True  # AsyncSequence, AsyncFallback, SequenceWithMemory: BT.CPP's own
    if spec.kind == "parallel" and (a.get("policy") == "selected" or a.get("synchronise") is False):
        return False  # py_trees' own policies, which BT.CPP's Parallel has not (nor can they take SKIPPED)
    # a conditions child too: its pre-conditions are tried only when its parent has reset it, as BT.CPP's do
    return spec.kind in SHARED and (btcpp or any(c.kind == "conditions" or may_skip(c) for c in spec.children))


def _read(value: Any) -> Any:
    """A wired argument's value now: a key's (None when it is not there) or the literal."""
    if isinstance(value, KeyRef):
        return py_trees.blackboard.Blackboard.storage.get(value.key)
    return value


class Script(py_trees.behaviour.Behaviour):
    """Script (SUCCESS after running its code) or ScriptCondition (SUCCESS when its code is true)."""

    def __init__(self, name: str, code: BoundScript, condition: bool):
        super().__init__(name)
        self.code, self.condition = code, condition

    def update(self) -> Status:
        if self.condition:
            return Status.SUCCESS if self.code.holds() else Status.FAILURE
        self.code.run()
        return Status.SUCCESS


def guard_condition(condition: dict[str, Any]) -> Callable[[], bool]:
    """Our guard's condition as a test of the blackboard now."""
    key = condition["input"].key
    compare = COMPARISONS[condition["op"]]
    value = condition["value"]
    storage = py_trees.blackboard.Blackboard.storage

    def holds() -> bool:
        if key not in storage:
            return False
        try:
            return bool(compare(storage[key], value))
        except TypeError:
            return False

    return holds


class Unset(py_trees.behaviour.Behaviour):
    """UnsetBlackboard: the entry removed (if it is there), SUCCESS."""

    def __init__(self, name: str, key: str):
        super().__init__(name)
        self.key = key

    def update(self) -> Status:
        py_trees.blackboard.Blackboard.storage.pop(self.key, None)
        return Status.SUCCESS


def make_btcpp(s: NodeSpec, kids: list[Behaviour], context: Context) -> Behaviour:
    """The node `s` ticking as BT.CPP's, over its built children."""
    a, k, name = s.args, s.kind, s.name
    if k == "sequence" and not a["memory"]:
        return bc.Reactive(name, kids)
    if k == "sequence":
        return bc.Sequence(name, kids, asynchronous=a.get("asynchronous", False),
                           keep_place=not a["restart_on_failure"])
    if k == "selector" and not a["memory"]:
        return bc.Reactive(name, kids, fallback=True)
    if k == "selector":
        return bc.Sequence(name, kids, asynchronous=a.get("asynchronous", False), fallback=True)
    if k == "parallel":
        counts = {"all": (-1, 1), "one": (1, 1)}.get(a["policy"], (a["success_count"], a["failure_count"]))
        return bc.Parallel(name, kids, *counts)
    if k == "parallel_all":
        return bc.ParallelAll(name, kids, a["max_failures"])
    if k == "if_then_else":
        return bc.IfThenElse(name, kids)
    if k == "while_do_else":
        return bc.WhileDoElse(name, kids)
    if k == "try_catch":
        return bc.TryCatch(name, kids, a["catch_on_halt"])
    if k == "switch":
        return bc.Switch(name, kids, a["variable"], list(a["cases"]), read=_read)
    if k in ("script", "script_condition"):
        return Script(name, a["code"], condition=k == "script_condition")
    if k == "unset":
        return Unset(name, a["key"].key)
    if k == "was_entry_updated":
        return bu.WasEntryUpdated(name, a["entry"].key)
    child = kids[0]
    if k == "conditions":
        return Conditions(name, child, {c: v for c, v in a.items() if isinstance(v, BoundScript)})
    if k == "subtree":
        return bd.PassThrough(name, child)
    if k == "guard":
        return bd.Guard(name, child, guard_condition(a["condition"]))
    if k == "inverter":
        return bd.Inverter(name, child)
    if k in ("force_success", "force_failure"):
        return bd.Force(name, child, Status.SUCCESS if k == "force_success" else Status.FAILURE)
    if k in ("retry", "repeat"):
        return bd.Loop(name, child, a["times"], repeat=k == "repeat")
    if k in ("skip_unless_updated", "wait_value_update"):
        return bu.EntryUpdated(name, child, a["entry"].key, SKIPPED if k == "skip_unless_updated" else Status.RUNNING)
    if k == "keep_running_until_failure":
        return bd.KeepRunningUntilFailure(name, child)
    if k == "run_once":
        return bd.RunOnce(name, child, a["then_skip"])
    if k == "precondition":
        return bd.Precondition(name, child, a["if"], STATUS_WORDS[a["else"]])
    if k == "delay":
        return bd.Delay(name, child, a["seconds"], context.clock)
    if k == "timeout":
        return bd.Timeout(name, child, a["seconds"], context.clock)
    if k == "loop":
        return _queue_loop(s, child)
    raise ValueError(f"no BT.CPP node for '{k}'")


def _queue_loop(s: NodeSpec, child: Behaviour) -> Behaviour:
    queue, out = s.args["queue"], s.args["value"].key

    def write(value: Any) -> None:
        py_trees.blackboard.Blackboard.storage[out] = value

    def read() -> Any:
        return _read(queue)

    def store(rest: list[Any]) -> None:
        # not a write: BT.CPP pops a blackboard queue in place, and its entry's sequence_id stays
        dict.__setitem__(py_trees.blackboard.Blackboard.storage, queue.key, rest)

    return bd.QueueLoop(s.name, child, queue, write, read, store, STATUS_WORDS[s.args["if_empty"]])
