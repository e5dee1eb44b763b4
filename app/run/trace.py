"""Traces: one JSON Lines record per tick, written while a mission runs and queried by tests.

Record 0 describes the run (mission, seed, the tree's nodes) and holds what happened before
the first tick. Every later record:

    {"tick": 12, "time": 1.2, "status": {"square/drive": "RUNNING"},
     "blackboard": {"/_nodes/square/drive/travelled": 0.31}, "events": [{"kind": "hal", ...}],
     "poses": {"bwibot": [0.31, 0.0, 0.0, "1"]}, "paths": {"bwibot": [[0.31, 0.0], [0.81, 0.0]]},
     "doors": {"d1": "open"}, "people": {"alice": [3.5, 2.0, "1"]}}

A status is SUCCESS, FAILURE, RUNNING, INVALID (not started, or reset) or SKIPPED (BT.CPP's: its
pre-conditions said not to run it this tick; see app/trees/skipped.py).
`status`, `blackboard`, `blackboard_deleted`, `events`, `poses` (where each robot believes it
is: x, y, theta to the millimetre and milliradian, and its floor), `paths` (the way each robot
means to go, a point every half metre), `doors` (open or closed as the robot believes) and
`people` (x, y, floor) appear only when non-empty, the last four with the entries that changed;
`blackboard` holds the keys whose value changed in the tick (a key rewritten with an equal
value, or a list mutated in place, is not a change). A fleet's trace (one world, each robot running
mission after mission) has no tree of its own: `trees` says, in the tick a robot's mission starts,
that mission's tree as record 0 would (`{"r1": [{"path": "deliver", "kind": "sequence"}, ...]}`),
and its nodes' statuses come under the robot's name (`r1/deliver`).
`Trace` answers questions about a finished run: status of node P at tick N, the first tick
where something holds, the events of a kind, the final outcome. `read_records` is the one reader
of trace files (`bwi replay`, `bwi view --replay`, `Trace.load`): a file cut short or going wrong
part of the way is read as far as it is good, and each problem is located (`file:line:col`).
"""

from __future__ import annotations

import dataclasses
import enum
import itertools
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import py_trees

from hal.interfaces import Pose2D
from world.diagnostics import Diagnostic, LoadError

_MISSING = object()
FORMAT = "bwi-trace/1"  # record 0's `format`: what a reader of traces checks it can read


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
                 stream: IO[str] | None = None, keep: bool = True, storage: dict[str, Any] | None = None):
        self._nodes = nodes
        self._storage = storage  # the run's blackboard (app.run.blackboard_space); None: py_trees' current one
        self._last = {path: py_trees.common.Status.INVALID for path, _ in nodes}
        self._stream = stream
        self._keep = keep
        self._events: list[dict[str, Any]] = []
        self._blackboard: dict[str, Any] = {}
        self._seen: dict[str, dict[str, Any]] = {}  # poses, paths, doors, people as last recorded
        self.records: list[dict[str, Any]] = []
        self.first = ""  # record 0 as written
        self.listeners: list[Callable[[dict[str, Any], str], None]] = []  # (record, its line) as each is done
        self._tracked: dict[str, list[tuple[str, py_trees.behaviour.Behaviour]]] = {}  # robot -> its mission's
        self._trees: dict[str, list[dict[str, Any]]] = {}  # trees to describe in the next record

    def event(self, event: dict[str, Any]) -> None:
        self._events.append(event)

    def header(self, tree: list[tuple[str, str, dict[str, Any]]], **fields: Any) -> None:
        """Record 0: the trace's format, the run's description and the tree's nodes as (path, kind, the
        arguments written in the tree) in tick order."""
        self._finish({"tick": 0, "time": 0.0, "format": FORMAT, **fields, "tree": _described(tree)})

    def track(self, robot: str, tree: list[tuple[str, str, dict[str, Any]]],
              nodes: list[tuple[str, py_trees.behaviour.Behaviour]]) -> None:
        """From the next record on, record the statuses of `robot`'s mission's nodes (under `robot/`),
        in place of its last mission's; the next record's `trees` describes it."""
        for path, _ in self._tracked.pop(robot, []):
            del self._last[path]
        self._tracked[robot] = [(f"{robot}/{path}", node) for path, node in nodes]
        self._last.update({path: py_trees.common.Status.INVALID for path, _ in self._tracked[robot]})
        self._trees[robot] = _described(tree)

    def record(self, tick: int, time: float, poses: dict[str, Pose2D] | None = None,
               paths: dict[str, list[tuple[float, float]]] | None = None, doors: dict[str, str] | None = None,
               people: dict[str, tuple[float, float, str]] | None = None) -> None:
        """One tick. So that a replay can draw the run from the trace alone, it also records, each when
        it changed: `poses`, where each robot believes it is (to the millimetre and milliradian, and
        its floor); `paths`, the way each means to go; `doors`, each door open or closed as the robot
        believes; `people`, where the people are (the simulation's truth, to the centimetre)."""
        record: dict[str, Any] = {"tick": tick, "time": time}
        rounded = {robot: [round(pose.x, 3), round(pose.y, 3), round(pose.theta, 3), pose.floor]
                   for robot, pose in (poses or {}).items()}
        placed = {name: [round(x, 2), round(y, 2), floor] for name, (x, y, floor) in (people or {}).items()}
        for name, now in (("poses", rounded), ("paths", paths), ("doors", doors), ("people", placed)):
            if now and (changed := self._changes(name, now)):
                record[name] = changed
        if self._trees:
            record["trees"], self._trees = self._trees, {}
        changed = {}
        last = self._last
        for path, node in itertools.chain(self._nodes, *self._tracked.values()):
            status = node.status
            if status is not last[path]:
                last[path] = status
                changed[path] = status.name
        if changed:
            record["status"] = changed
        self._finish(record)

    def _changes(self, name: str, now: dict[str, Any]) -> dict[str, Any]:
        last = self._seen.setdefault(name, {})
        changed = {}
        for key, value in now.items():
            before = last.get(key, _MISSING)
            if before is not value and before != value:
                last[key] = changed[key] = value
        return changed

    def _finish(self, record: dict[str, Any]) -> None:
        storage = self._storage if self._storage is not None else py_trees.blackboard.Blackboard.storage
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
        if self._stream is None and not self._keep and not self.listeners and record["tick"] != 0:
            return
        line = dumps(record)
        if record["tick"] == 0:
            self.first = line
        if self._stream is not None:
            self._stream.write(line + "\n")
            self._stream.flush()  # a run killed mid-mission leaves its trace up to the last whole tick
        if self._keep:
            self.records.append(json.loads(line))
        for listener in self.listeners:
            listener(record, line)


