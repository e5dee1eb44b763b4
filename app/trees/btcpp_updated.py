"""BehaviorTree.CPP's nodes that act on whether a blackboard entry was written since they last looked
(BT.CPP 4.10's src/actions/updated_action.cpp and src/decorators/updated_decorator.cpp): WasEntryUpdated,
SkipUnlessUpdated and WaitValueUpdate.

Each node keeps the write count (`StampedStorage.stamp`, BT.CPP's entry `sequence_id`) it saw last,
starting from 0, so its first look sees an entry written at least once as updated. An entry that is not
there is never updated, and the node keeps the count it had. The decorators look only when the child is
not running: a RUNNING child is ticked on to its end whatever the entry does. Halting one forgets that its
child was running (and halts the child, as 4.10 does; 4.8.2 left it running) but not the count it saw.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
from py_trees.common import Status

from app.trees.btcpp_controls import tick_child
from app.trees.btcpp_decorators import BtDecorator

Behaviour = py_trees.behaviour.Behaviour


class _Seen:
    """The count of writes of one entry a node saw last."""

    def __init__(self, key: str):
        self.key, self.count = key, 0

    def updated(self) -> bool:
        """Whether the entry is there and was written since the last look (which this look becomes)."""
        storage = py_trees.blackboard.Blackboard.storage
        if self.key not in storage:
            return False
        previous, self.count = self.count, storage.stamp(self.key)
        return previous != self.count


class WasEntryUpdated(Behaviour):
    """WasEntryUpdated: SUCCESS when the entry was written since the last tick of this node, else FAILURE."""

    def __init__(self, name: str, key: str):
        super().__init__(name)
        self.seen = _Seen(key)

    def update(self) -> Status:
        return Status.SUCCESS if self.seen.updated() else Status.FAILURE


class EntryUpdated(BtDecorator):
    """SkipUnlessUpdated (`otherwise` SKIPPED) / WaitValueUpdate (`otherwise` RUNNING): the child when the
    entry was written since the last look, else `otherwise`. A finished child is left as it ended (BT.CPP
    does not reset it), so its own pre-conditions are not tried again until its parent resets it."""

    def __init__(self, name: str, child: Behaviour, key: str, otherwise: Any):
        self.seen, self.otherwise = _Seen(key), otherwise
        super().__init__(name, child)

    def restart(self) -> None:
        self.child_running = False

    def stop(self, new_status: Status) -> None:
        if new_status is Status.INVALID and self.status is not Status.RUNNING:
            Behaviour.stop(self, new_status)  # BT.CPP resets a finished node's status only, not its child
            return
        super().stop(new_status)

    def run(self) -> Iterator[Behaviour]:
        if not self.child_running and not self.seen.updated():
            return self.otherwise
        status = yield from tick_child(self.decorated)
        self.child_running = status is Status.RUNNING
        return status
