"""A request that takes time: asked now, answered on some later tick (or failed, or cancelled).

HAL operations that cannot finish at once (ask a person, call an elevator, reach for an
object) return a `Request`. The backend completes it while it steps; a skill polls it on
each tick and returns RUNNING until it is done.
"""

from __future__ import annotations

from typing import Generic, TypeVar

T = TypeVar("T")

PENDING, DONE, FAILED, CANCELLED = "pending", "done", "failed", "cancelled"


class Request(Generic[T]):
    """`status` is pending until the backend calls `finish` or `fail`, or the asker `cancel`s."""

    def __init__(self, what: str):
        self.what = what
        self.status = PENDING
        self.result: T | None = None
        self.reason = ""
        self.feedback: dict = {}

    @property
    def pending(self) -> bool:
        return self.status == PENDING

    def finish(self, result: T) -> None:
        if self.status == PENDING:
            self.status, self.result = DONE, result

    def fail(self, reason: str) -> None:
        if self.status == PENDING:
            self.status, self.reason = FAILED, reason

    def cancel(self) -> None:
        if self.status == PENDING:
            self.status, self.reason = CANCELLED, "cancelled"

    def __repr__(self) -> str:
        return f"Request({self.what!r}, {self.status})"
