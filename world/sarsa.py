"""Learning which of several good plans is really fastest: SARSA(lambda) over a partial policy.

The partial policy is the graph of all plans within a suboptimality bound (`Planner.all_plans`):
in each state it passes through, the actions some plan takes there, and the state each leads to.
The learner picks among those actions (epsilon-greedy on Q), and after every action updates Q
with the reward minus its measured duration, with eligibility traces, as the BWIBots did
(Khandelwal et al. 2014: alpha 0.2, gamma 0.9999, lambda 0.9, epsilon 0.2). Q starts from the
planner's cost estimates, so the first choice is the planner's, and learning corrects it.

A state is the knowledge base's fluents without those that only count (the battery level, the
doors visited), so plans that reach the same situation by different routes share it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from world.diagnostics import Diagnostic, LoadError
from world.planner import Plan
from world.storage import load_learned, save_json

COUNTING = ("battery(", "visited(")


def situation(fluents: Iterable[str]) -> str:
    """A state's key: a short hash of its fluents (sorted), counting fluents left out."""
    kept = sorted(f for f in fluents if not f.startswith(COUNTING))
    return hashlib.sha1(";".join(kept).encode()).hexdigest()[:16]


@dataclass
class PartialPolicy:
    """Which actions the plans take in which state, and where each leads."""

    choices: dict[str, list[str]] = field(default_factory=dict)  # state -> actions, in plan order
    leads_to: dict[tuple[str, str], str] = field(default_factory=dict)  # (state, action) -> next state
    estimate: dict[tuple[str, str], float] = field(default_factory=dict)  # planner's seconds, to the goal
    plans: list[Plan] = field(default_factory=list)

    @classmethod
    def of(cls, plans: Sequence[Plan]) -> PartialPolicy:
        policy = cls(plans=list(plans))
        for plan in plans:
            keys = [situation(s) for s in plan.states]
            to_go = np.cumsum(plan.step_costs[::-1])[::-1] if plan.step_costs else []
            for t, action in enumerate(plan.actions):
                here = keys[t]
                options = policy.choices.setdefault(here, [])
                if action not in options:
                    options.append(action)
                policy.leads_to[(here, action)] = keys[t + 1]
                cost = float(to_go[t])
                policy.estimate[(here, action)] = min(policy.estimate.get((here, action), cost), cost)
        return policy

    def start(self) -> str:
        return situation(self.plans[0].states[0])


def plan_keys(plan: Plan) -> list[tuple[str, str]]:
    """(state, action) for each step of a plan."""
    return list(zip([situation(s) for s in plan.states], plan.actions))


@dataclass
class Sarsa:
    """SARSA(lambda) with accumulating traces; Q in negative seconds, kept by (state, action)."""

    alpha: float = 0.2
    gamma: float = 0.9999
    lam: float = 0.9
    epsilon: float = 0.2
    q: dict[tuple[str, str], float] = field(default_factory=dict)
    durations: dict[tuple[str, str], float] = field(default_factory=dict)  # mean measured seconds
    visits: dict[tuple[str, str], int] = field(default_factory=dict)
    episodes: int = 0
    traces: dict[tuple[str, str], float] = field(default_factory=dict)

    def value(self, state: str, action: str, policy: PartialPolicy) -> float:
        return self.q.get((state, action), -policy.estimate.get((state, action), 0.0))

    def choose(self, state: str, policy: PartialPolicy, rng: np.random.Generator | None = None) -> str | None:
        """Epsilon-greedy with `rng`; greedy without it."""
        options = policy.choices.get(state, [])
        if not options:
            return None
        if rng is not None and rng.random() < self.epsilon:
            return options[int(rng.integers(len(options)))]
        values = [self.value(state, a, policy) for a in options]
        return options[int(np.argmax(values))]  # ties: the first, i.e. the planner's order

    def greedy_path(self, state: str, policy: PartialPolicy, first: str | None = None) -> list[str]:
        """The actions the learner would take from `state` without exploring (starting with `first`)."""
        path: list[str] = []
        action = first or self.choose(state, policy)
        while action is not None and len(path) < 100:
            path.append(action)
            state = policy.leads_to[(state, action)]
            action = self.choose(state, policy)
        return path

    def begin_episode(self) -> None:
        self.traces = {}

    def update(self, state: str, action: str, seconds: float, policy: PartialPolicy,
               next_state: str | None = None, next_action: str | None = None) -> float:
        """One step's update (next_action None: the episode ended). Returns the TD error."""
        key = (state, action)
        n = self.visits.get(key, 0) + 1
        self.visits[key] = n
        self.durations[key] = self.durations.get(key, seconds) + (seconds - self.durations.get(key, seconds)) / n
        target = -seconds
        if next_state is not None and next_action is not None:
            target += self.gamma * self.value(next_state, next_action, policy)
        error = target - self.value(state, action, policy)
        self.traces[key] = self.traces.get(key, 0.0) + 1.0
        for k, e in list(self.traces.items()):
            self.q[k] = self.value(k[0], k[1], policy) + self.alpha * error * e
            self.traces[k] = e * self.gamma * self.lam
        if next_action is None:
            self.episodes += 1
            self.traces = {}
        return error

    def plan_cost(self, plan: Plan) -> float:
        """A plan's cost by what was measured (the planner's estimate for actions never tried)."""
        return sum(self.durations.get(k, c) for k, c in zip(plan_keys(plan), plan.step_costs))

    # -- kept across runs, one file per goal -----------------------------------------------------

    def save(self, path: str | Path, goal: str) -> None:
        def pack(table: dict[tuple[str, str], float | int]) -> dict[str, float | int]:
            return {f"{s} {a}": v for (s, a), v in sorted(table.items())}

        save_json(path, {"goal": goal, "episodes": self.episodes, "q": pack(self.q),
                         "durations": pack(self.durations), "visits": pack(self.visits),
                         "parameters": {"alpha": self.alpha, "gamma": self.gamma, "lambda": self.lam,
                                        "epsilon": self.epsilon}})

    @classmethod
    def load(cls, path: str | Path, **parameters: float) -> Sarsa:
        data = load_learned(path, "learned values", ("q", "durations", "visits"))
        if not isinstance(data.get("episodes", 0), int) or any(
                " " not in k for t in ("q", "durations", "visits") for k in data.get(t, {})):
            raise LoadError([Diagnostic(str(path), 1, 1, "learned values: not what bwibots writes "
                                                         "(episodes a whole number, keys 'STATE ACTION')")])

        def unpack(table: dict[str, float]) -> dict[tuple[str, str], float]:
            return {tuple(k.split(" ", 1)): v for k, v in table.items()}  # type: ignore[misc]

        return cls(**parameters, q=unpack(data.get("q", {})), durations=unpack(data.get("durations", {})),
                   visits={k: int(v) for k, v in unpack(data.get("visits", {})).items()},
                   episodes=int(data.get("episodes", 0)))


def values_file(folder: str | Path, goal: str) -> Path:
    """Where the values for one goal are kept: a readable name plus a hash of the goal's text."""
    readable = "".join(c if c.isalnum() else "_" for c in goal)[:48].strip("_")
    return Path(folder) / f"{readable}-{hashlib.sha1(goal.encode()).hexdigest()[:8]}.json"
