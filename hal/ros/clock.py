"""The wall clock, for runs on a real robot: `advance` sleeps so ticks keep the mission rate."""

from __future__ import annotations

import time


class WallClock:
    """Seconds of wall time since construction; `advance(dt)` waits until the next tick is due."""

    def __init__(self) -> None:
        self._start = time.monotonic()
        self._next = 0.0

    def now(self) -> float:
        return time.monotonic() - self._start

    def advance(self, dt: float) -> None:
        self._next += dt
        delay = self._next - self.now()
        if delay > 0:
            time.sleep(delay)
