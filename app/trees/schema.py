"""JSON Schemas for tree files and mission files, generated from the node catalog and skill registry.

Editors that read JSON Schema (VS Code's YAML extension, for one) then complete node types,
port names and argument values, and flag mistakes as you type.
"""

from __future__ import annotations

from typing import Any

from app.mission import MISSION_KEYS
from app.trees.nodes import CONTROL_NODES, REQUIRED, SUBTREE_DOC, SUBTREE_TAG
from app.trees.values import KINDS, PARAM_TYPES
from hal.backends import BACKENDS
from hal.sim.faults import KINDS as FAULT_KINDS
from skills.base import skill_types
from skills.ports import json_schema_of

PARAM = {"type": "string", "pattern": r"^\$\{[A-Za-z_][A-Za-z0-9_]*\}$", "description": "a tree parameter"}
KEY = {"type": "string", "pattern": r"^\{/?[A-Za-z_][A-Za-z0-9_/]*\}$", "description": "a blackboard key"}
NODE = {"$ref": "#/$defs/node"}
NAME = {"type": "string", "pattern": r"^[A-Za-z0-9_][A-Za-z0-9_\-]*$", "description": "node name (path segment)"}


def _value(data_type: Any, description: str = "", keys: bool = True) -> dict[str, Any]:
    options = [json_schema_of(data_type) or {}, PARAM] + ([KEY] if keys else [])
    out: dict[str, Any] = {"anyOf": options}
    if description:
        out["description"] = description
    return out


def _control_schema(tag: str) -> dict[str, Any]:
    ctrl = CONTROL_NODES[tag]
    props: dict[str, Any] = {"name": NAME}
    required = []
    for arg in ctrl.args:
        prop = _value(arg.type, arg.doc, keys=False)
        if arg.choices:
            prop["anyOf"][0] = {"enum": list(arg.choices)}
        if arg.default is not REQUIRED:
            prop["default"] = arg.default
        else:
            required.append(arg.name)
        props[arg.name] = prop
    if ctrl.category == "composite":
        props["children"] = {"type": "array", "items": NODE, "minItems": 1}
        required.append("children")
        body: dict[str, Any] = {"anyOf": [
            {"type": "object", "properties": props, "required": required, "additionalProperties": False},
            {"type": "array", "items": NODE, "minItems": 1},
        ]}
    else:
        props["child"] = NODE
        required.append("child")
        body = {"type": "object", "properties": props, "required": required, "additionalProperties": False}
    body["description"] = ctrl.doc
    return body


def _skill_schema(cls: type) -> dict[str, Any]:
    props: dict[str, Any] = {"name": NAME}
    required = []
    for port, info in cls.input_ports().items():
        prop = _value(info.data_type, info.description)
        if info.has_default:
            prop["default"] = info.default_value
        elif info.required:
            required.append(port)
        props[port] = prop
    for port, info in cls.output_ports().items():
        props[port] = {**KEY, "description": f"output: {info.description}"}
    obj = {"type": "object", "properties": props, "additionalProperties": False, "required": required,
           "description": cls.summary()}
    return obj if required else {"anyOf": [obj, {"type": "null"}], "description": cls.summary()}


def _node_defs() -> dict[str, Any]:
    options = []
    bodies: dict[str, Any] = {tag: _control_schema(tag) for tag in CONTROL_NODES}
    bodies[SUBTREE_TAG] = {
        "type": "object", "description": SUBTREE_DOC, "required": ["file"], "additionalProperties": False,
        "properties": {"file": {"type": "string"}, "name": NAME, "params": {"type": "object"}},
    }
    for tag, cls in skill_types().items():
        bodies[tag] = _skill_schema(cls)
    for tag, body in bodies.items():
        options.append({"type": "object", "properties": {tag: body}, "required": [tag],
                        "additionalProperties": False})
    return {"node": {"anyOf": options}}


def tree_schema() -> dict[str, Any]:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "bwibots tree file",
        "type": "object",
        "required": ["root"],
        "additionalProperties": False,
        "properties": {
            "tree": {"type": "string"}, "doc": {"type": "string"},
            "params": {"type": "object", "additionalProperties": {
                "anyOf": [{"type": "object", "properties": {
                    "type": {"enum": [*PARAM_TYPES, *KINDS]},
                    "default": {}, "doc": {"type": "string"}}}, {}]}},
            "root": NODE,
        },
        "$defs": _node_defs(),
    }


def _ros_options() -> dict[str, Any]:
    """The `ros:` options of `hal: {backend: ros, ros: {...}}` (hal/ros/config.py says what each is;
    not imported here, since importing hal.ros reaches for Debian's packages; a test keeps the two alike)."""
    topics, frames = ("cmd_vel", "odom", "scan", "amcl_pose", "initialpose", "move_base", "map", "battery", "rgb",
                      "depth", "camera_info", "dialog_say", "dialog_ask", "dialog_answer", "arm_command",
                      "arm_result"), ("map",)
    seconds = {"type": "number", "exclusiveMinimum": 0}
    return {"type": "object", "additionalProperties": False, "properties": {
        "namespace": {"type": "string"},
        "topics": {"type": "object", "additionalProperties": False,
                   "properties": {t: {"type": "string", "minLength": 1} for t in topics}},
        "frames": {"type": "object", "additionalProperties": False,
                   "properties": {f: {"type": "string", "minLength": 1} for f in frames}},
        "silence": seconds, "master_timeout": seconds, "start_timeout": seconds,
        "camera_mount": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}}


def mission_schema() -> dict[str, Any]:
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
