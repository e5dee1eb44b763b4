"""Items by their looks (dialog/language/looks.py), measured on real people's words.

- `study`: the dialog study's first commands that ask to bring or move an object (folds 0-2 of
  both experiments; fold 3, the test set, is never read), each grounded among all 32 study
  objects and among 4 at hand (the object meant and 3 others drawn with a fixed seed). The
  classifiers learn from the study's labels (`--labels`: its annotation of 81 words for every
  object, the labels its agent had from dialogs before fold 0, or both; never these commands),
  over the I Spy features of the object each one is (the pairing is computed and printed first).
- `ispy`: the I Spy players' descriptions, fold by fold, with classifiers trained on the labels of
  the other folds' games, among the game's 4 objects and among all 32.

Each row: the share of descriptions with no word a classifier knows (the grounder asks); how often
the best match is the object meant (ties broken at random, the expected value; chance is 1/32 and
1/4), over all and over those with a known word; of those, how often it answers right / wrong or
asks, and when it asks, how often the object meant is among those it asks about, and how many.

    python bench/looks.py [--corpus DIR] [--labels annotations|dialogs|both] [--data DIR]
                          [--contexts vision|all] [--no-ispy] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import random
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dialog.grounding.dataset import CONTEXTS, VISION, DatasetError, load_dataset  # noqa: E402
from dialog.grounding.games import labels_of, load_games  # noqa: E402
from dialog.grounding.study import ANNOTATIONS, DIALOG_LABELS, merged, pair_objects, study_annotations, study_labels  # noqa: E402
from dialog.language.looks import Looks, ground_item, train_looks  # noqa: E402
from world.datasets import DataSetError, locate  # noqa: E402

EXPERIMENTS = ("mturk_experiment", "mturk_v2_experiments")
FOLDS = (0, 1, 2)  # fold 3 is the test set
RAW = re.compile(r"get_from_user \(raw\): '(.*)'")
SOURCES = {"annotations": (ANNOTATIONS,), "dialogs": DIALOG_LABELS, "both": (ANNOTATIONS, *DIALOG_LABELS)}


def study_commands(corpus: Path) -> list[tuple[str, str]]:
    """(first command, object meant) of every bring / move task of folds 0-2."""
    out = []
    for experiment in EXPERIMENTS:
        for fold in FOLDS:
            for users in sorted((corpus / experiment / f"fold{fold}").glob("*/user_data")):
                logs = next((users.parent / d for d in ("logs", "log") if (users.parent / d).is_dir()), None)
                for drawn in sorted(users.glob("*.drawn.txt")):
                    uid, number = drawn.name.split(".")[:2]
                    task = dict(kv.partition(":")[::2] for kv in drawn.read_text().strip().split(";"))
                    log = logs / f"{uid}.log" if logs else None
                    if "patient" not in task or log is None or not log.is_file():
                        continue
                    # a log holds the worker's dialogs in order (mturk_v2: only the one task)
                    dialogs = log.read_text(errors="replace").split("running command dialog")[1:]
                    index = 0 if len(dialogs) == 1 else int(number) - 1
                    found = RAW.search(dialogs[index]) if 0 <= index < len(dialogs) else None
                    if found:
                        out.append((found.group(1), task["patient"]))
    return out


class Tally:
    """How one set of descriptions grounded."""

    def __init__(self):
        self.n = self.blind = self.right = self.wrong = self.asked_with_it = self.asked = 0
        self.best = self.ask_size = 0.0

    def add(self, looks: Looks, text: str, meant: str, candidates: list[str]) -> None:
        answer = ground_item(looks, text, candidates)
        self.n += 1
        if not answer.words:
            self.blind += 1
            return
        top = answer.ranked[0][1]
        tied = [item for item, match in answer.ranked if match >= top - 1e-9]
        self.best += (meant in tied) / len(tied)  # the best, ties broken at random: expected
        self.right += answer.item == meant
        self.wrong += answer.item not in (None, meant)
        if answer.item is None:
            self.asked += 1
            self.asked_with_it += meant in answer.ask
            self.ask_size += len(answer.ask)

    def row(self) -> dict:
        n, known = max(self.n, 1), max(self.n - self.blind, 1)
        return {"n": self.n, "no_known_word": self.blind / n, "top1": self.best / n, "top1_with_known_words":
                self.best / known, "answered_right": self.right / known, "answered_wrong": self.wrong / known,
                "asked": self.asked / known, "asked_with_it": self.asked_with_it / max(self.asked, 1),
                "ask_size": self.ask_size / max(self.asked, 1)}


def at_hand(meant: str, others: list[str], rng: random.Random) -> list[str]:
    table = [meant, *rng.sample([o for o in others if o != meant], 3)]
    rng.shuffle(table)
    return table


def bench_study(corpus: Path, ispy: Path, contexts, sources: tuple[Path, ...]) -> dict:
    started = time.perf_counter()
    pairing = pair_objects(corpus, ispy)
    paired = time.perf_counter()
    annotations = merged(*(study_annotations(corpus, source) for source in sources))
    looks = train_looks(load_dataset(ispy), study_labels(annotations, pairing), pairing.objects, contexts)
    trained = time.perf_counter()
    rng, among32, among4 = random.Random(0), Tally(), Tally()
    items = sorted(pairing.objects, key=lambda o: int(o.split("_")[1]))
    commands = study_commands(corpus)
    for text, meant in commands:
        among32.add(looks, text, meant, items)
        among4.add(looks, text, meant, at_hand(meant, items, rng))
    return {"pairing": pairing.objects, "pairing_min_margin": min(pairing.margin.values()),
            "among32": among32.row(), "among4": among4.row(), "words": len(looks.classifiers.words),
            "pair_seconds": paired - started, "train_seconds": trained - paired}


def bench_ispy(ispy: Path, contexts) -> dict:
    games, dataset = load_games(ispy), load_dataset(ispy)
    objects = {str(i): i for i in dataset.objects}
    among32, among4 = Tally(), Tally()
    started = time.perf_counter()
    for fold in sorted({g.fold for g in games}):
        looks = train_looks(dataset, labels_of([g for g in games if g.fold != fold]), objects, contexts)
        for game in (g for g in games if g.fold == fold):
            for turn in game.human:
                among4.add(looks, turn.description, str(turn.target), [str(o) for o in game.objects])
                among32.add(looks, turn.description, str(turn.target), list(objects))
    return {"among32": among32.row(), "among4": among4.row(), "seconds": time.perf_counter() - started}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corpus", type=Path, help="the dialog study's corpus (grounded_dialog_agent)")
    parser.add_argument("--data", help="the I Spy data set's folder")
    parser.add_argument("--contexts", choices=("vision", "all"), default="vision")
    parser.add_argument("--labels", choices=sorted(SOURCES), default="both",
                        help="the study's labels to learn from: its annotation of all 32 objects, or "
                             "those its agent gathered in dialogs before fold 0, or both")
    parser.add_argument("--no-ispy", action="store_true", help="only the study's commands")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    contexts = VISION if args.contexts == "vision" else CONTEXTS
    try:
        ispy = locate("ispy", args.data)
        out: dict = {"contexts": args.contexts, "labels": args.labels}
        if not args.no_ispy:
            out["ispy"] = bench_ispy(ispy, contexts)
        if args.corpus:
            out["study"] = bench_study(args.corpus, ispy, contexts, SOURCES[args.labels])
    except (DatasetError, DataSetError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    for name in ("study", "ispy"):
        for among in ("among32", "among4"):
            if name in out:
                r = out[name][among]
                print(f"{name:5} {among:7} n={r['n']:4} no known word {r['no_known_word']:.2f}  top1 {r['top1']:.3f}"
                      f" (known words {r['top1_with_known_words']:.3f}): right {r['answered_right']:.2f} wrong "
                      f"{r['answered_wrong']:.2f} asked {r['asked']:.2f} (it among them {r['asked_with_it']:.2f},"
                      f" {r['ask_size']:.1f} asked about)")
    if "study" in out:
        s = out["study"]
        right = sum(1 for o, i in s["pairing"].items() if i == int(o.split("_")[1]) + 1)
        print(f"pairing: {right}/32 oidx_N -> N+1, least margin {s['pairing_min_margin']:.2f}; "
              f"pair {s['pair_seconds']:.1f} s, train {s['train_seconds']:.1f} s, {s['words']} words")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
