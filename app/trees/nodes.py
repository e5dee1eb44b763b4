"""The control nodes of the YAML tree language: composites and decorators, and their arguments.

This catalog is the single description of the control vocabulary: the loader checks YAML
against it, the builder turns it into py_trees nodes, and the JSON Schema is generated from it.
Skills (the leaves) are described by their own ports instead (see `skills.base`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from app.trees.nav2_nodes import nav2_control_nodes

REQUIRED = object()
"""Marks an argument without a default."""


@dataclass(frozen=True)
class Arg:
    """One argument of a control node, e.g. `times` of `retry`."""

    name: str
    type: Any
    default: Any = REQUIRED
    doc: str = ""
    choices: tuple[Any, ...] = ()
    minimum: float | None = None
    infinite: bool = False  # a float that may be infinite (inf: no limit)
    script: bool = False  # BT.CPP script text, parsed and bound to the tree's keys as the tree loads
    wired: bool = False  # a literal or a blackboard key, read when the node ticks
    output: bool = False  # a blackboard key ('{goal}'), not a value: one the node writes (or reads and writes)
    forever: bool = False  # -1 is allowed below `minimum`: no limit


@dataclass(frozen=True)
class ControlNode:
    """A composite (has `children`) or a decorator (has one `child`)."""

    tag: str
    category: str  # "composite", "decorator" or "leaf" (a BT.CPP built-in action or condition)
    doc: str
    args: tuple[Arg, ...] = ()
    children: tuple[int, int] = (1, 1_000_000)  # how many children a composite takes


PRE = ("failure_if", "success_if", "skip_if", "while")
POST = ("on_success", "on_failure", "post", "on_halted")
BTCPP_NAMES = {"failure_if": "_failureIf", "success_if": "_successIf", "skip_if": "_skipIf", "while": "_while",
               "on_success": "_onSuccess", "on_failure": "_onFailure", "post": "_post", "on_halted": "_onHalted"}
"""The `conditions` decorator's arguments (BT.CPP's pre- and post-conditions) -> BT.CPP's attributes."""


