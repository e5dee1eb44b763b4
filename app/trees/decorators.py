"""Control nodes that py_trees lacks or implements on the wall clock: timeout and delay on the injected
clock, and a parallel that counts (BT.CPP's). A sequence that keeps its place after a failure is BT.CPP's
SequenceWithMemory (btcpp_controls)."""

from __future__ import annotations

from collections.abc import Iterator

import py_trees
from py_trees.common import Status

from hal.clock import Clock


class Timeout(py_trees.decorators.Decorator):
    """py_trees' Timeout semantics, on the mission clock instead of the wall clock.

    FAILURE (and the child stopped) once the child is still RUNNING after `duration`
    seconds since this decorator was entered; otherwise the child's status.
    """

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float, clock: Clock):
        super().__init__(name=name, child=child)
        self.duration = duration
        self.clock = clock
        self.finish_time = 0.0

    def initialise(self) -> None:
        self.finish_time = self.clock.now() + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        now = self.clock.now()
        if self.decorated.status == Status.RUNNING and now >= self.finish_time - 1e-9:
            self.feedback_message = "timed out"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:  # an infinite duration is no limit: nothing is left to count
            self.feedback_message = f"{self.finish_time - now:.3f}s left" if self.finish_time < float("inf") else ""
        return self.decorated.status


class Delay(py_trees.decorators.Decorator):
    """RUNNING for `duration` seconds of mission time without ticking the child, then the child's status
    (BT.CPP's Delay); once the child has finished, the next tick waits again."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, duration: float, clock: Clock):
        super().__init__(name=name, child=child)
        self.duration = duration
        self.clock = clock
        self.start_time = 0.0

    def initialise(self) -> None:
        self.start_time = self.clock.now()

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        if self.status != Status.RUNNING:
            self.initialise()
        if self.clock.now() < self.start_time + self.duration - 1e-9:
            self.feedback_message = f"{self.start_time + self.duration - self.clock.now():.3f}s to wait"
            self.status = Status.RUNNING
            yield self
            return
        self.feedback_message = ""
        yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status


def start_afresh(composite: py_trees.composites.Composite) -> None:
    """What py_trees' composites do on a tick that starts them: every child back to INVALID, then initialise."""
    for child in composite.children:
        if child.status != Status.INVALID:
            child.stop(Status.INVALID)
    composite.initialise()


def threshold(count: int, children: int) -> int:
    """A BT.CPP count: n, or with -1 all the children, -2 all but one, ..."""
    return count if count >= 0 else children + count + 1


class CountingParallel(py_trees.composites.Parallel):
    """BT.CPP's Parallel: tick, one after another, every child that has not finished in this run; SUCCESS as
    soon as `success_count` have succeeded, FAILURE as soon as `failure_count` have failed or too few are left to
    succeed; the children still running are then stopped."""

    def __init__(self, name: str, children: list[py_trees.behaviour.Behaviour], success_count: int,
                 failure_count: int):
        super().__init__(name, policy=py_trees.common.ParallelPolicy.SuccessOnAll(), children=children)
        self.success_count = success_count
        self.failure_count = failure_count

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        if self.status != Status.RUNNING:
            start_afresh(self)
        n = len(self.children)
        need, fatal = threshold(self.success_count, n), threshold(self.failure_count, n)
        for child in self.children:
            if child.status in (Status.SUCCESS, Status.FAILURE):
                continue  # finished in this run
            yield from child.tick()
            succeeded = sum(c.status == Status.SUCCESS for c in self.children)
            failed = sum(c.status == Status.FAILURE for c in self.children)
            if succeeded >= need:
                outcome = Status.SUCCESS
            elif failed >= fatal or n - failed < need:
                outcome = Status.FAILURE
            else:
                continue
            self.current_child = child
            self.stop(outcome)
            self.status = outcome
            yield self
            return
        self.status = Status.RUNNING
        yield self
