"""A running mission as the page sees it: every trace record as it is written, each robot's latest
scan as points on the map, the question the person here is asked (hal.keyboard), and on a fleet's
page the coordinator's reservation table and visitors (app.view.fleet_layer, fed by app.fleet.watching).

Everything here is called on the tick loop's thread and only appends under a lock, so the view
never makes a tick wait: the server's thread takes what is new when it can (`since`), and a slow
or absent browser only means it takes more at once. Scans are turned into points at most ten
times a second of wall time, since no page draws more often.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from app.run.runner import Runner
from app.run.trace import TraceRecorder
from app.view.fleet_layer import FleetLayer
from app.view.scene import Scene, scan_points, scene_of, shown_pictures
from hal.interfaces import Robot
from hal.keyboard import Asking, Keyboard
from world.building import Building

FRAME = 0.1  # seconds of wall time between the frames a page is sent (10 Hz at most)


@dataclass
class Watched:
    """What the page is fed from: a trace being written (its record 0 already), the building, the
    robots whose scans it draws, the person's keyboard (if they answer), the tick, and the outcome."""

    recorder: TraceRecorder
    building: Building | None
    robots: list[Robot]
    keyboard: Keyboard | None
    ticks: Callable[[], int]
    outcome: Callable[[], tuple[str, str]]  # (state, reason) once it has ended

    @staticmethod
    def of(runner: Runner) -> Watched:
        """A mission's run."""
        if runner.recorder is None:
            raise ValueError("the view reads the trace: make the runner with trace=True")
        return Watched(runner.recorder, runner.context.building, runner.robots, runner.backend.keyboard,
                       lambda: runner.ticks, lambda: (runner.lifecycle.state, runner.lifecycle.reason))


class LiveFeed:
    """Attached to a run before its first tick; the server reads it with `since(cursor)`."""

    def __init__(self, run: Watched):
        self.run = run
        self.scene: Scene = scene_of(json.loads(run.recorder.first), run.building)
        self._lock = threading.Lock()
        self._lines: list[str] = []  # every record after 0, as written
        self._scans: dict[str, str] = {}  # robot -> its latest scan message
        self._scanned = -1.0
        self.recorded: dict[int, float] = {}  # tick -> wall time it was recorded (perf_counter)
        # tick -> (tick, recorded -> drawn seconds, frame's oldest): the first page to draw each tick counts,
        # so pages repeating a tick (or a hostile one) cannot grow it past the run's ticks
        self.drawn: dict[int, tuple[int, float, float]] = {}
        self.asking: Asking | None = None
        self.pictures: set[str] = set()  # the picture files the run has shown: the only files served
        self.ended = False
        self.spent = 0.0  # seconds of the tick loop's time spent here (bench/view.py reports it)
        self.wake: Callable[[], None] = lambda: None  # the server's: something new to send
        self.fleet: FleetLayer | None = None  # a fleet's page: what the coordinator retains (fleet_heard)
        run.recorder.listeners.append(self._record)
        self.keyboard = run.keyboard
        if self.keyboard is not None:
            self.keyboard.open_page()
            self.keyboard.observers.append(self._asked)

    # -- the tick loop's side ------------------------------------------------------------------

    def _record(self, record: dict[str, Any], line: str) -> None:
        if record["tick"] == 0:
            return
        started = time.perf_counter()
        with self._lock:
            self._lines.append(line)
            self.recorded[record["tick"]] = started
        self.pictures.update(shown_pictures(record))
        self.wake()
        self.spent += time.perf_counter() - started

    def tick(self) -> None:
        """After each tick: the robots' scans, when a frame's time has passed since the last ones."""
        now = time.perf_counter()
        if now - self._scanned < FRAME:
            self.spent += time.perf_counter() - now
            return
        self._scanned = now
        scans = {}
        for robot in self.run.robots:
            if robot.navigator is None:
                continue
            pose, scan = robot.navigator.pose(), robot.lidar.scan()
            points = scan_points(pose.x, pose.y, pose.theta, scan.angles, scan.ranges, scan.mount)
            scans[robot.name] = json.dumps({"type": "scan", "robot": robot.name, "tick": self.run.ticks(),
                                            "floor": pose.floor, "points": points})
        with self._lock:
            self._scans.update(scans)
        self.spent += time.perf_counter() - now

    def _asked(self, asking: Asking | None) -> None:
        with self._lock:
            self.asking = asking
        self.wake()

    def fleet_heard(self, kind: str, body: dict[str, Any]) -> None:
        """The coordinator's retained `kind` (reservations, guidance) changed (called on the watcher's thread)."""
        if self.run.building is None:
            return  # nowhere to draw it
        with self._lock:
            if self.fleet is None:
                self.fleet = FleetLayer(self.run.building)
            self.fleet.heard(kind, body)
        self.wake()

    def end(self) -> None:
        with self._lock:
            self.ended = True
        self.wake()

    # -- the server's side ---------------------------------------------------------------------

    def hello(self) -> dict[str, Any]:
        return {"type": "hello", "mode": "live", "scene": self.scene.as_dict(), "problems": [],
                "answerable": self.keyboard is not None}

    def since(self, seen: dict[str, Any]) -> list[str]:
        """The messages a page needs that it has not `seen` (updated: records sent, scans' ticks,
        the question shown, the end)."""
        with self._lock:
            lines = self._lines[seen.get("records", 0):]
            scans = dict(self._scans)
            asking, ended = self.asking, self.ended
            fleet = self.fleet.message() if self.fleet is not None and seen.get("fleet") != self.fleet.version \
                else None
            if fleet is not None:
                seen["fleet"] = self.fleet.version
        messages = []
        if lines:
            seen["records"] = seen.get("records", 0) + len(lines)
            messages.append('{"type":"records","records":[' + ",".join(lines) + "]}")
        for robot, scan in scans.items():
            if seen.setdefault("scans", {}).get(robot) is not scan:
                seen["scans"][robot] = scan
                messages.append(scan)
        if fleet is not None:
            messages.append(json.dumps(fleet, separators=(",", ":")))
        shown = asking.number if asking else 0
        if seen.get("asking", 0) != shown:
            seen["asking"] = shown
            messages.append(json.dumps({"type": "asking", "asking": asking.as_dict() if asking else None}))
        if ended and not seen.get("ended"):
            seen["ended"] = True
            state, reason = self.run.outcome()
            messages.append(json.dumps({"type": "end", "outcome": state, "reason": reason}))
        return messages

    def answer(self, number: int, text: str) -> bool:
        """A person answered question `number` on the touchscreen: type it for the asker."""
        asking = self.asking
        if self.keyboard is None or asking is None or asking.number != number:
            return False
        self.keyboard.type(text)
        return True

    def was_drawn(self, tick: int, oldest: int) -> None:
        """A page drew the records up to `tick` (the frame began at `oldest`)."""
        now = time.perf_counter()
        with self._lock:
            at, first = self.recorded.get(tick), self.recorded.get(oldest)
        if at is not None and tick not in self.drawn:
            self.drawn[tick] = (tick, now - at, now - (first if first is not None else at))
