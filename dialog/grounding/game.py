"""The robot's side of I Spy (Thomason et al. 2016) and what it learns from playing, kept.

The robot has explored the objects on the table (each a few trials, the arm's numbers in the
dataset's layout) and holds the words' labels people gave. For a person's description it ranks the
objects by how well they match (the sum over the description's words of each word's score; ties
in a random order), and points at them in turn. To describe an object it picks the 3 words that
fit it best and the others least (score on it x objects - scores on the others, as the I Spy
robot); afterwards it asks about those words and two it is least sure of. Every answer is a label,
and the words retrain.

`Words` is what is kept between runs (`learned/ispy.json`, written atomically): every object's
explorations and every word's labels, so a later mission ("bring me the full red bottle") can use
them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from sklearn.feature_extraction.text import ENGLISH_STOP_WORDS

from dialog.grounding.classifiers import WordClassifiers
from dialog.grounding.dataset import dataset_of
from dialog.grounding.games import Labels
from world.storage import save_json

FORMAT = 1
# English's stop words, but for those that describe things (the I Spy players' "full", "empty",
# "thin", "top", "can" are words the I Spy robot learned)
STOP_WORDS = ENGLISH_STOP_WORDS - {"full", "empty", "thin", "thick", "top", "bottom", "side", "can", "fill"}
DESCRIBE_WITH = 3
ASK_ALSO = 2  # least-sure words asked about after a robot's turn


class CorruptWords(Exception):
    """A kept words file that cannot be read; the message names the file."""


def words_of(description: str) -> list[str]:
    """The words of a description that may name a property: lower case, stop words left out."""
    cleaned = "".join(c if c.isalnum() or c in "-'" else " " for c in description.lower())
    return [w for w in cleaned.split() if w not in STOP_WORDS and len(w) > 1]


# what a request says besides the object: "bring me the full red bottle" asks for "full red bottle"
ASKING = {"bring", "get", "fetch", "give", "hand", "take", "pass", "find", "grab", "want", "need", "like"}


def request_words(request: str) -> list[str]:
    """The words of a request that describe the object."""
    return [w for w in words_of(request) if w not in ASKING]


@dataclass
class Words:
    """What the robot knows: objects' explorations and words' labels (JSON-ready)."""

    explorations: dict[str, list[dict[str, list[float]]]] = field(default_factory=dict)  # object -> trials
    labels: dict[str, dict[str, list[bool]]] = field(default_factory=dict)  # word -> object -> labels

    def explored(self, obj: str, features: dict[tuple[str, str], np.ndarray]) -> None:
        self.explorations.setdefault(obj, []).append({"/".join(k): [float(x) for x in v] for k, v in features.items()})

    def label(self, word: str, obj: str, fits: bool) -> None:
        self.labels.setdefault(word, {}).setdefault(obj, []).append(fits)

    def to_json(self) -> dict:
        return {"format": FORMAT, "explorations": self.explorations, "labels": self.labels}


def load_words(path: Path) -> Words:
    """The kept words; none kept yet: empty. CorruptWords names the file when it cannot be read."""
    if not path.exists():
        return Words()
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != FORMAT:
            raise ValueError(f"format {data.get('format')!r}, expected {FORMAT}")
        return Words(dict(data["explorations"]), {w: {o: [bool(x) for x in ls] for o, ls in by.items()}
                                                  for w, by in data["labels"].items()})
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        raise CorruptWords(f"{path}: cannot be read as kept I Spy words: {error}") from None


def save_words(path: Path, words: Words) -> None:
    save_json(path, words.to_json())


class Grounder:
    """Word classifiers over the explored objects, retrained as labels come."""

    def __init__(self, words: Words):
        self.words = words
        self.names = sorted(words.explorations)
        ids = {name: i for i, name in enumerate(self.names, 1)}
        trials = {ids[n]: [{tuple(k.split("/")): np.asarray(v) for k, v in t.items()} for t in ts]
                  for n, ts in words.explorations.items()}
        self.ids = ids
        self.classifiers = WordClassifiers(dataset_of({i: n for n, i in ids.items()}, trials))
        self.classifiers.train(self._labels())

    def _labels(self, only: list[str] | None = None) -> Labels:
        return {w: {self.ids[o]: ls for o, ls in by.items() if o in self.ids}
                for w, by in self.words.labels.items() if only is None or w in only}

    def knows(self, word: str) -> bool:
        return word in self.classifiers.words

    def score(self, word: str, obj: str) -> float:
        return self.classifiers.score(word, self.ids[obj])

    def learn(self, word: str, obj: str, fits: bool) -> None:
        self.words.label(word, obj, fits)
        self.classifiers.train(self._labels([word]), [word])

    def match(self, words: list[str], obj: str) -> float:
        return sum(self.score(w, obj) for w in words)

    def ranked(self, words: list[str], table: list[str], rng: np.random.Generator) -> list[str]:
        """The objects on the table, best match first; ties in a random order."""
        jitter = rng.permutation(len(table))
        return [table[i] for i in sorted(range(len(table)), key=lambda i: (-self.match(words, table[i]), jitter[i]))]

    def describe(self, target: str, table: list[str], rng: np.random.Generator) -> tuple[list[str], list[str]]:
        """Words to describe `target` by (up to 3), and words to ask about afterwards (least sure first)."""
        known = sorted(self.words.labels)
        scores = {w: self.score(w, target) * len(table) - sum(self.score(w, o) for o in table if o != target)
                  for w in known}
        chosen = [w for w in sorted(known, key=lambda w: -scores[w]) if scores[w] > 0][:DESCRIBE_WITH]
        if not chosen:  # nothing learned yet: any words people have used
            chosen = list(rng.permutation(known)[:DESCRIBE_WITH]) if known else []
        others = [w for w in known if w not in chosen]
        unsure = sorted(others, key=lambda w: (abs(self.score(w, target)), w))[:ASK_ALSO]
        return [str(w) for w in chosen], [str(w) for w in unsure]
