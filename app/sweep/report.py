"""`bwi sweep report`: a sweep's figures by parameter, with 95% confidence intervals, and their plots.

For each grid parameter and each of its values (and for the sweep as a whole): how many runs, the
share that succeeded, and the mean of each figure of the summaries (simulated seconds, metres
driven, replans, questions, ticks) with the half-width of its 95% confidence interval from
Student's t. Runs that crashed twice have no summary: they are counted, not averaged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from app.sweep.store import flatten

METRICS = {"succeeded": "succeeded (share)", "mission_seconds": "simulated s", "distance_m": "driven m",
           "replans": "replans", "questions": "questions", "ticks": "ticks"}


@dataclass(frozen=True)
class Figure:
    mean: float
    ci95: float  # half-width; 0 with fewer than two runs


@dataclass(frozen=True)
class Group:
    """The runs that share one value of one parameter ('all' for the whole sweep)."""

    parameter: str
    value: Any
    runs: int
    crashed: int
    figures: dict[str, Figure]


def mean_ci(values: list[float]) -> Figure:
    if not values:
        return Figure(math.nan, math.nan)
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return Figure(mean, 0.0)
    from scipy.stats import t

    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return Figure(mean, float(t.ppf(0.975, n - 1)) * sd / math.sqrt(n))


def groups(rows: list[dict[str, Any]]) -> list[Group]:
    """The sweep as a whole, then each parameter's values in the order the grid gave them."""
    def group(parameter: str, value: Any, members: list[dict[str, Any]]) -> Group:
        done = [flatten(r["summary"]) for r in members if r.get("status") == "done" and r.get("summary")]
        figures = {m: mean_ci([float(d.get("outcome") == "succeeded") if m == "succeeded" else float(d.get(m, 0))
                               for d in done]) for m in METRICS}
        return Group(parameter, value, len(members), len(members) - len(done), figures)

    out = [group("all", "", rows)]
    parameters = list(rows[0]["params"]) if rows else []
    for p in parameters:
        values: list[Any] = []
        for r in rows:
            if r["params"].get(p) not in values:
                values.append(r["params"].get(p))
        out += [group(p, v, [r for r in rows if r["params"].get(p) == v]) for v in values]
    return out


def lines(table: list[Group]) -> list[str]:
    head = f"{'parameter':>14} {'value':>16} {'runs':>5} {'crashed':>7}  " + "  ".join(
        f"{label:>18}" for label in METRICS.values())
    out = [head]
    for g in table:
        cells = "  ".join(f"{f.mean:9.3g} ± {f.ci95:<6.3g}" for f in g.figures.values())
        out.append(f"{g.parameter:>14} {str(g.value)[:16]:>16} {g.runs:5d} {g.crashed:7d}  {cells}")
    return out


PANEL = (3.2, 2.6)  # inches of one panel
BLOCK = (2, 3)  # rows, columns of one parameter's panels (a figure each)
ASPECT = 1.4  # the width / height the blocks' arrangement comes nearest to


def arrangement(blocks: int) -> tuple[int, int]:
    """Rows and columns of parameter blocks whose figure's width / height is nearest ASPECT."""
    block_aspect = (BLOCK[1] * PANEL[0]) / (BLOCK[0] * PANEL[1])

    def off(columns: int) -> float:
        return abs(math.log(block_aspect * columns / math.ceil(blocks / columns) / ASPECT))

    columns = min(range(1, blocks + 1), key=off)
    return math.ceil(blocks / columns), columns


def plot(table: list[Group], path: str) -> None:
    """A block of panels per parameter (one panel per figure, each of the parameter's values with its
    confidence interval), the blocks in a grid near ASPECT wide to high."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parameters = [p for p in dict.fromkeys(g.parameter for g in table) if p != "all"] or ["all"]
    rows, columns = arrangement(len(parameters))
    fig = plt.figure(figsize=(PANEL[0] * BLOCK[1] * columns, PANEL[1] * BLOCK[0] * rows + 0.4), layout="constrained")
    blocks = fig.subfigures(rows, columns, squeeze=False).flat
    for p, block in zip(parameters, blocks):
        members = [g for g in table if g.parameter == p]
        xs = list(range(len(members)))
        block.suptitle(f"by {p}" if p != "all" else "the whole sweep", fontsize=10, fontweight="bold")
        for ax, (metric, label) in zip(block.subplots(*BLOCK).flat, METRICS.items()):
            ax.errorbar(xs, [g.figures[metric].mean for g in members], yerr=[g.figures[metric].ci95 for g in members],
                        fmt="o", capsize=4)
            ax.set_xticks(xs, [str(g.value) or "all" for g in members], rotation=20, fontsize=7)
            ax.set_xlabel(p, fontsize=7)
            ax.margins(x=0.25)  # the first and last values clear of the frame
            ax.set_title(label, fontsize=9)
    for unused in blocks:
        unused.set_visible(False)
    fig.suptitle("sweep: means with 95% confidence intervals")
    fig.savefig(path, dpi=110)
    plt.close(fig)
