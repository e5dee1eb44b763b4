"""YAML text with comments where the data says: PyYAML writes no comments, so a comment is put in the
data as a marker key (`Comments.mark`) and the dumped text has each marker line replaced by the
comment's lines at that indentation.

A marker first in a node's mapping puts the comment above the node (in a list, above its `- `); a
marker last in a mapping puts it after the mapping's other entries.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

_MARKER = re.compile(r"^(?P<indent> *)(?P<dash>- )?__xml_comment_(?P<n>\d+)__: null$")


def comment_lines(text: str) -> list[str]:
    """An XML comment's text as the lines of a YAML comment: each stripped, blank ones at its ends dropped."""
    lines = [line.strip() for line in text.strip("\n").splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    return lines


class Comments:
    """The comments of one YAML document being made, by marker."""

    def __init__(self) -> None:
        self.texts: list[list[str]] = []

    def mark(self, lines: list[str]) -> str:
        """A key to put in a mapping where `lines` go (its value: None)."""
        self.texts.append(lines)
        return f"__xml_comment_{len(self.texts) - 1}__"

    def dump(self, data: Any, header: list[str] | None = None) -> str:
        """`data` as YAML, each marker replaced by its comment, `header` lines as comments on top."""
        text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=110)
        lines = text.splitlines()
        out = [_comment("", line) for line in header or []]
        i = 0
        while i < len(lines):
            match = _MARKER.match(lines[i])
            if match is None:
                out.append(lines[i])
                i += 1
                continue
            indent = match["indent"]
            out.extend(_comment(indent, line) for line in self.texts[int(match["n"])])
            if match["dash"] and i + 1 < len(lines):  # the node's first key takes the list item's dash
                lines[i + 1] = indent + "- " + lines[i + 1][len(indent) + 2:]
            i += 1
        return "\n".join(out) + "\n"


def _comment(indent: str, line: str) -> str:
    return f"{indent}# {line}".rstrip()
