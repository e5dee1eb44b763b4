"""A run's Foxglove channels, logged into a `foxglove.Context`: whatever sinks the context has (an MCAP
file, app/run/mcap_log.py; the live WebSocket server, app/view/foxglove_live.py) get the same messages.

Channels (frames and times: app/run/foxglove_encode.py): the world's (app/run/foxglove_world.py:
`/map/<floor>`, `/tf_static`, `/tf`, `/<robot>/pose`, `/<robot>/scan`, these three live the latest
of each burst, at most ten a second of wall time; `/scene`, fed the trace's records and the run's
events), and the run's own:
- `/events`         foxglove.Log, every event as JSON (planner calls, questions, answers)
- `/tree`           foxglove.Log, a line per node whose status changed: `path: STATUS`
- `/trace`          the trace's records as written (JSON, schema `bwi.TraceRecord`), which
                    `bwi view --replay run.mcap` reads

Everything is driven by the tick loop (`record` from the trace's recorder, `event` from the runner,
`tick` after each tick) under one lock, which `resend` (a live viewer subscribing, on the server's
thread) also takes: what never changes again, and the scene as it is, are sent once more for it.
"""

from __future__ import annotations

import json
from typing import Any

import foxglove
from foxglove import channels as ch

from app.run import foxglove_encode as enc
from app.run.foxglove_world import WorldChannels

TRACE_SCHEMA = "bwi.TraceRecord"


class RunChannels(WorldChannels):
    """One run's channels in `context`; log times are `base_ns` + the mission's time."""

    def __init__(self, context: foxglove.Context, runner: Any, base_ns: int, every: float | None = None):
        """`every`: as WorldChannels' (None: every message logged at once, a file)."""
        super().__init__(context, runner.context.building, runner.robots, runner.clock.now, base_ns, every)
        self.runner = runner
        self.events = ch.LogChannel("/events", context=context)
        self.tree = ch.LogChannel("/tree", context=context)
        self.trace = foxglove.Channel("/trace", message_encoding="json", context=context,
                                      schema=foxglove.Schema(name=TRACE_SCHEMA, encoding="jsonschema",
                                                             data=b'{"type": "object"}'))
        self._first_trace = runner.recorder.first if runner.recorder is not None else None
        self.start()
        runner.watch(self.event)
        if runner.recorder is not None:
            runner.recorder.listeners.append(self.record)

    def start(self) -> None:
        """The world's start, and the trace's record 0."""
        super().start()
        if self._first_trace is not None:
            self.trace.log(self._first_trace.encode(), log_time=self.log_time(0.0))

    def record(self, record: dict[str, Any], line: str) -> None:
        """A trace record (tick >= 1): the record itself, the tree's changes, the scene's."""
        now = record["time"]
        at = self.log_time(now)
        with self._working():
            self._log(self.trace, line.encode(), at)
            for path, status in record.get("status", {}).items():
                self._log(self.tree, enc.log_line(now, "tree", f"{path}: {status}"), at)
            self.scene.record(record)
            for update in (self.scene.update_world(now, record), self.scene.update_paths(now, record)):
                if update is not None:
                    self._log(self.scene_channel, update, at)

    def event(self, event: dict[str, Any]) -> None:
        now = self.runner.clock.now()
        with self._working():
            self.scene.event(event)
            self._log(self.events, enc.log_line(now, str(event.get("kind", "")),
                                                json.dumps(event, sort_keys=True, default=str)), self.log_time(now))
