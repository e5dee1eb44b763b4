"""Who gets a task: every robot online bids its planner's cost for it from where it is (a busy
robot: the cost to finish its task, plus the new one); the lowest bid wins, ties going to the
robot whose name sorts first, so that the same bids always give the same winner. A robot that
cannot do the task bids None and is left out.

The baselines the benchmark compares the auction with (`chooser`): `random` (any robot that can do
it), `round_robin` (the robots that can do it in turn, by name) and `greedy` (the idle robot with
the cheapest cost to the task by the same bids, i.e. the same cost model; when none is idle, the
one that frees soonest: least work ahead)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

ALLOCATIONS = ("auction", "random", "round_robin", "greedy")


@dataclass(frozen=True)
class Bid:
    robot: str
    cost: float | None  # None: it cannot do the task
    reason: str = ""
    ahead: float | None = None  # seconds of the cost that are work it has first (0: idle; None: not said)


def _able(bids: list[Bid], online: set[str]) -> list[Bid]:
    return sorted((b for b in bids if b.cost is not None and b.robot in online), key=lambda b: b.robot)


def winner(bids: list[Bid], online: set[str]) -> Bid | None:
    """The lowest bid of a robot online, or None when no robot online can do the task."""
    return min(_able(bids, online), key=lambda b: (b.cost, b.robot), default=None)


def random_pick(bids: list[Bid], online: set[str], rng: np.random.Generator) -> Bid | None:
    """Any robot online that can do the task, whatever its cost."""
    able = _able(bids, online)
    return able[int(rng.integers(len(able)))] if able else None


class RoundRobin:
    """Each task to the next robot by name after the last one given a task (one that can do it)."""

    def __init__(self) -> None:
        self.last: str | None = None

    def __call__(self, bids: list[Bid], online: set[str]) -> Bid | None:
        able = _able(bids, online)
        if not able:
            return None
        later = [b for b in able if self.last is None or b.robot > self.last]
        chosen = (later or able)[0]
        self.last = chosen.robot
        return chosen


def greedy(bids: list[Bid], online: set[str]) -> Bid | None:
    """The idle robot (no work ahead) whose cost to the task is least; with none idle, the robot that
    frees soonest (least work ahead), whatever the task costs it from there."""
    able = _able(bids, online)
    idle = [b for b in able if b.ahead == 0]
    if idle:
        return min(idle, key=lambda b: (b.cost, b.robot))
    return min(able, key=lambda b: (b.ahead if b.ahead is not None else b.cost, b.robot), default=None)


def chooser(allocation: str, seed: int = 0) -> Callable[[list[Bid], set[str]], Bid | None]:
    """The coordinator's `choose` for `allocation` (one of ALLOCATIONS); `seed` is random's."""
    if allocation == "auction":
        return winner
    if allocation == "random":
        rng = np.random.default_rng(seed)
        return lambda bids, online: random_pick(bids, online, rng)
    if allocation == "round_robin":
        return RoundRobin()
    if allocation == "greedy":
        return greedy
    raise ValueError(f"no allocation '{allocation}' (one of {', '.join(ALLOCATIONS)})")
