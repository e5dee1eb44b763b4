"""What `bwi run` shows while a mission runs: a status line (simulated time, real-time factor, the
active node, the location the robot believes it is in) and, with --interactive, what the robot says,
why an action failed, and a clean line for every question a person at the terminal answers.

Drawn with rich on a terminal, a few times a second of wall time (the wall clock is read here only
for drawing; it never reaches the mission). The status line stands aside while a question waits for
an answer, so the typed answer gets its own line. With --speech, it also shows what was heard and
what the recognizer made of it.
"""

from __future__ import annotations

import time
from typing import Any

from py_trees.common import Status
from rich.markup import escape

from app.run.summary import ASKING
from world.spoken import spoken_name

REFRESH = 0.25  # seconds of wall time between redraws
# Events after which no question is pending: an answer, a skill's outcome, an action's end.
SETTLED = ("answered", "failed", "confirmed", "corrected", "action")


def asked_whom(event: dict[str, Any]) -> str:
    """Whom a question event is put to: the one it names, with who is near when that is known."""
    near = event.get("near")
    whom = event.get("to") or "whoever is near"
    if near is None:
        return whom
    return f"{whom} (near: {', '.join(near) or 'nobody'})"


class StatusLine:
    """Shown from before the mission is built ("starting") to its end; `watch(runner)` once it exists."""

    def __init__(self, runner: Any = None, enabled: bool = True, narrate: bool = False, console: Any = None):
        from rich.console import Console

        self.runner = runner
        self.narrate = narrate  # show the robot's words, answers heard and failures as they happen
        self.started = time.perf_counter()
        self._drawn = 0.0
        self._status = None
        self._asked: str | None = None  # whom the robot's pending question is put to
        self.console = console or Console(stderr=True, highlight=False)
        self.enabled = enabled and self.console.is_terminal
        if self.enabled:
            self._status = self.console.status("starting", spinner="dots")
            self._status.start()

    def watch(self, runner: Any) -> None:
        self.runner = runner
        runner.watch(self.event)

    def text(self) -> str:
        r = self.runner
        if r is None:
            return "starting"
        wall = time.perf_counter() - self.started
        factor = r.clock.now() / wall if wall > 0 else 0.0
        active = [path for path, node in r.built.nodes if node.status == Status.RUNNING]
        where = self.location()
        return (f"{r.clock.now():8.1f} s simulated  {factor:5.1f}x  {active[-1] if active else '-'}"
                + (f"  at {where}" if where else "") + (f"  asking {self._asked}" if self._asked else ""))

    def location(self) -> str | None:
        """Where the robot believes it is now (its localized pose), not where the last action left it, as
        people name it ("the robotics lab")."""
        robot = self.runner.context.robot
        building = self.runner.context.building
        if robot is None or building is None or robot.navigator is None:
            return None
        where = building.nearest_location(robot.navigator.pose())
        return spoken_name(building, where) if where is not None else None

    def event(self, event: dict[str, Any]) -> None:
        """Every event of the run: note whom a question is put to (the status line says so while the
        node asking runs); when narrating (--interactive, --speech), show what is said and what failed."""
        kind = event.get("kind")
        if kind == "hal" and event.get("command") in ASKING:
            self._asked = asked_whom(event)
        elif kind in SETTLED or (kind == "person" and "says" in event):
            self._asked = None
        if not self.narrate:
            return
        robot = event.get("robot", "the robot")
        if kind == "hal" and event.get("command") in ASKING:
            if self.enabled:  # the status line's last word stays: whom the question below is put to
                self.console.print(escape(self.text()), style="dim")
            self._stand_aside()  # the question and its prompt come next, on lines of their own
        elif kind == "hal" and event.get("command") == "say":
            self.console.print(f"[bold]{escape(robot)} says:[/bold] {escape(event.get('text', ''))}")
        elif kind == "action" and event.get("event") == "failed":
            why = event.get("reason") or "no reason given"
            self.console.print(f"[red]{escape(event['action'])} failed:[/red] {escape(why)}")
        elif kind == "speech" and "heard" in event:
            best = (event.get("recognized") or [["nothing", 0.0]])[0]
            self.console.print(f"  heard \"{escape(event['heard'])}\", recognized \"{escape(str(best[0]))}\" "
                               f"({float(best[1]):.2f})")
        elif kind == "replan":
            self.console.print(f"replanning: {escape(event.get('reason', ''))}")

    def progress(self, task: str, done: int, total: int) -> None:
        """Long work inside a tick: show what it is and how far it got, as a bar on the status line."""
        if self._status is None:
            return
        width = 24
        filled = int(width * done / total) if total else width
        self._status.update(escape(f"{task}  [{'#' * filled}{'.' * (width - filled)}] {done}/{total}"))

    def _stand_aside(self) -> None:
        if self._status is not None:
            self._status.stop()
            self._status = None

    def tick(self) -> None:
        if not self.enabled or self.runner is None:
            return
        if self._status is None:  # back after a question
            self._status = self.console.status(self.text(), spinner="dots")
            self._status.start()
        now = time.perf_counter()
        if now - self._drawn >= REFRESH:
            self._drawn = now
            self._status.update(escape(self.text()))

    def close(self) -> None:
        self._stand_aside()
        self.enabled = False
