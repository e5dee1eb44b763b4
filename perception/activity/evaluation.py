"""How well activities are recognised (Section 9.2): stratified 6-fold cross-validation repeated 10
times with random fold splits, scored by Cohen's kappa, for a descriptor with and without the
non-visual features, and with them but the robot's position (`location`) left out: the
robot's map position can give away where an activity was staged rather than what it looked like.

Everything learned is learned inside each fold from its training detections only: the codebooks
(k-means) as well as the SVM. The conditions share a fold's codebooks. A repetition's
kappa is over the predictions of its 6 folds together; the standard error is over the repetitions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from sklearn.metrics import cohen_kappa_score, confusion_matrix
from sklearn.model_selection import StratifiedKFold

from perception.activity.detection import LABELS
from perception.activity.model import ActivityModel, Codebook, FeatureSet
from perception.activity.nonvisual import GROUPS


@dataclass
class Scores:
    kappas: list[float]  # one per repetition
    confusion: np.ndarray  # (labels, labels) summed over repetitions: rows true, columns predicted
    labels: list[str]

    @property
    def kappa(self) -> float:
        return float(np.mean(self.kappas))

    @property
    def se(self) -> float:
        return float(np.std(self.kappas, ddof=1) / np.sqrt(len(self.kappas))) if len(self.kappas) > 1 else 0.0


def cross_validate(described: list[dict[str, np.ndarray]], labels: list[str], descriptor: str,
                   repetitions: int = 10, folds: int = 6, words: int = 40) -> dict[str, Scores]:
    """{"visual": Scores, "visual+nonvisual": Scores, "visual+nonvisual-position": Scores} for
    `descriptor` over these detections."""
    y = np.array(labels)
    present = [label for label in LABELS if label in set(labels)]
    runs: dict[str, list[float]] = {"visual": [], "visual+nonvisual": [], "visual+nonvisual-position": []}
    confusion = {name: np.zeros((len(present), len(present)), int) for name in runs}
    visual = FeatureSet(descriptor=descriptor, words=words, nonvisual=False)
    both = replace(visual, nonvisual=True)
    positionless = replace(both, nonvisual_groups=tuple(g for g in GROUPS if g != "location"))
    for rep in range(repetitions):
        predicted = {name: np.empty(len(y), dtype=object) for name in runs}
        splits = StratifiedKFold(folds, shuffle=True, random_state=rep).split(np.zeros(len(y)), y)
        for fold, (train, test) in enumerate(splits):
            seed = rep * folds + fold
            training = [described[i] for i in train]
            books = {"visual": Codebook.fit([d[descriptor] for d in training], words, seed)}
            for group, columns in GROUPS.items():
                books[group] = Codebook.fit([d["nonvisual"][:, columns] for d in training], both.nonvisual_words,
                                            seed + 1)
            for name, features in (("visual", visual), ("visual+nonvisual", both),
                                   ("visual+nonvisual-position", positionless)):
                model = ActivityModel.fit(training, list(y[train]), features, seed, books)
                predicted[name][test] = model.predict([described[i] for i in test])
        for name in runs:
            runs[name].append(float(cohen_kappa_score(y, predicted[name].astype(str))))
            confusion[name] += confusion_matrix(y, predicted[name].astype(str), labels=present)
    return {name: Scores(runs[name], confusion[name], present) for name in runs}
