"""What a run did, for the person who ran it: every action carried out, what failed and why, each
question asked with its answer, what the robot said (and, with --speech, what it recognized), how
far it drove, how often it replanned, and how long it all took.

The runner feeds it every event and the robot's odometry each tick, whether or not a trace is kept.
`lines()` is the text `bwi run` prints; `as_dict()` is `bwi run --summary json`. A resumed run's
summary is the whole mission's, since it first started: what the parts before it did (carried by
its journal) and this part, time and distance alike; this part's own time is said beside it.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import asdict, dataclass, field
from typing import Any

from hal.interfaces import Pose2D
from hal.odometry import driven_step

ASKING = ("ask_voice", "ask_screen")


@dataclass
class Exchange:
    """One question the robot asked, and the answer it got (None: none came)."""

    question: str
    answer: str | None = None
    by: str = ""  # who answered
    heard: str = ""  # with --speech: what the recognizer made of it
    score: float | None = None  # ... and how sure it was (0 to 1)


@dataclass
class Summary:
    actions: list[str] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)  # (what, why)
    asked_what: list[Exchange] = field(default_factory=list)
    said: list[str] = field(default_factory=list)
    replans: int = 0
    cheapest: list[str] = field(default_factory=list)  # each cheapest-plan search: "proven" or "within N steps"
    patrolled: str = ""  # "visited N of M stops; left out ...; round planned ... driven ..."
    started: str = ""  # where the robot started, when nobody said
    distance: float = 0.0
    people_seen: int = 0
    notes: list[str] = field(default_factory=list)  # what the run found and worked round (unreadable data, guesses)
    route: list[tuple[str, float, float]] = field(default_factory=list)  # (floor, x, y), map frame
    asked: list[tuple[str, float, float, str]] = field(default_factory=list)  # where it asked what
    earlier_seconds: float = 0.0  # a resumed run: the simulated seconds of the mission before this part
    _last: Pose2D | None = None

    @property
    def questions(self) -> int:
        return len(self.asked_what)

    def event(self, event: dict[str, Any]) -> None:
        kind = event.get("kind")
        if kind == "action" and event.get("event") == "done":
            self.actions.append(event["action"])
        elif kind == "action" and event.get("event") == "failed":
            why = event.get("reason", "")
            if self.failed and self.failed[-1][1] == why and why:
                self.failed.pop()  # the skill that did the action already said why: name the action instead
            self.failed.append((event["action"], why))
        elif kind == "failed":
            self.failed.append((str(event.get("skill", "")), event.get("reason", "")))
        elif kind == "hal" and event.get("command") in ASKING:
            self.asked_what.append(Exchange(event.get("text", "")))
            if self.route:
                floor, x, y = self.route[-1]
                self.asked.append((floor, x, y, event.get("text", "")))
        elif kind == "hal" and event.get("command") in ("say", "show"):
            if not self.said or self.said[-1] != event.get("text", ""):  # said and shown: once
                self.said.append(event.get("text", ""))
        elif kind == "person" and self.asked_what and self.asked_what[-1].answer is None:
            self.asked_what[-1].answer, self.asked_what[-1].by = event.get("says", ""), event.get("person", "")
        elif kind == "speech" and "heard" in event and self.asked_what:
            best = (event.get("recognized") or [["", 0.0]])[0]
            self.asked_what[-1].heard, self.asked_what[-1].score = str(best[0]), float(best[1])
        elif kind == "gave_up":
            self.failed.append((f"goal {event.get('goal', '')}", event.get("reason", "")))
        elif kind == "skipped":
            self.failed.append((f"skipped {event.get('target', '')}", event.get("reason", "")))
        elif kind == "replan":
            self.replans += 1
        elif kind == "planner" and "cheapest" in event:
            self.cheapest.append(event["cheapest"])
        elif kind == "start":
            self.started = event.get("why", "")
        elif kind == "patrol_done":
            self.patrolled = patrol_line(event)
        elif kind == "learned_data_unreadable":
            self.notes.append(f"{event.get('file', '')} could not be read ({event.get('reason', '')}); kept as "
                              f"{event.get('kept_as', '')}, and learning started again")
        elif kind == "went_on":
            self.notes.append(f"{event.get('reason', '')}: it went on believing it was in {event.get('guess')}, "
                              "and may have been in a room alike")
        elif kind == "detected":
            self.people_seen += len(event.get("people", []))

    def moved(self, pose: Pose2D) -> None:
        """The robot's odometry this tick (hal/odometry.py counts what is driven)."""
        step, self._last = driven_step(self._last, pose)
        self.distance += step

    def at(self, pose: Pose2D) -> None:
        """Where the robot believes it is this tick (kept every 10 cm, for the route picture)."""
        last = self.route[-1] if self.route else None
        if last is None or last[0] != pose.floor or math.hypot(pose.x - last[1], pose.y - last[2]) >= 0.1:
            self.route.append((pose.floor, round(pose.x, 3), round(pose.y, 3)))

    def lines(self, mission_seconds: float, wall_seconds: float, width: int = 100) -> list[str]:
        """The summary as indented, wrapped lines."""
        def item(head: str, text: str) -> list[str]:
            return textwrap.wrap(text, width, initial_indent=f"  {head}: ", subsequent_indent=" " * (len(head) + 4),
                                 break_on_hyphens=False) or [f"  {head}:"]

        out = item(f"done ({len(self.actions)})", ", ".join(self.actions) or "no planned actions")
        if self.started:
            out += item("start", self.started)
        if self.patrolled:
            out += item("patrol", self.patrolled)
        for note in self.notes:
            out += item("note", note)
        if self.cheapest:
            out += item("plans", plans_line(self.cheapest))
        for what, why in self.failed:
            out += item("failed", f"{what}: {why}" if why else what)
        for n, ex in enumerate(self.asked_what, 1):
            answer = "no answer" if ex.answer is None else f"{ex.by or 'someone'}: \"{ex.answer}\""
            heard = f" (spoken; recognized \"{ex.heard}\", {ex.score:.2f})" if ex.score is not None else ""
            out += item(f"asked {n}", f"\"{ex.question}\" -> {answer}{heard}")
        for text in self.said:
            out += item("said", f"\"{text}\"")
        factor = mission_seconds / wall_seconds if wall_seconds > 0 else math.inf
        whole = f" (the whole mission since it first started; this part {mission_seconds:.1f} s)" \
            if self.earlier_seconds else ""
        out += item("took", f"{self.earlier_seconds + mission_seconds:.1f} s simulated, {self.distance:.1f} m driven, "
                            f"{_count(self.questions, 'question')} asked, {_count(self.replans, 'replan')}{whole}; "
                            f"wall {wall_seconds:.1f} s ({factor:.1f}x real time)")
        return out

    def as_dict(self, mission_seconds: float, wall_seconds: float) -> dict[str, Any]:
        return {"actions": list(self.actions), "failed": [{"what": w, "why": y} for w, y in self.failed],
                "questions": [asdict(ex) for ex in self.asked_what], "said": list(self.said),
                "replans": self.replans, **({"plans": plans_line(self.cheapest)} if self.cheapest else {}),
                **({"patrol": self.patrolled} if self.patrolled else {}),
                **({"notes": list(self.notes)} if self.notes else {}),
                "distance_m": round(self.distance, 2), "people_seen": self.people_seen,
                "mission_seconds": round(self.earlier_seconds + mission_seconds, 3),
                **({"part_seconds": round(mission_seconds, 3)} if self.earlier_seconds else {}),
                "wall_seconds": round(wall_seconds, 3)}


