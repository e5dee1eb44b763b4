"""A person's name as people write it: the building's full name read apart (a title before it, a
nickname in quotes inside it, a title after a comma) and every way of putting its parts together.

    Robert "Bob" Brown      -> given robert, family brown, nickname bob
    Dr. Sybil Smalt         -> honorific dr: "dr smalt", "doctor sybil smalt", "the doctor"
    Walter Ward, Supervisor -> title supervisor: "the supervisor", "walter ward, supervisor"

People write the given and family names in either order ("Brown, Robert"), the family name alone
("bring smalt the wipes"), a nickname for the given name ("bob brown"), a courtesy title before the
family name ("Mr. Brown", "Dr. Nagel"), and the title before or after the name. Possessives
("Nagel's office", "Dr. Smalt's") come from the grammar over these names.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from world.building import Person

# What a written honorific is also said as ("Dr." is "doctor"), and the title it gives ("the doctor").
HONORIFICS = {"dr": ("dr", "doctor"), "doctor": ("dr", "doctor"), "prof": ("prof", "professor"),
              "professor": ("prof", "professor"), "mr": ("mr",), "mrs": ("mrs",), "ms": ("ms",),
              "miss": ("miss",), "mx": ("mx",)}
TITLED = {"dr": "doctor", "doctor": "doctor", "prof": "professor", "professor": "professor"}
COURTESY = ("mr", "mrs", "ms", "miss", "mx")  # before anyone's family name: we do not know who is which
# A nickname inside a full name: in double quotes, in single quotes that stand apart from the words
# (not O'Brien's), or in parentheses.
_NICKNAME = re.compile(r"[\"“”]([^\"“”]+)[\"“”]|(?:(?<=\s)|^)['‘’]([^'‘’]+)['‘’](?=\s|$)|\(([^()]+)\)")


@dataclass
class WrittenName:
    """The parts of a person's name."""

    given: str = ""
    family: str = ""
    middle: list[str] = field(default_factory=list)
    nicknames: list[str] = field(default_factory=list)
    honorific: str = ""  # "dr", as written without its dot
    titles: list[str] = field(default_factory=list)  # "supervisor", "the secretary"


def read_name(person: Person) -> WrittenName:
    """The parts of `person`'s full name, with their nicknames and title."""
    text = person.full_name.strip()
    name = WrittenName(nicknames=[n for n in person.nicknames if n.strip()])
    if person.title.strip():
        name.titles.append(person.title.strip())
    for match in _NICKNAME.finditer(text):
        name.nicknames.append(next(g for g in match.groups() if g).strip())
    text = _NICKNAME.sub(" ", text)
    if "," in text:  # "Walter Ward, Supervisor"; but "Brown, Robert" names the family first
        before, after = (part.strip() for part in text.split(",", 1))
        if len(_words(before)) == 1 and _words(after):
            before = f"{after} {before}"
        elif _words(after):
            name.titles.append(after)
        text = before
    words = _words(text)
    if words and words[0] in HONORIFICS:
        name.honorific, words = words[0], words[1:]
    for title in list(name.titles):  # title: Dr. is the honorific of "Dr. Sybil Smalt"
        if not name.honorific and len(_words(title)) == 1 and _words(title)[0] in HONORIFICS:
            name.honorific = _words(title)[0]
            name.titles.remove(title)
    if words:
        name.given, name.family, name.middle = words[0], (words[-1] if len(words) > 1 else ""), words[1:-1]
    name.titles = [t for t in name.titles if _words(t)]
    return name


def name_phrases(person: Person) -> list[str]:
    """Every way people write `person`'s name (lower case, words apart), the building's own name first."""
    name = read_name(person)
    firsts = [w for w in [name.given, *(_join(n) for n in name.nicknames)] if w]
    phrases = [_join(person.name), _join(person.full_name), *firsts]
    titles = [_bare(t) for t in name.titles]
    if name.family:
        phrases.append(name.family)
        full = [" ".join([first, *name.middle, name.family]) for first in firsts]
        full += [f"{first} {name.family}" for first in firsts]
        if name.given:
            full += [f"{name.given} {nick} {name.family}" for nick in firsts[1:]]  # Robert Bob Brown
        phrases += full + [f"{name.family} {first}" for first in firsts]  # "Brown, Robert"
        for said in HONORIFICS.get(name.honorific, ()) or COURTESY:
            phrases += [f"{said} {name.family}", f"{said} {name.given} {name.family}"]
        phrases += [f"{t} {rest}" for t in titles for rest in [name.family, *full]]  # "Supervisor Ward"
        phrases += [f"{rest} {t}" for t in titles for rest in full]  # "Walter Ward, Supervisor"
    if name.honorific and name.given:  # "Dr. Nancy"
        phrases += [f"{h} {name.given}" for h in HONORIFICS[name.honorific]]
    return list(dict.fromkeys(p for p in phrases if p))


def family_after(person: Person) -> tuple[set[str], str]:
    """The words a family name follows (given name, nicknames, honorific) and the family name:
    after "Dr. Nancy", "Negal" is likelier Nagel than a word of its own."""
    name = read_name(person)
    if not name.family:
        return set(), ""
    before = {name.given, *(_join(n) for n in name.nicknames), *HONORIFICS.get(name.honorific, ())}
    return {w for w in before if w and " " not in w}, name.family


def titles_of(person: Person) -> list[str]:
    """What `person` is called as one of a kind: "the secretary", "the supervisor", "the doctor"."""
    name = read_name(person)
    titles = [_bare(t) for t in name.titles]
    if name.honorific in TITLED:
        titles.append(TITLED[name.honorific])
    return list(dict.fromkeys(t for t in titles if t))


def _words(text: str) -> list[str]:
    return re.sub(r"[^a-z0-9' -]+", " ", text.lower().replace(".", " ")).split()


def _bare(title: str) -> str:
    """A title without its article: "the secretary" -> "secretary"."""
    return re.sub(r"^(the|a|an)\s+", "", _join(title))


def _join(text: str) -> str:
    return " ".join(_words(text))
