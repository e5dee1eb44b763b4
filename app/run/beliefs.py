"""What the robot is told before a mission starts (the mission's `knowledge:` section), and how the
simulated world differs from the building's defaults (its `world:` section). The two may disagree:
that is how a mission tests monitoring and replanning.

    knowledge:
      unknown: [dan]                 # nobody knows where these people are
      passto: {carol: alice}         # carol passed her mail to alice
      battery: 30                    # percent at the start (default: full)
      closed: [d3]                   # doors believed closed
      open: [d4]                     # doors believed open (even if closed by default)
      locked: [d5]                   # doors nobody can open
      items: {coffee: lab1}          # where each item is to be had
      holding: ["${item}"]           # what the robot carries at the start (parameters may be named)
      costs: ../learned/costs.json   # learned action durations, read and written back

    world:
      closed: [d4]                   # doors closed in the simulation
      opened: [d6]                   # doors open in the simulation
      people: {alice: o2}            # where people really are at the start
      battery: 60                    # the robot's battery at the start, percent
      error_rate: 0.1                # how often people answer wrong (default 0.03)
      misheard: 0.1                  # how often the robot mishears a spoken answer (default 0.05)
      misplaced: 0.2                 # the chance each person starts somewhere else than usual
      non_yielding: 0.3              # the share of walkers who do not yield to robots (1.0-1.4 m/s; default 0)
      colleagues: {alice: [eve]}     # who knows where whom usually is, besides office neighbours
      wants: {bob: {item: coffee, room: l1_101, person: alice}}   # what people ask the robot for
      # ... and, to a dialog in words (understand_command), what they say, in turn:
      #   wants: {bob: {item: calendar, person: alice, says: ["bring the calander to alice", "calendar"]}}
      #   and to move an item from one room to another: {item: tea, from: l1_kitchen, room: l1_101}
      ispy: data://ispy              # I Spy players' words, for the things made like its objects
      faults: [lidar_dropout@30:5, {kind: door_jam, at: 0, door: d3}]   # what goes wrong (hal/sim/faults.py)

Names are checked against the building, so a typo is a load-time error with the nearest name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from world.building import Building
from world.datasets import DataSetError, resolve
from world.diagnostics import Diagnostics, choices, nearest
from world.facts import atom, term
from world.knowledge import KnowledgeBase
from world.yaml_source import YList, YMap

if TYPE_CHECKING:
    from hal.sim.faults import Fault

KEYS = ("unknown", "passto", "battery", "closed", "open", "locked", "items", "holding", "costs")
WORLD_KEYS = ("closed", "opened", "people", "activities", "battery", "error_rate", "misheard", "misplaced",
              "non_yielding", "wants", "colleagues", "ispy", "faults")


@dataclass(frozen=True)
class Beliefs:
    unknown: tuple[str, ...] = ()
    passto: tuple[tuple[str, str], ...] = ()
    battery: int | None = None
    closed: tuple[str, ...] = ()
    open: tuple[str, ...] = ()
    locked: tuple[str, ...] = ()
    items: tuple[tuple[str, str], ...] = ()
    holding: tuple[str, ...] = ()
    costs: str = ""  # a path, resolved against the mission file

    def knowledge_base(self, building: Building, robot_location: str, near: str | None = None) -> KnowledgeBase:
        kb = KnowledgeBase.from_building(building, robot_location, self.battery, self.unknown, near)
        kb.passto |= set(self.passto)
        kb.state -= {atom("open", term(d)) for d in (*self.closed, *self.locked)}
        kb.state |= {atom("open", term(d)) for d in self.open}
        kb.locked |= set(self.locked)
        kb.item_at |= set(self.items)
        kb.state |= {atom("holding", term(i)) for i in self.holding}
        kb.items |= set(self.holding)
        if self.costs and Path(self.costs).exists():
            kb.load_costs(self.costs)
        return kb


@dataclass
class _Reader:
    file: str
    building: Building | None
    d: Diagnostics
    person_hint: str = ""  # how the command at hand puts someone in the building ('' when it cannot)

    def names(self, raw: YMap, key: str, known: dict | None, what: str) -> tuple[str, ...]:
        value = raw[key]
        if not isinstance(value, YList) or not all(isinstance(v, str) for v in value):
            self.d.add(self.file, *raw.where(key), f"{key} must be a list of {what} names")
            return ()
        for i, name in enumerate(value):
            self.check(name, known, what, value.where(i))
        return tuple(value)

    def pairs(self, raw: YMap, key: str, left: dict | None, right: dict,
              what: tuple[str, str]) -> tuple[tuple[str, str], ...]:
        value = raw[key]
        if not isinstance(value, YMap) or not all(isinstance(v, str) for v in value.values()):
            self.d.add(self.file, *raw.where(key), f"{key} must map {what[0]} names to {what[1]} names")
            return ()
        for name, other in value.items():
            self.check(str(name), left, what[0], value.key_pos[name])
            self.check(other, right, what[1], value.where(name))
        return tuple((str(a), b) for a, b in value.items())

    def groups(self, raw: YMap, key: str, people: dict) -> tuple[tuple[str, tuple[str, ...]], ...]:
        value = raw[key]
        if not isinstance(value, YMap) or not all(isinstance(v, YList) and all(isinstance(n, str) for n in v)
                                                  for v in value.values()):
            self.d.add(self.file, *raw.where(key), f"{key} must map person names to lists of person names")
            return ()
        for name, others in value.items():
            self.check(str(name), people, "person", value.key_pos[name])
            for i, other in enumerate(others):
                self.check(other, people, "person", others.where(i))
        return tuple((str(a), tuple(bs)) for a, bs in value.items())

    def check(self, name: str, known: dict | None, what: str, where: tuple[int, int]) -> None:
        if known is not None and self.building is not None and name not in known:
            plural = {"person": "people"}.get(what, what + "s")
            hint = f" ({self.person_hint})" if what == "person" and self.person_hint else ""
            self.d.add(self.file, *where, f"{self.building.name} has no {what} '{name}'"
                                          f"{choices(name, known, plural)}{hint}")


def read_beliefs(raw: object, where: tuple[int, int], file: str, building: Building | None,
                 d: Diagnostics, person_hint: str = "") -> Beliefs:
    """Check a `knowledge:` mapping against the building; problems go to `d` (an unknown person's
    with `person_hint`, how the command puts someone in the building)."""
    if raw is None:
        return Beliefs()
    if not isinstance(raw, YMap):
        d.add(file, *where, "knowledge must be a mapping (" + ", ".join(KEYS) + ")")
        return Beliefs()
    r = _Reader(file, building, d, person_hint)
    people = building.people if building else {}
    doors = building.doors if building else {}
    locations = building.locations if building else {}
    out: dict = {}
    for key in raw:
        if key not in KEYS:
            d.add(file, *raw.key_pos[key], f"knowledge has no '{key}'{nearest(str(key), KEYS)}")
        elif key in ("unknown",):
            out[key] = r.names(raw, key, people, "person")
        elif key == "holding":
            out[key] = r.names(raw, key, None, "item")
        elif key in ("closed", "open", "locked"):
            out[key] = r.names(raw, key, doors, "door")
        elif key == "passto":
            out[key] = r.pairs(raw, key, people, people, ("person", "person"))
        elif key == "items":
            out[key] = r.pairs(raw, key, None, locations, ("item", "location"))
        elif key == "battery":
            level = raw[key]
            if isinstance(level, bool) or not isinstance(level, int) or not 0 <= level <= 100:
                d.add(file, *raw.where(key), "knowledge.battery must be a percentage, 0 to 100")
            else:
                out[key] = level
        elif key == "costs":
            if not isinstance(raw[key], str):
                d.add(file, *raw.where(key), "knowledge.costs must be a file path")
            else:
                out[key] = str((Path(file).parent / raw[key]).resolve())
    return Beliefs(**out)


def read_world(raw: object, where: tuple[int, int], file: str, building: Building | None,
               d: Diagnostics, person_hint: str = "") -> dict:
    """Check a `world:` mapping; the result is keyword arguments of the simulation's SimConfig."""
    if raw is None:
        return {}
    if not isinstance(raw, YMap):
        d.add(file, *where, "world must be a mapping (" + ", ".join(WORLD_KEYS) + ")")
        return {}
    r = _Reader(file, building, d, person_hint)
    doors: dict[str, bool] = {}
    out: dict = {}
    for key in raw:
        if key not in WORLD_KEYS:
            d.add(file, *raw.key_pos[key], f"world has no '{key}'{nearest(str(key), WORLD_KEYS)}")
        elif key in ("closed", "opened"):
            for name in r.names(raw, key, building.doors if building else {}, "door"):
                doors[name] = key == "opened"
        elif key == "wants":
            wants = raw[key]
            if not isinstance(wants, YMap) or not all(
                    isinstance(w, YMap) and set(w) <= {"item", "room", "person", "from", "says"}
                    and (not isinstance(w.get("says"), YList) or all(isinstance(x, str) for x in w["says"]))
                    for w in wants.values()):
                d.add(file, *raw.where(key),
                      "world.wants maps people to {item, room, person, from, says: [what they say]}")
            else:
                for name in wants:
                    r.check(str(name), building.people if building else None, "person", wants.key_pos[name])
                out["wants"] = {str(k): {a: list(map(str, b)) if isinstance(b, list) else str(b)
                                         for a, b in v.items()} for k, v in wants.items()}
        elif key == "ispy":
            out["ispy"] = _players(raw[key], raw.where(key), file, d)
        elif key == "activities":
            out["activities"] = _activities(raw[key], raw.where(key), file, d)
        elif key == "faults":
            out["faults"] = _faults(raw[key], raw.where(key), file, building, d)
        elif key == "colleagues":
            known = r.groups(raw, key, building.people if building else {})
            out["colleagues"] = {a: list(bs) for a, bs in known}
        elif key in ("error_rate", "misheard", "misplaced", "non_yielding"):
            chance = raw[key]
            if isinstance(chance, bool) or not isinstance(chance, (int, float)) or not 0 <= chance <= 1:
                d.add(file, *raw.where(key), f"world.{key} is a probability, 0 to 1")
            else:
                out[key] = float(chance)
        elif key == "battery":
            level = raw[key]
            if isinstance(level, bool) or not isinstance(level, (int, float)) or not 0 <= level <= 100:
                d.add(file, *raw.where(key), "world.battery must be a percentage, 0 to 100")
            else:
                out["battery"] = float(level)
        else:
            people = r.pairs(raw, key, building.people if building else {}, building.locations if building else {},
                             ("person", "location"))
            out["people_at"] = dict(people)
    if doors:
        out["doors"] = doors
    return out


