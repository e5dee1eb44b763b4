"""The `conditions` decorator: BehaviorTree.CPP 4's pre- and post-conditions of a node (`_failureIf`,
`_successIf`, `_skipIf`, `_while`; `_onSuccess`, `_onFailure`, `_post`, `_onHalted`), as TreeNode::executeTick
and haltNode run them (src/tree_node.cpp, 4.8).

Before a tick of a node that has not started (IDLE or SKIPPED) the pre-conditions are tried in BT.CPP's
order: failure_if true -> FAILURE, success_if true -> SUCCESS, skip_if true -> SKIPPED, while false -> SKIPPED,
each without ticking the node. While the node is RUNNING only `while` is checked: false halts the node
(running on_halted) and returns SKIPPED. When the node (or a pre-condition) gives SUCCESS or FAILURE, the
script of that outcome runs, then `post`. Halted by its parent while RUNNING, it runs on_halted.

In BT.CPP these are attributes of the node itself; here they wrap it, so the trace shows the decorator
with the status BT.CPP's node would have (SKIPPED included) and the node beneath it.
"""

from __future__ import annotations

from collections.abc import Iterator

import py_trees
from py_trees.common import Status

from app.trees.nodes import PRE
from app.trees.scripts import BoundScript
from app.trees.skipped import SKIPPED, completed, idle, reset


class Conditions(py_trees.decorators.Decorator):
    """The child ticked as BT.CPP ticks a node with these pre- and post-condition scripts."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, scripts: dict[str, BoundScript]):
        super().__init__(name=name, child=child)
        self.pre = [(cond, scripts[cond]) for cond in PRE if cond in scripts]
        self.scripts = scripts

    def _precondition(self):
        if idle(self.status):
            for cond, script in self.pre:
                holds = script.holds()
                if holds and cond != "while":
                    return {"failure_if": Status.FAILURE, "success_if": Status.SUCCESS, "skip_if": SKIPPED}[cond]
                if not holds and cond == "while":
                    return SKIPPED
        elif self.status is Status.RUNNING and "while" in self.scripts and not self.scripts["while"].holds():
            reset(self.decorated)
            self._run("on_halted")
            return SKIPPED
        return None

    def _run(self, cond: str) -> None:
        script = self.scripts.get(cond)
        if script is not None:
            script.run()

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        outcome = self._precondition()
        if outcome is None:
            yield from self.decorated.tick()
            outcome = self.decorated.status
        if completed(outcome):
            self._run("on_success" if outcome is Status.SUCCESS else "on_failure")
            self._run("post")
        self.status = outcome
        yield self

    def update(self) -> Status:
        return self.decorated.status

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.status is Status.RUNNING:
            self._run("on_halted")
