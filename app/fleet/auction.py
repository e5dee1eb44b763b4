"""Who gets a task: every robot online bids its planner's cost for it from where it is (a busy
robot: the cost to finish its task, plus the new one); the lowest bid wins, ties going to the
robot whose name sorts first, so that the same bids always give the same winner. A robot that
cannot do the task bids None and is left out. `random_pick` is the baseline the benchmark
compares the auction with."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Bid:
    robot: str
    cost: float | None  # None: it cannot do the task
    reason: str = ""


def winner(bids: list[Bid], online: set[str]) -> Bid | None:
    """The lowest bid of a robot online, or None when no robot online can do the task."""
    able = [b for b in bids if b.cost is not None and b.robot in online]
    return min(able, key=lambda b: (b.cost, b.robot), default=None)


def random_pick(bids: list[Bid], online: set[str], rng: np.random.Generator) -> Bid | None:
    """Any robot online that can do the task, whatever its cost."""
    able = sorted((b for b in bids if b.cost is not None and b.robot in online), key=lambda b: b.robot)
    return able[int(rng.integers(len(able)))] if able else None