def _activities(raw: object, where: tuple[int, int], file: str, d: Diagnostics) -> dict:
    """world.activities: people doing things near the robot (hal/sim/humans/director.py):
    {every: seconds, kinds: {kind: weight}, scenes: [{at: seconds, kind: kind}]}."""
    from hal.sim.humans.scenes import KINDS

    shape = "world.activities is {every: seconds, kinds: {kind: weight}, scenes: [{at: seconds, kind: kind}]}"
    if not isinstance(raw, YMap):
        d.add(file, *where, shape)
        return {}
    out: dict = {}
    for key in raw:
        value, at = raw[key], raw.where(key)
        if key == "every":
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0:
                d.add(file, *at, "world.activities.every is seconds between scenes, 0 or more")
            else:
                out["every"] = float(value)
        elif key == "kinds":
            if not isinstance(value, YMap) or not value:
                d.add(file, *at, "world.activities.kinds maps activities to weights, e.g. {wave: 2, sit: 1}")
                continue
            for kind in value:
                weight = value[kind]
                if kind not in KINDS:
                    d.add(file, *value.key_pos[kind], f"no activity '{kind}'{nearest(str(kind), KINDS)}")
                elif isinstance(weight, bool) or not isinstance(weight, (int, float)) or weight <= 0:
                    d.add(file, *value.where(kind), f"the weight of '{kind}' must be a number above 0")
            out["kinds"] = {str(k): float(v) for k, v in value.items() if k in KINDS and isinstance(v, (int, float))}
        elif key == "scenes":
            scenes = []
            for i, scene in enumerate(value if isinstance(value, YList) else [None]):
                if not (isinstance(scene, YMap) and set(scene) == {"at", "kind"} and scene["kind"] in KINDS
                        and isinstance(scene["at"], (int, float)) and not isinstance(scene["at"], bool)
                        and scene["at"] >= 0):
                    place = value.where(i) if isinstance(value, YList) else at
                    d.add(file, *place, "each of world.activities.scenes is {at: seconds, kind: one of "
                                        + ", ".join(KINDS) + "}")
                else:
                    scenes.append([float(scene["at"]), str(scene["kind"])])
            out["scenes"] = scenes
        else:
            known = ("every", "kinds", "scenes")
            d.add(file, *raw.key_pos[key], f"world.activities has no '{key}'{nearest(str(key), known)}")
    return out


