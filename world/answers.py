"""What the planner answered before, by the question: the facts it was given and what it was asked.

With a budget of solver conflicts (the simulation), a plan, a check of the rest of a plan, or the
state after an action is a function of the facts alone: the same trace on any machine. The same
question comes again, and clingo grounds and solves it again for nothing: a fleet robot bidding on
a task from where it stood when it last bid, every run of a mission from its start, a replan from
a state seen before. The answers are kept, the oldest let go past KEPT.
"""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable, Sequence
from typing import Any

KEPT = 512  # a plan with its states is some tens of kB: a long-lived robot keeps a few MB at most
_answers: dict[str, Any] = {}
_lock = threading.Lock()  # the robots of a fleet plan on threads of their own


def question(kind: str, facts: Sequence[str], *more: Any) -> str:
    """A question's key: a digest of what is asked and of every fact (a big floor has thousands of them,
    too many to keep a copy of for each answer)."""
    text = "\n".join([kind, repr(more), *facts])
    return hashlib.blake2b(text.encode(), digest_size=20).hexdigest()


def remembered(key: str, work: Callable[[], Any], keep: Callable[[], bool] = lambda: True) -> Any:
    """What `work()` answered for `key` before, else its answer now (kept if `keep()` says so after it:
    not an answer cut short by a stop request). Callers must not change what they are given."""
    with _lock:
        if key in _answers:
            return _answers[key]
    answer = work()  # not under the lock: another robot's question need not wait for this one
    if keep():
        with _lock:
            while len(_answers) >= KEPT:
                del _answers[next(iter(_answers))]  # the oldest
            _answers[key] = answer
    return answer
