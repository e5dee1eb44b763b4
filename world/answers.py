"""What the planner answered before, by the question: the facts it was given and what it was asked.

With a budget of solver conflicts (the simulation), a plan, a check of the rest of a plan, or the
state after an action is a function of the facts alone: the same trace on any machine. The same
question comes again, and clingo grounds and solves it again for nothing: a fleet robot bidding on
a task from where it stood when it last bid, every run of a mission from its start, a replan from
a state seen before. The answers are kept, the oldest let go past KEPT.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

KEPT = 1024
_answers: dict[tuple, Any] = {}


def remembered(key: tuple, work: Callable[[], Any], keep: Callable[[], bool] = lambda: True) -> Any:
    """What `work()` answered for `key` before, else its answer now (kept if `keep()` says so after it:
    not an answer cut short by a stop request). Callers must not change what they are given."""
    if key in _answers:
        return _answers[key]
    answer = work()
    if keep():
        if len(_answers) >= KEPT:
            del _answers[next(iter(_answers))]  # the oldest
        _answers[key] = answer
    return answer
