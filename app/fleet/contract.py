"""The fleet's topics and payloads over MQTT 5, version 1, in the spirit of VDA 5050: every payload is
a JSON object with `"v": 1`, checked against its JSON Schema when it is received.

    bwi/v1/<robot>/state        robot -> all, retained: where it is, its battery, busy or idle, its
                                task and the tree node running, whether its way is blocked (the
                                others give way from these poses: app.fleet.peers)
    bwi/v1/<robot>/connection   robot -> all, retained: online, or offline (its MQTT last will)
    bwi/v1/<robot>/task         coordinator -> robot: call for a bid, assign, abort
    bwi/v1/<robot>/bid          robot -> coordinator: its cost for a task called for (and how much
                                of it is work it has first: 0 when idle)
    bwi/v1/<robot>/report       robot -> coordinator: a task running, done or failed, and why
    bwi/v1/<robot>/reserve      robot -> coordinator: ask for a shared resource (app.fleet.reservations)
                                for a window, extend it (late), say it entered, is blocked or passed
    bwi/v1/<robot>/reservation  coordinator -> robot: granted, wait (with the window offered), moved,
                                back off (a head-on meeting lost), go, expired
    bwi/v1/<robot>/visitor      robot -> coordinator: a visitor it guides seen at its decision point:
                                passed the right way, took a wrong turn (into `went`), or arrived
    bwi/v1/fleet/reservations   coordinator -> all, retained: the reservation table (for the view)
    bwi/v1/fleet/guidance       coordinator -> all, retained: the visitors being guided, each with
                                their way, where they are, and which robot stands where (the view)
    bwi/v1/fleet/submit         submitter -> coordinator: a task to do (a mission of the robots'
                                catalogues, by name, never a path; and its params)
    bwi/v1/fleet/tasks          coordinator -> all, retained: the task board
    bwi/v1/<robot>/clock        robot -> coordinator, in a simulated world only (`bwi fleet sim`): the
                                world's time at the end of a round (steps of the world), once the
                                robot's messages of that round are sent, and the robots of that world
    bwi/v1/fleet/round          coordinator -> all (`bwi fleet serve --sim-time`): that round handled,
                                all it answered sent (app.fleet.rounds)

A payload that is not JSON (NaN and Infinity are not JSON either), too large, nested too deeply, of
another version, against its schema, or from a robot name that is not the topic's, is refused with
the reason (`Refused`), never half taken.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

import jsonschema

from hal.payloads import PayloadError, read_payload

VERSION = 1
PREFIX = f"bwi/v{VERSION}"
MAX_PAYLOAD = 64 * 1024  # bytes: a task board of a few hundred tasks; anything bigger is refused
ROBOT_NAME = r"^[a-z][a-z0-9_]{0,31}$"  # a robot's name is one topic level, and its broker user name
TASK_ID = r"^[A-Za-z0-9_.:-]{1,64}$"
MISSION_NAME = r"^[A-Za-z0-9_-]{1,64}$"  # a name in the robots' catalogues (app.fleet.catalogue): no path
STATUSES = ("queued", "assigned", "running", "done", "failed")
RESOURCE = r"^[A-Za-z0-9_.:-]{1,64}$"  # an elevator's, door's or corridor's name (world.resources)
RESERVE_OPS = ("ask", "extend", "enter", "blocked", "release")
ANSWERS = ("granted", "wait", "moved", "back_off", "go", "expired", "released")
SIGHTINGS = ("passed", "wrong_turn", "arrived")  # what a robot saw a visitor do (app.fleet.guiding)
VISITOR_NAME = r"^[A-Za-z0-9_.:-]{1,64}$"
LOCATION = r"^[A-Za-z0-9_.:-]{1,64}$"  # a location of the building's map

_name = {"type": "string", "pattern": ROBOT_NAME}
_task = {"type": "string", "pattern": TASK_ID}
_v = {"const": VERSION}
_pose = {"type": "object", "required": ["x", "y", "theta", "floor"], "additionalProperties": False,
         "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "theta": {"type": "number"},
                        "floor": {"type": "string", "maxLength": 64}}}
_params = {"type": "object", "maxProperties": 32, "propertyNames": {"maxLength": 64},
           "additionalProperties": {"type": ["string", "number", "boolean"], "maxLength": 256}}
_mission = {"type": "string", "pattern": MISSION_NAME}
_resource = {"type": "string", "pattern": RESOURCE}
_time = {"type": "number", "minimum": 0}
_round = {"type": "integer", "minimum": 0}
_held = {"type": "object", "required": ["resource", "robot", "start", "end"], "additionalProperties": False,
         "properties": {"resource": _resource, "robot": _name, "start": _time, "end": _time,
                        "priority": {"type": "integer"}, "task": _task, "inside": {"type": "boolean"}}}


_visitor = {"type": "string", "pattern": VISITOR_NAME}
_location = {"type": "string", "pattern": LOCATION}
_guided = {"type": "object", "required": ["visitor", "task", "goal", "at", "way", "stands", "status"],
           "additionalProperties": False,
           "properties": {"visitor": _visitor, "task": _task, "goal": _location, "at": _location,
                          "way": {"type": "array", "maxItems": 200, "items": _location},
                          "stands": {"type": "array", "maxItems": 50, "items": {
                              "type": "object", "required": ["robot", "at", "toward", "task"],
                              "additionalProperties": False,
                              "properties": {"robot": _name, "at": _location, "toward": _location, "task": _task}}},
                          "escort": {"type": ["string", "null"], "pattern": ROBOT_NAME},
                          "hold": {"type": "number", "minimum": 0},
                          "status": {"enum": ["guided", "arrived", "failed"]}}}


def _object(required: list[str], **properties: Any) -> dict[str, Any]:
    return {"type": "object", "required": ["v", *required], "additionalProperties": False,
            "properties": {"v": _v, **properties}}


SCHEMAS: dict[str, dict[str, Any]] = {
    "state": _object(["robot", "time", "pose", "busy"], robot=_name, time={"type": "number", "minimum": 0},
                     pose=_pose, battery={"type": "number", "minimum": 0, "maximum": 1}, busy={"type": "boolean"},
                     task={"type": ["string", "null"], "pattern": TASK_ID},
                     node={"type": ["string", "null"], "maxLength": 512}, blocked={"type": "boolean"}),
    "connection": _object(["robot", "state"], robot=_name, state={"enum": ["online", "offline"]}),
    "task": _object(["order", "task"], order={"enum": ["call", "assign", "abort"]}, task=_task, mission=_mission,
                    params=_params, reason={"type": "string", "maxLength": 512}),
    "bid": _object(["robot", "task", "cost"], robot=_name, task=_task,
                   cost={"type": ["number", "null"], "minimum": 0}, ahead={"type": "number", "minimum": 0},
                   reason={"type": "string", "maxLength": 512}),
    "report": _object(["robot", "task", "status"], robot=_name, task=_task,
                      status={"enum": ["running", "done", "failed"]}, reason={"type": "string", "maxLength": 1024},
                      summary={"type": "object"}),
    "reserve": _object(["robot", "op", "resource"], robot=_name, op={"enum": list(RESERVE_OPS)},
                       resource=_resource, start=_time, end=_time, priority={"type": "integer"}, task=_task,
                       via={"type": "string", "maxLength": 64}, way_back={"type": "number", "minimum": 0}),
    "reservation": _object(["resource", "answer"], resource=_resource, answer={"enum": list(ANSWERS)},
                           start=_time, end=_time, holder=_name, reason={"type": "string", "maxLength": 512}),
    "reservations": _object(["time", "reservations"], time=_time,
                            reservations={"type": "array", "maxItems": 500, "items": _held}),
    "visitor": _object(["robot", "visitor", "at", "event"], robot=_name, visitor=_visitor, at=_location,
                       event={"enum": list(SIGHTINGS)}, went=_location),
    "guidance": _object(["time", "visitors"], time=_time,
                        visitors={"type": "array", "maxItems": 100, "items": _guided}),
    "clock": _object(["robot", "round", "time", "world"], robot=_name, round=_round, time=_time,
                     world={"type": "array", "minItems": 1, "maxItems": 500, "uniqueItems": True, "items": _name}),
    "round": _object(["round", "time"], round=_round, time=_time),
    "submit": _object(["mission"], mission=_mission, params=_params, task=_task),
    "tasks": _object(["tasks"], tasks={"type": "array", "maxItems": 1000, "items": {
        "type": "object", "required": ["task", "mission", "status"], "additionalProperties": False,
        "properties": {"task": _task, "mission": _mission, "params": _params, "status": {"enum": list(STATUSES)},
                       "robot": {"type": ["string", "null"]}, "reason": {"type": "string"},
                       "submitted": {"type": "number"}, "finished": {"type": ["number", "null"]}}}}),
}
ROBOT_KINDS = ("state", "connection", "task", "bid", "report", "reserve", "reservation", "visitor",
               "clock")  # bwi/v1/<robot>/<kind>
FLEET_KINDS = ("submit", "tasks", "reservations", "guidance", "round")  # bwi/v1/fleet/<kind>
_VALIDATORS = {kind: jsonschema.Draft202012Validator(schema) for kind, schema in SCHEMAS.items()}


class Refused(ValueError):
    """A message the fleet does not take, and why."""


@dataclass(frozen=True)
class Message:
    """A checked message: its kind (state, bid, ...), the robot its topic names (None for fleet topics)
    and its payload."""

    kind: str
    robot: str | None
    body: dict[str, Any]


def topic(kind: str, robot: str | None = None) -> str:
    if kind in FLEET_KINDS:
        return f"{PREFIX}/fleet/{kind}"
    if kind not in ROBOT_KINDS or robot is None or not re.match(ROBOT_NAME, robot):
        raise ValueError(f"no topic for {kind!r} of robot {robot!r}")
    return f"{PREFIX}/{robot}/{kind}"


def read(topic_name: str, payload: bytes) -> Message:
    """The message on `topic_name`, checked; raises Refused."""
    parts = topic_name.split("/")
    if len(parts) != 4 or "/".join(parts[:2]) != PREFIX:
        raise Refused(f"not a {PREFIX} topic: {topic_name}")
    owner, kind = parts[2], parts[3]
    robot = None if owner == "fleet" else owner
    if (robot is None and kind not in FLEET_KINDS) or (robot is not None and kind not in ROBOT_KINDS):
        raise Refused(f"no such topic: {topic_name}")
    if robot is not None and not re.match(ROBOT_NAME, robot):
        raise Refused(f"'{robot}' is not a robot's name (lower case letters, digits, _; up to 32)")
    if len(payload) > MAX_PAYLOAD:
        raise Refused(f"{topic_name}: {len(payload)} bytes, more than {MAX_PAYLOAD}")
    try:
        body = read_payload(payload, _VALIDATORS[kind], VERSION, "this fleet")
    except PayloadError as exc:
        raise Refused(f"{topic_name}: {exc}") from None
    if robot is not None and "robot" in body and body["robot"] != robot:
        raise Refused(f"{topic_name}: says it is from '{body['robot']}'")
    return Message(kind, robot, body)


def write(kind: str, **fields: Any) -> bytes:
    """A payload of `kind`, checked before it is sent (our own mistakes are caught here, not by others)."""
    body = {"v": VERSION, **{k: v for k, v in fields.items() if v is not None or k in ("task", "node", "cost")}}
    error = jsonschema.exceptions.best_match(_VALIDATORS[kind].iter_errors(body))
    if error is not None:
        raise ValueError(f"a {kind} payload that would be refused: {error.message}")
    return json.dumps(body, separators=(",", ":"), sort_keys=True).encode()
