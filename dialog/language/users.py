"""Simulated users for the language experiment (Table 2): people who word commands the way people do.

Each user, from a seed, has habits: the verbs they use ("bring", "fetch", "deliver", "take", ...),
filler words, how they name people (first name, full name, nickname, title) and places (owner's
office, room number, names, kind), the words they use for items (name, alias, a few words around
it), and how often they misspell. Misspellings recur across users (each word has the same few
likely slips), as real ones do. A user may leave a part out ("bring coffee"), and answers the
agent's questions about their goal, in the words they are used to unless the robot did not
understand (then, sometimes, in others); they confirm only the goal they meant, and walk away
after a few "I didn't understand"s in a row.
"""

from __future__ import annotations

import random
import zlib
from dataclasses import dataclass

from dialog.language.agent import DialogAgent
from dialog.language.grounding import Goal
from world.building import Building

BRING_VERBS = ["bring", "bring", "fetch", "deliver", "take", "get", "carry"]
WALK_VERBS = ["go to", "go to", "walk to", "head to", "navigate to", "move to", "drive to"]
FILLERS = ["", "", "please", "could you", "can you please", "hey robot", "i would like you to", "um"]
ITEM_WRAPS = ["{}", "{}", "some {}", "a {}", "the {}", "a cup of {}", "my {}"]
TO_WORDS = ["to", "to", "for"]
# Words people use for things that no building file lists: shared by the whole population of users,
# so that what one conversation teaches, the next person may say.
FOLK_WORDS = {"coffee": ["joe", "espresso", "latte"], "tea": ["chai", "earl grey"], "sandwich": ["sub", "hoagie"],
              "soda": ["cola", "coke", "soft drink"], "calendar": ["day planner", "planner", "agenda"]}


@dataclass
class Outcome:
    goal: Goal
    understood: Goal | None  # what the agent ended with
    questions: int
    not_understood: int
    turns: int
    transcript: list[tuple[str, str]]

    @property
    def completed(self) -> bool:
        return self.understood == self.goal


