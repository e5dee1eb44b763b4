"""The keyword matcher: the strongest simple baseline for a command typed against a building, the one
bench/language.py's corpus figures stand beside. It finds the building's words in the command, in
order: people by name, full name's parts, nickname or a title only one person has (and a person's
office where they are named with a room word or possessive); rooms by their own names (numbers) or
by a kind only one room has ("the kitchen"); items by an alias only one item has. No grammar, no
relations, no spelling mistakes forgiven.

    KeywordMatcher(building).match("bring Walter the pineapple", "bring")
        -> Guess(person="walter", item="oidx_4", ...)
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from dialog.language.words import normalize
from world.building import Building

ROOM_WORDS = {"office", "room", "desk", "place", "'s"}  # after a name: the person's office
TO = {"to", "into", "toward", "towards"}
IN = {"in", "at", "inside", "on"}  # where it goes, when no room comes after "to"
FROM = {"from", "out", "of"}
SKIPPED = {"the", "a", "an", "my", "his", "her", "their", "our", "your", "this", "that", "dr", "room", "office"}


@dataclass(frozen=True)
class Guess:
    """What the matcher takes a command to say, in the building's names (None: nothing found)."""

    location: str | None = None  # walk: the room; move: where the item goes
    person: str | None = None
    item: str | None = None
    source: str | None = None


@dataclass(frozen=True)
class Mention:
    at: int  # the word's position in the command
    kind: str  # person | room | item
    name: str
    before: str  # the word before it


class KeywordMatcher:
    """The building's unambiguous words, looked for in a command."""

    def __init__(self, building: Building):
        self.building = building
        self.words: dict[tuple[str, ...], set[tuple[str, str]]] = defaultdict(set)
        for person in building.people.values():
            for word in [person.name, person.full_name, *person.full_name.split(), *person.nicknames]:
                self._add(word, "person", person.name)
            if person.title:
                self._add(person.title.removeprefix("the ").rstrip("."), "person", person.name)
        for location in building.locations.values():
            for word in location.names:
                self._add(word, "room", location.name)
            if location.is_room and location.kind != "room":
                self._add(location.kind, "room", location.name)
                self._add(location.kind.split()[0], "room", location.name)  # "the printer", "the conference"
        for item in building.items.values():
            for word in [item.name, *item.aliases]:
                self._add(word, "item", item.name)
        # Only a word that names one thing is a keyword ("dr" names three people, "lab" four rooms).
        self.words = {w: names for w, names in self.words.items() if len(names) == 1}
        self.longest = max((len(w) for w in self.words), default=1)

    def _add(self, text: str, kind: str, name: str) -> None:
        words = tuple(normalize(text).split())
        if words:
            self.words[words].add((kind, name))

    def mentions(self, text: str) -> list[Mention]:
        """The building's keywords in `text`, in order, the longest first where they overlap."""
        words = normalize(text).split()
        found, i = [], 0
        while i < len(words):
            for n in range(min(self.longest, len(words) - i), 0, -1):
                key = tuple(words[i:i + n])
                if key in self.words:
                    (kind, name), = self.words[key]
                    found.append(Mention(i, kind, name, _before(words, i)))
                    after = i + n < len(words) and words[i + n] in ROOM_WORDS
                    before = i and (words[i - 1] in ROOM_WORDS or words[i - 1] == "of" and i > 1 and
                                    words[i - 2] in ROOM_WORDS)  # "office S", "the office of Robert"
                    if kind == "person" and (after or before):
                        office = self.building.people[name].office
                        found.append(Mention(i, "room", office, _before(words, i)))
                    i += n
                    break
            else:
                i += 1
        return found

    def match(self, text: str, action: str) -> Guess:
        """What `text` says for a task of `action` (walk, bring, move): the first keyword of each kind
        (a move's rooms: after "from" the source, after "to" where it goes, else in the order said)."""
        found = self.mentions(text)
        people = [m.name for m in found if m.kind == "person"]
        items = [m.name for m in found if m.kind == "item"]
        rooms = [m for m in found if m.kind == "room"]
        if action == "move":  # a move is between rooms: "take it to Walter" is to his office
            named = {m.at for m in rooms}
            rooms = sorted(rooms + [Mention(m.at, "room", self.building.people[m.name].office, m.before)
                                    for m in found if m.kind == "person" and m.at not in named], key=lambda m: m.at)
        if action == "walk":
            location = rooms[0].name if rooms else None
            if location is None and people:  # "go to walter": where walter is
                location = self.building.people[people[0]].office
            return Guess(location=location)
        if action == "bring":
            return Guess(person=people[0] if people else None, item=items[0] if items else None)
        source = next((m.name for m in rooms if m.before in FROM), None)
        goal = next((m.name for m in rooms if m.before in TO and m.name != source), None) or \
            next((m.name for m in rooms if m.before in IN and m.name != source), None)
        rest = [m.name for m in rooms if m.name not in (source, goal)]
        if source is None and rest:
            source = rest.pop(0)
        if goal is None and rest:
            goal = rest.pop(0)
        return Guess(location=goal, item=items[0] if items else None, source=source)


def _before(words: list[str], i: int) -> str:
    """The word that says what a mention is for: the one before it, past determiners and titles."""
    j = i - 1
    while j >= 0 and words[j] in SKIPPED:
        j -= 1
    return words[j] if j >= 0 else ""
