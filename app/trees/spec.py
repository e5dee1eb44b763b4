"""The checked, parameter-free description of a tree: what the loader produces and the builder reads.

A `NodeSpec` has every parameter substituted, every port wired (to a literal or a `KeyRef`)
and its place in the tree (`path`) and in the blackboard (`namespace`) fixed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class KeyRef:
    """A blackboard key, absolute (`/deliver/person`). Written `{person}` in YAML."""

    key: str

    def __str__(self) -> str:
        return "{" + self.key + "}"


@dataclass(frozen=True)
class Param:
    """A declared tree parameter."""

    name: str
    type: Any
    default: Any
    doc: str = ""
    kind: str = ""  # for a name: what it names (person, location, door, or any name), checked against the building

    @property
    def required(self) -> bool:
        from app.trees.nodes import REQUIRED

        return self.default is REQUIRED


@dataclass(frozen=True)
class Source:
    file: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass
class NodeSpec:
    """One node. `kind` is its YAML type (sequence, retry, drive, subtree, ...)."""

    kind: str
    name: str
    path: str
    namespace: str
    source: Source
    args: dict[str, Any] = field(default_factory=dict)
    children: list["NodeSpec"] = field(default_factory=list)

    def walk(self):
        """This node and all below it, depth first in tick order."""
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass
class TreeSpec:
    """A loaded tree file: its name, doc, declared parameters and root."""

    name: str
    doc: str
    params: dict[str, Param]
    root: NodeSpec
    file: str
