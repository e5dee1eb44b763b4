"""How the robot names the building's things to people: the words people use, never internal ids.

A thing on a table (`o1_red_water_bottle`) is "the red water bottle": its name without the floor's
`oN_` prefix. A place is its first own name ("the robotics lab", "ann's office"), a number said with
its kind ("office 101"; a BWI map's `l3_414b` is "room 414b"), or its kind ("the corridor"). A door is
named by the rooms it joins ("the door to office 201", "the door between office 101 and the lab").
People and items are called what the building calls them ("alice", "coffee").
"""

from __future__ import annotations

import re

from world.building import Building, Door, Location

THING_PREFIX = re.compile(r"^o\d+_")
PLACE_PREFIX = re.compile(r"^l\d+_")
NUMBERED = re.compile(r"^\d+[a-z]?$", re.IGNORECASE)  # "101", "414b": said after the room's kind
ID = re.compile(r"\b[A-Za-z][A-Za-z0-9]*_[A-Za-z0-9_]+\b")  # what an internal name looks like in a text


def thing_words(name: str) -> str:
    """A thing's name in words: o1_red_water_bottle -> 'red water bottle'."""
    return THING_PREFIX.sub("", name).replace("_", " ")


def spoken_name(building: Building | None, name: str, article: bool = True) -> str:
    """What people call `name` (an object, a place, a door, a person or an item of `building`).
    `article=False` leaves out a leading "the", for sentences that bring their own ("your ...")."""
    if building is not None and name in building.locations:
        said = place_name(building.locations[name])
    elif building is not None and name in building.doors:
        said = door_name(building, building.doors[name])
    elif (building is not None and name in building.objects) or THING_PREFIX.match(name):
        said = f"the {thing_words(name)}"
    else:
        return name  # a person or an item: its name is the word people use
    return said if article else re.sub(r"^the ", "", said)


def place_name(location: Location) -> str:
    """'office 101', 'the robotics lab', "ann's office", 'room 414b', 'the corridor'."""
    own = location.names[0] if location.names else PLACE_PREFIX.sub("", location.name)
    if NUMBERED.match(own):
        return f"{location.kind} {own}"
    if location.names:
        return own if "'" in own else f"the {own}"  # "ann's office" takes no article
    # what the id says besides the kind ("elev_east": the east elevator), so three cabs are three names
    rest = [w for w in own.split("_") if w and not location.kind.startswith(w)]
    return f"the {' '.join(rest)} {location.kind}" if rest else f"the {location.kind}"


def door_name(building: Building, door: Door) -> str:
    """A door by the rooms it joins: to the one room beside a corridor, or between two rooms."""
    sides = [building.locations[s] for s in door.locations if s in building.locations]
    rooms = [s for s in sides if s.is_room]
    if len(rooms) == 1:
        return f"the door to {place_name(rooms[0])}"
    if any(s.kind == "elevator" for s in sides):
        return "the elevator door"
    joined = rooms if len(rooms) == 2 else sides
    if len(joined) == 2:
        return f"the door between {place_name(joined[0])} and {place_name(joined[1])}"
    return f"door {door.name}"


def in_words(building: Building | None, text: str) -> str:
    """`text` with every internal name of the building in it said as people say it ("I am taking the
    o1_mug to ann" -> "I am taking the mug to ann"): texts written with a tree's parameters in them."""
    if building is None:
        return text

    def said(match: re.Match[str]) -> str:
        name = match.group(0)
        if name not in building.objects and name not in building.locations and name not in building.doors:
            return name
        before = text[:match.start()]
        return spoken_name(building, name, article=not re.search(r"\b(the|your|my|a|an)\s+$", before, re.I))

    return ID.sub(said, text)
