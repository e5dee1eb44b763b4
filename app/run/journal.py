"""A mission's journal: what a run must not lose when its process dies (`bwi run --journal FILE`).

After every action of a plan the runner writes, atomically, what the robot knows (the planner's
fluents: what it delivered, what it carries, where people are, which doors it found closed), what
people told it and who was wrong, the durations it learned, where each robot really is, and the
summary so far. `bwi run MISSION --resume FILE` after a crash (a power cut, SIGKILL) starts from
there: the same mission, seed and parameters, the robot where it was, believing what it knew. A
plan then starts from that knowledge, so a delivery already made is not made again.

What the journal cannot know is an act done after its last entry: an item handed over in the very
tick the process died is handed over again. The entry is written in the tick the action ends, before
the next one starts, so that window is one tick of the tree.

Faults on resume: a `kill` is what the journal recovers from, so it is not injected again; other
faults still to come keep their times, counted from the entry (the simulation restarts at 0).
The journal's time, like the summary of a resumed run, counts from when the mission first started,
however often it was resumed.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from app.run.summary import Exchange, Summary
from hal.interfaces import Pose2D
from world.diagnostics import Diagnostic, LoadError
from world.knowledge import KnowledgeBase
from world.storage import save_json

FORMAT = "bwi-journal/1"


@dataclass
class Journal:
    mission: str  # the mission file, resolved
    seed: int
    params: dict[str, Any]
    building: str
    time: float = 0.0  # simulated seconds since the mission first started (all parts) when it was written
    entries: int = 0
    state: list[str] = field(default_factory=list)  # the first robot's fluents
    notinside: list[list[str]] = field(default_factory=list)  # [person, place] found not there
    told: list[list[str]] = field(default_factory=list)  # [person, place, who said so]
    learned: dict[str, float] = field(default_factory=dict)  # measured action durations
    poses: dict[str, list] = field(default_factory=dict)  # robot -> [x, y, theta, floor], the truth
    summary: dict[str, Any] = field(default_factory=dict)  # what the run did so far (Summary fields)
    outcome: str = ""  # set when the mission ended: there is nothing to resume
    resumed: int = 0  # how many times it was resumed

    # -- writing ---------------------------------------------------------------------------------

    def record(self, time: float, knowledge: KnowledgeBase | None, poses: dict[str, Pose2D],
               summary: Summary) -> None:
        """`time`: this part's clock (a resumed run's starts at 0 again)."""
        self.time, self.entries = round(summary.earlier_seconds + time, 3), self.entries + 1
        if knowledge is not None:
            self.state = sorted(knowledge.state)
            self.notinside = sorted([p, r] for p, r in knowledge.notinside)
            self.told = sorted([p, r, who] for (p, r), who in knowledge.told.items())
            self.learned = dict(sorted(knowledge.learned.items()))
        self.poses = {name: [round(p.x, 4), round(p.y, 4), round(p.theta, 4), p.floor] for name, p in poses.items()}
        self.summary = {"actions": list(summary.actions), "failed": [list(f) for f in summary.failed],
                        "questions": [asdict(e) for e in summary.asked_what], "said": list(summary.said),
                        "replans": summary.replans, "distance": round(summary.distance, 3)}

    def save(self, path: str | Path) -> None:
        save_json(path, {"format": FORMAT, **asdict(self)})

    # -- reading ---------------------------------------------------------------------------------

    @classmethod
    def load(cls, path: str | Path) -> Journal:
        """The journal in `path`, or a located error saying why it cannot be resumed from."""
        file = str(path)
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as error:
            raise LoadError([Diagnostic(file, 1, 1, f"journal: {error.strerror or error}")]) from None
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise LoadError([Diagnostic(file, error.lineno, error.colno, f"journal: not JSON ({error.msg})")]) from None
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise LoadError([Diagnostic(file, 1, 1, f"not a bwi journal (format {FORMAT})")])
        data.pop("format")
        if problem := _problem(data):
            raise LoadError([Diagnostic(file, 1, 1, f"journal: {problem} (not what bwi run writes)")])
        return cls(**data)

    def differs(self, mission: str, seed: int, params: dict[str, Any], building: str) -> str:
        """Why this journal is not one of this mission's ('' when it is)."""
        mine = {"mission": mission, "seed": seed, "params": params, "building": building}
        theirs = {"mission": self.mission, "seed": self.seed, "params": self.params, "building": self.building}
        wrong = [f"{k} {theirs[k]!r}, not {mine[k]!r}" for k in mine if json.dumps(mine[k], sort_keys=True, default=str)
                 != json.dumps(theirs[k], sort_keys=True, default=str)]
        return "the journal is of another run: " + "; ".join(wrong) if wrong else ""

    # -- resuming --------------------------------------------------------------------------------

    def restore(self, knowledge: KnowledgeBase | None, summary: Summary) -> None:
        """Believe what the journal says, and carry on its summary."""
        if knowledge is not None:
            knowledge.state = set(self.state)
            knowledge.notinside = {(p, r) for p, r in self.notinside}
            knowledge.told = {(p, r): who for p, r, who in self.told}
            knowledge.learned.update(self.learned)
        s = self.summary
        summary.actions[:0] = s.get("actions", [])
        summary.failed[:0] = [tuple(f) for f in s.get("failed", [])]
        summary.asked_what[:0] = [Exchange(**e) for e in s.get("questions", [])]
        summary.said[:0] = s.get("said", [])
        summary.replans += int(s.get("replans", 0))
        summary.distance += float(s.get("distance", 0.0))
        summary.earlier_seconds = self.time
        summary.notes.append(f"resumed from a journal written at {self.time:.1f} s, after {len(s.get('actions', []))} "
                             f"actions (resumed {self.resumed} time{'s' if self.resumed != 1 else ''})")

    def pose(self, robot: str) -> Pose2D | None:
        p = self.poses.get(robot)
        return Pose2D(float(p[0]), float(p[1]), float(p[2]), str(p[3])) if p else None

    def faults_still_to_come(self, faults: list[dict]) -> list[dict]:
        """The mission's faults for the resumed run: no kill, the rest after the entry, counted from it."""
        return [{**f, "at": round(f["at"] - self.time, 6)} for f in faults
                if f["kind"] != "kill" and f["at"] > self.time + 1e-9]


