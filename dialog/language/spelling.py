"""Words people mistype, mended into the building's own words: misspellings by edit distance
("offce" -> office, "Smlat" -> smalt, "Nagle" -> nagel), words run together ("officeof" -> office
of, "drsmalt" -> dr smalt) and possessives without their apostrophe ("smalts office").

Only a word the lexicon does not know is mended, and only into the lexicon's own words (the
grammar's, the building's names, kinds, items and rooms, the learned ones): a word far from all of
them stays unknown. Each mending has a confidence in 0..1 that the parser adds to a parse's score
as its logarithm, as a recognizer's score would be.

The rules, for a misspelling (distances are optimal string alignment: a swap of two letters is one
edit, as "smlat" for "smalt" is one slip of the fingers):
- up to 4 letters: never mended. Almost every short word is one edit from some word of the
  building ("to" from "tom", "a" from "an"); of the 4-letter words one edit from the study's
  words in the first commands of folds 0-2, most were English meant as typed ("then", "than",
  "went", "wall", "mail", "walt": 20 of 21, "nage" the one slip);
- 5 to 8 letters: one edit, and a word of 5 letters keeps its first letter (people seldom
  mistype the first; "wring" is not "bring");
- 9 letters or more: two edits.
The confidence is 1 - edits / the longer word's length ("smlat" -> smalt 0.8, "kitchin" ->
kitchen 0.86). Several words as near: each is a reading of its own (at most ALTERNATIVES).

A typed word that is a word of English ("small", "forward", "water", also "nagle": pocketsphinx's
pronouncing dictionary) is as often meant as typed: the parser mends it only when no reading of the
text without that mending parses ("bring coffee to nagle", but not "go to the small office"), never
into the fragments of a command that does not parse ("take the small bottle" says no Dr. Smalt), and
its confidence is ENGLISH_DOUBT times less. After a given name (below) it is mended all the same.

Words run together are split into the fewest known words of 2 letters or more (confidence 0.9),
never a word of English ("forward" is not "for ward"); a name with an "s" is its possessive (0.95).

Right after a person's given name, nickname or honorific, a word is matched against the family
names that follow it with two edits at any length from 3 letters ("Dr. Nancy Negal", "Nancy Nag"):
the given name says whose name it is. Numbers are never mended: another number is another room.
"""

from __future__ import annotations

import importlib.util
import re
from collections.abc import Collection, Iterable
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

from rapidfuzz import process
from rapidfuzz.distance import OSA, JaroWinkler

MISSPELT, RUN_TOGETHER, POSSESSIVE = "misspelt", "run together", "possessive"
ALTERNATIVES = 3  # readings of one misspelt word at most
RUN_TOGETHER_CONFIDENCE = 0.9  # every part is a known word, but the reader guessed the spaces
POSSESSIVE_CONFIDENCE = 0.95  # a name and an "s": "nagels office"
ENGLISH_DOUBT = 0.3  # a word of English is mended with this times the confidence (a guess: 1 in 3 is a slip)
SHORTEST_SPLIT, SHORTEST_PART, MOST_PARTS = 4, 2, 3  # "goto"; "a" is never a part
FAMILY_EDITS, SHORTEST_FAMILY = 2, 3  # a family name after its given name


@dataclass(frozen=True)
class Correction:
    """One way to read a typed word as the lexicon's words, and how sure that is."""

    typed: str
    words: tuple[str, ...]
    confidence: float
    how: str  # MISSPELT | RUN_TOGETHER | POSSESSIVE
    english: bool = False  # the typed word is a word of English: mended only where a whole parse says so

    def __str__(self) -> str:
        return f"{self.typed} -> {' '.join(self.words)} ({self.how}, {self.confidence:.2f})"


@lru_cache(maxsize=1)
def english_words() -> frozenset[str]:
    """The words of English: the pronouncing dictionary pocketsphinx ships with its model (none
    without pocketsphinx)."""
    spec = importlib.util.find_spec("pocketsphinx")  # its files, without loading its decoder
    folders = list(spec.submodule_search_locations or []) if spec else []
    path = next((p for f in folders if (p := Path(f) / "model" / "en-us" / "cmudict-en-us.dict").is_file()), None)
    if path is None:
        return frozenset()
    return frozenset(re.findall(r"^([^ (\n]+)", path.read_text(encoding="utf-8", errors="replace"), re.M))


def max_edits(length: int) -> int:
    """The edits allowed in a typed word of `length` letters (the rules above)."""
    return 0 if length <= 4 else 1 if length <= 8 else 2


