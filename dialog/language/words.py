"""The words of a building: what its rooms, people, items and things are called, as lexicon entries,
and the table from the parser's constants back to the building's names.

A room is named by its own names ("robotics lab", "3414") and by its kind ("the lab", "the printer
[room]"); a person by every way people write their name and by their title (dialog/language/names.py);
an item by its name and aliases; a thing (the printer) by its name without the floor's `oN_` prefix
(then "the printer" is the thing, not a printer room). Possessives
("alice's office") come from the grammar, over the `owns` facts of world.building's offices.
Multi-word names are one token, joined by `_` (`tokens` joins them in what people type).
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

from dialog.language.names import name_phrases, titles_of
from world.building import KINDS, ROOM_KINDS, Building
from world.spoken import thing_words

PERSON, PLACE, ITEM, THING, FLOOR = "person", "place", "item", "thing", "floor"


@dataclass(frozen=True)
class Entry:
    """One lexicon entry: a word (multi-word joined by `_`), its CCG category and its meaning."""

    word: str
    category: str
    meaning: str
    source: str = "grammar"  # grammar | building | learned

    @property
    def key(self) -> str:
        """The entry's feature name for the parser's weights."""
        return f"{self.word} := {self.category} : {self.meaning}"


@dataclass
class Symbols:
    """The parser's constants for a building's names, both ways, and what kind of thing each is."""

    to_name: dict[str, str]  # constant -> building name
    kind: dict[str, str]  # constant -> PERSON | PLACE | ITEM | THING | FLOOR
    to_constant: dict[str, str]  # building name -> constant

    def add(self, name: str, kind: str, prefix: str) -> str:
        constant = f"{prefix}_{re.sub(r'[^a-z0-9]+', '_', name.lower()).strip('_')}"
        while constant in self.to_name and self.to_name[constant] != name:
            constant += "_"
        self.to_name[constant], self.kind[constant], self.to_constant[name] = name, kind, constant
        return constant


def normalize(text: str) -> str:
    """Lower case, accents dropped, possessives split off ("alice's" -> "alice 's"), punctuation gone."""
    text = text.replace("\u2019", "'").replace("\u2018", "'")  # typographic apostrophes: "alice’s"
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii").lower()
    text = re.sub(r"\b(\d)\.(\d{3}[a-z]?)\b", r"\1\2", text)  # GDC's room 3.414b is 3414b
    text = re.sub(r"(\w)'s\b", r"\1 's", text)
    text = re.sub(r"(\w)s'(?=\s|$)", r"\1s 's", text)
    return " ".join(re.sub(r"[^a-z0-9' ]+", " ", text).split())


def phrase(words: str) -> str:
    """A name as one token: "Robotics Lab" -> "robotics_lab"."""
    return "_".join(normalize(words).replace(" 's", "s").split())


def tokens(text: str, multiword: set[str], longest: int = 4) -> list[str]:
    """The text's tokens, joining the lexicon's multi-word phrases (longest match first)."""
    return join(normalize(text).split(), multiword, longest)


def join(words: list[str], multiword: set[str], longest: int = 4) -> list[str]:
    """The words with the lexicon's multi-word phrases among them joined (longest match first)."""
    out: list[str] = []
    i = 0
    while i < len(words):
        for n in range(min(longest, len(words) - i), 1, -1):
            joined = "_".join(words[i:i + n])
            if joined in multiword:
                out.append(joined)
                i += n
                break
        else:
            out.append(words[i])
            i += 1
    return out


def building_words(building: Building) -> tuple[list[Entry], Symbols]:
    """Lexicon entries for everything in `building` people may name, and the constants' table."""
    symbols = Symbols({}, {}, {})
    entries: list[Entry] = []

    def name(word: str, constant: str) -> None:
        if phrase(word):
            entries.append(Entry(phrase(word), "NP", constant, "building"))

    for person in building.people.values():
        c = symbols.add(person.name, PERSON, "p")
        for word in name_phrases(person):
            name(word, c)
        for title in titles_of(person):
            entries.append(Entry(phrase(title), "N", rf"\x.titled(x,{c})", "building"))
    for item in building.items.values():
        c = symbols.add(item.name, ITEM, "i")
        for word in [item.name, *item.aliases]:
            name(word, c)
    kinds: set[str] = set(KINDS)  # the format's words for rooms, whether or not this building has each
    for location in building.locations.values():
        c = symbols.add(location.name, PLACE, "l")
        for word in location.names or _numbers(location.name):
            name(word, c)
        kinds.add(location.kind)
    things = {thing_word(t) for t in building.objects}
    present = {location.kind for location in building.locations.values()}
    for kind in sorted(kinds):
        predicate = phrase(kind)
        short = predicate.removesuffix("_room")  # "the printer", "conference": the room, if no thing is called so
        for word in [predicate] + ([short] if short != predicate and kind in present and short not in things else []):
            entries.append(Entry(word, "N", rf"\x.{predicate}(x)", "building"))
            entries.append(Entry(word + "s", "N", rf"\x.{predicate}(x)", "building"))  # "one of the labs"
        entries.append(Entry(predicate, "NP/NP", r"\x.x", "building"))  # "office 103"
        if kind in ROOM_KINDS:  # "office B" on a plan that marks each office with its owner's initial
            entries.append(Entry(predicate, "NP/NP", rf"\x.the(\y.({predicate}(y) & owns(x,y)))", "building"))
    for thing in building.objects.values():
        symbols.add(thing.name, THING, "t")
        entries.append(Entry(thing_word(thing.name), "N", rf"\x.is_thing(x,{thing_kind(thing.name)})", "building"))
    for floor in building.floors:
        c = symbols.add(floor, FLOOR, "f")
        for word in (f"floor {floor}", f"{floor} floor", f"level {floor}"):
            name(word, c)
    return entries, symbols


def _numbers(location_name: str) -> list[str]:
    """A BWI map's room, which has no names, by the number its id says: l3_414b is 414b and 3414b
    (and "3.414b", as GDC writes it: normalize joins a floor's dot)."""
    numbered = re.fullmatch(r"l(\d+)_(\d+[a-z]?)", location_name)
    return [numbered[2], numbered[1] + numbered[2]] if numbered else []


def thing_word(thing_name: str) -> str:
    """What a thing is called: its name without the floor's prefix (o1_coffee_machine -> coffee_machine)."""
    return phrase(thing_words(thing_name))


def thing_kind(thing_name: str) -> str:
    """The constant for what a thing is, as the `is_thing` facts say it (o1_printer -> k_printer)."""
    return "k_" + thing_word(thing_name)
