"""Port types: the few data types a port may carry, their names, checks and JSON Schemas.

Ports use py_trees' `PortInformation`. Load-time checks of YAML literals against a port's
declared type live here, so the loader, the registry listing and the JSON Schema agree.
"""

from __future__ import annotations

from typing import Any, get_args, get_origin

from py_trees.ports import PortInformation

__all__ = ["PortInformation", "type_name", "coerce_literal", "json_schema_of"]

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

    YAML's int is accepted where a float is declared; YAML's bool is never taken for a number.
    """
    if data_type is Any or data_type is object:
        return True, value
    if data_type is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:  # NaN
            return False, value
        return True, float(value)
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


def json_schema_of(data_type: Any) -> dict[str, Any]:
    if data_type in _JSON:
        return {"type": _JSON[data_type]}
    if get_origin(data_type) is list:
        (item,) = get_args(data_type) or (Any,)
        return {"type": "array", "items": json_schema_of(item)}
    return {}
