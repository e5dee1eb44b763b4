"""The I Spy evaluations of the BWIBots paper: how well each system's words agree with people
(Table 3) and how many guesses the robot needed as it learned (Figure 13).

Each system learns from its own condition's games, as in the paper: the multi-modal robot from
fold 0 and the `exp_` games, the vision-only robot (look contexts only) from fold 0 and the
`con_` games.

Table 3: leave one object out over the 32; the held-out object's labels are set aside, the words
retrained, and each of its labels compared with the word's decision; precision, recall and F1 per
word (words whose compared labels are all of one kind are left out), averaged over the words.
Figure 13: fold by fold, train on the folds before and replay each human description of the
fold: the 4 objects on the table are ranked by their match (the sum over the description's words
of the best score of each word's predicates), and the expected number of guesses, ties broken at
random, is the rank of the one meant: higher + (tied + 1) / 2.
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass

from scipy import stats

from dialog.grounding.classifiers import WordClassifiers
from dialog.grounding.dataset import CONTEXTS, VISION, Dataset
from dialog.grounding.games import Game, HumanTurn, Labels, games_for, labels_of

SYSTEMS = {"multimodal": ("exp", CONTEXTS), "vision": ("con", VISION)}


@dataclass
class Agreement:
    """One word's agreement with people's labels of held-out objects."""

    word: str
    precision: float
    recall: float
    f1: float
    labels: int


def leave_one_object_out(dataset: Dataset, labels: Labels) -> list[Agreement]:
    """Table 3's measure for one system (dataset: its contexts; labels: its games')."""
    full = WordClassifiers(dataset)
    full.train(labels)
    counts = {word: [[0, 0], [0, 0]] for word in labels}  # [label][decision]
    for held in sorted(dataset.objects):
        words = [w for w, by in labels.items() if held in by]
        if not words:
            continue
        # words without a label of the held-out object train exactly as with all the labels
        without = {w: {o: v for o, v in labels[w].items() if o != held} for w in words}
        fold = WordClassifiers(dataset)
        fold.train(without)
        for word in words:
            decision = int(fold.decide(word, held))
            for label in labels[word][held]:
                counts[word][int(label)][decision] += 1
    out = []
    for word, cm in counts.items():
        if not sum(cm[0]) or not sum(cm[1]):  # only one kind of label
            continue
        tp, fp, fn = cm[1][1], cm[0][1], cm[1][0]
        precision = tp / (tp + fp) if tp + fp else 0.0
        recall = tp / (tp + fn) if tp + fn else 0.0
        f1 = 2 * precision * recall / (precision + recall) if tp else 0.0
        out.append(Agreement(word, precision, recall, f1, sum(cm[0]) + sum(cm[1])))
    return out


def table3(dataset: Dataset, games: list[Game]) -> dict:
    """Both systems' mean precision / recall / F1 and the t-tests between them (F1: `p_f1`,
    unpaired over each system's words as the paper's table; `p_f1_paired` over the words both have)."""
    results = {}
    for system, (condition, contexts) in SYSTEMS.items():
        labels = labels_of(games_for(games, condition, range(4)))
        results[system] = leave_one_object_out(dataset.subset(contexts), labels)
    out: dict = {}
    for system, agreements in results.items():
        out[system] = {key: round(statistics.mean(getattr(a, key) for a in agreements), 3)
                       for key in ("precision", "recall", "f1")}
        out[system]["words"] = len(agreements)
    multi, vision = ({a.word: a for a in results[s]} for s in ("multimodal", "vision"))
    shared = sorted(set(multi) & set(vision))
    for key in ("precision", "recall", "f1"):
        unpaired = stats.ttest_ind([getattr(a, key) for a in multi.values()],
                                   [getattr(a, key) for a in vision.values()])
        paired = stats.ttest_rel([getattr(multi[w], key) for w in shared], [getattr(vision[w], key) for w in shared])
        out[f"p_{key}"] = round(float(unpaired.pvalue), 4)
        out[f"p_{key}_paired"] = round(float(paired.pvalue), 4)
    out["shared_words"] = len(shared)
    return out


def expected_guesses(classifiers: WordClassifiers, turn: HumanTurn, table: list[int]) -> float:
    """Guesses the robot needs on average for a description, ties among the best broken at random."""
    def match(obj: int) -> float:
        return sum(max(classifiers.score(word, obj) for word in clause) for clause in turn.clauses)
    scores = {obj: match(obj) for obj in table}
    meant = scores[turn.target]
    higher = sum(1 for s in scores.values() if s > meant)
    tied = sum(1 for s in scores.values() if s == meant)  # the one meant among them
    return higher + (tied + 1) / 2


def guesses_by_fold(dataset: Dataset, games: list[Game], folds: range | list[int] = range(4)
                    ) -> dict[str, list[list[float]]]:
    """Each system's expected guesses for every human turn of each fold (0..3), trained on the folds before."""
    out = {}
    for system, (condition, contexts) in SYSTEMS.items():
        seen = dataset.subset(contexts)
        out[system] = []
        for fold in folds:
            classifiers = WordClassifiers(seen)
            classifiers.train(labels_of(games_for(games, condition, range(fold))))
            turns = [(turn, game.objects) for game in games_for(games, condition, [fold]) for turn in game.human]
            out[system].append([expected_guesses(classifiers, turn, table) for turn, table in turns])
    return out

