"""The coordinator's task board, journalled in SQLite so that a coordinator started again goes on
where it stopped: every change is one committed transaction, so the journal is never half written.

A task goes queued -> assigned (to the robot whose bid won) -> running (the robot said so) -> done
or failed. A task whose robot went offline or aborted it goes back to queued, to be auctioned
again; it remembers the robots that had it. Done and failed are final: a task is never done twice.
What became of the reservations of shared resources (app.fleet.schedule) and of visitors' guidance
(app.fleet.guiding) is journalled beside.
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

MOVES = {  # status (contract.STATUSES) -> the statuses it may go to
    "queued": {"assigned", "failed"},
    "assigned": {"running", "queued", "done", "failed"},
    "running": {"done", "failed", "queued"},
    "done": set(),
    "failed": set(),
}


class BoardError(ValueError):
    """A change the board does not allow (an unknown task, a move out of a final status)."""


@dataclass
class Task:
    task: str
    mission: str
    params: dict[str, Any] = field(default_factory=dict)
    status: str = "queued"
    robot: str | None = None
    reason: str = ""
    submitted: float = 0.0
    finished: float | None = None
    tried: list[str] = field(default_factory=list)  # robots that had it before

    def as_dict(self) -> dict[str, Any]:
        """As the retained board message lists it (app.fleet.contract: tasks)."""
        return {"task": self.task, "mission": self.mission, "params": self.params, "status": self.status,
                "robot": self.robot, "reason": self.reason, "submitted": self.submitted, "finished": self.finished}


SCHEMA = """
CREATE TABLE IF NOT EXISTS tasks (
    number INTEGER PRIMARY KEY AUTOINCREMENT,
    task TEXT UNIQUE NOT NULL,
    mission TEXT NOT NULL,
    params TEXT NOT NULL,
    status TEXT NOT NULL,
    robot TEXT,
    reason TEXT NOT NULL DEFAULT '',
    submitted REAL NOT NULL,
    finished REAL,
    tried TEXT NOT NULL DEFAULT '[]'
);
CREATE TABLE IF NOT EXISTS reservation_moves (
    number INTEGER PRIMARY KEY AUTOINCREMENT,
    resource TEXT NOT NULL,
    robot TEXT NOT NULL,
    what TEXT NOT NULL,
    start REAL,
    end REAL,
    reason TEXT NOT NULL,
    at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS guidance_moves (
    number INTEGER PRIMARY KEY AUTOINCREMENT,
    visitor TEXT NOT NULL,
    what TEXT NOT NULL,
    detail TEXT NOT NULL,
    at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS moves (
    number INTEGER PRIMARY KEY AUTOINCREMENT,
    task TEXT NOT NULL,
    status TEXT NOT NULL,
    robot TEXT,
    reason TEXT NOT NULL,
    at REAL NOT NULL
);
"""


class Board:
    """The tasks, in the order they were submitted, kept in the journal at `path`."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.db = sqlite3.connect(self.path, isolation_level=None)  # transactions by hand, below
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=FULL")  # a change reported is a change on disk
        self.db.executescript(SCHEMA)

    def close(self) -> None:
        self.db.close()

    # -- reading ---------------------------------------------------------------------------------

    def tasks(self, status: str | None = None) -> list[Task]:
        query = "SELECT task, mission, params, status, robot, reason, submitted, finished, tried FROM tasks"
        rows = self.db.execute(query + (" WHERE status = ?" if status else "") + " ORDER BY number",
                               (status,) if status else ()).fetchall()
        return [Task(t, m, json.loads(p), s, r, why, sub, fin, json.loads(tried))
                for t, m, p, s, r, why, sub, fin, tried in rows]

    def get(self, task: str) -> Task:
        found = [t for t in self.tasks() if t.task == task]
        if not found:
            raise BoardError(f"no task '{task}' on the board")
        return found[0]

    def history(self, task: str) -> list[tuple[str, str | None, str]]:
        """(status, robot, reason) of every move of `task`, in order."""
        rows = self.db.execute("SELECT status, robot, reason FROM moves WHERE task = ? ORDER BY number", (task,))
        return [tuple(row) for row in rows.fetchall()]

    # -- changes ---------------------------------------------------------------------------------

    def submit(self, mission: str, params: dict[str, Any], at: float, task: str | None = None) -> Task:
        """A new queued task (named `task`, or t1, t2, ... in order)."""
        with self._transaction():
            if task is None:
                (count,) = self.db.execute("SELECT COUNT(*) FROM tasks").fetchone()
                task = f"t{count + 1}"
            if self.db.execute("SELECT 1 FROM tasks WHERE task = ?", (task,)).fetchone():
                raise BoardError(f"task '{task}' is already on the board")
            self.db.execute("INSERT INTO tasks (task, mission, params, status, submitted) VALUES (?, ?, ?, ?, ?)",
                            (task, mission, json.dumps(params, sort_keys=True), "queued", at))
            self._moved(task, "queued", None, "submitted", at)
        return self.get(task)

    def move(self, task: str, status: str, at: float, robot: str | None = None, reason: str = "") -> Task:
        """Change `task`'s status (and robot); back to queued, the robot it had joins `tried`."""
        current = self.get(task)
        if status not in MOVES[current.status]:
            raise BoardError(f"task '{task}' is {current.status}: it cannot become {status}")
        with self._transaction():
            tried = current.tried + ([current.robot] if status == "queued" and current.robot else [])
            keep = robot if robot is not None else (None if status == "queued" else current.robot)
            finished = at if status in ("done", "failed") else None
            self.db.execute("UPDATE tasks SET status = ?, robot = ?, reason = ?, finished = ?, tried = ? "
                            "WHERE task = ?", (status, keep, reason, finished, json.dumps(tried), task))
            self._moved(task, status, keep, reason, at)
        return self.get(task)

    def explain(self, task: str, why: str, at: float) -> bool:
        """Say why queued `task` stays queued (nobody could take it, and why); whether that is news."""
        current = self.get(task)
        if current.status != "queued" or current.reason == why:
            return False
        with self._transaction():
            self.db.execute("UPDATE tasks SET reason = ? WHERE task = ?", (why, task))
            self._moved(task, "queued", None, why, at)
        return True

    def orphaned(self, robot: str, at: float, why: str) -> list[Task]:
        """The tasks `robot` had but did not finish, queued again (it went offline, say)."""
        return [self.move(t.task, "queued", at, reason=why) for t in self.tasks()
                if t.robot == robot and t.status in ("assigned", "running")]

    def note_reservation(self, resource: str, robot: str, what: str, window: tuple[float, float] | None,
                         reason: str, at: float) -> None:
        """Journal what became of a reservation (app.fleet.schedule): granted, wait, moved, expired ..."""
        start, end = window if window is not None else (None, None)
        with self._transaction():
            self.db.execute("INSERT INTO reservation_moves (resource, robot, what, start, end, reason, at) "
                            "VALUES (?, ?, ?, ?, ?, ?, ?)", (resource, robot, what, start, end, reason, at))

    def reservation_history(self, resource: str | None = None) -> list[tuple[str, str, str]]:
        """(resource, robot, what) of every journalled change of the reservations (of `resource`), in order."""
        rows = self.db.execute("SELECT resource, robot, what FROM reservation_moves"
                               + (" WHERE resource = ?" if resource else "") + " ORDER BY number",
                               (resource,) if resource else ())
        return [tuple(row) for row in rows.fetchall()]

    def note_guidance(self, visitor: str, what: str, detail: str, at: float) -> None:
        """Journal what became of a visitor's guidance (app.fleet.guiding): planned, seen, re-planned ..."""
        with self._transaction():
            self.db.execute("INSERT INTO guidance_moves (visitor, what, detail, at) VALUES (?, ?, ?, ?)",
                            (visitor, what, detail, at))

    def guidance_history(self, visitor: str) -> list[tuple[str, str]]:
        """(what, detail) of every journalled change of `visitor`'s guidance, in order."""
        rows = self.db.execute("SELECT what, detail FROM guidance_moves WHERE visitor = ? ORDER BY number", (visitor,))
        return [tuple(row) for row in rows.fetchall()]

    def _moved(self, task: str, status: str, robot: str | None, reason: str, at: float) -> None:
        self.db.execute("INSERT INTO moves (task, status, robot, reason, at) VALUES (?, ?, ?, ?, ?)",
                        (task, status, robot, reason, at))

    def _transaction(self) -> "_Transaction":
        return _Transaction(self.db)


class _Transaction:
    """BEGIN IMMEDIATE ... COMMIT, or ROLLBACK if anything raised: a change is all there or not at all."""

    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self) -> None:
        self.db.execute("BEGIN IMMEDIATE")

    def __exit__(self, kind: Any, value: Any, trace: Any) -> None:
        self.db.execute("COMMIT" if kind is None else "ROLLBACK")