class Speller:
    """Mends unknown words into `vocabulary` (single words); `possessors` are the names of people."""

    def __init__(self, vocabulary: Iterable[str], possessors: Iterable[str] = (),
                 families: dict[str, set[str]] | None = None, english: Collection[str] | None = None):
        self._english = english  # None: pocketsphinx's, read when a word is first mended
        self.known = set(vocabulary)
        self.targets = sorted(w for w in self.known if w.isalpha())  # not numbers, not "'s"
        self.parts = {w for w in self.targets if len(w) >= SHORTEST_PART}
        self.possessors = set(possessors)
        self.families = families or {}  # a given name (or honorific) -> the family names that follow it
        self.mend = lru_cache(maxsize=4096)(self._mend)

    def knows(self, word: str) -> bool:
        return word in self.known

    @property
    def english(self) -> Collection[str]:
        if self._english is None:
            self._english = english_words()
        return self._english

    def _mend(self, word: str, before: str = "") -> tuple[Correction, ...]:
        """The ways to read `word` (typed after `before`) as known words, best first; none if it is
        known or far from all."""
        if word in self.known or not word.isalpha():
            return ()
        family = () if self._possessive(word) else self._family(word, before)
        if family:  # the given name says whose family name it is, a word of English or not ("Dr. Nagle")
            return family
        ways = self._ways(word)
        if ways and word in self.english:  # never split, as "forward" is not "for ward" (walter)
            ways = tuple(replace(way, english=True, confidence=way.confidence * ENGLISH_DOUBT) for way in ways
                         if way.how != RUN_TOGETHER)
        return ways

    def _possessive(self, word: str) -> tuple[Correction, ...]:
        for ending in ("s", "es"):  # "nagels office", "Heidies' office"
            if word.endswith(ending) and word[:-len(ending)] in self.possessors:
                return (Correction(word, (word[:-len(ending)], "'s"), POSSESSIVE_CONFIDENCE, POSSESSIVE),)
        return ()

    def _ways(self, word: str) -> tuple[Correction, ...]:
        possessive = self._possessive(word)
        if possessive:
            return possessive
        split = self._split(word)
        if split:
            return (Correction(word, split, RUN_TOGETHER_CONFIDENCE, RUN_TOGETHER),)
        return self._nearest(word)

    def _nearest(self, word: str) -> tuple[Correction, ...]:
        edits = max_edits(len(word))
        if not edits:
            return ()
        found = process.extract(word, self.targets, scorer=OSA.distance, score_cutoff=edits, limit=None)
        found = [(w, d) for w, d, _ in found if len(word) >= 6 or w[0] == word[0]]
        if not found:
            return ()
        best = min(d for _, d in found)
        near = [w for w, d in found if d == best]
        near.sort(key=lambda w: (-JaroWinkler.similarity(word, w), w))  # the likelier slip first
        return tuple(Correction(word, (w,), 1.0 - best / max(len(word), len(w)), MISSPELT)
                     for w in near[:ALTERNATIVES])

    def _family(self, word: str, before: str) -> tuple[Correction, ...]:
        """After a given name, a family name misspelt further than alone ("Dr. Nancy Negal", "Nancy
        Nag"): up to FAMILY_EDITS edits from a family name that follows that given name."""
        near = [(OSA.distance(word, family), family) for family in self.families.get(before, ())]
        near = sorted((d, f) for d, f in near if d <= FAMILY_EDITS and len(word) >= SHORTEST_FAMILY)
        return tuple(Correction(word, (f,), 1.0 - d / max(len(word), len(f)), MISSPELT)
                     for d, f in near if d == near[0][0])[:ALTERNATIVES]

    def _split(self, word: str) -> tuple[str, ...] | None:
        """`word` as the fewest known words run together (each of 2 letters or more, the last may be a
        name's possessive), or None."""
        if len(word) < SHORTEST_SPLIT:
            return None
        # best[i]: the fewest known parts that make word[:i]
        best: list[tuple[str, ...] | None] = [()] + [None] * len(word)
        for end in range(SHORTEST_PART, len(word) + 1):
            for start in range(end - SHORTEST_PART, -1, -1):
                before = best[start]
                if before is None or word[start:end] not in self.parts or len(before) >= MOST_PARTS:
                    continue
                if best[end] is None or len(before) + 1 < len(best[end]):
                    best[end] = (*before, word[start:end])
        parts = best[len(word)]
        if parts is None and word.endswith("s") and (owner := best[len(word) - 1]) and owner[-1] in self.possessors:
            parts = (*owner, "'s")  # "drsmalts office"
        return parts if parts and len(parts) > 1 else None
