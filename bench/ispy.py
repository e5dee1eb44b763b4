"""Grounded words on the real I Spy data (Thomason et al. 2016): Table 3 and Figure 13 of the
BWIBots paper, both systems, next to the paper's numbers.

Each system learns only from its own condition's games (multi-modal: fold 0 and `exp_`; vision
only, the look contexts: fold 0 and `con_`), as in the paper. Table 3: leave one object out over
the 32, every word retrained without the held-out object's labels (dialog/grounding/evaluation.py).
Figure 13: the human turns of each fold replayed with the classifiers of the folds before. The
whole computation runs, nothing is cached between runs; it is deterministic, so the spread given
is over words (Table 3) and over human turns (Figure 13), not over repetitions.

    python bench/ispy.py [--data DIR] [--plot FILE.png] [--json FILE]

JSON keys: table3: {multimodal: {precision, recall, f1, words}, vision: {...}, p_f1 (unpaired,
as the paper's table), p_f1_paired, p_precision, p_recall, ...}; figure13: {multimodal: [g0, g1,
g2, g3], vision: [...]}; figure13_stdev; paper: the paper's numbers; seconds.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_data import data_file  # noqa: E402  (bench/, beside this script)

from dialog.grounding.dataset import DatasetError, load_dataset  # noqa: E402
from dialog.grounding.evaluation import guesses_by_fold, table3  # noqa: E402
from dialog.grounding.games import load_games  # noqa: E402

PAPER = {"table3": {"multimodal": {"precision": 0.378, "recall": 0.348, "f1": 0.354},
                    "vision": {"precision": 0.250, "recall": 0.179, "f1": 0.196}},
         "figure13": {"multimodal": [2.5, 1.93, 1.73, 2.1], "vision": [2.5, 2.48, 2.48, 2.4]}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, help="the I Spy folder (default: data set ispy, found as bwi data says)")
    parser.add_argument("--plot", metavar="FILE.png", help="draw Figure 13")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    start = time.perf_counter()
    try:
        folder = args.data or data_file("data://ispy")
        dataset, games = load_dataset(folder), load_games(folder)
    except DatasetError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    folds = guesses_by_fold(dataset, games)
    figure = {s: [round(statistics.mean(f), 3) for f in fs] for s, fs in folds.items()}
    spread = {s: [round(statistics.stdev(f), 3) for f in fs] for s, fs in folds.items()}
    table = table3(dataset, games)
    seconds = round(time.perf_counter() - start, 1)

    print(f"I Spy, {len(dataset.objects)} objects, {len(games)} games; Table 3 (leave one object out, mean over words)")
    print(f"{'':12} {'precision':>17} {'recall':>17} {'f1':>17} {'words':>6}")
    for system in ("multimodal", "vision"):
        ours, paper = table[system], PAPER["table3"][system]
        print(f"{system:12} " + " ".join(f"{ours[k]:>7.3f} (p. {paper[k]:.3f})" for k in ("precision", "recall", "f1"))
              + f" {ours['words']:>6}")
    print(f"F1 multi-modal > vision: unpaired p = {table['p_f1']:.4f} (the paper's table: p < 0.05), paired over "
          f"{table['shared_words']} shared words p = {table['p_f1_paired']:.4f}")
    print("\nFigure 13: expected guesses per fold (mean over the fold's human turns [stdev]; paper)")
    for system in ("multimodal", "vision"):
        print(f"{system:12} " + "  ".join(f"{g:.2f} [{s:.2f}] ({p})" for g, s, p in
                                          zip(figure[system], spread[system], PAPER["figure13"][system])))
    print(f"turns per fold: {[len(f) for f in folds['multimodal']]} multi-modal, {[len(f) for f in folds['vision']]} "
          f"vision; {seconds} s")
    print("goal: multi-modal F1 above vision with p < 0.05; multi-modal guesses below vision by fold 2")
    if args.plot:
        plot(args.plot, figure)
        print(f"plot: {args.plot}")
    if args.json:
        Path(args.json).write_text(json.dumps({"table3": table, "figure13": figure, "figure13_stdev": spread,
                                               "paper": PAPER, "seconds": seconds}, indent=1) + "\n")
    return 0


def plot(path: str, figure: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for system, style in (("multimodal", "o-"), ("vision", "s-")):
        ax.plot(range(4), figure[system], style, label=f"{system} (ours)")
        ax.plot(range(4), PAPER["figure13"][system], style, alpha=0.35, label=f"{system} (paper)")
    ax.set_xticks(range(4))
    ax.set_xlabel("fold")
    ax.set_ylabel("robot's expected guesses")
    ax.set_title("Figure 13: I Spy, guesses as the robot learns")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    sys.exit(main())
