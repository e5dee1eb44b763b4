"""Traces: one JSON Lines record per tick, written while a mission runs and queried by tests.

Record 0 describes the run (mission, seed, the tree's nodes) and holds what happened before
the first tick. Every later record:

    {"tick": 12, "time": 1.2, "status": {"square/drive": "RUNNING"},
     "blackboard": {"/_nodes/square/drive/travelled": 0.31}, "events": [{"kind": "hal", ...}],
     "poses": {"bwibot": [0.31, 0.0, 0.0, "1"]}}

`status`, `blackboard`, `blackboard_deleted`, `events` and `poses` (where each robot believes it
is: x, y, theta to the millimetre and milliradian, and its floor; robots that did not move are
left out) appear only when non-empty;
`blackboard` holds the keys whose value changed in the tick (a key rewritten with an equal
value, or a list mutated in place, is not a change).
`Trace` answers questions about a finished run: status of node P at tick N, the first tick
where something holds, the events of a kind, the final outcome.
"""

from __future__ import annotations

import dataclasses
import enum
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import py_trees

from hal.interfaces import Pose2D

_MISSING = object()


def to_json(value: Any) -> Any:
    """JSON-friendly form of a blackboard value or event field."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if value is None or isinstance(value, (str, int, float, bool)):
        return value
    if hasattr(value, "tolist"):
        return value.tolist()
    return repr(value)


def dumps(record: dict[str, Any]) -> str:
    return json.dumps(record, separators=(",", ":"), default=to_json, allow_nan=True)


def _same(a: Any, b: Any) -> bool:
    if a is b:
        return True
    if type(a) is not type(b):
        return False
    try:
        return bool(a == b)
    except Exception:  # e.g. numpy arrays: ambiguous truth value
        return False


class TraceRecorder:
    """Collects what changed in each tick and writes it (to a stream and/or memory)."""

    def __init__(self, nodes: list[tuple[str, py_trees.behaviour.Behaviour]],
                 stream: IO[str] | None = None, keep: bool = True):
        self._nodes = nodes
        self._last = {path: py_trees.common.Status.INVALID for path, _ in nodes}
        self._stream = stream
        self._keep = keep
        self._events: list[dict[str, Any]] = []
        self._blackboard: dict[str, Any] = {}
        self._poses: dict[str, list[Any]] = {}
        self.records: list[dict[str, Any]] = []

    def event(self, event: dict[str, Any]) -> None:
        self._events.append(event)

    def header(self, tree: list[tuple[str, str]], **fields: Any) -> None:
        """Record 0: the run's description and the tree's nodes as (path, kind) in tick order."""
        record = {"tick": 0, "time": 0.0, **fields, "tree": [{"path": p, "kind": k} for p, k in tree]}
        self._finish(record)

    def record(self, tick: int, time: float, poses: dict[str, Pose2D] | None = None) -> None:
        """One tick; `poses`: where each robot believes it is (recorded when it moved a millimetre or a
        milliradian, or changed floor), so a replay can draw the robots from the trace alone."""
        record: dict[str, Any] = {"tick": tick, "time": time}
        moved = {}
        for robot, pose in (poses or {}).items():
            now = [round(pose.x, 3), round(pose.y, 3), round(pose.theta, 3), pose.floor]
            if self._poses.get(robot) != now:
                self._poses[robot] = moved[robot] = now
        if moved:
            record["poses"] = moved
        changed = {}
        last = self._last
        for path, node in self._nodes:
            status = node.status
            if status is not last[path]:
                last[path] = status
                changed[path] = status.name
        if changed:
            record["status"] = changed
        self._finish(record)

    def _finish(self, record: dict[str, Any]) -> None:
        storage = py_trees.blackboard.Blackboard.storage
        written = {}
        previous = self._blackboard
        for key, value in storage.items():
            if not _same(previous.get(key, _MISSING), value):
                written[key] = value
        if written:
            record["blackboard"] = {k: to_json(v) for k, v in sorted(written.items())}
        if len(previous) + len(written) != len(storage):
            deleted = sorted(k for k in previous if k not in storage)
            if deleted:
                record["blackboard_deleted"] = deleted
        self._blackboard = dict(storage)
        if self._events:
            record["events"] = self._events
            self._events = []
        if self._stream is not None:
            self._stream.write(dumps(record) + "\n")
        if self._keep:
            self.records.append(json.loads(dumps(record)))


class Trace:
    """A finished run's records, with the questions tests ask of them."""

    def __init__(self, records: list[dict[str, Any]]):
        if not records or records[0].get("tick") != 0:
            raise ValueError("a trace starts with its tick-0 record")
        self.records = records
        self.header = records[0]

    @classmethod
    def load(cls, path: str | Path) -> "Trace":
        with open(path, encoding="utf-8") as f:
            return cls([json.loads(line) for line in f if line.strip()])

    @property
    def last_tick(self) -> int:
        return self.records[-1]["tick"]

    @property
    def paths(self) -> list[str]:
        return [n["path"] for n in self.header.get("tree", [])]

    def at(self, tick: int) -> dict[str, Any]:
        """The record of one tick (ticks are consecutive from 0)."""
        if not 0 <= tick <= self.last_tick:
            raise IndexError(f"tick {tick} is not in this trace (0..{self.last_tick})")
        return self.records[tick]

    def status(self, path: str, tick: int) -> str:
        """Status of node `path` after tick `tick` (INVALID before it first ran)."""
        if path not in self.paths:
            raise KeyError(f"no node '{path}' in this trace")
        status = "INVALID"
        for record in self.records[: tick + 1]:
            status = record.get("status", {}).get(path, status)
        return status

    def statuses(self, tick: int) -> dict[str, str]:
        """Every node's status after `tick`."""
        current = {p: "INVALID" for p in self.paths}
        for record in self.records[: tick + 1]:
            current.update(record.get("status", {}))
        return current

    def history(self, path: str) -> list[str]:
        """Status of `path` after each tick, from tick 1 to the last."""
        status, out = "INVALID", []
        for record in self.records[1:]:
            status = record.get("status", {}).get(path, status)
            out.append(status)
        return out

    def blackboard(self, key: str, tick: int, default: Any = None) -> Any:
        value = default
        for record in self.records[: tick + 1]:
            if key in record.get("blackboard", {}):
                value = record["blackboard"][key]
            if key in record.get("blackboard_deleted", ()):
                value = default
        return value

    def events(self, kind: str | None = None) -> Iterator[tuple[int, dict[str, Any]]]:
        """(tick, event) for every event, or those of one kind, in order."""
        for record in self.records:
            for event in record.get("events", ()):
                if kind is None or event.get("kind") == kind:
                    yield record["tick"], event

    def first_tick(self, predicate: Callable[[dict[str, Any]], bool] | None = None, *,
                   path: str | None = None, status: str | None = None) -> int | None:
        """First tick whose record satisfies `predicate`, or where node `path` reaches `status`."""
        for record in self.records:
            if predicate is not None and predicate(record):
                return record["tick"]
            if path is not None and record.get("status", {}).get(path) == status:
                return record["tick"]
        return None

    def plans(self) -> list[list[str]]:
        """The sequence of plans the planner produced (not the plans it was asked to check), in order."""
        return [e["plan"] for _, e in self.events("planner") if e.get("call") == "plan"]

    @property
    def outcome(self) -> str:
        """The lifecycle's last state (succeeded, failed, aborted; running if cut short)."""
        state = "loaded"
        for _, event in self.events("lifecycle"):
            state = event["to"]
        return state