def _btcpp_nodes() -> tuple[ControlNode, ...]:
    """The control nodes that come from BehaviorTree.CPP 4.8 and tick as it does (see `build_btcpp`)."""
    status = ("success", "failure", "skipped")
    entry = Arg("entry", object, REQUIRED, "the blackboard entry watched, like '{goal}'", output=True)
    when = {"failure_if": "FAILURE without ticking the node, when true before it starts",
            "success_if": "SUCCESS without ticking the node, when true before it starts",
            "skip_if": "SKIPPED without ticking the node, when true before it starts",
            "while": "SKIPPED when false before the node starts; while it runs, false halts it (SKIPPED)",
            "on_success": "run when the node succeeds", "on_failure": "run when the node fails",
            "post": "run when the node succeeds or fails", "on_halted": "run when the node is halted"}
    return (
        ControlNode("conditions", "decorator",
                    "BT.CPP's pre- and post-conditions of the child (scripts): "
                    + ", ".join(f"{c} ({BTCPP_NAMES[c]})" for c in (*PRE, *POST)) + ". A parent goes on past "
                    "a SKIPPED child; a sequence or fallback whose children were all skipped is SKIPPED.",
                    tuple(Arg(c, str, None, when[c], script=True) for c in (*PRE, *POST))),
        ControlNode("if_then_else", "composite",
                    "Tick the first child until it finishes; on SUCCESS the second, on FAILURE the third "
                    "(FAILURE without one) to its end (BT.CPP's IfThenElse). As BT.CPP's, it loads with any number of "
                    "children and fails on its first tick unless it has 2 or 3.", children=(1, 1_000_000)),
        ControlNode("try_catch", "composite",
                    "All children but the last as a sequence; when one fails, the last runs to its end and "
                    "this FAILs whatever it returned (BT.CPP 4.10's TryCatch).",
                    (Arg("catch_on_halt", bool, False, "run the last child once too when halted in the others"),),
                    children=(2, 1_000_000)),
        ControlNode("while_do_else", "composite",
                    "Tick the first child every tick: while it succeeds tick the second, when it fails the "
                    "third (FAILURE without one), halting the other (BT.CPP's WhileDoElse). It loads with any "
                    "number of children and fails on its first tick unless it has 2 or 3, as BT.CPP's.",
                    children=(1, 1_000_000)),
        ControlNode("switch", "composite",
                    "Tick the child of the first case equal to `variable` (as text, or as numbers), else the "
                    "last child: one child per case and a default (BT.CPP's Switch2 to Switch6).",
                    (Arg("variable", object, REQUIRED, "the value to switch on, usually a blackboard key", wired=True),
                     Arg("cases", list, REQUIRED, "the case values, 2 to 6")), children=(3, 7)),
        ControlNode("parallel_all", "composite",
                    "Tick every child to its end; FAILURE when at least `max_failures` failed, else SUCCESS "
                    "(BT.CPP's ParallelAll).",
                    (Arg("max_failures", int, 1, "failures that fail it (-1: all, ...)"),)),
        ControlNode("run_once", "decorator",
                    "Tick the child until it finishes once; afterwards SKIPPED, or with then_skip: false the "
                    "status it finished with (BT.CPP's RunOnce).",
                    (Arg("then_skip", bool, True, "SKIPPED after the first run (false: that run's status)"),)),
        ControlNode("precondition", "decorator",
                    "Tick the child when the script `if` holds (and on while it runs), else return `else` "
                    "(BT.CPP's Precondition).",
                    (Arg("if", str, REQUIRED, "the condition (a script)", script=True),
                     Arg("else", str, "failure", "the status when it does not hold",
                         choices=("success", "failure", "running", "skipped")))),
        ControlNode("keep_running_until_failure", "decorator",
                    "RUNNING while the child succeeds (ticking it again on the next tick), FAILURE when it "
                    "fails (BT.CPP's KeepRunningUntilFailure)."),
        ControlNode("loop", "decorator",
                    "Take the first item of `queue` into `value` and tick the child, one item per run of it, "
                    "RUNNING until the queue is empty, then `if_empty`; FAILURE when the child fails "
                    "(BT.CPP's LoopInt, LoopDouble, LoopString, LoopBool). A listed queue starts full on each "
                    "run; a queue on the blackboard is used up there.",
                    (Arg("queue", list, REQUIRED, "the items, or a blackboard key holding a list", wired=True),
                     Arg("value", object, REQUIRED, "the key each item is written to", output=True),
                     Arg("if_empty", str, "success", "the status once the queue is empty", choices=status))),
        ControlNode("script", "leaf", "Run a BT.CPP script on the blackboard, then SUCCESS (BT.CPP's Script).",
                    (Arg("code", str, REQUIRED, "the script: x := 1; count += 1; msg := 'at ' .. place",
                         script=True),)),
        ControlNode("unset", "leaf", "Remove a blackboard entry, then SUCCESS (BT.CPP's UnsetBlackboard).",
                    (Arg("key", object, REQUIRED, "the entry to remove", output=True),)),
        ControlNode("was_entry_updated", "leaf",
                    "SUCCESS when the entry was written since this node last looked (at its first look: when "
                    "it was ever written), else FAILURE (BT.CPP's WasEntryUpdated).", (entry,)),
        ControlNode("skip_unless_updated", "decorator",
                    "Tick the child when the entry was written since this node last looked, and on to its "
                    "end while it runs; else SKIPPED (BT.CPP's SkipUnlessUpdated).", (entry,)),
        ControlNode("wait_value_update", "decorator",
                    "Tick the child when the entry was written since this node last looked, and on to its "
                    "end while it runs; else RUNNING (BT.CPP's WaitValueUpdate).", (entry,)),
        ControlNode("script_condition", "leaf",
                    "SUCCESS when the script's value is true, else FAILURE (BT.CPP's ScriptCondition).",
                    (Arg("code", str, REQUIRED, "the condition: battery > 20 && !lost", script=True),)),
    )



