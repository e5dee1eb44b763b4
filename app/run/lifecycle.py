"""The mission lifecycle as a `transitions` state machine; every transition goes into the trace.

    loaded --start--> running --succeed--> succeeded
                      running --succeed_partly--> partial  (the tree succeeded, but a skill fell short)
                      running --fail-----> failed
                      running <-pause/resume-> paused
    loaded | running | paused --abort--> aborted
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from transitions import EventData, Machine

STATES = ["loaded", "running", "paused", "succeeded", "partial", "failed", "aborted"]
TRANSITIONS = [
    {"trigger": "start", "source": "loaded", "dest": "running"},
    {"trigger": "pause", "source": "running", "dest": "paused"},
    {"trigger": "resume", "source": "paused", "dest": "running"},
    {"trigger": "succeed", "source": "running", "dest": "succeeded"},
    {"trigger": "succeed_partly", "source": "running", "dest": "partial"},
    {"trigger": "fail", "source": "running", "dest": "failed"},
    {"trigger": "abort", "source": ["loaded", "running", "paused"], "dest": "aborted"},
]
FINAL = {"succeeded", "partial", "failed", "aborted"}


class Lifecycle:
    """Where a mission run is. Trigger with `lifecycle.start()`, `.fail(reason="...")`, ..."""

    state: str

    def __init__(self, emit: Callable[[dict[str, Any]], None]):
        self._emit = emit
        self.reason = ""
        self.machine = Machine(model=self, states=STATES, transitions=TRANSITIONS, initial="loaded",
                               send_event=True, after_state_change="_record", auto_transitions=False)

    def _record(self, event: EventData) -> None:
        self.reason = str(event.kwargs.get("reason", ""))
        record = {"kind": "lifecycle", "trigger": event.event.name,
                  "from": event.transition.source, "to": event.transition.dest}
        if self.reason:
            record["reason"] = self.reason
        self._emit(record)

    @property
    def finished(self) -> bool:
        return self.state in FINAL
