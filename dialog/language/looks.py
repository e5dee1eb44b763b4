"""Items by their looks: "the white jar", "the yellow can", "the jar with a red lid" grounded among
the items at hand through the word classifiers of I Spy (dialog.grounding.classifiers), for items
the robot has sensed.

Each word of the description a classifier knows scores each candidate from -1 (surely not) to 1
(surely); a candidate's match is the sum. The best is the answer when it stands clear of the next
(by `CLOSE`); otherwise the close ones are an ambiguity to ask about. Words no classifier knows
(names, "bring", "please") are ignored and reported; a description of only such words asks.

    looks = train_looks(dataset, labels, {"oidx_0": 1, ...})     # item name -> sensed object id
    ground_item(looks, "the yellow can", ["oidx_5", "oidx_11", "oidx_13", "oidx_28"])
        -> LooksAnswer(item="oidx_5", confidence=0.8, ..., ignored=[], ask=[])

A building whose items have no sensed object (the default building's coffee and tea) has no looks:
its items are grounded by their names only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from dialog.grounding.classifiers import WordClassifiers
from dialog.grounding.dataset import VISION, Context, Dataset, load_dataset
from dialog.grounding.game import request_words
from dialog.grounding.games import Labels
from dialog.grounding.study import ANNOTATIONS, DIALOG_LABELS, merged, pair_objects, study_annotations, study_labels

# matches within this of the best are too close to choose between: ask. On the study's fold 0-2
# commands among 4 at hand (bench/looks.py) 0.05 answers 30% right and 4% wrong, asking the rest;
# 0.25 answers 14% right, 2.5% wrong
CLOSE = 0.05
# of the confidences: softmax of the matches times this; 4 makes the study's fold 0-2 commands most
# likely (among 4 at hand; log-likelihood per command -1.13, against -1.17 at 2 and -1.25 at 12)
SHARPNESS = 4.0


@dataclass
class Looks:
    """Word classifiers and which of their objects each item is."""

    classifiers: WordClassifiers
    objects: dict[str, int]  # item name -> object id in the classifiers' dataset

    def knows(self, word: str) -> str | None:
        """The word a classifier judges for `word` (itself, or its singular: "wipes" -> "wipe")."""
        for form in (word, word.removesuffix("s"), word.removesuffix("es")):
            if form and form in self.classifiers.words and self.classifiers.words[form].used:
                return form
        return None

    def applies(self, items: list[str]) -> bool:
        """Whether these items can be told apart by their looks (every one was sensed)."""
        return bool(items) and all(i in self.objects for i in items)


@dataclass
class LooksAnswer:
    item: str | None  # the best, when it stands clear
    confidence: float  # of the best, 0..1 (softmax over the candidates)
    ranked: list[tuple[str, float]]  # every candidate and its match, best first
    words: list[str] = field(default_factory=list)  # the words judged
    ignored: list[str] = field(default_factory=list)  # the words no classifier knows
    ask: list[str] = field(default_factory=list)  # the candidates to ask between (none when clear)


def ground_item(looks: Looks, description: str, candidates: list[str] | None = None) -> LooksAnswer:
    """The item among `candidates` (all that have looks by default) the description fits best."""
    items = list(looks.objects) if candidates is None else list(candidates)
    unknown = [i for i in items if i not in looks.objects]
    if unknown:
        raise ValueError(f"no looks for item(s) {unknown}")
    if not items:
        raise ValueError("no candidate items")
    words, ignored = [], []
    for word in request_words(description):
        form = looks.knows(word)
        (words if form else ignored).append(form or word)
    match = {i: sum(looks.classifiers.score(w, looks.objects[i]) for w in words) for i in items}
    ranked = sorted(match.items(), key=lambda pair: (-pair[1], items.index(pair[0])))
    top = ranked[0][1]
    weights = {i: math.exp(SHARPNESS * (m - top)) for i, m in ranked}
    confidence = weights[ranked[0][0]] / sum(weights.values())
    if not words:
        return LooksAnswer(None, 1.0 / len(items), ranked, words, ignored, items)
    close = [i for i, m in ranked if m >= top - CLOSE]
    if len(close) > 1:
        return LooksAnswer(None, confidence, ranked, words, ignored, close)
    return LooksAnswer(ranked[0][0], confidence, ranked, words, ignored, [])


def train_looks(dataset: Dataset, labels: Labels, objects: dict[str, int],
                contexts: list[Context] | None = None, words: list[str] | None = None) -> Looks:
    """Classifiers of `words` (all labelled ones by default) over `contexts` (looking: colour, shape
    and VGG by default, what a description of looks is about and the quickest to train)."""
    missing = sorted(set(objects.values()) - set(dataset.objects))
    if missing:
        raise ValueError(f"object id(s) {missing} are not in the dataset")
    classifiers = WordClassifiers(dataset.subset(VISION if contexts is None else contexts))
    classifiers.train(labels, words)
    return Looks(classifiers, dict(objects))


def study_looks(corpus: Path, ispy: Path, sources: tuple[Path, ...] = (ANNOTATIONS, *DIALOG_LABELS),
                contexts: list[Context] | None = None) -> Looks:
    """Looks of the dialog study's objects (items `oidx_N`): the I Spy features of the object each
    one is (dialog.grounding.study), and classifiers trained on the study's labels in `sources`
    (folders under the corpus: by default its annotation of 81 words for all 32 objects and the
    labels its agent had from dialogs before fold 0)."""
    pairing = pair_objects(corpus, ispy)
    annotations = merged(*(study_annotations(corpus, source) for source in sources))
    return train_looks(load_dataset(ispy), study_labels(annotations, pairing), pairing.objects, contexts)
