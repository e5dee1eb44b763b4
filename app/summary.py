"""What a run did, in a few lines for the person who ran it: the actions carried out, how far the
robot drove, the questions it asked, how often it replanned, and how long it all took.

The runner feeds it every event and the robot's odometry each tick, whether or not a trace is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from hal.interfaces import Pose2D

ASKING = ("ask_voice", "ask_screen")


@dataclass
class Summary:
    actions: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    questions: int = 0
    replans: int = 0
    distance: float = 0.0
    people_seen: int = 0
    route: list[tuple[str, float, float]] = field(default_factory=list)  # (floor, x, y), map frame
    asked: list[tuple[str, float, float, str]] = field(default_factory=list)  # where it asked what
    _last: Pose2D | None = None

    def event(self, event: dict[str, Any]) -> None:
        kind = event.get("kind")
        if kind == "action" and event.get("event") == "done":
            self.actions.append(event["action"])
        elif kind == "action" and event.get("event") == "failed":
            self.failed.append(event["action"])
        elif kind == "hal" and event.get("command") in ASKING:
            self.questions += 1
            if self.route:
                floor, x, y = self.route[-1]
                self.asked.append((floor, x, y, event.get("question", "")))
        elif kind == "replan":
            self.replans += 1
        elif kind == "detected":
            self.people_seen += len(event.get("people", []))

    def moved(self, pose: Pose2D) -> None:
        """The robot's odometry this tick (a floor change is a ride, not a drive)."""
        last = self._last
        if last is not None and last.floor == pose.floor:
            self.distance += math.hypot(pose.x - last.x, pose.y - last.y)
        self._last = pose

    def at(self, pose: Pose2D) -> None:
        """Where the robot believes it is this tick (kept every 10 cm, for the route picture)."""
        last = self.route[-1] if self.route else None
        if last is None or last[0] != pose.floor or math.hypot(pose.x - last[1], pose.y - last[2]) >= 0.1:
            self.route.append((pose.floor, round(pose.x, 3), round(pose.y, 3)))

    def lines(self, mission_seconds: float, wall_seconds: float) -> list[str]:
        shown = ", ".join(self.actions[:12]) + (f", ... ({len(self.actions)} in all)" if len(self.actions) > 12 else "")
        factor = mission_seconds / wall_seconds if wall_seconds > 0 else math.inf
        out = [f"  done: {shown or 'no planned actions'}"]
        if self.failed:
            out.append(f"  failed: {', '.join(self.failed)}")
        out.append(f"  {mission_seconds:.1f} s simulated, {self.distance:.1f} m driven, {self.questions} question(s) "
                   f"asked, {self.replans} replan(s); wall {wall_seconds:.1f} s ({factor:.1f}x real time)")
        return out
