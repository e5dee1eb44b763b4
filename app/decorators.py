"""Decorators that py_trees lacks or implements on the wall clock: timeout on the injected clock."""

from __future__ import annotations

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
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"{self.finish_time - now:.3f}s left"
        return self.decorated.status
