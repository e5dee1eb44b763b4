"""How the dialog agent says the building's names and a goal back to the person: places as "office 101
on floor 1", items known by an id with the word they go by ("oidx_5 (a can)"), a goal as what the robot
will do ("bring coffee to bob"), and a list of choices for "Which do you mean".
"""

from __future__ import annotations

from dialog.language.goal import Goal
from world.building import Building
from world.spoken import place_name


def place(building: Building, name: str | None) -> str:
    """A place with its floor; "somewhere" for none."""
    if name is None:
        return "somewhere"
    location = building.locations.get(name)
    if location is None:
        return name
    return f"{place_name(location)} on floor {location.floor}"


def item(building: Building, name: str | None) -> str | None:
    """An item as people can tell it: an id ("oidx_5", a sensed object's) with the word it goes by."""
    known = building.items.get(name or "")
    if known is None or not known.aliases or not any(ch.isdigit() or ch == "_" for ch in known.name):
        return name
    return f"{known.name} (a {known.aliases[0]})"


def it(building: Building, name: str | None) -> str:
    """The item of a question: "the coffee", "oidx_5 (a can)", or "it" when none is believed."""
    said = item(building, name)
    return "it" if name is None else said if said != name else f"the {name}"


def name(building: Building, named: str) -> str:
    """Anything the building names: an item, a place, or a person as they are."""
    if named in building.items:
        return item(building, named) or named
    return place(building, named) if named in building.locations else named


def choices(building: Building, names: list[str]) -> str:
    """ "a, b or c"."""
    said = [name(building, n) for n in names]
    return ", ".join(said[:-1]) + " or " + said[-1]


def goal_said(building: Building, goal: Goal | None) -> str:
    """What the robot will do: "go to office 101 on floor 1", "bring coffee to bob"."""
    if goal is None:
        return "do nothing"
    if goal.action == "walk":
        return f"go to {place(building, goal.location)}"
    if goal.action == "search":
        return f"look for {goal.person}"
    thing = item(building, goal.item)
    to = goal.person or place(building, goal.location)
    if goal.action == "move":
        return f"take {thing} from {place(building, goal.source)} to {to}"
    return f"bring {thing} to {to}"
