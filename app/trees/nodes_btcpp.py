"""The control nodes of the tree language that come from BehaviorTree.CPP 4.8 (and tick as it does, see
`btcpp_controls`, `btcpp_decorators`, `conditions`): their YAML tags, arguments and documentation.
`nodes.CONTROL_NODES` lists them with the others."""

from __future__ import annotations

from typing import TYPE_CHECKING

from app.trees.conditions import BTCPP_NAMES, POST, PRE

if TYPE_CHECKING:
    from app.trees.nodes import ControlNode


def _nodes() -> tuple["ControlNode", ...]:
    from app.trees.nodes import REQUIRED, Arg, ControlNode

    status = ("success", "failure", "skipped")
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
                    "(FAILURE without one) to its end (BT.CPP's IfThenElse).", children=(2, 3)),
        ControlNode("while_do_else", "composite",
                    "Tick the first child every tick: while it succeeds tick the second, when it fails the "
                    "third (FAILURE without one), halting the other (BT.CPP's WhileDoElse).", children=(2, 3)),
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
        ControlNode("script_condition", "leaf",
                    "SUCCESS when the script's value is true, else FAILURE (BT.CPP's ScriptCondition).",
                    (Arg("code", str, REQUIRED, "the condition: battery > 20 && !lost", script=True),)),
    )


BTCPP_NODES = _nodes()