def _faults(raw: object, where: tuple[int, int], file: str, building: Building | None, d: Diagnostics) -> list:
    """world.faults (hal/sim/faults.py): each `KIND@TIME[:ARGS]`, or {kind, at, robot, ARG: value}; as
    plain mappings {kind, at, robot, args} for the simulation."""
    from hal.sim.faults import FaultError, make_fault, parse_fault

    if not isinstance(raw, YList):
        d.add(file, *where, "world.faults is a list of faults, each KIND@TIME[:ARGS] (e.g. lidar_dropout@30:5) "
                            "or {kind: KIND, at: seconds, ...}")
        return []
    out = []
    for i, item in enumerate(raw):
        at = raw.where(i)
        try:
            if isinstance(item, str):
                fault = parse_fault(item)
            elif isinstance(item, YMap) and "kind" in item and "at" in item:
                args = {str(k): v for k, v in item.items() if k not in ("kind", "at", "robot")}
                fault = make_fault(str(item["kind"]), item["at"], args, str(item.get("robot", "")))
            else:
                raise FaultError("a fault is KIND@TIME[:ARGS] or {kind: KIND, at: seconds, ...}")
        except FaultError as error:
            d.add(file, *at, f"world.faults: {error}")
            continue
        if building is not None and (problem := fault_names(fault, building)):
            d.add(file, *at, f"world.faults: {problem}")
            continue
        out.append(fault_data(fault))
    return out


