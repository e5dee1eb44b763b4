"""Values written in YAML: parameter references `${name}`, blackboard keys `{key}`, and types.

Shared by the tree loader and the mission loader so both read values the same way.
"""

from __future__ import annotations

import math
import re
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any

from app.trees.nodes import REQUIRED
from app.trees.spec import KeyRef, Param
from skills.ports import coerce_literal, type_name
from world.diagnostics import Diagnostics, choices, nearest
from world.yaml_source import Pos, YList, YMap

PARAM_REF = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")
KEY_REF = re.compile(r"\{(/?[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z_][A-Za-z0-9_]*)*)\}")

PARAM_TYPES: dict[str, Any] = {"any": object, "str": str, "int": int, "float": float,
                               "bool": bool, "list": list, "dict": dict}
# Parameters that name something: text the planner reads as an ASP constant. A person, location or
# door must also be one of the building's, an item one the building lists (when it lists any: a BWI map
# folder without a people file lists none) or the knowledge base says where to get; a `name` need
# only be spelt as a name.
NAME_KINDS = ("person", "location", "door", "item", "name")
# goal: fluents for the planner, e.g. served(alice,coffee) and loc(l1_101); places: a list of doors or locations
KINDS = (*NAME_KINDS, "goal", "places")
ASP_NAME = re.compile(r"[a-z][A-Za-z0-9_]*")


@dataclass(frozen=True)
class Names:
    """The names a building has, by kind (person, location, door), to check name parameters against."""

    building: str
    known: dict[str, Collection[str]]
    hints: dict[str, str] = field(default_factory=dict)  # kind -> how to add one (--person NAME@LOCATION)


class Unbound:
    """Stands for a required parameter nobody gave, when a tree file is checked on its own."""

    def __init__(self, name: str):
        self.name = name

    def __str__(self) -> str:
        return "${" + self.name + "}"

    __repr__ = __str__


def absolute_key(namespace: str, key: str) -> str:
    if key.startswith("/"):
        return key
    return namespace.rstrip("/") + "/" + key


def infer_type(value: Any) -> Any:
    for t in (bool, int, float, str, list, dict):
        if isinstance(value, t):
            return t
    return object


class Resolver:
    """Substitutes parameters and reads key references within one tree instance."""

    def __init__(self, file: str, env: dict[str, Any], namespace: str, diagnostics: Diagnostics):
        self.file = file
        self.env = env
        self.namespace = namespace
        self.diagnostics = diagnostics

    def problem(self, pos: Pos, message: str) -> None:
        self.diagnostics.add(self.file, pos[0], pos[1], message)

    def resolve(self, value: Any, pos: Pos) -> Any:
        """Return `value` with `${p}` replaced and `{key}` turned into KeyRef, recursively."""
        if isinstance(value, str):
            return self._resolve_str(value, pos)
        if isinstance(value, YMap):
            out = YMap({k: self.resolve(v, value.where(k)) for k, v in value.items()})
            out.pos, out.key_pos, out.value_pos = value.pos, value.key_pos, value.value_pos
            return out
        if isinstance(value, YList):
            out_list = YList(self.resolve(v, value.where(i)) for i, v in enumerate(value))
            out_list.pos, out_list.item_pos = value.pos, value.item_pos
            return out_list
        return value

    def _resolve_str(self, text: str, pos: Pos) -> Any:
        whole = PARAM_REF.fullmatch(text)
        if whole:
            return self._lookup(whole.group(1), pos)
        key = KEY_REF.fullmatch(text)
        if key:
            return KeyRef(absolute_key(self.namespace, key.group(1)))

        def substitute(match: re.Match) -> str:
            value = self._lookup(match.group(1), pos)
            if isinstance(value, KeyRef):
                self.problem(pos, f"parameter '{match.group(1)}' is a blackboard key and cannot be part of a text")
            return str(value)

        return PARAM_REF.sub(substitute, text) if "${" in text else text

    def _lookup(self, name: str, pos: Pos) -> Any:
        if name in self.env:
            return self.env[name]
        self.problem(pos, f"unresolved parameter '${{{name}}}'{nearest(name, self.env)}")
        return Unbound(name)


def check_value(value: Any, data_type: Any, what: str, pos: Pos, resolver: Resolver,
                infinite: bool = False) -> tuple[bool, Any]:
    """Type-check a resolved literal; a KeyRef is accepted for any type (checked when read). A float
    may be infinite only where `infinite` says so (a parameter, a timeout's seconds: no limit)."""
    if isinstance(value, (KeyRef, Unbound)):
        return True, value
    if value is None:
        resolver.problem(pos, f"{what} needs a value")
        return False, value
    ok, coerced = coerce_literal(value, data_type)
    if not ok:
        resolver.problem(pos, f"{what} expects {type_name(data_type)}, got {type_name(type(value))} {value!r}")
    elif not infinite and isinstance(coerced, float) and math.isinf(coerced):
        resolver.problem(pos, f"{what} cannot be infinite (got {coerced}): inf means no limit only in a timeout's "
                              "seconds")
        return False, value
    return ok, coerced