def _texts(value: Any, n: int | None = None) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value) and (n is None or len(value) == n)


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


SHAPES: dict[str, Any] = {
    "mission": lambda v: isinstance(v, str), "seed": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "params": lambda v: isinstance(v, dict), "building": lambda v: isinstance(v, str), "time": _number,
    "entries": lambda v: isinstance(v, int), "state": _texts,
    "notinside": lambda v: isinstance(v, list) and all(_texts(p, 2) for p in v),
    "told": lambda v: isinstance(v, list) and all(_texts(p, 3) for p in v),
    "learned": lambda v: isinstance(v, dict) and all(_number(x) for x in v.values()),
    "poses": lambda v: isinstance(v, dict) and all(isinstance(p, list) and len(p) == 4 and all(map(_number, p[:3]))
                                                   and isinstance(p[3], str) for p in v.values()),
    "summary": lambda v: isinstance(v, dict) and _texts(v.get("actions", [])) and _texts(v.get("said", []))
    and isinstance(v.get("failed", []), list) and all(_texts(f, 2) for f in v.get("failed", []))
    and isinstance(v.get("questions", []), list)
    and all(isinstance(q, dict) and set(q) <= set(Exchange.__dataclass_fields__) and isinstance(q.get("question"), str)
            for q in v.get("questions", []))
    and isinstance(v.get("replans", 0), int) and _number(v.get("distance", 0.0)),
    "outcome": lambda v: isinstance(v, str), "resumed": lambda v: isinstance(v, int) and not isinstance(v, bool),
}


def _problem(data: dict[str, Any]) -> str:
    """What in a journal's fields is not as `Journal` writes it ('' when all is)."""
    required = ("mission", "seed", "params", "building")
    if missing := [k for k in required if k not in data]:
        return "no " + ", ".join(missing)
    if unknown := [k for k in data if k not in SHAPES]:
        return "unknown field " + ", ".join(map(repr, unknown))
    return next((f"{k} is malformed" for k, v in data.items() if not SHAPES[k](v)), "")
