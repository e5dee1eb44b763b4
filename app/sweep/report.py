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


def plot(table: list[Group], path: str) -> None:
    """One panel per figure; within it, each parameter's values with their confidence intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parameters = [p for p in dict.fromkeys(g.parameter for g in table) if p != "all"] or ["all"]
    fig, axes = plt.subplots(len(parameters), len(METRICS), figsize=(3.2 * len(METRICS), 2.8 * len(parameters)),
                             squeeze=False)
    for row, p in enumerate(parameters):
        members = [g for g in table if g.parameter == p]
        for col, (metric, label) in enumerate(METRICS.items()):
            ax = axes[row][col]
            xs = list(range(len(members)))
            ax.errorbar(xs, [g.figures[metric].mean for g in members], yerr=[g.figures[metric].ci95 for g in members],
                        fmt="o", capsize=4)
            ax.set_xticks(xs, [str(g.value) or "all" for g in members], rotation=20, fontsize=7)
            ax.set_title(label, fontsize=9)
            if col == 0:
                ax.set_ylabel(p)
    fig.suptitle("sweep: means with 95% confidence intervals")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
