"""The skills a tree can use, with their ports, as plain data: what `bwi skills --json` prints and what the
view shows when a node is clicked (Groot2 calls such a list its palette)."""

from __future__ import annotations

import math
from typing import Any

from skills.base import skill_types
from skills.ports import type_name


def _plain(value: Any) -> Any:
    """A default as JSON can hold it: an infinite or NaN float as the word a tree file writes for it."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)  # 'inf', '-inf', 'nan': JSON has no such numbers (a browser refuses Infinity)
    return value


def skill_listing() -> list[dict[str, Any]]:
    """Every skill registered, with its one-line doc and its ports (name, direction, type, required, default, doc)."""
    out = []
    for tag, cls in skill_types().items():
        def ports(table: dict, direction: str) -> list[dict[str, Any]]:
            return [{"name": n, "direction": direction, "type": type_name(i.data_type),
                     "required": bool(i.required and not i.has_default),
                     "default": _plain(i.default_value), "doc": i.description} for n, i in table.items()]
        out.append({"name": tag, "doc": cls.summary(),
                    "ports": ports(cls.input_ports(), "in") + ports(cls.output_ports(), "out")})
    return out
