"""BehaviorTree.CPP 4.8's decorators (src/decorators/*.cpp, include/behaviortree_cpp/decorators/*.h),
tick for tick, on py_trees: Inverter, ForceSuccess, ForceFailure, RetryUntilSuccessful, Repeat,
KeepRunningUntilFailure, RunOnce, Precondition, Delay, Timeout, LoopInt/Double/String/Bool and the
SubTree node.

As in `btcpp_controls`: SKIPPED passes through as BT.CPP passes it, finished children are reset, and the
loops return RUNNING after a child that was IDLE finished (BT.CPP's wake-up, ticking exactly once); a child
that was RUNNING and finishes is run again in the same tick. Delay and Timeout count the mission clock and,
like BT.CPP's timers, act between ticks: a delay is never over on its first tick, a timeout ends a child
still RUNNING on the first tick at or after its deadline, before ticking it (0 means no timeout).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import py_trees
from py_trees.common import Status

from app.trees.btcpp_controls import tick_child
from app.trees.scripts import BoundScript
from app.trees.skipped import SKIPPED, completed, idle, reset, settle
from app.trees.wake_up import WakingNode
from hal.clock import Clock

Behaviour = py_trees.behaviour.Behaviour


class BtDecorator(WakingNode, py_trees.decorators.Decorator):
    """A BT.CPP decorator: `run` is its tick (a generator returning the status); halting calls `restart`."""

    def __init__(self, name: str, child: Behaviour):
        super().__init__(name=name, child=child)
        self.restart()

    def tick(self) -> Iterator[Behaviour]:
        if self.status is not Status.RUNNING:
            settle(self.decorated)
        self.status = yield from self.run()
        yield self

    def update(self) -> Status:
        return self.status

    def terminate(self, new_status: Status) -> None:
        if new_status is Status.INVALID:
            self.restart()


class PassThrough(BtDecorator):
    """SubTree: the child's status, SKIPPED included."""

    def run(self) -> Iterator[Behaviour]:
        return (yield from tick_child(self.decorated))


class Guard(BtDecorator):
    """Our guard where its child may be SKIPPED: the condition every tick; false halts the child and FAILs."""

    def __init__(self, name: str, child: Behaviour, holds: Callable[[], bool]):
        self.holds = holds
        super().__init__(name, child)

    def run(self) -> Iterator[Behaviour]:
        if not self.holds():
            reset(self.decorated)
            return Status.FAILURE
        status = yield from tick_child(self.decorated)
        if completed(status):
            reset(self.decorated)
        return status


class Inverter(BtDecorator):
    def run(self) -> Iterator[Behaviour]:
        self.status = Status.RUNNING
        status = yield from tick_child(self.decorated)
        if completed(status):
            reset(self.decorated)
            return Status.FAILURE if status is Status.SUCCESS else Status.SUCCESS
        return status


class Force(BtDecorator):
    """ForceSuccess / ForceFailure: a finished child's outcome replaced by `outcome`."""

    def __init__(self, name: str, child: Behaviour, outcome: Status):
        self.outcome = outcome
        super().__init__(name, child)

    def run(self) -> Iterator[Behaviour]:
        self.status = Status.RUNNING
        status = yield from tick_child(self.decorated)
        if completed(status):
            reset(self.decorated)
            return self.outcome
        return status


class Loop(BtDecorator):
    """RetryUntilSuccessful (`until` SUCCESS, counting failures) or Repeat (`until` FAILURE, counting
    successes): up to `times` runs (-1: forever)."""

    def __init__(self, name: str, child: Behaviour, times: int, repeat: bool):
        self.times, self.repeat = times, repeat
        super().__init__(name, child)

    def restart(self) -> None:
        self.count = 0

    def run(self) -> Iterator[Behaviour]:
        again, final = (Status.SUCCESS, Status.FAILURE) if self.repeat else (Status.FAILURE, Status.SUCCESS)
        looping = self.count < self.times or self.times == -1
        self.status = Status.RUNNING
        while looping:
            settle(self.decorated)
            before = self.decorated.status
            status = yield from tick_child(self.decorated)
            if status is again:
                self.count += 1
                looping = self.count < self.times or self.times == -1
                reset(self.decorated)
                if idle(before) and looping:
                    return self.woken()
            elif status is final:
                self.count = 0
                reset(self.decorated)
                return final
            elif status is Status.RUNNING:
                return status
            else:
                reset(self.decorated)
                return SKIPPED
        self.count = 0
        return again


