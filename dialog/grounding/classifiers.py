"""A classifier per word over every behaviour x sense, each context weighted by how reliable it
proved (Sinapov et al. 2014, as the I Spy robot did).

For a word, the objects people said it fits are positive and those they said it does not are
negative (an object's labels are a vote; a tie says nothing). In each context an SVM (degree-2
polynomial kernel, C = 1) learns from every observation of those objects; its reliability is
Cohen's kappa of leave-one-object-out predictions on them (below 0: 0, and the context is not
used). The word's decision for an object is the reliability-weighted vote of the contexts, each
voting the share of the object's observations it calls positive (from -1 to 1):

    score(word, object) = sign(sum k_c d_c) * |sum k_c d_c| / contexts used

A word with no labels, or only one kind, has no classifier and scores 0 everywhere.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import sklearn
from sklearn.exceptions import ConvergenceWarning
from sklearn.svm import SVC

from dialog.grounding.dataset import Context, Dataset
from dialog.grounding.games import Labels

MAX_ITERATIONS = 100  # the I Spy robot's SVM stopped there (OpenCV CV_TERMCRIT_ITER, 100)


@dataclass
class Sense:
    """One context's SVM for a word, and how far it can be trusted."""

    svm: SVC
    rows: np.ndarray  # the training observations (rows of the context), for the kernel
    kappa: float


@dataclass
class Word:
    senses: dict[Context, Sense]

    @property
    def used(self) -> int:
        return sum(1 for s in self.senses.values() if s.kappa > 0)


class WordClassifiers:
    """Every word's classifiers over the contexts of `dataset` (all, or only look's for vision-only)."""

    def __init__(self, dataset: Dataset):
        self.dataset = dataset
        self.words: dict[str, Word] = {}

    def train(self, labels: Labels, words: list[str] | None = None) -> None:
        """(Re)train the words (all of `labels` by default) from their labels."""
        for word in (labels if words is None else words):
            examples = _votes(labels.get(word, {}))
            trained = self._train(examples) if len(set(examples.values())) == 2 else None
            if trained is None:
                self.words.pop(word, None)
            else:
                self.words[word] = trained

    def score(self, word: str, obj: int) -> float:
        """Decision x confidence, from -1 (surely not) to 1 (surely); 0 for a word it cannot judge."""
        trained = self.words.get(word)
        if trained is None or not trained.used:
            return 0.0
        total = 0.0
        for context, sense in trained.senses.items():
            if sense.kappa > 0:
                total += sense.kappa * self._vote(context, sense, obj)
        sign = 1.0 if total > 0 else -1.0
        return sign * abs(total) / trained.used

    def decide(self, word: str, obj: int) -> bool:
        return self.score(word, obj) > 0

    def reliability(self, word: str) -> dict[Context, float]:
        trained = self.words.get(word)
        return {c: s.kappa for c, s in trained.senses.items()} if trained else {}

    # -- training ---------------------------------------------------------------------------

    def _train(self, examples: dict[int, bool]) -> Word:
        objects = sorted(examples)
        senses = {}
        for context, data in self.dataset.contexts.items():
            rows = data.rows_of(objects)
            owners = data.objects[rows]
            y = np.array([1 if examples[o] else -1 for o in owners])
            kernel = data.gram()
            truth, said = [], []
            for held in objects:  # leave one object out: how reliable is this context?
                train, test = rows[owners != held], rows[owners == held]
                y_train = y[owners != held]
                if len(set(y_train)) < 2:
                    continue
                svm = _svm(kernel[np.ix_(train, train)], y_train)
                said += list(svm.predict(kernel[np.ix_(test, train)]))
                truth += [1 if examples[held] else -1] * len(test)
            kappa = _kappa(truth, said)
            senses[context] = Sense(_svm(kernel[np.ix_(rows, rows)], y), rows, kappa)
        return Word(senses)

    def _vote(self, context: Context, sense: Sense, obj: int) -> float:
        data = self.dataset.contexts[context]
        rows = data.rows_of([obj])
        said = sense.svm.predict(data.gram()[np.ix_(rows, sense.rows)])
        return 2.0 * float(np.mean(said == 1)) - 1.0


def _votes(by_object: dict[int, list[bool]]) -> dict[int, bool]:
    """Each object's label by majority; objects with as many yes as no are left out."""
    out = {}
    for obj, labels in by_object.items():
        balance = sum(1 if label else -1 for label in labels)
        if balance:
            out[obj] = balance > 0
    return out


def _svm(kernel: np.ndarray, y: np.ndarray) -> SVC:
    """The I Spy robot's SVM: C = 1, and, as its OpenCV solver did, at most 100 iterations. On the
    raw numbers (finger positions in the thousands) the solver would not converge otherwise; the
    paper's figures come from the stopped one (with standardized numbers, see the issue note)."""
    # thousands of small fits: checking each one's arguments would take most of the time
    with sklearn.config_context(assume_finite=True, skip_parameter_validation=True), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return SVC(kernel="precomputed", C=1.0, max_iter=MAX_ITERATIONS).fit(kernel, y)


def _kappa(truth: list[int], said: list[int]) -> float:
    """Cohen's kappa of the predictions, from their 2 x 2 table; below 0 or undefined (one class on
    both sides): 0, no better than chance."""
    if not truth:
        return 0.0
    t, s = np.asarray(truth) == 1, np.asarray(said) == 1
    observed = float(np.mean(t == s))
    chance = float(t.mean() * s.mean() + (1 - t.mean()) * (1 - s.mean()))
    return max(0.0, (observed - chance) / (1 - chance)) if chance < 1 else 0.0