CONTROL_NODES: dict[str, ControlNode] = {
    node.tag: node
    for node in (
        ControlNode(
            "sequence", "composite",
            "Tick children in order until one fails. With memory, a RUNNING child is resumed on the next "
            "tick; without memory (reactive), earlier children are re-ticked every tick.",
            (Arg("memory", bool, True, "resume from the running child instead of starting over"),
             Arg("restart_on_failure", bool, True, "after a FAILURE start again at the first child (false: at the "
                 "child that failed, like BT.CPP's SequenceWithMemory; needs memory)"),
             Arg("asynchronous", bool, None, "after a child succeeds, RUNNING for one tick before the next child "
                 "(BT.CPP's AsyncSequence; needs memory)")),
        ),
        ControlNode(
            "selector", "composite",
            "Tick children in priority order until one succeeds. Without memory (reactive, the default) a "
            "higher-priority child that succeeds interrupts a running lower one.",
            (Arg("memory", bool, False, "resume from the running child instead of starting over"),
             Arg("asynchronous", bool, None, "after a child fails, RUNNING for one tick before the next child "
                 "(BT.CPP's AsyncFallback; needs memory)")),
        ),
        ControlNode(
            "parallel", "composite",
            "Tick all children every tick. Policy all: SUCCESS when all succeed; one: when any succeeds; "
            "selected: when the named children succeed; with these any FAILURE fails the parallel. Policy count "
            "(BT.CPP's Parallel): tick the children not finished yet, one after another; SUCCESS once "
            "success_count have succeeded, FAILURE once failure_count have failed or too few are left to succeed.",
            (
                Arg("policy", str, "all", "success policy", choices=("all", "one", "selected", "count")),
                Arg("synchronise", bool, True, "stop re-ticking children that already succeeded"),
                Arg("selected", list, [], "names of the children that must succeed (policy: selected)"),
                Arg("success_count", int, -1, "successes needed (policy: count; -1: all, -2: all but one, ...)"),
                Arg("failure_count", int, 1, "failures that fail it (policy: count; -1: all, ...)"),
            ),
        ),
        ControlNode("retry", "decorator", "Re-run the child after a FAILURE, up to `times` failures in all "
                    "(-1: until it succeeds).",
                    (Arg("times", int, REQUIRED, "failures allowed before giving up (-1: no limit)", minimum=1,
                         forever=True),)),
        ControlNode("repeat", "decorator",
                    "Re-run the child after each SUCCESS until it has succeeded `times` times (-1: forever); "
                    "a FAILURE fails at once.",
                    (Arg("times", int, REQUIRED, "successes needed (-1: repeat forever)", minimum=-1),)),
        ControlNode("timeout", "decorator",
                    "FAILURE (and stop the child) when the child is still RUNNING after `seconds` of mission "
                    "time (the injected clock, simulated in simulation).",
                    (Arg("seconds", float, REQUIRED, "time allowed (inf: no limit)", minimum=0.0, infinite=True),)),
        ControlNode("delay", "decorator",
                    "Wait `seconds` of mission time (RUNNING), then tick the child and return its status; "
                    "start waiting again when the child has finished.",
                    (Arg("seconds", float, REQUIRED, "time to wait before the child", minimum=0.0),)),
        ControlNode("inverter", "decorator", "Swap the child's SUCCESS and FAILURE."),
        ControlNode("force_success", "decorator", "Report SUCCESS when the child finishes, whatever it returned."),
        ControlNode("force_failure", "decorator", "Report FAILURE when the child finishes, whatever it returned."),
        ControlNode("guard", "decorator",
                    "Check a blackboard condition every tick before the child; when it does not hold, stop "
                    "the child and FAIL. condition: {input: '{key}', op: '==', value: V}.",
                    (Arg("condition", dict, REQUIRED, "{input: '{key}', op: == != < <= > >=, value: V}"),)),
        *_btcpp_nodes(),
    )
}

SUBTREE_TAG = "subtree"
SUBTREE_DOC = "Include another tree file with parameters, in its own blackboard namespace."
NAME_KEY = "name"

CONTROL_NODES.update(nav2_control_nodes(ControlNode, Arg, REQUIRED))
