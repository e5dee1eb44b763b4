"""The knowledge base: what the robot believes now, as fluents of the planning domain, and what it
knows about people and items that does not change while it acts.

Fluents are ASP terms as text, in clingo's own spelling (`loc(l1_lab)`, `inside(alice,o1)`,
`open(d1)`, `battery(8)`); `world.facts.term` spells a building name. The planner reads the
knowledge base as facts and writes the state back after each accepted update.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from world.building import Building
from world.facts import atom, term
from world.storage import load_learned, save_json

BATTERY_LEVELS = 100  # battery(L): percent; each move drains one
# seconds "not there" holds for someone who walks about (a route in the building): long enough not to
# look in the same room again at once, short enough to look again once they may have come back. Only the
# places on their route fade: off it, "not there" holds.
FADE = 120.0


@dataclass
class KnowledgeBase:
    state: set[str]
    passto: set[tuple[str, str]] = field(default_factory=set)  # (giver, receiver) of mail
    notinside: set[tuple[str, str]] = field(default_factory=set)  # (person, place) found not there
    told: dict[tuple[str, str], str] = field(default_factory=dict)  # (person, place) -> who said they were there
    item_at: set[tuple[str, str]] = field(default_factory=set)  # (item, location) where to get it
    items: set[str] = field(default_factory=set)  # items known besides those in item_at (carried ones)
    locked: set[str] = field(default_factory=set)  # doors nobody can open
    battery_max: int = BATTERY_LEVELS
    learned: dict[str, float] = field(default_factory=dict)  # measured seconds by action (world.facts keys)
    moving: dict[str, set[str]] = field(default_factory=dict)  # who walks about -> the places of their route
    ruled_out_at: dict[tuple[str, str], float] = field(default_factory=dict)  # (person, place) -> when, for `moving`

    @classmethod
    def from_building(cls, building: Building, robot_location: str, battery: int | None = None,
                      unknown: tuple[str, ...] = (), near: str | None = None) -> KnowledgeBase:
        """What a robot told about `building` believes: doors as designed, people where they usually are
        (except those in `unknown`), itself in `robot_location` (`near` an object) with a full battery."""
        elevator_doors = building.elevator_doors()
        state = {atom("loc", term(robot_location)), atom("battery", str(BATTERY_LEVELS if battery is None
                                                                        else battery))}
        if near is not None:
            state.add(atom("near", term(near)))
        state |= {atom("open", term(d.name)) for d in building.doors.values()
                  if d.open_by_default and d.name not in elevator_doors}
        # Colleagues know where each other are (the robot learns otherwise when it asks).
        state |= {atom("knows", term(p), atom("ploc", term(o))) for p in building.people for o in building.people
                  if p != o}
        for person in building.people.values():
            if person.name not in unknown:
                state.add(atom("inside", term(person.name), term(person.location or person.office)))
        return cls(state, moving={p.name: set(p.route) for p in building.people.values() if p.route})

    # -- questions -----------------------------------------------------------------------------

    def holds(self, fluent: str) -> bool:
        return fluent in self.state

    def location(self) -> str | None:
        return self._argument("loc")

    def forget(self, *names: str) -> None:
        """Drop every fluent `name(...)` of these names: what holds only for the errand at hand
        (`unattended`, `impassable`)."""
        self.state = {f for f in self.state if not f.startswith(tuple(name + "(" for name in names))}

    def battery(self) -> int | None:
        level = self._argument("battery")
        return None if level is None else int(level)

    def where_is(self, person: str) -> str | None:
        prefix = f"inside({term(person)},"
        for fluent in self.state:
            if fluent.startswith(prefix):
                return fluent[len(prefix):-1].strip('"')
        return None

    def _argument(self, name: str) -> str | None:
        for fluent in self.state:
            if fluent.startswith(name + "("):
                return fluent[len(name) + 1:-1].strip('"')
        return None

    # -- where people are not ---------------------------------------------------------------------

    def rule_out(self, person: str, place: str, now: float) -> None:
        """`person` was looked for in `place` at `now` and is not there."""
        self.notinside.add((person, place))
        if self._fades(person, place):
            self.ruled_out_at[(person, place)] = now

    def _fades(self, person: str, place: str) -> bool:
        return place in self.moving.get(person, ())

    def fade(self, now: float) -> list[tuple[str, str]]:
        """Forget where someone who walks about was not, on their route, FADE seconds after looking:
        they may have come back. A "not there" with no time (from a journal: its clock was another
        run's) starts fading now. Returns the (person, place) pairs forgotten."""
        stale = sorted(k for k in self.notinside
                       if self._fades(*k) and now - self.ruled_out_at.setdefault(k, now) >= FADE - 1e-9)
        for key in stale:
            self.notinside.discard(key)
            del self.ruled_out_at[key]
        return stale

    # -- as facts ------------------------------------------------------------------------------

    def facts(self) -> list[str]:
        facts = [atom("init", f) for f in sorted(self.state)]
        facts += [atom("passto", term(a), term(b)) for a, b in sorted(self.passto)]
        facts += [atom("notinside", term(p), term(r)) for p, r in sorted(self.notinside)]
        facts += [atom("on_route", term(p), term(r)) for p in sorted(self.moving) for r in sorted(self.moving[p])]
        facts += [atom("item", term(i)) for i in sorted(self.items | {i for i, _ in self.item_at})]
        facts += [atom("item_at", term(i), term(r)) for i, r in sorted(self.item_at)]
        facts += [atom("locked", term(d)) for d in sorted(self.locked)]
        facts += [atom("battery_max", str(self.battery_max)), f"level(0..{self.battery_max})"]
        return facts

    # -- learned costs, kept across runs ---------------------------------------------------------

    def save_costs(self, path: str | Path) -> None:
        save_json(path, self.learned)

    def load_costs(self, path: str | Path) -> None:
        self.learned.update({str(k): float(v) for k, v in load_learned(path, "learned costs").items()})