def declare_params(raw: Any, file: str, diagnostics: Diagnostics) -> dict[str, Param]:
    """Read a tree's `params:` section: `name: default` or `name: {type, default, doc}`."""
    if raw is None:
        return {}
    if not isinstance(raw, YMap):
        pos = getattr(raw, "pos", (1, 1))
        diagnostics.add(file, pos[0], pos[1], "params must be a mapping of name to default or {type, default, doc}")
        return {}
    params: dict[str, Param] = {}
    for name, spec in raw.items():
        pos = raw.where(name)
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            diagnostics.add(file, *raw.key_pos.get(name, raw.pos), f"bad parameter name {name!r}")
            continue
        formal = isinstance(spec, YMap) and spec and set(spec) <= {"type", "default", "doc"} and (
            "type" in spec or "default" in spec)
        if not formal:
            default = REQUIRED if spec is None else spec
            params[name] = Param(name, infer_type(spec) if spec is not None else object, default)
            continue
        type_word = spec.get("type")
        default = spec.get("default", REQUIRED)
        if type_word is None:
            data_type = infer_type(default) if default is not REQUIRED else object
        elif isinstance(type_word, str) and type_word in PARAM_TYPES:
            data_type = PARAM_TYPES[type_word]
        elif isinstance(type_word, str) and type_word in KINDS:
            data_type = list if type_word == "places" else str
        else:
            diagnostics.add(file, *spec.where("type"), f"unknown parameter type {type_word!r}"
                            f"{nearest(str(type_word), [*PARAM_TYPES, *KINDS])}")
            continue
        kind = type_word if type_word in KINDS else ""
        own_key = isinstance(default, str) and KEY_REF.fullmatch(default) is not None  # '{seen}': a key, any type
        if default is not REQUIRED and default is not None and not own_key:
            ok, default = coerce_literal(default, data_type)
            if not ok:
                diagnostics.add(file, *spec.where("default"),
                                f"default of parameter '{name}' is not a {type_name(data_type)}")
                continue
        named = kind and default is not REQUIRED and default is not None and not own_key
        if named and (why := name_problem(default, kind)):
            diagnostics.add(file, *spec.where("default"), f"default of parameter '{name}': {why}")
            continue
        doc = spec.get("doc", "")
        params[name] = Param(name, data_type, REQUIRED if default is None else default, str(doc), kind)
    return params


def name_problem(value: Any, kind: str) -> str:
    """Why `value` cannot be a name of this kind as the planner spells names, or a goal it reads
    ('' when it can)."""
    if kind == "places":
        return next((why for v in value if (why := name_problem(v, "place"))), "") if isinstance(value, list) \
            else f"{value!r} is not a list of doors or locations"
    text = str(value)
    if kind == "goal":
        from world.goals import PlanningError, goal_facts

        try:
            goal_facts(text)
        except PlanningError as error:
            return str(error)
        return ""
    if ASP_NAME.fullmatch(text):
        return ""
    if not text:
        return "an empty name" if kind == "name" else f"an empty {kind} name"
    hint = f" (did you mean '{text.lower()}'?)" if ASP_NAME.fullmatch(text.lower()) else ""
    return (f"'{text}' is not {'an' if kind[0] in 'aeiou' else 'a'} {kind} name: names are lower-case letters, "
            f"digits and _, starting with a letter{hint}")


def check_name(value: Any, param: Param, names: Names | None) -> str:
    """Why a name parameter's value will not do here ('' when it will): its spelling, and with a
    building, whether the building has it."""
    if isinstance(value, (KeyRef, Unbound)):
        return ""
    if why := name_problem(value, param.kind):
        return why
    kind = "place" if param.kind == "places" else param.kind
    if names is None or kind not in names.known:  # goals' names are checked with the knowledge base
        return ""
    known = names.known[kind]
    missing = [v for v in (value if param.kind == "places" else [value]) if v not in known]
    if not missing:
        return ""
    plural = {"person": "people", "location": "locations", "door": "doors", "place": "doors and locations",
              "item": "items the robot can bring"}[kind]
    hint = names.hints.get(kind, "")
    what = "door or location" if kind == "place" else kind
    return (f"{names.building} has no {what} '{missing[0]}'{choices(str(missing[0]), known, plural)}; "
            f"choose with --set {param.name}=" + ("[NAME, ...]" if param.kind == "places" else "NAME")
            + (f", or {hint}" if hint else ""))


def bind_params(declared: dict[str, Param], given: dict[str, Any], given_pos: dict[str, tuple],
                resolver: Resolver, where: Pos, tree_name: str, placeholders: bool = False,
                names: Names | None = None) -> dict[str, Any]:
    """Match given parameter values (already resolved in the caller) to a tree's declarations; with
    `names`, values that name people, locations or doors are checked against the building."""
    env: dict[str, Any] = {}
    for name, value in given.items():
        pos = given_pos.get(name, where)
        at = resolver
        if len(pos) == 3:  # (file, line, col): given somewhere else, e.g. on the command line
            at = Resolver(pos[0], {}, resolver.namespace, resolver.diagnostics)  # type: ignore[misc]
            pos = pos[1:]  # type: ignore[assignment]
        if name not in declared:
            at.problem(pos, f"tree '{tree_name}' has no parameter '{name}'{nearest(str(name), declared)}")
            continue
        # A parameter may be infinite: where it is used says whether that will do.
        ok, value = check_value(value, declared[name].type, f"parameter '{name}'", pos, at, infinite=True)
        if ok and declared[name].kind and (why := check_name(value, declared[name], names)):
            at.problem(pos, f"parameter '{name}': {why}")
            ok = False
        # A bad value is reported once, here; uses of it further down stay quiet.
        env[name] = value if ok else Unbound(name)
    for name, param in declared.items():
        if name not in given:
            if param.required and placeholders:
                env[name] = Unbound(name)
            elif param.required:
                resolver.problem(where, f"tree '{tree_name}' needs parameter '{name}'")
                env[name] = Unbound(name)
            else:
                env[name] = param.default
                if param.kind and (why := check_name(param.default, param, names)):
                    resolver.problem(where, f"tree '{tree_name}': the default of parameter '{name}' will not do: "
                                            f"{why}; set another (--set {name}=...)")
                    env[name] = Unbound(name)
    return env