class KeepRunningUntilFailure(BtDecorator):
    def run(self) -> Iterator[Behaviour]:
        self.status = Status.RUNNING
        status = yield from tick_child(self.decorated)
        if completed(status):
            reset(self.decorated)
            return Status.FAILURE if status is Status.FAILURE else Status.RUNNING
        return Status.RUNNING


class RunOnce(BtDecorator):
    """The child once; afterwards SKIPPED (then_skip) or the status it ended with. Halting does not forget."""

    def __init__(self, name: str, child: Behaviour, then_skip: bool = True):
        self.then_skip, self.done, self.outcome = then_skip, False, Status.INVALID
        super().__init__(name, child)

    def run(self) -> Iterator[Behaviour]:
        if self.done:
            return SKIPPED if self.then_skip else self.outcome
        self.status = Status.RUNNING
        status = yield from tick_child(self.decorated)
        if completed(status):
            self.done, self.outcome = True, status
            reset(self.decorated)
        return status


class Precondition(BtDecorator):
    """Precondition (script_precondition.h): tick the child while it runs once `condition` held; else `otherwise`."""

    def __init__(self, name: str, child: Behaviour, condition: BoundScript, otherwise: Any):
        self.condition, self.otherwise = condition, otherwise
        super().__init__(name, child)

    def restart(self) -> None:
        self.child_running = getattr(self, "child_running", False)

    def run(self) -> Iterator[Behaviour]:
        if not self.child_running:
            self.child_running = self.condition.holds()
            if not self.child_running:
                return self.otherwise
        status = yield from tick_child(self.decorated)
        if completed(status):
            reset(self.decorated)
            self.child_running = False
        return status


class Delay(BtDecorator):
    def __init__(self, name: str, child: Behaviour, seconds: float, clock: Clock):
        self.seconds, self.clock = seconds, clock
        super().__init__(name, child)

    def restart(self) -> None:
        self.started_at: float | None = None

    def run(self) -> Iterator[Behaviour]:
        now = self.clock.now()
        if self.started_at is None:
            self.started_at = now
            self.status = Status.RUNNING
            return Status.RUNNING  # BT.CPP's timer fires between ticks, never within the first
        if now < self.started_at + self.seconds - 1e-9:
            return Status.RUNNING
        status = yield from tick_child(self.decorated)
        if completed(status):
            self.started_at = None
            reset(self.decorated)
        return status


class Timeout(BtDecorator):
    def __init__(self, name: str, child: Behaviour, seconds: float, clock: Clock):
        self.seconds, self.clock = seconds, clock
        super().__init__(name, child)

    def restart(self) -> None:
        self.deadline: float | None = None

    def run(self) -> Iterator[Behaviour]:
        now = self.clock.now()
        if self.deadline is None:
            self.deadline = now + self.seconds if self.seconds > 0 else float("inf")
            self.status = Status.RUNNING
        elif now >= self.deadline - 1e-9 and self.decorated.status is Status.RUNNING:
            reset(self.decorated)
            self.deadline = None
            self.feedback_message = "timed out"
            return Status.FAILURE
        status = yield from tick_child(self.decorated)
        if completed(status):
            self.deadline = None
            reset(self.decorated)
        return status


class QueueLoop(BtDecorator):
    """LoopInt / LoopDouble / LoopString / LoopBool (loop_node.h): each tick the child not running pops the
    queue's front into `value` and ticks the child; RUNNING until the queue is empty, then `if_empty`;
    FAILURE at the child's first failure. A literal queue starts full at every run; a queue on the
    blackboard is consumed there."""

    def __init__(self, name: str, child: Behaviour, queue: Any, write: Callable[[Any], None],
                 read: Callable[[], list[Any] | None], store: Callable[[list[Any]], None], if_empty: Any):
        self.static = list(queue) if isinstance(queue, list) else None
        self.write, self.read, self.store, self.if_empty = write, read, store, if_empty
        super().__init__(name, child)

    def restart(self) -> None:
        self.child_running = False

    def run(self) -> Iterator[Behaviour]:
        popped = False
        if idle(self.status):
            self.child_running = False
            if self.static is not None:
                self.current = list(self.static)
        if not self.child_running:
            if self.static is None:
                queue = self.read()
                self.current = list(queue) if isinstance(queue, list) else []
            if self.current:
                value, self.current = self.current[0], self.current[1:]
                if self.static is None:
                    self.store(self.current)
                self.write(value)
                popped = True
        if not popped and not self.child_running:
            return self.if_empty
        self.status = Status.RUNNING
        status = yield from tick_child(self.decorated)
        self.child_running = status is Status.RUNNING
        if completed(status):
            reset(self.decorated)
        return Status.FAILURE if status is Status.FAILURE else Status.RUNNING