def plans_line(cheapest: list[str]) -> str:
    """How sure the cheapest plans are: proven, or the cheapest of the plans up to some length."""
    proven = cheapest.count("proven")
    steps = sorted({int(c.split()[1]) for c in cheapest if c != "proven"})
    parts = [f"{proven} proven cheapest"] if proven else []
    if steps:
        parts.append(f"{len(cheapest) - proven} the cheapest within {' or '.join(map(str, steps))} steps "
                     "(a longer plan may be cheaper)")
    return "; ".join(parts)


def patrol_line(done: dict[str, Any]) -> str:
    """What a patrol did, from its `patrol_done` event: the stops visited and skipped, the places it
    left out (and why), and its round's planned length beside the length driven."""
    line = f"visited {done.get('visits', 0)} of {done.get('stops', 0)} stops"
    if done.get("skipped"):
        line += f" (skipped {', '.join(done['skipped'])})"
    if done.get("left_out"):
        line += (f"; left out {len(done['left_out'])} of the {done.get('asked', '?')} asked for: "
                 + ", ".join(f"{place} ({why})" for place, why in done["left_out"]))
    if "planned_m" in done:
        rounds = done.get("rounds", 1)
        line += (f"; {'a round' if rounds != 1 else 'round'} planned {done['planned_m']:.0f} m "
                 f"({done.get('planned_s', 0):.0f} s), driven {done.get('driven_m', 0):.0f} m"
                 + (f" in {rounds} rounds" if rounds != 1 else ""))
    if done.get("returned_to"):
        line += f", then back to {done['returned_to']}"
    return line


def _count(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")
