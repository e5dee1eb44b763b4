"""CORPP: commonsense reasoning (the logical and the probabilistic reasoner) gives the POMDP its
prior, and the POMDP asks questions until it is sure enough to deliver.

`Dialog` runs one conversation: the policy picks a question, the person's answer updates the
belief, until the policy delivers. `SimulatedUser` answers as the POMDP's observation model
says people do (for the experiment; in a mission the person answers through the robot's Voice).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from dialog.pomdp import ATTRIBUTES, Model, Policy

Request = tuple[str, str, str]
MAX_QUESTIONS = 20


def belief_of(model: Model, distribution: dict[Request, float] | None) -> np.ndarray:
    """A distribution over requests as a belief vector (None: uniform over every request)."""
    states = model.states
    if distribution is None:
        return np.full(len(states), 1.0 / len(states))
    b = np.array([distribution.get(s, 0.0) for s in states])
    return b / b.sum()


def uniform_over(model: Model, requests: list[Request]) -> np.ndarray:
    allowed = set(requests)
    b = np.array([1.0 if s in allowed else 0.0 for s in model.states])
    return b / b.sum()


def question_text(attribute: str, value: str) -> str:
    if value:
        return {"item": f"Is it {value} you would like?", "room": f"Should I bring it to {value}?",
                "person": f"Is it for {value}?"}[attribute]
    return {"item": "What would you like me to bring?", "room": "Which room should I bring it to?",
            "person": "Who is it for?"}[attribute]


@dataclass
class Outcome:
    request: Request  # what the robot delivered
    questions: list[tuple[str, str, str]] = field(default_factory=list)  # (attribute, value, answer)
    reward: float = 0.0


class Dialog:
    """One conversation by a policy from a prior belief; `answer(attribute, value)` asks the person."""

    def __init__(self, policy: Policy, prior: np.ndarray):
        self.policy, self.model = policy, policy.model
        self.O = self.model.observation_matrices()
        self.belief = prior.copy()

    def next(self, asked: int, max_questions: int = MAX_QUESTIONS) -> tuple[str, str] | Request:
        """The next question (attribute, value: '' for a wh-question), or the request to deliver."""
        m, n_q = self.model, len(self.model.questions)
        action = self.policy.action(self.belief)
        if action >= n_q or asked >= max_questions:
            return m.states[action - n_q if action >= n_q else int(np.argmax(self.belief))]
        return m.questions[action]

    def hear(self, attribute: str, value: str, answer: str) -> None:
        """Take in the answer to a question (an answer outside the domain tells nothing)."""
        self.hear_hypotheses(attribute, value, [(answer, 1.0)])

    def hear_hypotheses(self, attribute: str, value: str, hypotheses: list[tuple[str, float]]) -> None:
        """Take in a recognizer's n-best answers with their scores: the belief is weighed by
        sum over hypotheses of score x P(that answer | request), as soft evidence."""
        m = self.model
        q = m.questions.index((attribute, value))
        likelihood = np.zeros(len(m.states))
        for text, score in hypotheses:
            key = text if text in ("yes", "no") else f"{attribute}:{text}"
            if key in m.observations and score > 0:
                likelihood += score * self.O[q, :, m.observations.index(key)]
        if likelihood.any():
            posterior = self.belief * likelihood
            self.belief = posterior / posterior.sum()

    def run(self, answer: Callable[[str, str], str], truth: Request | None = None,
            max_questions: int = MAX_QUESTIONS) -> Outcome:
        m = self.model
        out = Outcome(("", "", ""))
        while True:
            step = self.next(len(out.questions), max_questions)
            if len(step) == 3:
                out.request = step  # type: ignore[assignment]
                if truth is not None:
                    out.reward += m.reward if out.request == truth else -m.penalty
                return out
            attribute, value = step  # type: ignore[misc]
            heard = answer(attribute, value)
            out.questions.append((attribute, value, heard))
            out.reward -= m.wh_cost if value == "" else m.polar_cost
            self.hear(attribute, value, heard)


class SimulatedUser:
    """Answers as the observation model says: a wh-answer right with 1/n^0.1, a polar one with 0.95."""

    def __init__(self, truth: Request, model: Model, rng: np.random.Generator):
        self.truth, self.model, self.rng = truth, model, rng

    def __call__(self, attribute: str, value: str) -> str:
        a = ATTRIBUTES.index(attribute)
        right = self.truth[a]
        if value:
            correct = self.rng.random() < self.model.polar_accuracy
            return ("yes" if value == right else "no") if correct else ("no" if value == right else "yes")
        if self.rng.random() < self.model.wh_accuracy(attribute):
            return right
        others = [v for v in self.model.values[a] if v != right]
        return others[int(self.rng.integers(len(others)))] if others else right
