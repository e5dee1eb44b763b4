"""Words people mistype, mended into the building's own words: misspellings by edit distance
("offce" -> office, "Smlat" -> smalt, "Nagle" -> nagel), words run together ("officeof" -> office
of, "drsmalt" -> dr smalt) and possessives without their apostrophe ("smalts office").

Only a word the lexicon does not know is mended, and only into the lexicon's own words (the
grammar's, the building's names, kinds, items and rooms, the learned ones): a word far from all of
them stays unknown. Each mending has a confidence in 0..1 that the parser adds to a parse's score
as its logarithm, as a recognizer's score would be.

The rules, for a misspelling (distances are optimal string alignment: a swap of two letters is one
edit, as "smlat" for "smalt" is one slip of the fingers):
- up to 3 letters: never mended. Almost every short word is one edit from some name ("to" from
  "tom", "a" from "an"), and a short word is rarely misspelt;
- 4 to 8 letters: one edit, and a word of fewer than 6 letters keeps its first letter (people
  seldom mistype the first; "talk" is not "walk");
- 9 letters or more: two edits.
The confidence is 1 - edits / the longer word's length ("nagle" -> nagel 0.8, "kitchin" ->
kitchen 0.86). Several words as near: each is a reading of its own (at most ALTERNATIVES).
Numbers are never mended: another number is another room.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache

from rapidfuzz import process
from rapidfuzz.distance import OSA, JaroWinkler

MISSPELT, RUN_TOGETHER, POSSESSIVE = "misspelt", "run together", "possessive"
ALTERNATIVES = 3  # readings of one misspelt word at most
RUN_TOGETHER_CONFIDENCE = 0.9  # every part is a known word, but the reader guessed the spaces
POSSESSIVE_CONFIDENCE = 0.95  # a name and an "s": "nagels office"
SHORTEST_SPLIT, SHORTEST_PART, MOST_PARTS = 5, 2, 3


@dataclass(frozen=True)
class Correction:
    """One way to read a typed word as the lexicon's words, and how sure that is."""

    typed: str
    words: tuple[str, ...]
    confidence: float
    how: str  # MISSPELT | RUN_TOGETHER | POSSESSIVE

    def __str__(self) -> str:
        return f"{self.typed} -> {' '.join(self.words)} ({self.how}, {self.confidence:.2f})"


def max_edits(length: int) -> int:
    """The edits allowed in a typed word of `length` letters (the rules above)."""
    return 0 if length <= 3 else 1 if length <= 8 else 2


class Speller:
    """Mends unknown words into `vocabulary` (single words); `possessors` are the names of people."""

    def __init__(self, vocabulary: Iterable[str], possessors: Iterable[str] = ()):
        self.known = set(vocabulary)
        self.targets = sorted(w for w in self.known if w.isalpha())  # not numbers, not "'s"
        self.parts = {w for w in self.targets if len(w) >= SHORTEST_PART}
        self.possessors = set(possessors)
        self.mend = lru_cache(maxsize=4096)(self._mend)

    def knows(self, word: str) -> bool:
        return word in self.known

    def _mend(self, word: str) -> tuple[Correction, ...]:
        """The ways to read `word` as known words, best first; none if it is known or far from all."""
        if word in self.known or not word.isalpha():
            return ()
        if word.endswith("s") and word[:-1] in self.possessors:
            return (Correction(word, (word[:-1], "'s"), POSSESSIVE_CONFIDENCE, POSSESSIVE),)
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

    def _split(self, word: str) -> tuple[str, ...] | None:
        """`word` as the fewest known words run together (each of 2 letters or more), or None."""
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
        return parts if parts and len(parts) > 1 else None
