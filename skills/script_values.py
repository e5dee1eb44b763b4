"""What BT.CPP's script operators do with values (include/behaviortree_cpp/scripting/operators.hpp), on our
blackboard's Python values: numbers (bool, int, float) and strings. The parser is `script_language`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

FLOAT_EPSILON = 1.1920928955078125e-07  # std::numeric_limits<float>::epsilon(): BT.CPP's equality of reals


class ScriptRuntimeError(RuntimeError):
    """A script that parses but cannot run on this blackboard (an entry missing, types that do not mix)."""


def truth(value: Any) -> bool:
    if isinstance(value, str):
        if value in ("true", "false"):
            return value == "true"
        try:
            return float(value) != 0
        except ValueError:
            raise ScriptRuntimeError(f"'{value}' is not a boolean") from None
    if not is_number(value):
        raise ScriptRuntimeError(f"{type(value).__name__} {value!r} is not a boolean")
    return value != 0


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, str)


def as_number(v: Any, enums: Mapping[str, int]) -> float:
    """BT.CPP's StringToDouble: true / false, an enum name, else the text as a number."""
    if is_number(v):
        return v
    if v == "true" or v == "false":
        return 1.0 if v == "true" else 0.0
    if v in enums:
        return enums[v]
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ScriptRuntimeError(f"'{v}' is not a number") from None


def text(v: Any) -> str:
    """A number as BT.CPP turns it into text: an integer as it is, a real with std::to_string's six decimals."""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return f"{v:.6f}"
    return str(v)


def compare(op: str, lv: Any, rv: Any, enums: Mapping[str, int]) -> bool:
    if isinstance(lv, str) and isinstance(rv, str):
        pass
    elif is_number(lv) or is_number(rv):
        if not (is_number(lv) or isinstance(lv, str)) or not (is_number(rv) or isinstance(rv, str)):
            raise ScriptRuntimeError(f"can't mix different types in comparison: {type(lv).__name__} "
                                     f"{op} {type(rv).__name__}")
        lv, rv = as_number(lv, enums), as_number(rv, enums)
        if op in ("==", "!="):
            same = abs(lv - rv) <= FLOAT_EPSILON
            return same if op == "==" else not same
    elif op not in ("==", "!=") or type(lv) is not type(rv):
        raise ScriptRuntimeError(f"can't mix different types in comparison: {type(lv).__name__} "
                                 f"{op} {type(rv).__name__}")
    return {"==": lv == rv, "!=": lv != rv, "<": lv < rv, ">": lv > rv, "<=": lv <= rv, ">=": lv >= rv}[op]


def arith(op: str, lv: Any, rv: Any) -> Any:
    if is_number(lv) and is_number(rv):
        lf, rf = float(lv), float(rv)
        if op in ("+", "-", "*", "/"):
            if op == "/" and rf == 0:
                return math.copysign(math.inf, lf) if lf else math.nan
            return {"+": lf + rf, "-": lf - rf, "*": lf * rf, "/": lf / rf if rf else 0.0}[op]
        if op in ("&", "|", "^"):
            if not (float(lv).is_integer() and float(rv).is_integer()):
                raise ScriptRuntimeError("binary operators are not allowed if one of the operands is not an integer")
            li, ri = int(lv), int(rv)
            return float({"&": li & ri, "|": li | ri, "^": li ^ ri}[op])
        if op in ("&&", "||"):
            return (bool(lv) and bool(rv)) if op == "&&" else (bool(lv) or bool(rv))
    if op == "+" and isinstance(lv, str) and isinstance(rv, str):
        return lv + rv
    if op == ".." and (isinstance(lv, str) or isinstance(rv, str)) and all(
            isinstance(v, str) or is_number(v) for v in (lv, rv)):
        return text(lv) + text(rv)
    raise ScriptRuntimeError(f"operation {op} not permitted on {type(lv).__name__} and {type(rv).__name__}")


def stored_like(old: Any, value: Any, name: str, enums: Mapping[str, int]) -> Any:
    """What an entry holding `old` holds after `= value`: BT.CPP keeps an entry's type where it can."""
    if isinstance(value, str) and is_number(old):
        return as_number(value, enums)
    if isinstance(old, bool) and is_number(value) and not isinstance(value, bool):
        if value not in (0, 1):
            raise ScriptRuntimeError(f"entry [{name}] is a bool: can't assign {value}")
        return bool(value)
    if isinstance(old, int) and not isinstance(old, bool) and isinstance(value, float):
        if not value.is_integer():
            raise ScriptRuntimeError(f"entry [{name}] is an integer: assigning {value} would truncate it")
        return int(value)
    if isinstance(old, str) and is_number(value):
        raise ScriptRuntimeError(f"entry [{name}] is a string: can't assign the number {value}")
    return value
