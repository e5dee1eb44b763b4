"""The people database of CORPP: roles, payments and registrations (deliberately incomplete), the
rooms people are usually in, the items the robot can bring, and the times of day.

    items: [coffee, sandwich, soda]
    times: [morning, noon, afternoon]
    people:
      alice: {role: prof, paid: true, office: l1_101}
      carol: {role: prof, office: l2_201}       # paid: unknown
    facts: ["-paid(carol)"]                     # more ASP facts, if need be

Read with the same YAML reader as buildings and missions, so a mistake names the file and line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from world.diagnostics import Diagnostics, nearest
from world.yaml_source import YList, YMap, load_yaml

DEFAULT = Path(__file__).parent / "data" / "people.yaml"
ROLES = ("prof", "student", "staff")
PERSON_KEYS = ("role", "paid", "registered", "office")
TOP_KEYS = ("items", "times", "people", "facts")


@dataclass(frozen=True)
class Person:
    name: str
    role: str
    office: str
    paid: bool | None = None  # None: nobody knows
    registered: bool | None = None


@dataclass(frozen=True)
class PeopleDB:
    items: tuple[str, ...]
    times: tuple[str, ...]
    people: tuple[Person, ...]
    facts: tuple[str, ...] = ()
    source: str = ""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.people)

    @property
    def rooms(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(p.office for p in self.people))

    def person(self, name: str) -> Person:
        for p in self.people:
            if p.name == name:
                return p
        raise KeyError(f"{self.source}: no person '{name}' in the database{nearest(name, self.names)}")


@dataclass
class _Reader:
    file: str
    d: Diagnostics = field(default_factory=Diagnostics)

    def words(self, data: YMap, key: str) -> tuple[str, ...]:
        value = data.get(key)
        if not isinstance(value, YList) or not value or not all(isinstance(v, str) for v in value):
            self.d.add(self.file, *data.where(key) if key in data else data.pos, f"{key} must be a list of names")
            return ()
        return tuple(value)


def load_people(path: str | Path = DEFAULT, rooms: set[str] | None = None) -> PeopleDB:
    """Read and check a people database; raise LoadError naming file and line. `rooms`: the building's
    locations, to check offices against."""
    file = str(path)
    data = load_yaml(Path(path))
    r = _Reader(file)
    if not isinstance(data, YMap):
        r.d.add(file, 1, 1, "a people database is a mapping with items:, times: and people:")
        r.d.raise_if_any()
    for key in data:
        if key not in TOP_KEYS:
            r.d.add(file, *data.key_pos[key], f"unknown key '{key}'{nearest(str(key), TOP_KEYS)}")
    items, times = r.words(data, "items"), r.words(data, "times")
    people = []
    raw = data.get("people")
    if not isinstance(raw, YMap) or not raw:
        where = data.where("people") if "people" in data else data.pos
        r.d.add(file, *where, "people must map names to {role, office, ...}")
        raw = YMap()
    for name, entry in raw.items():
        where = raw.where(name)
        if not isinstance(entry, YMap):
            r.d.add(file, *where, f"person '{name}' must be {{role, office, paid, registered}}")
            continue
        for key in entry:
            if key not in PERSON_KEYS:
                r.d.add(file, *entry.key_pos[key], f"person '{name}' has no '{key}'{nearest(str(key), PERSON_KEYS)}")
        role, office = entry.get("role"), entry.get("office")
        if role not in ROLES:
            r.d.add(file, *(entry.where("role") if "role" in entry else where),
                    f"person '{name}': role must be one of {', '.join(ROLES)}{nearest(str(role), ROLES)}")
        if not isinstance(office, str):
            r.d.add(file, *where, f"person '{name}' needs an office")
        elif rooms is not None and office not in rooms:
            r.d.add(file, *entry.where("office"), f"person '{name}': no location '{office}'{nearest(office, rooms)}")
        flags = {}
        for key in ("paid", "registered"):
            if key in entry and not isinstance(entry[key], bool):
                r.d.add(file, *entry.where(key), f"person '{name}': {key} is true or false (leave it out if unknown)")
            flags[key] = entry.get(key)
        people.append(Person(str(name), str(role), str(office), flags["paid"], flags["registered"]))
    facts = tuple(data.get("facts") or ())
    r.d.raise_if_any()
    return PeopleDB(items, times, tuple(people), facts, file)
