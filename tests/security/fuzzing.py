"""Fuzzing a network surface against its real server: one frame for the fleet, the view and ROS.

A `Surface` starts the real server(s) and a robot behind them (`with surface:`), offers a hypothesis
strategy of the messages an attacker could send, sends one (`send`), and says what became of them
(`tally`): how many were tried, how many crashed something (the server stopped answering, the
robot's tick raised), how many were dropped with a logged reason, how many went unexplained (dropped
with no reason logged, or taken when they should not have been), and how many ticks the robot
lost. `fuzz` drives a surface for a number of examples (tests) or of seconds (bench/fuzz.py), in
rounds of fresh hypothesis runs, generating only: a fuzz run finds and counts, it does not shrink.

Goals: crashes 0, ticks lost 0, unexplained 0: every message dropped says why in the log.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass
from typing import Any, Protocol

from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

ROUND = 100  # examples per hypothesis run: the time budget is checked between runs


@dataclass
class Tally:
    """What became of the messages sent to one surface."""

    surface: str
    tried: int = 0
    crashes: int = 0  # the server stopped answering, or the robot's tick raised
    dropped: int = 0  # refused, with the reason logged
    ticks_lost: int = 0  # ticks the robot should have done and did not
    unexplained: int = 0  # dropped with no reason logged, or taken where it should have been refused
    seconds: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class Surface(Protocol):
    """A network surface with its real server running while inside `with`."""

    name: str

    def __enter__(self) -> "Surface": ...

    def __exit__(self, *exc: object) -> None: ...

    def messages(self) -> st.SearchStrategy[Any]:
        """What an attacker could send: well-formed, malformed and hostile, in one strategy."""
        ...

    def send(self, message: Any) -> None:
        """Send one message; never raises for what the server does with it."""
        ...

    def tally(self) -> Tally:
        """Everything sent so far, once the server has taken it all in (it waits for that)."""
        ...


class Records(logging.Handler):
    """Every log record from `level` up, kept: what a surface's servers said of what they dropped."""

    def __init__(self, level: int = logging.DEBUG, logger: str | None = None) -> None:
        super().__init__(level)
        self.logger = logger  # whose messages `saying` looks at (None: everyone's)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)

    def saying(self, start: str) -> list[str]:
        """The messages (of `logger`) that begin with `start`."""
        return [r.getMessage() for r in list(self.records)
                if self.logger in (None, r.name) and r.getMessage().startswith(start)]


def fuzz(surface: Surface, examples: int | None = None, seconds: float | None = None, seed: int = 0) -> Tally:
    """Send `surface` `examples` messages, or as many as fit in `seconds`; its tally at the end.
    `surface` must already be entered."""
    assert (examples is None) != (seconds is None), "examples or seconds"
    start, done, rounds = time.monotonic(), 0, 0
    while True:
        left = ROUND if examples is None else min(ROUND, examples - done)
        if left <= 0 or (seconds is not None and time.monotonic() - start >= seconds):
            break
        _one_round(surface, left, seed + rounds)
        done, rounds = done + left, rounds + 1
    tally = surface.tally()
    tally.seconds = round(time.monotonic() - start, 2)
    return tally


def _one_round(surface: Surface, count: int, number: int) -> None:
    @settings(max_examples=count, database=None, deadline=None, phases=[Phase.generate], derandomize=False,
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def run(data: st.DataObject) -> None:
        surface.send(data.draw(surface.messages()))

    seed(number)(run)()
