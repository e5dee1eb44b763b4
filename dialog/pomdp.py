"""CORPP's POMDP: which question to ask next to find out the request <item, room, person>, and when
to deliver; solved by point-based value iteration (PBVI, Pineau et al. 2003) in numpy.

States are the requests (the episode ends with a delivery, so no terminal state is needed).
Actions: three wh-questions (which item / room / person?), one polar question per value ("is it
coffee?"), one delivery per request. Observations: every value, yes and no. The defaults are the
original CORPP model's: a wh-answer is right with probability 1/n^0.1 for n values (the rest
spread evenly), a polar answer with 0.95; a wh-question costs 1, a polar one 2, a right delivery
earns 50, a wrong one costs `penalty`.

Solved policies are cached on disk (atomically), keyed by everything that defines them.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from world.stop import StopRequest
from world.storage import write_atomically

ATTRIBUTES = ("item", "room", "person")


@dataclass(frozen=True)
class Model:
    values: tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]  # items, rooms, persons
    penalty: float = 60.0
    reward: float = 50.0
    wh_cost: float = 1.0
    polar_cost: float = 2.0
    polar_accuracy: float = 0.95
    wh_exponent: float = 0.1
    discount: float = 0.99

    # -- the spaces ------------------------------------------------------------------------------

    @property
    def states(self) -> list[tuple[str, str, str]]:
        items, rooms, persons = self.values
        return [(i, r, p) for i in items for r in rooms for p in persons]

    @property
    def observations(self) -> list[str]:
        return [f"{k}:{v}" for k, vs in zip(ATTRIBUTES, self.values) for v in vs] + ["yes", "no"]

    @property
    def questions(self) -> list[tuple[str, str]]:
        """(attribute, value) for each question: value '' for a wh-question."""
        return [(k, "") for k in ATTRIBUTES] + [(k, v) for k, vs in zip(ATTRIBUTES, self.values) for v in vs]

    def wh_accuracy(self, attribute: str) -> float:
        return 1.0 / len(self.values[ATTRIBUTES.index(attribute)]) ** self.wh_exponent

    # -- the matrices ----------------------------------------------------------------------------

    def observation_matrices(self) -> np.ndarray:
        """O[q, s, o]: the probability of answer o to question q in state s."""
        states, obs = self.states, self.observations
        index = {o: j for j, o in enumerate(obs)}
        out = np.zeros((len(self.questions), len(states), len(obs)))
        for q, (k, v) in enumerate(self.questions):
            a = ATTRIBUTES.index(k)
            for s, state in enumerate(states):
                if v == "":
                    n, right = len(self.values[a]), self.wh_accuracy(k)
                    for value in self.values[a]:
                        out[q, s, index[f"{k}:{value}"]] = right if value == state[a] else (1 - right) / max(n - 1, 1)
                else:
                    yes = self.polar_accuracy if state[a] == v else 1 - self.polar_accuracy
                    out[q, s, index["yes"]], out[q, s, index["no"]] = yes, 1 - yes
        return out

    def question_costs(self) -> np.ndarray:
        return np.array([-self.wh_cost if v == "" else -self.polar_cost for _, v in self.questions])

    def delivery_rewards(self) -> np.ndarray:
        """R[d, s] for delivering request d in state s."""
        n = len(self.states)
        return np.where(np.eye(n, dtype=bool), self.reward, -self.penalty)

    def key(self) -> str:
        return hashlib.sha1(json.dumps(self.__dict__, sort_keys=True, default=list).encode()).hexdigest()[:16]


@dataclass
class Policy:
    """Alpha vectors and the action each stands for: a question index, or len(questions) + delivery."""

    alphas: np.ndarray
    actions: np.ndarray
    model: Model
    seconds: float = 0.0

    def action(self, belief: np.ndarray) -> int:
        return int(self.actions[int(np.argmax(self.alphas @ belief))])

    def value(self, belief: np.ndarray) -> float:
        return float(np.max(self.alphas @ belief))


def update(belief: np.ndarray, O: np.ndarray, question: int, observation: int) -> np.ndarray:
    """Bayes: the belief after hearing `observation` to `question`."""
    posterior = belief * O[question, :, observation]
    total = posterior.sum()
    return posterior / total if total > 0 else belief


def belief_points(model: Model, starts: list[np.ndarray], n: int, rng: np.random.Generator,
                  depth: int = 8) -> np.ndarray:
    """Beliefs reachable from `starts` by asking random questions and hearing likely answers."""
    O = model.observation_matrices()
    points = [b / b.sum() for b in starts]
    points += list(np.eye(len(model.states)))  # certainty about each request
    while len(points) < n:
        b = starts[int(rng.integers(len(starts)))].copy()
        b /= b.sum()
        truth = int(rng.choice(len(b), p=b))
        for _ in range(int(rng.integers(1, depth + 1))):
            q = int(rng.integers(len(model.questions)))
            o = int(rng.choice(O.shape[2], p=O[q, truth]))
            b = update(b, O, q, o)
            points.append(b)
    return np.array(points[:max(n, len(starts))])


def solve(model: Model, starts: list[np.ndarray], points: int = 600, iterations: int = 60, seed: int = 0,
          tolerance: float = 1e-4, progress: Callable[[int, int], None] | None = None,
          stop: StopRequest | None = None) -> Policy:
    """PBVI: point-based backups over beliefs reached from `starts` until the values settle.
    `progress(done, total)` hears after each backup (total: the most there may be). A `stop` request
    (Ctrl-C) is looked at before each question's backup (a few milliseconds each; a whole solve takes
    up to a minute) and raises `Stopped`."""
    started = time.perf_counter()
    rng = np.random.default_rng(seed)
    B = belief_points(model, starts, points, rng)
    O = model.observation_matrices()  # (Q, S, Obs)
    costs = model.question_costs()
    deliver = model.delivery_rewards()  # (D, S)
    n_q = len(model.questions)
    # Only the answers a question can get: a polar question's yes and no, a wh-question's values. The
    # others have probability 0 in every state and add nothing to a backup, and there are 15 of them.
    answers = [np.flatnonzero(O[q].any(axis=0)) for q in range(n_q)]
    likely = [np.ascontiguousarray(O[q][:, answers[q]].T) for q in range(n_q)]  # (answers, S)
    alphas = deliver.copy()
    actions = n_q + np.arange(len(deliver))
    previous = None
    for iteration in range(iterations):
        if progress is not None:
            progress(iteration, iterations)
        candidates, cand_actions = [deliver], [n_q + np.arange(len(deliver))]
        for q in range(n_q):
            if stop is not None:
                stop.check()
            weighted = B[:, None, :] * likely[q][None, :, :]  # (B, answers, S)
            pick = np.argmax(weighted @ alphas.T, axis=2)  # (B, answers): best alpha for each answer
            future = (alphas[pick] * likely[q][None, :, :]).sum(axis=1)  # (B, S)
            candidates.append(costs[q] + model.discount * future)
            cand_actions.append(np.full(len(B), q))
        stacked = np.concatenate(candidates)  # (D + Q*B, S)
        stacked_actions = np.concatenate(cand_actions)
        chosen = np.argmax(B @ stacked.T, axis=1)  # per belief, the best of all backed-up vectors
        keep = np.unique(chosen)
        alphas, actions = stacked[keep], stacked_actions[keep]
        value = np.max(B @ alphas.T, axis=1)
        if previous is not None and np.max(np.abs(value - previous)) < tolerance:
            break
        previous = value
    if progress is not None:
        progress(iterations, iterations)  # settled: done, however many backups it took
    return Policy(alphas, actions, model, time.perf_counter() - started)


def cached_solve(model: Model, starts: list[np.ndarray], folder: str | Path,
                 progress: Callable[[int, int], None] | None = None, stop: StopRequest | None = None,
                 **options) -> Policy:
    """`solve`, or the policy solved before for the same model, start beliefs and options (a solve
    given up on a `stop` request keeps nothing)."""
    digest = hashlib.sha1(model.key().encode() + b"".join(np.round(b, 6).tobytes() for b in starts)
                          + json.dumps(options, sort_keys=True).encode()).hexdigest()[:20]
    path = Path(folder) / f"corpp-{digest}.npz"
    if path.exists():
        with np.load(path) as data:
            return Policy(data["alphas"], data["actions"], model, float(data["seconds"]))
    policy = solve(model, starts, progress=progress, stop=stop, **options)
    buffer = io.BytesIO()
    np.savez(buffer, alphas=policy.alphas, actions=policy.actions, seconds=policy.seconds)
    write_atomically(path, buffer.getvalue())
    return policy
