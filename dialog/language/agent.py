"""The dialog agent: a belief over what the person wants (the action and its arguments), updated from
the parser's n-best readings and the answers to its questions; it asks for the missing or uncertain
part, asks which one when a description fits several, confirms, and gives up politely after a limit.

    agent = DialogAgent(parser, grounder)
    agent.start()                        -> "How can I help?"
    agent.hear("bring java to bob")      -> Reply("You want me to bring coffee to bob?")
    agent.hear("yes")                    -> Reply(..., done=True, goal=Goal("bring", item="coffee", person="bob"))

`conversation` keeps what was said, with the part of the goal each answer was asked for: after the
person confirms the robot did the right thing, dialog.language.learning learns from it.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from nltk.sem.logic import Expression, LambdaExpression

from dialog.language import saying
from dialog.language.grounding import Goal, Grounder, NotGrounded, body_of, head_of
from dialog.language.looks import Looks, ground_item
from dialog.language.parser import Parser, Reading
from dialog.language.words import ITEM, PERSON, PLACE, normalize

MAX_TURNS = 8  # the person's turns before the agent gives up
YES = {"yes", "yeah", "yep", "sure", "correct", "right", "ok", "okay", "y", "affirmative", "please do"}
NO = {"no", "nope", "wrong", "n", "incorrect", "not really"}
NEGATIONS = {"don't", "dont", "do not", "never", "not", "doesn't", "cancel", "never mind"}  # not "stop" ("stop by ...")
FRAGMENT = 0.6  # belief a fragment adds, against a whole parse's 1
SLOTS = {"walk": ("location",), "bring": ("item", "recipient"), "search": ("person", "location"),
         "move": ("item", "source", "destination")}
# what each argument of an action's meaning says: move(i,s,d) -> item, source, destination
ARGUMENTS = {"walk": ("location",), "bring": ("item", "recipient"), "search": ("person", "location"),
             "move": ("item", "source", "destination")}
WHICH_AT_MOST = 4  # items a description of looks may leave open for "which do you mean" (more: ask again)
QUESTIONS = {"location": "Where should I go?", "item": "What should I bring?", "person": "Who should I look for?"}


@dataclass
class Reply:
    text: str
    done: bool = False
    goal: Goal | None = None
    understood: bool = True  # False: the turn told the agent nothing it could use


@dataclass
class Said:
    """One turn of the person's: the words, and the part of the goal they were asked for."""

    text: str
    asked: str  # "command", a slot (item, recipient, location, person, source, destination), "which:<slot>"
    # or "confirm"


@dataclass
class Belief:
    action: Counter = field(default_factory=Counter)
    slots: dict[str, Counter] = field(default_factory=lambda: {s: Counter() for s in (
        "location", "item", "recipient", "person", "source", "destination")})

    def best(self, slot: str) -> list[tuple[str, float]]:
        return self.slots[slot].most_common()


