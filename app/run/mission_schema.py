"""The JSON Schema of mission files (`bwi schema`): what editors complete and check in a mission, made from
the mission file's keys, the backends and the faults the simulation can inject."""

from __future__ import annotations

from typing import Any

from app.run.mission import MISSION_KEYS
from hal.backends import BACKENDS
from hal.sim.faults import KINDS as FAULT_KINDS


def _ros_options() -> dict[str, Any]:
    """The `ros:` options of `hal: {backend: ros, ros: {...}}` (hal/ros/config.py says what each is;
    not imported here, since importing hal.ros reaches for Debian's packages; a test keeps the two alike)."""
    topics, frames = ("cmd_vel", "odom", "scan", "amcl_pose", "initialpose", "move_base", "map", "floor",
                      "change_floor", "battery", "rgb", "depth", "camera_info", "dialog_say", "dialog_ask",
                      "dialog_answer", "arm_command", "arm_result"), ("map",)
    seconds = {"type": "number", "exclusiveMinimum": 0}
    return {"type": "object", "additionalProperties": False, "properties": {
        "namespace": {"type": "string"},
        "topics": {"type": "object", "additionalProperties": False,
                   "properties": {t: {"type": "string", "minLength": 1} for t in topics}},
        "frames": {"type": "object", "additionalProperties": False,
                   "properties": {f: {"type": "string", "minLength": 1} for f in frames}},
        "silence": seconds, "master_timeout": seconds, "start_timeout": seconds, "clock_timeout": seconds,
        "camera_mount": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}}


def mission_schema() -> dict[str, Any]:
    """The schema of a mission file."""
    pose = {"type": "object", "additionalProperties": False, "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "theta": {"type": "number"},
        "floor": {"type": ["string", "integer"]}}}
    names = {"type": "array", "items": {"type": "string"}}
    props: dict[str, Any] = {
        "mission": {"type": "string"}, "doc": {"type": "string"},
        "modules": {**names, "description": "Python modules or .py files to import for their skills"},
        "building": {"type": "string", "description": "'default' or a path"},
        "hal": {"oneOf": [{"enum": sorted(BACKENDS)}, {
            "type": "object", "additionalProperties": False, "required": ["backend"],
            "properties": {"backend": {"enum": sorted(BACKENDS)}, "ros": _ros_options()}}]},
        "robots": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["name"], "additionalProperties": False,
            "properties": {"name": {"type": "string"}, "start": pose}}},
        "knowledge": {"type": "object", "additionalProperties": False, "description": "what the robot is told",
                      "properties": {
                          "unknown": names, "closed": names, "open": names, "locked": names, "holding": names,
                          "passto": {"type": "object", "additionalProperties": {"type": "string"}},
                          "items": {"type": "object", "additionalProperties": {"type": "string"}},
                          "battery": {"type": "integer", "minimum": 0, "maximum": 100},
                          "costs": {"type": "string"}}},
        "world": {"type": "object", "additionalProperties": False,
                  "description": "how the simulated world differs from the building",
                  "properties": {"closed": names, "opened": names,
                                 "battery": {"type": "number", "minimum": 0, "maximum": 100},
                                 "error_rate": {"type": "number", "minimum": 0, "maximum": 1},
                                 "misheard": {"type": "number", "minimum": 0, "maximum": 1},
                                 "misplaced": {"type": "number", "minimum": 0, "maximum": 1},
                                 "non_yielding": {"type": "number", "minimum": 0, "maximum": 1},
                                 "colleagues": {"type": "object", "additionalProperties": names},
                                 "wants": {"type": "object"},
                                 "ispy": {"type": "string",
                                          "description": "the I Spy dataset's folder: data://ispy, or a path"},
                                 "activities": {
                                     "type": "object", "additionalProperties": False,
                                     "description": "people doing things near the robot",
                                     "properties": {
                                         "every": {"type": "number", "minimum": 0},
                                         "kinds": {"type": "object", "additionalProperties": {
                                             "type": "number", "exclusiveMinimum": 0}},
                                         "scenes": {"type": "array", "items": {
                                             "type": "object", "required": ["at", "kind"],
                                             "additionalProperties": False,
                                             "properties": {"at": {"type": "number", "minimum": 0},
                                                            "kind": {"type": "string"}}}}}},
                                 "faults": {"type": "array", "description": "what goes wrong (hal/sim/faults.py)",
                                            "items": {"oneOf": [
                                                {"type": "string", "pattern": "^[a-z_]+@[0-9.]+(:.*)?$"},
                                                {"type": "object", "required": ["kind", "at"], "properties": {
                                                    "kind": {"enum": list(FAULT_KINDS)},
                                                    "at": {"type": "number", "minimum": 0},
                                                    "robot": {"type": "string"}}}]}},
                                 "people": {"type": "object", "additionalProperties": {"type": "string"}}}},
        "actions": {"type": "object", "additionalProperties": {"type": "string"},
                    "description": "planner action -> 'skill port ...'"},
        "tree": {"type": "string", "description": "path of the tree file, relative to this file"},
        "params": {"type": "object"},
        "seed": {"type": "integer"},
        "rate": {"type": "number", "exclusiveMinimum": 0},
        "limits": {"type": "object", "additionalProperties": False, "properties": {
            "seconds": {"type": "number", "exclusiveMinimum": 0}, "ticks": {"type": "integer", "minimum": 1}}},
    }
    assert set(props) == set(MISSION_KEYS)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": "bwibots mission file",
            "type": "object", "required": ["tree"], "additionalProperties": False, "properties": props}
