"""The live status line of `bwi run`: simulated time, real-time factor, the active node and where
the robot is. Drawn with rich on a terminal, a few times a second of wall time (the wall clock
is read here only for drawing; it never reaches the mission)."""

from __future__ import annotations

import time
from typing import Any

from py_trees.common import Status

REFRESH = 0.25  # seconds of wall time between redraws


class StatusLine:
    def __init__(self, runner: Any, enabled: bool = True):
        self.runner = runner
        self.enabled = enabled
        self.started = time.perf_counter()
        self._drawn = 0.0
        self._status = None
        if enabled:
            from rich.console import Console

            self.console = Console(stderr=True)
            self.enabled = self.console.is_terminal
        if self.enabled:
            self._status = self.console.status("starting", spinner="dots")
            self._status.start()

    def text(self) -> str:
        r = self.runner
        wall = time.perf_counter() - self.started
        factor = r.clock.now() / wall if wall > 0 else 0.0
        active = [path for path, node in r.built.nodes if node.status == Status.RUNNING]
        kb = r.context.knowledge
        where = kb.location() if kb is not None else None
        return (f"{r.clock.now():8.1f} s simulated  {factor:5.1f}x  {active[-1] if active else '-'}"
                + (f"  at {where}" if where else ""))

    def tick(self) -> None:
        if not self.enabled or self._status is None:
            return
        now = time.perf_counter()
        if now - self._drawn >= REFRESH:
            self._drawn = now
            self._status.update(self.text())

    def close(self) -> None:
        if self._status is not None:
            self._status.stop()
            self._status = None
