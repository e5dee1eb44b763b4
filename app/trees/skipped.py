"""SKIPPED, BehaviorTree.CPP 4's fifth status, for our py_trees nodes.

py_trees' `Status` is a closed enum (SUCCESS, FAILURE, RUNNING, INVALID) and its composites treat
anything but SUCCESS as a reason to stop, so SKIPPED cannot be one of its members nor pass through its
nodes. The design:

- `SKIPPED` is one object standing beside the enum, with the same `name` / `value` ("SKIPPED"), held in
  a node's `status` like any status, so the trace, the MCAP log and the view show it without a case of
  their own.
- Only our own nodes ever see it: a node that can come back SKIPPED (a `conditions` decorator with
  `skip_if` / `while`, `run_once`, `precondition` or `loop` told to skip, a BT.CPP composite whose
  children were all skipped) sits under our BT.CPP-semantics composites and decorators
  (`btcpp_controls`, `btcpp_decorators`), which the builder chooses wherever a child may be SKIPPED, and
  which treat it as BT.CPP 4.8 does (a Sequence goes on to the next child and is SKIPPED when every
  child was, a Parallel does not count it, ...). py_trees' own nodes keep every tree that has no
  SKIPPED in it.
- BT.CPP leaves a skipped node IDLE and only tells its parent; here the node holds SKIPPED until its
  parent resets it (to INVALID), so that the trace shows which nodes were skipped in a tick. Everything
  that asks "has this node started?" counts SKIPPED as IDLE (`idle`), as BT.CPP's pre-conditions do.
- BT.CPP resets a finished child to IDLE as soon as its parent is done with it, so its trace would
  lose every SUCCESS and FAILURE of the tick. Here `reset` halts a RUNNING child at once (as BT.CPP
  does, running its on_halted) but only marks a finished or skipped one, which `settle` resets just
  before the child is ticked again or its parent starts again: the same ticks, and the trace still
  shows how each node ended.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import Status


class _Skipped:
    """The SKIPPED status: quacks like a member of `py_trees.common.Status` where statuses are shown."""

    name = "SKIPPED"
    value = "SKIPPED"

    def __repr__(self) -> str:
        return "<Status.SKIPPED>"

    def __reduce__(self) -> str:
        return "SKIPPED"


SKIPPED: Any = _Skipped()


def idle(status: Any) -> bool:
    """Not started in BT.CPP's sense: IDLE (our INVALID) or SKIPPED."""
    return status is Status.INVALID or status is SKIPPED


def completed(status: Any) -> bool:
    """BT.CPP's isStatusCompleted: SUCCESS or FAILURE."""
    return status is Status.SUCCESS or status is Status.FAILURE


def reset(node: py_trees.behaviour.Behaviour) -> None:
    """BT.CPP's resetChild / haltChild: halt it now if RUNNING; a finished one goes back to IDLE (INVALID
    here) when it is next settled."""
    if node.status is Status.RUNNING:
        node.stop(Status.INVALID)
    elif node.status is not Status.INVALID:
        node.bt_reset = True  # type: ignore[attr-defined]


def settle(node: py_trees.behaviour.Behaviour) -> None:
    """Carry out a reset that `reset` put off."""
    if getattr(node, "bt_reset", False):
        node.bt_reset = False  # type: ignore[attr-defined]
        if node.status is not Status.INVALID:
            node.stop(Status.INVALID)


STATUS_WORDS = {"success": Status.SUCCESS, "failure": Status.FAILURE, "running": Status.RUNNING,
                "skipped": SKIPPED}
"""The statuses a tree may name (precondition's `else`, loop's `if_empty`), BT.CPP's words lower-cased."""
