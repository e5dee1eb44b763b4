"""A lexicon: the grammar's words, the building's words and the learned ones, as one nltk.ccg lexicon.

The grammar (grammar.ccg, and floorplan.py's words for where places are) says how commands are put
together; `building_words` adds the names of the building's rooms, people, items and things;
learning adds what conversations taught. Learned
entries that name something the building does not have are left out (a lexicon learned in one
building may be used in another). Its speller (dialog/language/spelling.py) mends typed words into
these words and no others.
"""

from __future__ import annotations

import functools
import re
from collections import defaultdict
from functools import cached_property
from pathlib import Path

from nltk.ccg import lexicon as ccg_lexicon
from nltk.ccg.lexicon import Token
from nltk.sem.logic import Expression

from dialog.language.floorplan import floorplan_entries
from dialog.language.names import family_after
from dialog.language.spelling import Speller
from dialog.language.words import PERSON, Entry, Symbols, building_words, phrase
from world.building import ROOM_KINDS, Building

GRAMMAR = Path(__file__).with_name("grammar.ccg")
_LINE = re.compile(r"^(\S+)\s*=>\s*(.+?)\s*\{(.*)\}\s*$")


def grammar_entries(path: Path = GRAMMAR) -> tuple[str, list[Entry]]:
    """The grammar file's primitives line and its entries."""
    primitives, entries = "", []
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith(":-"):
            primitives = line
            continue
        match = _LINE.match(line)
        if match is None:
            raise ValueError(f"{path}: not an entry: {line}")
        entries.append(Entry(match[1], match[2].strip(), match[3].strip()))
    return primitives, entries


class Lexicon:
    """Every entry the parser may use in one building."""

    def __init__(self, building: Building, learned: list[Entry] | None = None):
        self.building = building
        self.primitives, grammar = grammar_entries()
        grammar += floorplan_entries()
        words, self.symbols = building_words(building)
        kept = [e for e in (learned or []) if _names_only(e.meaning, self.symbols)]
        self.entries: list[Entry] = list(dict.fromkeys(grammar + words + kept))

    @cached_property
    def ccg(self) -> ccg_lexicon.CCGLexicon:
        primitives = tuple(p.strip() for p in self.primitives.removeprefix(":-").split(","))
        entries: dict[str, list[Token]] = defaultdict(list)
        for e in self.entries:
            category, meaning = _parsed(e.category, e.meaning, primitives)
            entries[e.word].append(Token(e.word, category, meaning))
        return ccg_lexicon.CCGLexicon(primitives[0], list(primitives), {}, entries)

    @cached_property
    def words(self) -> set[str]:
        return {e.word for e in self.entries}

    @cached_property
    def multiword(self) -> set[str]:
        return {w for w in self.words if "_" in w}

    @cached_property
    def people(self) -> set[str]:
        """The words (multi-word ones too) that name a person."""
        return {e.word for e in self.entries if e.category == "NP" and self.symbols.kind.get(e.meaning) == PERSON}

    @cached_property
    def rooms(self) -> set[str]:
        """The words for a kind of room ("office", "conference_room"), that a person may own."""
        return {phrase(kind) for kind in ROOM_KINDS} | {"room"}

    @cached_property
    def speller(self) -> Speller:
        """Mends typed words into this lexicon's words: each word of its phrases ("conference" of
        conference_room) is a word people may misspell; people's names take a possessive "s"."""
        families: dict[str, set[str]] = {}
        for person in self.building.people.values():
            before, family = family_after(person)
            for word in before:
                families.setdefault(word, set()).add(family)
        return Speller({part for w in self.words for part in w.split("_")}, {w for w in self.people if "_" not in w},
                       families)

    def knows(self, word: str) -> bool:
        return word in self.words

    @cached_property
    def categories(self) -> dict[str, set[str]]:
        """Each known word's categories, as the entries write them."""
        return {word: {e.category for e in entries} for word, entries in self._by_word.items()}

    def entries_of(self, word: str) -> list[Entry]:
        return self._by_word.get(word, [])

    @cached_property
    def _by_word(self) -> dict[str, list[Entry]]:
        out: dict[str, list[Entry]] = defaultdict(list)
        for e in self.entries:
            out[e.word].append(e)
        return dict(out)


@functools.lru_cache(maxsize=8192)
def _parsed(category: str, meaning: str, primitives: tuple[str, ...]) -> tuple[object, Expression]:
    """An entry's category and meaning as nltk's objects, parsed once per process: every lexicon shares
    the grammar's and the floor plan's hundreds of entries (nltk.ccg.lexicon.fromstring's parsing)."""
    parsed, _ = ccg_lexicon.augParseCategory(category, set(primitives), {})
    return parsed, Expression.fromstring(meaning)


def _names_only(meaning: str, symbols: Symbols) -> bool:
    """Whether every building constant (p_, l_, i_, t_, f_ ...) in a meaning is this building's."""
    return all(c in symbols.to_name for c in re.findall(r"\b[plitf]_[a-z0-9_]+", meaning))


def verb_entries(action: str) -> list[Entry]:
    """The grammar's entries for the verbs of `action` (bring: its two frames), for a learned synonym."""
    _, entries = grammar_entries()
    seen, verbs = set(), []
    for e in entries:
        verb = e.category.lstrip("(").startswith("S/") and f".{action}(" in e.meaning
        if verb and (e.category, e.meaning) not in seen:
            seen.add((e.category, e.meaning))
            verbs.append(e)
    return verbs