def with_faults(world: dict, faults: list[Fault], building: Building | None, names: list[str],
                where: tuple[int, int], file: str, command_line: str, d: Diagnostics) -> dict:
    """The world with the command line's faults added, every fault's robot checked against `names`
    (a mistake in the file is reported at `where`, its world: section)."""
    given = []
    for fault in faults:
        if building is not None and (problem := fault_names(fault, building)):
            d.add(command_line, 1, 1, f"--fault {fault.spelled()}: {problem}")
        else:
            given.append(fault_data(fault))
    for fault in [*world.get("faults", []), *given]:
        if fault["robot"] and fault["robot"] not in names:
            d.add(file, *where, f"a {fault['kind']} fault is for robot '{fault['robot']}', which the mission does "
                                f"not have{nearest(fault['robot'], names)}")
    return {**world, "faults": [*world.get("faults", []), *given]} if given else world


def fault_names(fault: Fault, building: Building) -> str:
    """What in a fault names nothing of `building` ('' when all is known)."""
    from hal.sim.faults import check_names

    elevator_doors = building.elevator_doors()
    return check_names(fault, set(building.doors), set(building.elevators), set(building.people),
                       set(building.locations), elevator_doors)


def fault_data(fault: Fault) -> dict:
    """A fault as plain data (JSON, a mission's world), which `hal.backends.sim_config` reads back."""
    return {"kind": fault.kind, "at": fault.at, "robot": fault.robot, "args": dict(fault.args)}


def _players(folder: object, where: tuple[int, int], file: str, d: Diagnostics) -> dict:
    """world.ispy: the I Spy dataset's folder (data://ispy, or relative to the mission file), whose players' words the
    simulated people use for the things made like its objects."""
    from dialog.grounding.dataset import DatasetError
    from dialog.grounding.games import what_players_said

    if not isinstance(folder, str):
        d.add(file, *where, "world.ispy is the I Spy dataset's folder (data://ispy, or a path)")
        return {}
    try:
        path = resolve(folder, Path(file).parent)
    except DataSetError as error:
        (d.add_missing if error.absent else d.add)(file, *where, f"world.ispy: {error}")
        return {}
    try:
        return what_players_said(path)
    except DatasetError as error:
        d.add(file, *where, f"world.ispy: {error}")
        return {}
