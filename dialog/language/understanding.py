"""One command understood, as data a caller can use: the goal (when the agent would ask to confirm
it), else its question, and in either case its belief over every part of the goal.

    understood = understand(learner, "bring it to sybil")
    understood.question                  -> "What should I bring to sybil?"
    understood.belief["person"]          -> {"value": "sybil", "confidence": 0.6}
    understood.as_json()                 -> what `bwi understand --json` prints

Each call holds a fresh dialog (dialog.language.agent) with the learner's parser and grounder, so
many commands are understood in one process with the lexicon built once (`bwi understand -`,
bench/language.py).

The belief's slots are the study's: action; location (where to go, or a delivery's room); person
(whom to bring it to, to look for, or whose room a move takes it to); item; source (where a move
takes it from); goal (where a move takes it). A slot's confidence is the belief mass of its best
value over the turn's evidence (its total mass, at least 1): a whole parse all of whose readings
agree gives 1, a fragment of one 0.6 (dialog.language.agent.FRAGMENT), two places a description fits
equally 0.5 each (and "tied" lists both).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Protocol

from dialog.language.agent import DialogAgent
from dialog.language.goal import Goal
from dialog.language.grounding import Grounder
from dialog.language.looks import Looks
from dialog.language.parser import Parser
from dialog.language.words import PERSON, PLACE

MAX_TEXT = 500  # characters of one utterance read; the rest is left out, and said so
BELIEF_SLOTS = ("action", "location", "person", "item", "source", "goal")


class HasParser(Protocol):
    """What understanding needs of a learner (dialog.language.learning.Learner)."""

    parser: Parser
    grounder: Grounder


@dataclass
class Understanding:
    """What the agent made of one command."""

    goal: Goal | None  # what it would ask the person to confirm
    question: str | None  # else what it asks
    belief: dict[str, dict[str, Any]]  # slot -> {"value": best or None, "confidence": 0..1}
    parses: list[tuple[str, float]] = field(default_factory=list)  # meaning, score; best first
    unknown: list[str] = field(default_factory=list)  # words the lexicon does not have
    note: str = ""  # e.g. that only part of a long text was read

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"goal": self.goal.as_dict() if self.goal else None, "question": self.question,
                               "belief": self.belief, "parses": [[m, s] for m, s in self.parses],
                               "unknown": self.unknown}
        if self.note:
            out["note"] = self.note
        return out


def understand(learner: HasParser, text: str, looks: Looks | None = None) -> Understanding:
    """The first turn of a fresh dialog about `text` (its first MAX_TEXT characters); with `looks`, the
    items' looks ground descriptions of them ("the yellow can": dialog.language.looks)."""
    agent = DialogAgent(learner.parser, learner.grounder, looks=looks)
    reply = agent.hear(text[:MAX_TEXT])
    reading = agent.readings[-1] if agent.readings else None
    goal = agent.proposal()
    return Understanding(goal=goal, question=None if goal else reply.text, belief=belief_of(agent),
                         parses=[(str(p.meaning), round(p.score, 3)) for p in (reading.parses if reading else [])],
                         unknown=list(reading.unknown) if reading else [],
                         note=f"only the first {MAX_TEXT} characters were read" if len(text) > MAX_TEXT else "")


def belief_of(agent: DialogAgent) -> dict[str, dict[str, Any]]:
    """The agent's belief over the study's slots, each its best value and that value's confidence."""
    belief, kind_of = agent.belief, agent.grounder.kind_of
    recipients = belief.slots["recipient"]
    places = belief.slots["location"] + Counter({n: m for n, m in recipients.items() if kind_of(n) == PLACE})
    if not places and agent.action() == "walk":  # going to someone: to their office
        places = Counter(dict(agent.ranked("walk", "location")))
    destinations = Counter(dict(agent.ranked(agent.action() or "", "destination")))
    people = belief.slots["person"] + Counter({n: m for n, m in (recipients + destinations).items()
                                               if kind_of(n) == PERSON})  # a move's to someone: its goal's person
    counters = {"location": places, "person": people, "item": belief.slots["item"],
                "source": belief.slots["source"], "goal": _rooms(agent, destinations)}
    out = {"action": _best(belief.action)}
    if out["action"]["value"] is None and (inferred := agent.action()) is not None:
        # no verb said it; what the parts imply ("... to alice": bringing), as surely as the parts are
        out["action"] = {"value": inferred, "confidence": max(_best(c)["confidence"] for c in counters.values())}
    out |= {slot: _best(counters[slot]) for slot in BELIEF_SLOTS[1:]}
    return out


def _rooms(agent: DialogAgent, destinations: Counter) -> Counter:
    """A move's destinations as rooms (a person's: their office), for the study's "goal"."""
    rooms: Counter = Counter()
    for name, mass in destinations.items():
        is_person = agent.grounder.kind_of(name) == PERSON
        rooms[agent.grounder.building.people[name].office if is_person else name] += mass
    return rooms


def _best(counter: Counter) -> dict[str, Any]:
    """The best value and its confidence; with "tied", every value as likely as it (then which one is
    "value" says nothing: the first in the building's order)."""
    ranked = counter.most_common()
    if not ranked or ranked[0][1] <= 0:
        return {"value": None, "confidence": 0.0}
    name, mass = ranked[0]
    out: dict[str, Any] = {"value": name, "confidence": round(min(1.0, mass / max(1.0, sum(counter.values()))), 3)}
    tied = [n for n, m in ranked if m >= mass - 1e-9]
    if len(tied) > 1:
        out["tied"] = tied
    return out