def _described(tree: list[tuple[str, str, dict[str, Any]]]) -> list[dict[str, Any]]:
    """A tree's nodes as record 0 lists them: path, kind and the arguments written in the tree."""
    return [{"path": p, "kind": k, **({"args": to_json(a)} if a else {})} for p, k, a in tree]


def check_header(first: Any) -> str:
    """What is wrong with a first record ('' when it is ours and of this format)."""
    if not isinstance(first, dict) or first.get("tick") != 0 or not isinstance(first.get("tree"), list):
        return "not a bwibots trace: its first record is not a tick-0 record with the tree"
    written = first.get("format", "")
    if written and written != FORMAT:
        return f"written in trace format '{written}'; this bwi reads '{FORMAT}'"
    return ""


def read_records(path: str | Path, strict: bool = False) -> tuple[list[dict[str, Any]], list[Diagnostic]]:
    """A trace file's records as far as they are good, and what was wrong (`file:line:col`). Raises
    LoadError when nothing can be read (no file, not a trace, no record), and with `strict` when
    any record is bad."""
    shown = str(path)
    records: list[dict[str, Any]] = []
    problems: list[Diagnostic] = []
    try:
        f = open(path, encoding="utf-8", errors="replace")
    except (FileNotFoundError, IsADirectoryError):
        raise LoadError([Diagnostic(shown, 1, 1, "file not found")]) from None
    with f:
        for number, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                why = "cut short (the file ends inside it)" if not line.endswith("\n") else f"not JSON: {exc.msg}"
                problems.append(Diagnostic(shown, number, exc.colno, f"record {why}; read up to tick "
                                                                     f"{records[-1]['tick'] if records else 0}"))
                break
            if not records:
                if why := check_header(record):
                    raise LoadError([Diagnostic(shown, number, 1, why)])
                if "format" not in record:
                    problems.append(Diagnostic(shown, number, 1, "written by an older bwi (no format): "
                                                                 "what it does not hold is left out"))
            elif not isinstance(record, dict) or record.get("tick") != records[-1]["tick"] + 1:
                got = record.get("tick") if isinstance(record, dict) else type(record).__name__
                problems.append(Diagnostic(shown, number, 1, f"expected tick {records[-1]['tick'] + 1}, "
                                                             f"found {got}; read up to there"))
                break
            records.append(record)
    if not records:
        raise LoadError(problems or [Diagnostic(shown, 1, 1, "empty: no trace records")])
    if strict and problems:
        raise LoadError(problems)
    return records, problems


class Trace:
    """A finished run's records, with the questions tests ask of them."""

    def __init__(self, records: list[dict[str, Any]]):
        if not records or records[0].get("tick") != 0:
            raise ValueError("a trace starts with its tick-0 record")
        self.records = records
        self.header = records[0]

    @classmethod
    def load(cls, path: str | Path) -> "Trace":
        """The whole trace in a file; LoadError if any of it cannot be read (read_records)."""
        return cls(read_records(path, strict=True)[0])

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
