"""BT.CPP scripts bound to one tree instance: each name of the script becomes the blackboard key it means
there, fixed when the tree loads. A name that is a parameter of the (sub)tree means what the caller gave:
its key (`{goal}`: the caller's key, as BT.CPP's remapped SubTree port) or its literal (read-only); `@name`
is the root blackboard's key `/name`; any other name is a key of the tree's own namespace."""

from __future__ import annotations

from collections import ChainMap
from typing import Any

import py_trees

from app.trees.spec import KeyRef
from app.trees.values import Resolver, Unbound, absolute_key
from skills.script_language import Script, ScriptRuntimeError, ScriptSyntaxError, parse
from world.yaml_source import Pos

ENUMS: dict[str, int] = {}
"""Scripting enums (BT.CPP's `registerScriptingEnum`): name -> value, shared by every script."""


def register_enums(**values: int) -> None:
    """Let scripts name these values (`register_enums(RED=0, GREEN=1)`), as BT.CPP's registered enums."""
    ENUMS.update(values)


class BoundScript:
    """A parsed script and what its names mean in one tree instance. Shown (trace, render) as its text."""

    def __init__(self, script: Script, keys: dict[str, str], constants: dict[str, Any], where: str = ""):
        self.where = where  # file:line:col of the script, for the errors it meets when it runs
        self.script = script
        self.text = script.text
        self._keys = keys
        self._constants = {"=" + name: value for name, value in constants.items()}

    def __repr__(self) -> str:
        return self.text

    def _key(self, name: str) -> str:
        return self._keys.get(name) or "=" + name

    def _storage(self):
        storage = py_trees.blackboard.Blackboard.storage
        return ChainMap(storage, self._constants) if self._constants else storage

    def run(self) -> Any:
        """Run the script on the current blackboard; its value."""
        try:
            return self.script.evaluate(self._storage(), self._key, ENUMS)
        except ScriptRuntimeError as exc:
            raise ScriptRuntimeError(f"{self.where}: {exc}" if self.where else str(exc)) from None

    def holds(self) -> bool:
        """The script's value as a condition."""
        try:
            return self.script.holds(self._storage(), self._key, ENUMS)
        except ScriptRuntimeError as exc:
            raise ScriptRuntimeError(f"{self.where}: {exc}" if self.where else str(exc)) from None


def bind_script(text: Any, what: str, pos: Pos, r: Resolver) -> BoundScript | None:
    """Parse `text` and bind its names in the resolver's tree instance; None (reported at `pos`) when it is not
    a script or assigns a parameter given as a literal."""
    if not isinstance(text, str):
        r.problem(pos, f"{what} must be a script (text), got {type(text).__name__} {text!r}")
        return None
    try:
        script = parse(str(text))
    except ScriptSyntaxError as exc:
        r.problem(pos, f"{what} is not a script: {exc} in '{text}'")
        return None
    keys: dict[str, str] = {}
    constants: dict[str, Any] = {}
    for name in script.names():
        if name.startswith("@"):
            keys[name] = "/" + name[1:]
            continue
        bound = r.env.get(name, None)
        if isinstance(bound, KeyRef):
            keys[name] = bound.key
        elif name in r.env and not isinstance(bound, Unbound):
            constants[name] = bound
        else:
            keys[name] = absolute_key(r.namespace, name)
    for name in constants:
        if _assigns(script.text, name):
            r.problem(pos, f"{what} assigns '{name}', a parameter given as a literal ({constants[name]!r}): "
                      "pass it a blackboard key to write")
            return None
    return BoundScript(script, keys, constants, f"{r.file}:{pos[0]}:{pos[1]}")


def _assigns(text: str, name: str) -> bool:
    import re

    return re.search(rf"(?<![A-Za-z0-9_@]){re.escape(name)}\s*(:=|\+=|-=|\*=|/=|=(?!=))", text) is not None


__all__ = ["BoundScript", "ENUMS", "ScriptRuntimeError", "bind_script", "register_enums"]
