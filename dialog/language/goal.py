"""A goal someone asked for, as plain data: what the parser grounds to, the agent confirms and a
mission plans for. It imports nothing heavy, so skills can name it without loading the parser."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Goal:
    """What someone asked for, in the building's names. A move takes `item` from the room `source`
    to the room `location` (with `person` when it was said as someone's: "to alice")."""

    action: str  # walk | bring | search | move
    location: str | None = None
    item: str | None = None
    person: str | None = None
    source: str | None = None

    def as_dict(self) -> dict:
        return {"action": self.action, "location": self.location, "item": self.item, "person": self.person,
                "source": self.source}

    def slots(self) -> dict[str, str]:
        """The parts a dialog asks for, filled: location, item, person, a delivery's recipient (its
        person, else its place), a move's source and destination (its person, else its room)."""
        if self.action == "walk":
            return {"location": self.location} if self.location else {}
        if self.action == "search":
            return {k: v for k, v in (("person", self.person), ("location", self.location)) if v}
        out = {"item": self.item} if self.item else {}
        if self.action == "move":
            out |= {k: v for k, v in (("source", self.source), ("destination", self.person or self.location)) if v}
            return out
        if self.person or self.location:
            out["recipient"] = self.person or self.location
        return out
