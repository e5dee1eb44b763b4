"""Reading a JSON payload that came over the network (the fleet's MQTT messages, the ROS side's
std_msgs/String): strict JSON only (no NaN or Infinity, no number that overflows to infinity, no
nesting deeper than the decoder goes), of our version, against its JSON Schema. One reader, so that
every surface refuses the same things, saying why in the same words."""

from __future__ import annotations

import json
import math
from typing import Any

import jsonschema


class PayloadError(ValueError):
    """A payload that is not taken, and why."""


def read_payload(data: str | bytes, validator: jsonschema.protocols.Validator, version: int, speaker: str) -> Any:
    """The JSON value in `data`, checked by `validator`; raises PayloadError. `speaker` says who speaks
    `version` ("this fleet") when a payload is of another."""
    try:
        body = json.loads(data.decode("utf-8") if isinstance(data, bytes) else data,
                          parse_constant=_not_a_number, parse_float=_finite)
    except PayloadError:
        raise
    except ValueError as exc:  # not UTF-8, not JSON, an integer of more digits than Python reads
        raise PayloadError(f"not JSON ({exc})") from None
    except RecursionError:  # the decoder's own limit: a payload of [[[[... would stop the reader's thread
        raise PayloadError("nested too deeply") from None
    if isinstance(body, dict) and "v" in body and body["v"] != version:
        raise PayloadError(f"version {short(repr(body['v']), 32)}; {speaker} speaks {version}")
    error = jsonschema.exceptions.best_match(validator.iter_errors(body))
    if error is not None:
        where = "/".join(str(p) for p in error.absolute_path) or "payload"
        raise PayloadError(f"{where}: {short(error.message)}")
    return body


def short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[:limit] + "..."


def _not_a_number(word: str) -> float:
    raise PayloadError(f"not JSON: {word} is not a number JSON has")


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise PayloadError(f"not JSON: {short(text, 32)} overflows to {value}")
    return value
