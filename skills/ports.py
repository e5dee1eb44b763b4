"""Port types: the few data types a port may carry, their names, checks and JSON Schemas.

Ports use py_trees' `PortInformation`. Load-time checks of YAML literals against a port's
declared type live here, so the loader, the registry listing and the JSON Schema agree.
"""

from __future__ import annotations

import json
from typing import Any, get_args, get_origin

import yaml
from py_trees.ports import PortInformation

JSON_PREFIX = "json:"
"""How BehaviorTree.CPP 4 marks a JSON value in an attribute (`{...}` alone is a blackboard key)."""

__all__ = ["PortInformation", "TextLiteral", "type_name", "coerce_literal", "json_schema_of"]


class TextLiteral(str):
    """A literal written as text whose type only its port knows: an attribute of a BT.CPP XML tree.

    `coerce_literal` reads it as the port's type: "2.5" for a float, "true" for a bool, "a;b;c"
    (BT.CPP's way) or "[a, b]" for a list; for a port of any type, as a YAML scalar would read.
    """

_SIMPLE = {object: "any", str: "str", int: "int", float: "float", bool: "bool", dict: "dict", list: "list"}
_JSON = {str: "string", int: "integer", float: "number", bool: "boolean", dict: "object", list: "array"}


def type_name(data_type: Any) -> str:
    if data_type in _SIMPLE:
        return _SIMPLE[data_type]
    if isinstance(data_type, type):
        for known in (bool, int, float, str, dict, list):  # YAML's own subclasses read as these
            if issubclass(data_type, known):
                return _SIMPLE[known]
    if get_origin(data_type) is list:
        (item,) = get_args(data_type) or (Any,)
        return f"list[{type_name(item)}]"
    return getattr(data_type, "__name__", str(data_type))


def coerce_literal(value: Any, data_type: Any) -> tuple[bool, Any]:
    """Check a YAML literal against a port type. Returns (ok, value as the port wants it).

    YAML's int is accepted where a float is declared, and so is text that is a float in Python's
    notation (inf, -infinity, 1e3); YAML's bool is never taken for a number, nor NaN.
    """
    if isinstance(value, TextLiteral):
        return _coerce_text(str(value), data_type)
    if data_type is Any or data_type is object:
        return True, value
    if data_type is float:
        number = value
        if isinstance(value, str):  # a float YAML reads as text: inf, or a quoted "1e3"
            try:
                number = float(value)
            except ValueError:
                return False, value
        if isinstance(number, bool) or not isinstance(number, (int, float)) or number != number:  # NaN
            return False, value
        return True, float(number)
    if data_type is int:
        return (isinstance(value, int) and not isinstance(value, bool)), value
    if get_origin(data_type) is list:
        if not isinstance(value, list):
            return False, value
        (item_type,) = get_args(data_type) or (Any,)
        out = []
        for item in value:
            ok, item = coerce_literal(item, item_type)
            if not ok:
                return False, value
            out.append(item)
        return True, out
    if data_type is list:
        return isinstance(value, list), list(value) if isinstance(value, list) else value
    if data_type is dict:
        return isinstance(value, dict), dict(value) if isinstance(value, dict) else value
    if isinstance(data_type, type):
        return isinstance(value, data_type), value
    return False, value


def text_value(text: str) -> Any:
    """Text for a port of any type, read as a value: true / false, a number, a [list] or {mapping}
    in YAML's flow style, a quoted string; anything else is the text itself (so "yes" stays a word)."""
    stripped = text.strip()
    if stripped.lower() in ("true", "false"):
        return stripped.lower() == "true"
    for number in (int, float):
        try:
            value = number(stripped)
        except ValueError:
            continue
        return value if value == value else text  # not NaN
    if stripped.startswith(JSON_PREFIX):  # BT.CPP 4's mark of a JSON value
        try:
            return json.loads(stripped[len(JSON_PREFIX):])
        except ValueError:
            return text
    if stripped[:1] in "[{\"'" and stripped:
        try:
            value = yaml.safe_load(stripped)
        except yaml.YAMLError:
            return text
        if isinstance(value, (list, dict, str)):
            return value
    return text


def _coerce_text(text: str, data_type: Any) -> tuple[bool, Any]:
    stripped = text.strip()
    if data_type is Any or data_type is object:
        return True, text_value(text)
    if data_type is bool:
        word = stripped.lower()
        if word in ("true", "1"):
            return True, True
        return (True, False) if word in ("false", "0") else (False, text)
    if data_type in (int, float):
        try:
            return coerce_literal(data_type(stripped), data_type)
        except ValueError:
            return False, text
    if data_type is list or get_origin(data_type) is list:
        if not stripped:
            return coerce_literal([], data_type)
        if stripped.startswith("["):
            items = text_value(stripped)
            return coerce_literal(items, data_type) if isinstance(items, list) else (False, text)
        (item_type,) = get_args(data_type) or (object,)
        read = [_coerce_text(part.strip(), item_type) for part in text.split(";")]
        return (True, [value for _, value in read]) if all(ok for ok, _ in read) else (False, text)
    if data_type is dict:
        value = text_value(stripped)
        return isinstance(value, dict), value
    if data_type is str:
        return True, text
    return coerce_literal(text, data_type)


def json_schema_of(data_type: Any) -> dict[str, Any]:
    if data_type in _JSON:
        return {"type": _JSON[data_type]}
    if get_origin(data_type) is list:
        (item,) = get_args(data_type) or (Any,)
        return {"type": "array", "items": json_schema_of(item)}
    return {}
