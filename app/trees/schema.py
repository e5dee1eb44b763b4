"""The JSON Schema of tree files, generated from the node catalog and skill registry (that of mission
files is app/run/mission_schema.py).

Editors that read JSON Schema (VS Code's YAML extension, for one) then complete node types,
port names and argument values, and flag mistakes as you type.
"""

from __future__ import annotations

from typing import Any

from app.trees.nodes import CONTROL_NODES, REQUIRED, SUBTREE_DOC, SUBTREE_TAG
from app.trees.values import KINDS, PARAM_TYPES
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
        prop = _value(arg.type, arg.doc, keys=arg.wired or arg.output)
        if arg.choices:
            prop["anyOf"][0] = {"enum": list(arg.choices)}
        if arg.default is REQUIRED:
            required.append(arg.name)
        elif arg.default is not None:  # None: an optional argument with no default (a condition left out)
            prop["default"] = arg.default
        props[arg.name] = prop
    if ctrl.category == "composite":
        props["children"] = {"type": "array", "items": NODE, "minItems": 1}
        required.append("children")
        body: dict[str, Any] = {"anyOf": [
            {"type": "object", "properties": props, "required": required, "additionalProperties": False},
            {"type": "array", "items": NODE, "minItems": 1},
        ]}
    else:
        if ctrl.category == "decorator":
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
