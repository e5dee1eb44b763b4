"""One clingo Control grounded step by step (the incremental planning domain), and the budget its
solving may spend.

A budget is either wall time (a real robot: a plan must come in time) or solver conflicts (the
simulation: the same search on every machine, so a slow machine cannot change a trace). Whether a
plan counts as optimal, and how many plans are enumerated, then depends only on the problem.
A budget may also carry the run's stop request (Ctrl-C): every solve runs on a handle that is
cancelled through clingo's own `SolveHandle.cancel()` as soon as the stop is requested, and the
budget is then spent (`stopped`), so that no further step is solved.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import clingo

from world.stop import StopRequest

DOMAIN = Path(__file__).parent / "asp" / "domain.lp"
Model = tuple[list[clingo.Symbol], list[int]]
POLL = 0.05  # wall seconds between looks at the stop request while clingo solves (it never changes a result)


@dataclass
class Budget:
    """What one planner call may spend: `seconds` of wall time, or `conflicts` of clasp's search."""

    seconds: float | None = 10.0
    conflicts: int | None = None
    started: float = field(default_factory=time.perf_counter)
    used: int = 0  # conflicts so far
    exceeded: bool = False
    stop: StopRequest | None = None  # the run's stop request (Ctrl-C): once set, nothing more is solved

    @classmethod
    def deterministic(cls, conflicts: int) -> "Budget":
        return cls(seconds=None, conflicts=conflicts)

    @property
    def stopped(self) -> bool:
        return self.stop is not None and self.stop.requested

    def left(self) -> bool:
        if self.stopped:
            self.exceeded = True
        if self.exceeded:
            return False
        if self.seconds is not None and time.perf_counter() - self.started > self.seconds:
            self.exceeded = True
        return not self.exceeded

    def describe(self) -> str:
        if self.stopped:
            return f"stopped: {self.stop.why}"  # type: ignore[union-attr]
        return f"{self.seconds:g} s" if self.seconds is not None else f"{self.conflicts} solver conflicts"


class Search:
    """`solve_at(h)` asks for the goal at step h, grounding the steps up to h first."""

    def __init__(self, facts: Iterable[str], budget: Budget, options: Sequence[str] = ()):
        self.budget = budget
        self.control = clingo.Control(["--warn=none", *options])
        self.control.load(str(DOMAIN))
        self.control.add("base", [], "\n".join(f + "." for f in facts))
        self.control.ground([("base", []), ("state", [clingo.Number(0)]), ("check", [clingo.Number(0)])])
        self.grounded = 0
        self.query: int | None = None

    def extend(self, horizon: int, observe: bool = False) -> None:
        while self.grounded < horizon:
            t = clingo.Number(self.grounded + 1)
            parts = [("step", [t]), ("state", [t]), ("check", [t])]
            self.control.ground(parts + ([("observe", [t])] if observe else []))
            self.grounded += 1

    def solve_at(self, horizon: int, mode: str) -> Model | None:
        """The last model's atoms and cost with the goal at `horizon`, or None (unsatisfiable / out of budget)."""
        found = self.models(horizon, mode, 1 if mode == "ignore" else 0)  # opt: improve to the optimum
        return found[-1] if found else None

    def models(self, horizon: int, mode: str, limit: int) -> list[Model]:
        """Models (atoms, cost) with the goal at `horizon`: up to `limit` (0: as the mode needs)."""
        self.extend(horizon)
        if self.query is not None:
            self.control.assign_external(clingo.Function("query", [clingo.Number(self.query)]), False)
        self.control.assign_external(clingo.Function("query", [clingo.Number(horizon)]), True)
        self.query = horizon
        config = self.control.configuration.solve
        config.opt_mode = mode
        config.models = limit
        found: list[Model] = []
        budget = self.budget
        if not budget.left():
            return found

        def keep(m: clingo.Model) -> None:
            found.append((m.symbols(shown=True), list(m.cost)))

        left = 0
        if budget.conflicts is not None:
            left = budget.conflicts - budget.used
            config.solve_limit = str(max(left, 1))
        # Asynchronous, so that this thread waits in slices and sees a stop request at once: a signal
        # is handled between the slices, never inside clingo (the models come on clingo's thread).
        with self.control.solve(on_model=keep, async_=True) as handle:
            while not handle.wait(self._slice(budget)):
                if budget.stopped or (budget.seconds is not None and not budget.left()):
                    handle.cancel()
                    budget.exceeded = True
                    break
            handle.get()
        if budget.conflicts is not None:
            spent = int(self.control.statistics["solving"]["solvers"]["conflicts"])
            budget.used += spent
            if spent >= left:
                budget.exceeded = True  # stopped by the limit: whatever was found may not be all
        return found

    @staticmethod
    def _slice(budget: Budget) -> float:
        """How long to wait for the solve before looking at the stop request and the clock again."""
        if budget.seconds is None:
            return POLL
        return min(POLL, max(budget.seconds - (time.perf_counter() - budget.started), 0.0))
