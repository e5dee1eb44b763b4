"""Read YAML keeping where every value came from, so later checks can name file:line:col.

`load_yaml` returns plain Python data in which mappings are `YMap` and lists are `YList`:
dict and list subclasses that also remember the 1-based (line, col) of themselves, of each
key and of each value. Scalars stay plain (str, int, float, bool, None). Numbers are read in every
notation YAML 1.2 (and JSON) has, 1e3 as well as 1.0e+3 (PyYAML, after YAML 1.1, took 1e3 for text).
"""

from __future__ import annotations

import pickle
import re
import threading
from pathlib import Path
from typing import Any

import yaml

from world.diagnostics import Diagnostic, LoadError

Pos = tuple[int, int]


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, with YAML 1.2's floats: an exponent needs no dot (1e3, 2E-4)."""


EXPONENT_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", EXPONENT_FLOAT, list("-+0123456789"))


def read_scalar(text: str) -> Any:
    """One value as a YAML file would read it (--set key=VALUE): 2 an int, 1e3 a float, x a text."""
    if not text:
        return ""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError:
        return text


class YMap(dict):
    """A YAML mapping with positions: `pos`, `key_pos[key]`, `value_pos[key]`."""

    pos: Pos = (1, 1)

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.key_pos: dict[Any, Pos] = {}
        self.value_pos: dict[Any, Pos] = {}

    def where(self, key: Any) -> Pos:
        """Position of the value at `key`, else of the key, else of the mapping."""
        return self.value_pos.get(key) or self.key_pos.get(key) or self.pos


class YList(list):
    """A YAML sequence with positions: `pos` and `item_pos[i]`."""

    pos: Pos = (1, 1)

    def __init__(self, *args: Any):
        super().__init__(*args)
        self.item_pos: list[Pos] = []

    def where(self, index: int) -> Pos:
        return self.item_pos[index] if 0 <= index < len(self.item_pos) else self.pos


def position_of(value: Any, default: Pos = (1, 1)) -> Pos:
    return getattr(value, "pos", default)


_PLAIN_TAGS = {"tag:yaml.org,2002:map", "tag:yaml.org,2002:seq", "tag:yaml.org,2002:omap"}


def _mark(node: yaml.Node) -> Pos:
    return (node.start_mark.line + 1, node.start_mark.column + 1)


class _Converter:
    """Turns a composed YAML node graph into YMap / YList / scalars, collecting problems."""

    def __init__(self, path: str):
        self.path = path
        self.problems: list[Diagnostic] = []
        self.loader = yaml.SafeLoader("")
        self.active: set[int] = set()

    def problem(self, pos: Pos, message: str) -> None:
        self.problems.append(Diagnostic(self.path, pos[0], pos[1], message))

    def convert(self, node: yaml.Node) -> Any:
        if id(node) in self.active:
            self.problem(_mark(node), "recursive YAML alias")
            return None
        self.active.add(id(node))
        try:
            if not isinstance(node, yaml.ScalarNode) and node.tag not in _PLAIN_TAGS:
                self.problem(_mark(node), f"YAML tag '{node.tag}' is not supported here")
            if isinstance(node, yaml.MappingNode):
                return self._mapping(node)
            if isinstance(node, yaml.SequenceNode):
                out = YList(self.convert(item) for item in node.value)
                out.item_pos = [_mark(item) for item in node.value]
                out.pos = _mark(node)
                return out
            try:
                return self.loader.construct_object(node, deep=True)
            except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:
                self.problem(_mark(node), f"cannot read value: {exc}".splitlines()[0])
                return None
        finally:
            self.active.discard(id(node))

    def _mapping(self, node: yaml.MappingNode) -> YMap:
        try:
            self.loader.flatten_mapping(node)
        except yaml.YAMLError as exc:
            self.problem(_mark(node), f"bad merge key: {getattr(exc, 'problem', exc)}")
        out = YMap()
        out.pos = _mark(node)
        for key_node, value_node in node.value:
            key = self.convert(key_node)
            try:
                hash(key)
            except TypeError:
                self.problem(_mark(key_node), "a mapping key must be a plain value")
                continue
            if key in out:
                self.problem(_mark(key_node), f"duplicate key '{key}'")
                continue
            out[key] = self.convert(value_node)
            out.key_pos[key] = _mark(key_node)
            out.value_pos[key] = _mark(value_node)
        return out


KEPT = 512  # parses kept (the files of a few dozen missions: trees, buildings, people)
_parsed: dict[tuple[str, str], bytes] = {}  # (path, text) -> what it parsed to, pickled
_lock = threading.Lock()  # a fleet's robots read missions on threads of their own


def parse_yaml(text: str, path: str) -> Any:
    """Parse one YAML document from `text`; raise LoadError naming `path` on any problem.

    A process reads the same files again and again (every mission its trees and building, a fleet
    robot every task it bids on, a test run hundreds of missions), and PyYAML's reader, in Python, is
    slow: what the same text at the same path parsed to is kept, and each caller gets its own copy
    (unpickled: YMap's and YList's positions with it), which it may change. What fails to parse is
    parsed again next time, to the same diagnostics."""
    key = (path, text)
    with _lock:
        kept = _parsed.get(key)
    if kept is not None:
        return pickle.loads(kept)
    value = _parse(text, path)
    pickled = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
    with _lock:
        while len(_parsed) >= KEPT:
            del _parsed[next(iter(_parsed))]  # the oldest
        _parsed[key] = pickled
    return value


def _parse(text: str, path: str) -> Any:
    try:
        documents = list(yaml.compose_all(text, Loader=_Loader))
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        what = exc.problem or exc.context or "invalid YAML"
        raise LoadError([Diagnostic(path, line, col, f"YAML syntax error: {what}")]) from None
    except yaml.YAMLError as exc:
        raise LoadError([Diagnostic(path, 1, 1, f"YAML error: {exc}")]) from None
    except RecursionError:
        raise LoadError([Diagnostic(path, 1, 1, "YAML nested too deeply")]) from None
    if len(documents) > 1:
        raise LoadError([Diagnostic(path, *_mark(documents[1]), "expected one YAML document, found several")])
    if not documents or documents[0] is None:
        return None
    converter = _Converter(path)
    try:
        value = converter.convert(documents[0])
    except RecursionError:
        raise LoadError([Diagnostic(path, 1, 1, "YAML nested too deeply")]) from None
    if converter.problems:
        raise LoadError(converter.problems)
    return value


def load_yaml(path: Path, referenced_from: tuple[str, Pos] | None = None) -> Any:
    """Read and parse a YAML file. A missing file is reported where it was referenced."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        where, pos = referenced_from or (str(path), (1, 1))
        raise LoadError([Diagnostic(where, pos[0], pos[1], f"file not found: {path}")]) from None
    except IsADirectoryError:
        where, pos = referenced_from or (str(path), (1, 1))
        raise LoadError([Diagnostic(where, pos[0], pos[1], f"expected a file, found a folder: {path}")]) from None
    except (UnicodeDecodeError, OSError) as exc:
        raise LoadError([Diagnostic(str(path), 1, 1, f"cannot read file: {exc}")]) from None
    return parse_yaml(text, str(path))
