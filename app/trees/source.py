"""Where tree data comes from: a file as the user named it, and mappings and lists that keep the position
each value was written at, whether a YAML file or a BT.CPP XML file was read. Both readers and the
loader use it, so neither reader depends on the other."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from world.yaml_source import Pos, YList, YMap


def display_path(path: Path) -> str:
    """A path as a user would type it: relative to the working folder when inside it."""
    try:
        return str(path.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def tree_ref(path: str | Path) -> tuple[str, str | None]:
    """`file.xml#ID` (one tree of a BT.CPP file) -> ('file.xml', 'ID'); a plain path -> (path, None)."""
    file, mark, tree_id = str(path).partition("#")
    return file, tree_id if mark else None


def is_xml(path: str | Path) -> bool:
    """A BT.CPP XML tree file (or one tree of it, `file.xml#ID`), rather than a YAML one."""
    return Path(tree_ref(path)[0]).suffix.lower() == ".xml"


def ymap(pos: Pos, entries: list[tuple[str, Any, Pos]]) -> YMap:
    """A mapping as the YAML reader makes it: each value with the position it was written at."""
    out = YMap()
    out.pos = pos
    for key, value, where in entries:
        out[key] = value
        out.key_pos[key] = out.value_pos[key] = where
    return out


def ylist(pos: Pos, items: list[tuple[Any, Pos]]) -> YList:
    """A list as the YAML reader makes it: each item with the position it was written at."""
    out = YList(value for value, _ in items)
    out.pos, out.item_pos = pos, [where for _, where in items]
    return out
