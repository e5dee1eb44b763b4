"""A run recorded as MCAP for Foxglove (`bwi run ... --mcap run.mcap`), in Foxglove's well-known
schemas so that the Foxglove app opens it as it is (foxglove-sdk writes it). The channels are
app/run/foxglove_channels.py's, the same the live server sends.

Log times are the run's start on the wall clock (`--start-time ISO` to give it) plus the mission's
time; each message's own timestamp is the mission's time. So the same seed gives the same messages,
and with the same `--start-time` the same file, byte for byte.
"""

from __future__ import annotations

import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import foxglove

from app.run.foxglove_channels import TRACE_SCHEMA, RunChannels

__all__ = ["McapLog", "TRACE_SCHEMA", "start_time_ns"]
CHUNK = 256 * 1024  # bytes of messages per chunk


def start_time_ns(text: str | None) -> int:
    """`--start-time`: an ISO 8601 date and time (no zone: UTC) as nanoseconds since the epoch; none:
    now. Raises ValueError saying what is wrong."""
    if text is None:
        return time.time_ns()
    try:
        when = datetime.fromisoformat(text)
    except ValueError:
        raise ValueError(f"invalid --start-time {text!r}: a date and time as ISO 8601 writes it, "
                         "e.g. 2026-12-24T10:00:00Z") from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=timezone.utc)
    since = when - datetime(1970, 1, 1, tzinfo=timezone.utc)
    if since.days < 0:
        raise ValueError(f"invalid --start-time {text!r}: before 1970")
    return (since.days * 86_400 + since.seconds) * 1_000_000_000 + since.microseconds * 1000


class McapLog:
    """Writes one run; its channels are told by the runner (events, trace records) and `tick` after every tick."""

    def __init__(self, path: str | Path, runner: Any, start_ns: int | None = None):
        self.context = foxglove.Context()
        # Small chunks: a run that is killed loses only its last seconds (bwi view --replay reads the rest).
        self.writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=self.context,
                                         writer_options=foxglove.mcap.MCAPWriteOptions(chunk_size=CHUNK))
        self.channels = RunChannels(self.context, runner, time.time_ns() if start_ns is None else start_ns)

    def tick(self) -> None:
        self.channels.tick()

    def close(self) -> None:
        self.writer.close()
