"""Mission files: which building, which robots, which backend, which tree with which parameters.

    mission: square
    doc: Drive a one-metre square.
    building: default          # 'default', or a path (multimap, map YAML or compact building)
    hal: sim                   # backend: sim (default), or {backend: ros, ros: {namespace: /r1, topics: {...}}}
    robots:
      - name: bwibot
        start: {x: 0.0, y: 0.0, theta: 0.0, floor: "1"}
    modules: [mylab.skills]    # Python modules (or .py files beside the mission) to import for their skills
    knowledge: {unknown: [dan]}  # what the robot is told (app/run/beliefs.py)
    actions: {approach: approach_door door}  # which skill does each planner action (skills/planning.py)
    world: {closed: [d4]}        # how the simulated world differs from the building (app/run/beliefs.py)
    tree: ../trees/square.yaml
    params: {side: 1.0}
    seed: 0
    rate: 10                   # ticks per second
    limits: {seconds: 600, ticks: 100000}
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from app.run.beliefs import Beliefs, read_beliefs, read_world, with_faults
from app.run.robots import (  # noqa: F401
    COMMAND_LINE,
    RobotSpec,
    people_at,
    place_robots,
    read_robots,
    start_in,
    start_pose,
    with_people,
)
from app.trees.loader import TreeLoader
from app.trees.spec import TreeSpec
from app.trees.values import Names, Resolver
from hal.backends import BACKENDS
from hal.sim.faults import Fault
from world.building import Building
from world.datasets import is_data_path
from world.diagnostics import Diagnostic, Diagnostics, LoadError, MissingDataError, nearest
from world.loader import load_building, not_found, shipped_buildings
from world.people_file import with_people as building_with_people_file
from world.yaml_source import YList, YMap, load_yaml, read_scalar

MISSION_KEYS = ("mission", "doc", "modules", "building", "hal", "robots", "knowledge", "world", "actions", "tree",
                "params", "seed", "rate", "limits")
DEFAULT_BUILDING = "default"  # the building bwibots ships (world/buildings/default.yaml)
PERSON_HINT = "put someone there with --person NAME@LOCATION"  # for the commands that take --person


@dataclass(frozen=True)
class Limits:
    """When to give up: simulated seconds and ticks (whichever comes first)."""

    seconds: float = 3600.0
    ticks: int = 1_000_000


@dataclass
class Mission:
    name: str
    file: str
    tree: TreeSpec
    params: dict[str, Any]
    building: str = DEFAULT_BUILDING
    hal: str = "sim"
    hal_options: dict[str, Any] = field(default_factory=dict)  # the rest of a `hal:` mapping (ros: {...})
    robots: list[RobotSpec] = field(default_factory=lambda: [RobotSpec("bwibot")])
    seed: int = 0
    rate: float = 10.0
    limits: Limits = field(default_factory=Limits)
    knowledge: Beliefs = field(default_factory=Beliefs)
    world: dict[str, Any] = field(default_factory=dict)  # the simulation's truth where it differs (read_world)
    people: dict[str, str] = field(default_factory=dict)  # --person NAME@LOCATION: who is where (with_people)
    people_file: str | None = None  # --people FILE: the building's people and items (world/people_file.py)
    actions: dict[str, str] = field(default_factory=dict)  # planner action -> "skill port ..." (skills/planning.py)

    @property
    def dt(self) -> float:
        return 1.0 / self.rate


def parse_overrides(pairs: list[str]) -> dict[str, Any]:
    """`--set key=value` pairs; values are read as YAML scalars (2 -> int, 2.5 and 1e3 -> float, x -> str)."""
    out: dict[str, Any] = {}
    problems = []
    for pair in pairs:
        key, sep, raw = pair.partition("=")
        if not sep or not key:
            problems.append(Diagnostic(COMMAND_LINE, 1, 1, f"--set expects key=value, got '{pair}'"))
            continue
        out[key] = read_scalar(raw)
    if problems:
        raise LoadError(problems)
    return out


class _Checker:
    def __init__(self, file: str, data: YMap, diagnostics: Diagnostics):
        self.file, self.data, self.d = file, data, diagnostics

    def get(self, key: str, types: tuple[type, ...], default: Any, what: str) -> Any:
        if key not in self.data:
            return default
        value = self.data[key]
        if isinstance(value, bool) and bool not in types or not isinstance(value, types):
            self.d.add(self.file, *self.data.where(key), f"'{key}' must be {what}")
            return default
        return value


def _hal(data: YMap, file: str, d: Diagnostics, chosen: str | None) -> tuple[str, dict[str, Any]]:
    """`hal: NAME` or `hal: {backend: NAME, ros: {...}}`; `chosen` (--hal) replaces the backend's name."""
    raw = data.get("hal", "sim")
    where = data.where("hal") if "hal" in data else data.pos
    options: dict[str, Any] = {}
    if isinstance(raw, YMap):
        options = {str(k): v for k, v in raw.items() if k != "backend"}
        raw = raw.get("backend", "sim")
    if not isinstance(raw, str):
        d.add(file, *where, "'hal' must be a backend name, or a mapping with backend: and its options")
        raw = "sim"
    name = chosen or raw
    if name not in BACKENDS:
        d.add(COMMAND_LINE if chosen else file, *((1, 1) if chosen else where),
              f"unknown HAL backend '{name}'{nearest(name, BACKENDS)}")
    for key in options:
        if key != "ros":
            d.add(file, *where, f"hal: has no '{key}' (a backend's options go under its name: ros:)")
    if "ros" in options:
        from hal.ros.config import problems

        for _, message in problems(_plain(options["ros"])):
            d.add(file, *where, message)
        options["ros"] = _plain(options["ros"])
    return name, options