class SimulatedUser:
    """One person with their own habits of speech."""

    def __init__(self, building: Building, seed: int):
        self.building, self.rng = building, random.Random(seed)
        r = self.rng
        self.verbs = r.sample(BRING_VERBS, 2)
        self.walks = r.sample(WALK_VERBS, 2)
        self.filler = r.choice(FILLERS)
        self.slips = r.choice([0.0, 0.1, 0.25])  # chance a word is misspelled
        self.leaves_out = r.random() < 0.3
        # Told what to ask for by a picture, as the paper's users were ("the item in slot 5"), most people
        # call an item by a word of their own.
        self.folk = r.choice([0.6, 0.8, 1.0])
        self.patience = r.choice([2, 3, 4])  # "I didn't understand"s in a row before they walk away
        self.habit: dict[str, str] = {}  # the word they use for each item, once they have chosen
        self.rephrase = False  # the robot did not understand: say it another way
        self.said: dict[str, str] = {}  # the word they last used for each item

    # -- how they say things --------------------------------------------------------------------

    def _spell(self, word: str) -> str:
        if len(word) < 4 or self.rng.random() >= self.slips:
            return word
        return self.rng.choice(_slips(word))

    def _item(self, item: str) -> str:
        listed = [item, *self.building.items[item].aliases]
        if item not in self.habit:
            folk = FOLK_WORDS.get(item, []) if self.rng.random() < self.folk else []
            self.habit[item] = self._spell(self.rng.choice(folk or listed))
        word = self.habit[item]
        if self.rephrase:  # another of the words they know for it than the one just not understood
            word = self.rng.choice([w for w in listed + FOLK_WORDS.get(item, []) if w != self.said.get(item)])
        self.said[item] = word
        return self.rng.choice(ITEM_WRAPS).format(word)

    def _person(self, name: str) -> str:
        p = self.building.people[name]
        ways = [name, name] + ([p.full_name] if p.full_name else []) + p.nicknames + ([p.title] if p.title else [])
        return " ".join(self._spell(w) for w in self.rng.choice(ways).lower().split())

    def _place(self, name: str) -> str:
        location = self.building.locations[name]
        owners = self.building.owners_of(name)
        ways = [f"{self._person(o)}'s office" for o in owners]
        for own in location.names:
            ways.append(f"{location.kind} {own}" if own.isdigit() else f"the {own}")
            if own.isdigit():
                ways.append(f"room {own}")
        return self.rng.choice(ways or [f"the {location.kind}"])

    def command(self, goal: Goal) -> str:
        r = self.rng
        if goal.action == "walk":
            said = f"{r.choice(self.walks)} {self._place(goal.location)}"
        elif self.leaves_out and r.random() < 0.5:
            said = f"{r.choice(self.verbs)} {self._item(goal.item)}"
        else:
            said = f"{r.choice(self.verbs)} {self._item(goal.item)} {r.choice(TO_WORDS)} {self._person(goal.person)}"
        return f"{self.filler} {said}".strip()

    def answer(self, question: str, goal: Goal, agent: DialogAgent) -> str:
        if "You want me to" in question:
            return "yes" if agent.proposal() == goal else "no"
        if "Which do you mean" in question:
            options = agent.options
            meant = goal.location if goal.action == "walk" else goal.person or goal.location
            if meant in options:
                return self.rng.choice([str(options.index(meant) + 1), self._place(meant)]) \
                    if meant in self.building.locations else self._person(meant)
            return "neither"
        if "bring" in question and "Who" in question:
            return self._person(goal.person) if goal.person else self._place(goal.location)
        if "What should I bring" in question:
            return self._item(goal.item) if goal.item else "nothing"
        if "Where should I go" in question:
            return self._place(goal.location) if goal.location else "nowhere"
        return self.command(goal)  # "How can I help?": say it again, maybe differently

    def converse(self, agent: DialogAgent, goal: Goal) -> Outcome:
        """Hold one conversation to convey `goal`."""
        transcript = [("robot", agent.start())]
        self.rephrase = False
        text = self.command(goal)
        missed = 0
        while True:
            transcript.append(("user", text))
            reply = agent.hear(text)
            transcript.append(("robot", reply.text))
            if reply.done:
                understood = reply.goal
                break
            missed = 0 if reply.understood else missed + 1
            if missed >= self.patience:
                transcript.append(("user", "(walks away)"))
                understood = None
                break
            self.rephrase = not reply.understood and self.rng.random() < 0.5
            text = self.answer(reply.text, goal, agent)
        return Outcome(goal, understood, agent.questions, agent.not_understood, len(agent.conversation), transcript)


def _slips(word: str) -> list[str]:
    """The same three likely misspellings of a word for everyone: a letter doubled, dropped, swapped."""
    r = random.Random(zlib.crc32(word.encode()))
    out = []
    for kind in ("double", "drop", "swap"):
        i = r.randrange(1, len(word) - 1)
        if kind == "double":
            out.append(word[:i] + word[i] + word[i:])
        elif kind == "drop":
            out.append(word[:i] + word[i + 1:])
        else:
            out.append(word[:i - 1] + word[i] + word[i - 1] + word[i + 1:])
    return out


def goals_of(building: Building, rng: random.Random, navigation: int, delivery: int) -> list[Goal]:
    """Random goals: walk to a room that has a name or an owner, and bring an item to a person."""
    places = sorted(n for n, loc in building.locations.items()
                    if loc.is_room and (loc.names or any(p.office == n for p in building.people.values())))
    people, items = sorted(building.people), sorted(building.items)
    return [Goal("walk", location=rng.choice(places)) for _ in range(navigation)] + \
        [Goal("bring", item=rng.choice(items), person=rng.choice(people)) for _ in range(delivery)]
