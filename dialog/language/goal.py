"""A goal someone asked for, as plain data: what the parser grounds to, the agent confirms and a
mission plans for. It imports nothing heavy, so skills can name it without loading the parser."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Goal:
    """What someone asked for, in the building's names."""

    action: str  # walk | bring | search
    location: str | None = None
    item: str | None = None
    person: str | None = None

    def as_dict(self) -> dict:
        return {"action": self.action, "location": self.location, "item": self.item, "person": self.person}