def _plain(value: Any) -> Any:
    """YAML-sourced mappings and lists as plain dicts and lists."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def load_mission(path: str | Path, overrides: dict[str, Any] | None = None, building: str | None = None,
                 seed: int | None = None, people: list[str] | None = None, start: str | None = None,
                 hal: str | None = None, people_file: str | None = None, faults: list[Fault] | None = None) -> Mission:
    """Load and check a mission file and its tree; raise LoadError listing every problem.

    `building`, `people_file` (its people and items: world/people_file.py), `people` (NAME@LOCATION:
    who is where, added to the building if new; None when the command has no --person, so that no
    message suggests it), `start` (a location to start the robot in),
    `hal` (the backend) and `faults` (added to the world's) come from the command line and override the file."""
    source, d = read_mission(path, building, seed, people, start, hal, people_file, faults)
    return bind_params(source, overrides, d)


@dataclass
class MissionSource:
    """A mission file read and checked up to its params (its modules imported): `bind_params` makes
    a Mission of it for any params without reading the mission file again or importing anything (a
    fleet's robot bids on its catalogue's missions so: app/fleet/catalogue.py)."""

    path: Path
    data: YMap
    name: str
    hal: str
    hal_options: dict[str, Any]
    building_name: str
    building: Building | None
    robots: list[RobotSpec]
    seed: int
    rate: float
    limits: Limits
    world: dict[str, Any]
    people: dict[str, str]
    people_file: str | None
    person_hint: str
    tree_file: str
    raw_params: YMap


def read_mission(path: str | Path, building: str | None = None, seed: int | None = None,
                 people: list[str] | None = None, start: str | None = None, hal: str | None = None,
                 people_file: str | None = None, faults: list[Fault] | None = None,
                 ) -> tuple[MissionSource, Diagnostics]:
    """The mission file at `path` up to its params, and the problems found so far (not raised yet:
    `bind_params` adds its own and raises them all); raises LoadError when there is no tree to bind."""
    chosen_hal = hal
    path = Path(path)
    data = load_yaml(path)
    file = str(path)
    d = Diagnostics()
    if not isinstance(data, YMap):
        raise LoadError([Diagnostic(file, *getattr(data, "pos", (1, 1)), "a mission file is a mapping with tree:")])
    for key in data:
        if key not in MISSION_KEYS:
            d.add(file, *data.key_pos[key], f"unknown key '{key}' in mission{nearest(str(key), MISSION_KEYS)}")
    c = _Checker(file, data, d)
    name = c.get("mission", (str,), path.stem, "a name")
    hal, hal_options = _hal(data, file, d, chosen_hal)
    chosen_building = building if building is not None else c.get("building", (str,), DEFAULT_BUILDING, "a path")
    the_building = None
    where = (COMMAND_LINE, (1, 1)) if building is not None else (file, data.where("building"))
    found = chosen_building in shipped_buildings() or is_data_path(chosen_building)
    if not found:  # a path, relative to where it was given
        base = Path.cwd() if building is not None else path.parent
        resolved = (base / chosen_building)
        found = resolved.exists()
        if not found:
            d.add(where[0], *where[1], not_found(chosen_building, resolved.resolve()))
        chosen_building = str(resolved)
    try:
        if found:
            the_building = load_building(chosen_building)
            if people_file is not None:
                the_building = building_with_people_file(the_building, people_file)
    except MissingDataError as exc:  # said where the building is named (data:// stays: it is found where it runs)
        d.missing.extend(Diagnostic(where[0], *where[1], f"building {chosen_building}: {m.message}")
                         for m in exc.diagnostics)
        the_building = None
    except LoadError as exc:
        d.items.extend(exc.diagnostics)
        the_building = None
    rate = c.get("rate", (int, float), 10.0, "a number of ticks per second")
    if rate <= 0:
        d.add(file, *data.where("rate"), "rate must be positive")
        rate = 10.0
    mission_seed = c.get("seed", (int,), 0, "an integer")
    if mission_seed < 0:
        d.add(file, *data.where("seed"), "seed must be 0 or more")
        mission_seed = 0
    limits = _limits(data, file, d)
    robots = read_robots(data, file, d)
    placed_people: dict[str, str] = {}
    if the_building is not None:
        placed_people = people_at(people or [], the_building, d)
        the_building = with_people(the_building, placed_people)
        if start is not None and robots:
            robots[0] = start_in(start, robots[0], the_building, d)
        robots = place_robots(robots, the_building, data, file, d)
    person_hint = PERSON_HINT if people is not None else ""
    world = read_world(data.get("world"), data.where("world") if "world" in data else data.pos, file,
                       the_building, d, person_hint)
    world = with_faults(world, faults or [], the_building, [r.name for r in robots],
                        data.where("world") if "world" in data else data.pos, file, COMMAND_LINE, d)
    if world.get("faults") and hal != "sim":
        where = (COMMAND_LINE, 1, 1) if faults else (file, *data.where("world"))
        d.add(*where, f"faults are made in the simulation; a robot over {hal} meets its own (drop them, or --hal sim)")
    tree_file = c.get("tree", (str,), None, "a tree file path")
    if tree_file is None:
        if "tree" not in data:
            d.add(file, *data.pos, "mission has no 'tree:' (path of the tree file)")
        d.raise_if_any()
        raise LoadError(d.items)
    raw_params = data.get("params") or YMap()
    if not isinstance(raw_params, YMap):
        d.add(file, *data.where("params"), "params must be a mapping of name: value")
        raw_params = YMap()
    _import_modules(data, file, path.parent, d)  # before the loader looks up skills
    return MissionSource(path, data, name, hal, hal_options, chosen_building, the_building, robots,
                         seed if seed is not None else mission_seed, float(rate), limits, world, placed_people,
                         people_file, person_hint, tree_file, raw_params), d


def bind_params(source: MissionSource, overrides: dict[str, Any] | None = None,
                d: Diagnostics | None = None) -> Mission:
    """The Mission of `source` with its params (`overrides` over the file's), its knowledge and tree
    resolved with them; raises LoadError listing every problem (those of `d` first)."""
    d = d if d is not None else Diagnostics()
    data, file, path, the_building, raw_params = source.data, str(source.path), source.path, source.building, \
        source.raw_params
    person_hint, tree_file = source.person_hint, source.tree_file
    loader = TreeLoader()
    loader.diagnostics = d
    caller = Resolver(file, {}, "/", d)
    given = {k: caller.resolve(v, raw_params.where(k)) for k, v in raw_params.items()}
    given_pos = {k: raw_params.where(k) for k in raw_params}
    for key, value in (overrides or {}).items():
        given[key] = value
        given_pos[key] = (COMMAND_LINE, 1, 1)
    # The knowledge section may name the mission's parameters: holding: ["${item}"].
    raw_knowledge = Resolver(file, given, "/", d).resolve(data.get("knowledge"), data.where("knowledge")) \
        if "knowledge" in data else None
    beliefs = read_beliefs(raw_knowledge, data.where("knowledge") if "knowledge" in data else data.pos,
                           file, the_building, d, person_hint)
    if the_building is not None:
        loader.names = building_names(the_building, person_hint, beliefs)
    target = (path.parent / tree_file).resolve()
    loader.stack.append(target)
    try:
        tree = loader.load_file(target, given, given_pos, (file, data.where("tree")), "/", "", caller=caller)
    except RecursionError:
        d.add(file, 1, 1, "tree nested too deeply")
        tree = None
    d.raise_if_any()
    assert tree is not None
    return Mission(name=source.name, file=file, tree=tree, params=given, building=source.building_name,
                   hal=source.hal, hal_options=dict(source.hal_options), robots=list(source.robots), seed=source.seed,
                   rate=source.rate, limits=source.limits, knowledge=beliefs, world=source.world,
                   people=dict(source.people), actions=_actions(data, file, d), people_file=source.people_file)


def building_of(mission: Mission) -> Building:
    """The mission's building as it runs: loaded, with its people file, with people where they were put."""
    building = load_building(mission.building)
    if mission.people_file is not None:
        building = building_with_people_file(building, mission.people_file)
    return with_people(building, mission.people)


def _import_modules(data: YMap, file: str, folder: Path, d: Diagnostics) -> None:
    """Import the mission's `modules:` (dotted names, or .py files relative to the mission) so that
    the skills they define are registered."""
    raw = data.get("modules")
    if raw is None:
        return
    if not isinstance(raw, YList) or not all(isinstance(m, str) for m in raw):
        d.add(file, *data.where("modules"), "modules must be a list of Python module names or .py files")
        return
    for i, name in enumerate(raw):
        try:
            if name.endswith(".py"):
                source = (folder / name).resolve()
                if not source.is_file():
                    d.add(file, *raw.where(i), f"module file not found: {source}")
                    continue
                spec = importlib.util.spec_from_file_location(f"bwi_mission_{source.stem}", source)
                assert spec is not None and spec.loader is not None
                module = importlib.util.module_from_spec(spec)
                sys.modules[spec.name] = module
                spec.loader.exec_module(module)
            else:
                importlib.import_module(name)
        except Exception as error:  # the user's module: say which and why, then go on checking
            d.add(file, *raw.where(i), f"cannot import '{name}': {type(error).__name__}: {error}")


def building_names(building: Building, person_hint: str = PERSON_HINT, beliefs: Beliefs | None = None) -> Names:
    """What name parameters of a mission's tree are checked against (with the people placed by --person);
    `person_hint` says how to add a person ('' where the command cannot). Items are the building's and
    those the knowledge base says where to get; a building that lists none (a BWI map folder without a
    people file) leaves items unchecked, as it says nothing of what there is to bring."""
    known = {"person": set(building.people), "location": set(building.locations), "door": set(building.doors),
             "place": {*building.doors, *building.locations}}
    if building.items:
        known["item"] = {*building.items, *(item for item, _ in (beliefs.items if beliefs else ()))}
    hints = {"item": "add it to the building's items (for a BWI map folder, to its people file's: --people FILE)"}
    return Names(building.name, known, {**hints, **({"person": person_hint} if person_hint else {})})


def _actions(data: YMap, file: str, d: Diagnostics) -> dict[str, str]:
    """The mission's map of planner actions to skills, each checked (skill and ports exist)."""
    from skills.planning import check_actions

    raw = data.get("actions")
    if raw is None:
        return {}
    if not isinstance(raw, YMap) or not all(isinstance(v, str) for v in raw.values()):
        d.add(file, *data.where("actions"),
              "actions maps planner actions to 'skill port ...' (approach: approach_door door)")
        return {}
    for name, spec in raw.items():
        if why := check_actions({name: spec}):
            d.add(file, *raw.where(name), why)
    return {str(k): v for k, v in raw.items()}


def _limits(data: YMap, file: str, d: Diagnostics) -> Limits:
    raw = data.get("limits")
    if raw is None:
        return Limits()
    if not isinstance(raw, YMap):
        d.add(file, *data.where("limits"), "limits must be {seconds, ticks}")
        return Limits()
    for key in raw:
        if key not in ("seconds", "ticks"):
            d.add(file, *raw.key_pos[key], f"limits has no '{key}'{nearest(str(key), ('seconds', 'ticks'))}")
    seconds, ticks = raw.get("seconds", Limits.seconds), raw.get("ticks", Limits.ticks)
    if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or seconds <= 0:
        d.add(file, *raw.where("seconds"), "limits.seconds must be a positive number")
        seconds = Limits.seconds
    if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks <= 0:
        d.add(file, *raw.where("ticks"), "limits.ticks must be a positive integer")
        ticks = Limits.ticks
    return Limits(float(seconds), ticks)
