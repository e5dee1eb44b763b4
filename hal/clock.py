"""The one injected clock. In simulation it is simulated time, advanced only by the runner.

Skills and decorators read `clock.now()`; nothing in them calls the wall clock, so a run
in simulation is the same at any machine speed. A real-robot backend brings a wall clock
with the same two methods, whose `advance` waits for the next tick.
"""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    """Seconds since the start of the run."""

    def now(self) -> float: ...

    def advance(self, dt: float) -> None:
        """Move time forward by dt (simulation), or wait until dt has passed (real robot)."""
        ...


class SimClock:
    """Simulated time: starts at 0 and moves only when `advance` is called.

    Time is kept as an integer count of microseconds so that adding 0.1 a thousand times
    gives exactly 100.0 and traces print the same numbers on every machine.
    """

    def __init__(self) -> None:
        self._us = 0

    def now(self) -> float:
        return self._us / 1_000_000

    def advance(self, dt: float) -> None:
        if dt < 0:
            raise ValueError("time does not go backwards")
        self._us += round(dt * 1_000_000)


class Pacer:
    """Holds a simulation to `rate` times real time (0: as fast as it can): `wait(sim_elapsed)` after
    each step sleeps while the simulation is ahead of the wall clock. For people watching (a view,
    a served robot), never for tests: their simulated time does not wait."""

    def __init__(self, rate: float):
        self.rate = rate
        self.start = time.monotonic()

    def wait(self, sim_elapsed: float) -> None:
        if self.rate > 0:
            ahead = sim_elapsed / self.rate - (time.monotonic() - self.start)
            if ahead > 0:
                time.sleep(ahead)
