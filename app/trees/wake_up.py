"""BT.CPP's wake-up: a node that returns RUNNING only to give the tree a turn (AsyncSequence, AsyncFallback,
SequenceWithMemory after a child that started and succeeded, Repeat and RetryUntilSuccessful between runs)
asks to be woken, and BT.CPP's tickOnce, the way a robot's loop (Nav2's too) ticks a tree, ticks the root
again at once while the root is RUNNING and someone asked. `tick_while_woken` gives a built root that
behaviour, so one tick of ours is one tickOnce of BT.CPP's."""

from __future__ import annotations

from collections.abc import Iterator

import py_trees
from py_trees.common import Status

MAX_WAKES = 10_000  # a tree that asks for ever (a retry forever of a child that fails at once) hangs BT.CPP


class WakeUp:
    """The signal of one tree: set by its nodes, read and cleared by its root's tick."""

    def __init__(self) -> None:
        self.requested = False
        self.used = False  # a node of this tree can ask


def tick_while_woken(root: py_trees.behaviour.Behaviour, wake: WakeUp) -> None:
    """Make `root.tick` tick again while the root is RUNNING and a node asked to be woken."""
    tick_once = root.tick

    def tick() -> Iterator[py_trees.behaviour.Behaviour]:
        for _ in range(MAX_WAKES):
            wake.requested = False
            yield from tick_once()
            if root.status is not Status.RUNNING or not wake.requested:
                return
        raise RuntimeError(f"the tree under '{root.name}' asked to be woken {MAX_WAKES} times in one tick "
                           "(BT.CPP would tick it for ever)")

    root.tick = tick  # type: ignore[method-assign]


class WakingNode:
    """What BT.CPP's control nodes and decorators share here (btcpp_controls.BtControl, btcpp_decorators.
    BtDecorator): `run` is the node's tick (a generator returning its status), `restart` its halt(), and
    `woken` its emitWakeUpSignal."""

    wake_up: WakeUp | None = None  # set by the builder: the tree's wake-up signal

    def woken(self) -> Status:
        """RUNNING, asking the tree to tick again at once (BT.CPP's emitWakeUpSignal)."""
        if self.wake_up is not None:
            self.wake_up.requested = True
        return Status.RUNNING

    def restart(self) -> None:
        """BT.CPP's halt() of this node: back to its first state."""

    def run(self) -> Iterator[py_trees.behaviour.Behaviour]:
        raise NotImplementedError
        yield