class DialogAgent:
    """Holds one conversation toward one goal."""

    def __init__(self, parser: Parser, grounder: Grounder, max_turns: int = MAX_TURNS, looks: Looks | None = None):
        self.parser, self.grounder, self.max_turns = parser, grounder, max_turns
        self.looks = looks  # the items' looks, when the robot has sensed them (dialog.language.looks)
        self.belief = Belief()
        self.asked = "command"
        self.options: list[str] = []  # of a "which" question
        self.conversation: list[Said] = []
        self.questions = 0
        self.not_understood = 0
        self.readings: list[Reading] = []
        self._grounded: dict[str, list[Goal]] = {}  # a meaning's goals, grounded once per dialog

    def start(self) -> str:
        return "How can I help?"

    def proposal(self) -> Goal | None:
        """The goal the agent is asking the person to confirm, if it is."""
        return self._goal() if self.asked == "confirm" else None

    def hear(self, text: str, heard: list[tuple[str, float]] | None = None) -> Reply:
        """The person's next turn, and what the agent says back. A spoken turn may come with the
        recognizer's n-best (`heard`: text and score, best first), each weighed as evidence."""
        self.conversation.append(Said(text, self.asked))
        words = normalize(text)
        first = words.split()[0] if words else ""
        if self.asked == "confirm":
            if words in YES or first in YES:
                return Reply("Okay.", done=True, goal=self._goal())
            if words in NO or first in NO:
                self.belief = Belief()
                self.asked = "command"
                return self._ask("Sorry. What should I do?")
        if self.asked == "command" and _negated(words):  # "don't go to the kitchen" asks for nothing to do
            return self._ask("Okay, I won't. What should I do instead?")
        learned = False
        for hypothesis, score in (heard or [(text, 1.0)]):
            learned = self._update(hypothesis, score) or learned
        if len(self.conversation) >= self.max_turns:
            return Reply("Sorry, I could not understand you. I will not do anything.", done=True,
                         understood=learned)
        reply = self._next()
        if not learned:
            self.not_understood += 1
            reply.text, reply.understood = "Sorry, I didn't understand. " + reply.text, False
        return reply

    # -- the belief ------------------------------------------------------------------------------

    def _update(self, text: str, confidence: float = 1.0) -> bool:
        """Add what one turn says (believed with `confidence`) to the belief; whether it said anything usable."""
        if self.asked.startswith("which:"):
            return self._which(text, self.asked.removeprefix("which:"))
        roots = ("S",) if self.asked == "command" else ("NP", "S", "PP")
        reading = self.parser.read(text, roots)
        self.readings.append(reading)
        confidence *= reading.confidence  # a mended word ("smlat" -> smalt) is believed less than one typed right
        before = self._mass()
        # the readings that mean something here share the belief: one that grounds to nothing ("the office
        # of the office across from alice") is no evidence against the others
        parses = [p for p in reading.parses if self._means(p.meaning)] or reading.parses
        scores = [p.score for p in parses]
        top = max(scores, default=0.0)
        weights = [math.exp(s - top) for s in scores]
        total = sum(weights) or 1.0
        for parse, weight in zip(parses, weights):
            self._add_meaning(parse.meaning, confidence * weight / total)
        if self._mass() <= before + 1e-9:  # no parse means anything here: what its parts say
            for fragment in reading.fragments:
                if fragment.category == "FROM":  # "from the kitchen": where a move takes it from
                    self._add_argument("source", fragment.meaning, confidence * FRAGMENT, said_from=True)
                else:
                    self._add_meaning(fragment.meaning, confidence * FRAGMENT)
        if self.asked in ("command", "item"):
            self._add_looks(text, confidence)
        return self._mass() > before + 1e-9

    def _add_looks(self, text: str, confidence: float) -> None:
        """The item a description of its looks fits ("the yellow can"), when the building's items have
        looks and no item, or a word several items answer to ("can"), is named: the best among those
        (then its looks outweigh the word's even share), or the few close ones (then the agent asks which)."""
        named = self.belief.slots["item"]
        items = list(named) if len(named) > 1 else [] if named else list(self.grounder.building.items)
        if self.looks is None or not items or not self.looks.applies(items):
            return
        answer = ground_item(self.looks, text, items)
        if answer.item:
            self.belief.slots["item"][answer.item] += confidence * answer.confidence + sum(named.values())
        elif answer.words and len(answer.ask) <= WHICH_AT_MOST:
            for name in answer.ask:
                self.belief.slots["item"][name] += confidence / len(answer.ask)

    def _means(self, meaning: Expression) -> bool:
        """Whether a parse means anything in the building: a verb still seeking words, a goal, or a
        noun phrase that names something."""
        if isinstance(meaning, LambdaExpression):
            return True
        if head_of(meaning) in SLOTS:
            return bool(self._goals(meaning))
        try:
            return bool(self.grounder.refer(meaning).names)
        except NotGrounded:
            return False

    def _goals(self, meaning: Expression) -> list[Goal]:
        key = str(meaning)
        if key not in self._grounded:
            self._grounded[key] = self.grounder.goals(meaning)
        return self._grounded[key]

    def _add_meaning(self, meaning: Expression, weight: float) -> None:
        if isinstance(meaning, LambdaExpression):  # a verb still seeking some of its words
            meaning = body_of(meaning)
            action = head_of(meaning)
            if action in SLOTS:
                self.belief.action[action] += weight
                for slot, argument in zip(ARGUMENTS[action], meaning.uncurry()[1]):
                    # the words it has: "fetch tea" says tea; in "bring walter ..." read as bring(walter, ?)
                    # (the rest unknown), walter is a person, so he is whom to bring it to
                    self._add_argument(slot, argument, weight, ARGUMENTS[action])
            return
        action = head_of(meaning)
        if action in SLOTS:
            goals = self._goals(meaning)
            if goals:
                self.belief.action[action] += weight
            for goal in goals:
                for slot, value in goal.slots().items():
                    self.belief.slots[slot][value] += weight / len(goals)
            return
        try:  # a noun phrase: an answer, or a part of a command
            referent = self.grounder.refer(meaning)
        except NotGrounded:
            return
        for name, kind in zip(referent.names, referent.kinds):
            for slot in _slots_for(kind, self.asked):
                self.belief.slots[slot][name] += weight / len(referent.names)

    def _add_argument(self, slot: str, argument: Expression, weight: float, others: tuple[str, ...] = (),
                      said_from: bool = False) -> None:
        """What one argument of a verb still seeking others says, in the slot its place gives it
        ("take the mug from the kitchen": the kitchen is where from), when it is of a kind that fits; else
        in the first of the verb's `others` slots its kind fits (a fragment parsed with the arguments the
        wrong way round, as a sentence with an unknown word can be). A person said after "from"
        (`said_from`) is where a move takes the thing from: their office."""
        if argument.free():  # a word still missing
            return
        try:
            referent = self.grounder.refer(argument)
        except NotGrounded:
            return
        pairs = list(zip(referent.names, referent.kinds))
        if slot == "source" and said_from:  # "get the can from mallory": from her office
            people = self.grounder.building.people
            pairs = [(people[n].office, PLACE) if k == PERSON and people[n].office else (n, k) for n, k in pairs]
        fitting = [n for n, k in pairs if slot in _slots_for(k, slot)]
        if not fitting:
            for other in others:
                fitting = [n for n, k in pairs if other in _slots_for(k, other)]
                if fitting:
                    slot = other
                    break
        for name in fitting:
            self.belief.slots[slot][name] += weight / len(fitting)

    def _which(self, text: str, slot: str) -> bool:
        words = normalize(text)
        if words in NO or words in ("neither", "none", "none of them", "neither of them"):
            self.belief.slots[slot] = Counter()  # then it asks for that part again
            return True
        reading = self.parser.read(text, ("NP", "S", "PP"))
        self.readings.append(reading)
        chosen: set[str] = set()
        for meaning in [p.meaning for p in reading.parses] + [f.meaning for f in reading.fragments]:
            try:
                chosen |= set(self.grounder.refer(meaning).names) & set(self.options)
            except NotGrounded:
                pass
        if not chosen and slot == "item" and self.looks is not None and self.looks.applies(self.options):
            chosen = {i for i in [ground_item(self.looks, text, self.options).item] if i}  # "the yellow one"
        for word in normalize(text).split():  # "the second one", "113"
            index = {"first": 0, "second": 1, "third": 2, "fourth": 3, "1": 0, "2": 1, "3": 2}.get(word)
            if index is not None and index < len(self.options) and not chosen:
                chosen = {self.options[index]}
        if len(chosen) != 1:
            return False
        (name,) = chosen
        self.belief.slots[slot] = Counter({name: 1.0})
        return True

    def _mass(self) -> float:
        return sum(self.belief.action.values()) + sum(sum(c.values()) for c in self.belief.slots.values())

    # -- what to say -----------------------------------------------------------------------------

    def _next(self) -> Reply:
        action = self._action()
        if action is None:
            self.asked = "command"
            return self._ask("I can go somewhere, bring something to someone, or take something from one room to "
                             "another. How can I help?")
        for slot in SLOTS[action]:
            ranked = self.ranked(action, slot)
            if action == "search" and slot == "location" and not ranked:
                continue  # where to look need not be said: anywhere; if said, which one
            if action == "move" and not ranked:
                self.asked = slot
                it = saying.it(self.grounder.building, self._value("item"))
                return self._ask({"item": "What should I take?", "source": f"Where should I take {it} from?",
                                  "destination": f"Where should I take {it} to?"}[slot])
            if slot == "recipient" and not ranked:
                self.asked = slot
                return self._ask(f"Who should I bring {saying.it(self.grounder.building, self._value('item'))} to?")
            if not ranked:
                self.asked = slot
                recipient = self._value("recipient")
                if slot == "item" and recipient:
                    return self._ask(f"What should I bring to {saying.name(self.grounder.building, recipient)}?")
                return self._ask(QUESTIONS[slot])
            top = ranked[0][1]
            close = [name for name, mass in ranked if mass >= 0.6 * top]
            if len(close) > 1:
                self.asked, self.options = f"which:{slot}", close
                return self._ask(f"Which do you mean: {saying.choices(self.grounder.building, close)}?")
        self.asked = "confirm"
        return self._ask(f"You want me to {saying.goal_said(self.grounder.building, self._goal())}?")

    def _ask(self, text: str) -> Reply:
        self.questions += 1
        return Reply(text)

    def action(self) -> str | None:
        """The action the agent believes is wanted (inferred from the parts when no verb said it)."""
        return self._action()

    def _action(self) -> str | None:
        ranked = self.belief.action.most_common(1)
        if not ranked and self.belief.slots["source"]:
            return "move"  # only a move takes a thing from somewhere
        if not ranked and self.belief.slots["item"]:
            return "bring"  # only bringing takes an item
        if not ranked and self.belief.slots["location"]:
            return "walk"  # a place alone: going there
        if not ranked and any(self.grounder.kind_of(n) == PERSON for n in self.belief.slots["recipient"]):
            return "bring"  # "... to alice" with a verb it does not know: something to bring her
        return ranked[0][0] if ranked else None

    def ranked(self, action: str, slot: str) -> list[tuple[str, float]]:
        """The slot's values for the action, best first. A move's destination may have come as a place
        alone, which the belief keeps as a location ("take it from 101 to 102": no parse spans it)."""
        ranked = self.belief.best(slot)
        if not ranked and action == "move" and slot == "destination":
            return [(n, m) for n, m in self.belief.best("location") if n not in self.belief.slots["source"]]
        if not ranked and action == "walk" and slot == "location":  # "go to sybil next to the pod": her office
            people = self.belief.slots["person"] + Counter(
                {n: m for n, m in self.belief.slots["recipient"].items() if self.grounder.kind_of(n) == PERSON})
            offices: Counter = Counter()
            for name, mass in people.items():
                if self.grounder.building.people[name].office in self.grounder.building.locations:
                    offices[self.grounder.building.people[name].office] += mass
            return offices.most_common()
        return ranked

    def _value(self, slot: str) -> str | None:
        ranked = self.belief.best(slot)
        return ranked[0][0] if ranked else None

    def _goal(self) -> Goal | None:
        action = self._action()
        if action is None:
            return None
        if action == "walk":
            ranked = self.ranked("walk", "location")
            return Goal("walk", location=ranked[0][0] if ranked else None)
        if action == "search":
            return Goal("search", person=self._value("person"), location=self._value("location"))
        if action == "move":
            return self._move()
        recipient = self._value("recipient")
        if recipient is not None and self.grounder.kind_of(recipient) == PLACE:
            return Goal("bring", item=self._value("item"), location=recipient)
        return Goal("bring", item=self._value("item"), person=recipient)

    def _move(self) -> Goal:
        """A move's goal: the destination said as a person is their office."""
        ranked = self.ranked("move", "destination")
        destination, person = ranked[0][0] if ranked else None, None
        if destination is not None and self.grounder.kind_of(destination) == PERSON:
            destination, person = self.grounder.building.people[destination].office, destination
        return Goal("move", item=self._value("item"), source=self._value("source"), location=destination,
                    person=person)


def _negated(words: str) -> bool:
    """Whether a command says what not to do ("don't go to the kitchen", "please do not bring tea")."""
    said = words.removeprefix("please ").split()
    return bool(said) and (said[0] in NEGATIONS or " ".join(said[:2]) in NEGATIONS)


def _slots_for(kind: str, asked: str) -> tuple[str, ...]:
    """The slots an entity of this kind may fill (the one asked for first)."""
    fits = {PERSON: ("recipient", "person", "destination"), ITEM: ("item",),
            PLACE: ("location", "recipient", "source", "destination")}.get(kind, ())
    if asked in fits:
        return (asked,)
    return fits[:1]
