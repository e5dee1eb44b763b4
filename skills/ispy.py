"""I Spy at a table (Thomason et al. 2016) and fetching an object by its words.

`play_ispy` explores the objects on the table with every behaviour, then plays rounds with the
person there: the person describes an object and the robot points at its guesses until told yes;
the robot describes one with its best words, the person guesses, and the robot asks whether words
fit. Every answer is a label; the word classifiers (dialog/grounding) retrain as they come, and all
of it is kept atomically in the data folder's `learned/ispy.json` for later runs.

`fetch_object` picks, among objects on the table, the one the words of a request fit best ("bring me
the full red bottle"), from what I Spy games taught, and grasps and lifts it; words it was never
taught get "I don't know that word yet".

Both are one coroutine each: the game yields each HAL request (a question, a point, an arm
behaviour) and goes on when it is done. Questions are of kind `ispy_describe`, `ispy_is_it`
(about the object pointed at), `ispy_guess` (choices: the objects still possible) and `ispy_word`
(about `word=object`), so simulated players can answer (hal/sim/people.py).
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

from py_trees.common import Status

from hal.interfaces import Question
from hal.request import DONE, Request
from skills.asking import ANSWER_TIMEOUT, CHANNELS, answer_text
from skills.base import Coroutine
from skills.manipulation import NO_ARM, explore
from skills.ports import PortInformation

YES = {"yes", "sure", "yeah", "yep"}
WORDS_FILE = "learned/ispy.json"
Game = Generator[Request, Request, Status]


class Playing(Coroutine):
    """A game of questions, pointing and arm behaviours, as one coroutine."""

    def ask(self, question: Question) -> Request:
        robot = self.context.require_robot(self.TAG)
        device = robot.screen if self.get_input("channel") == "screen" else robot.voice
        self.emit("asked", text=question.text, question=question.kind, about=question.about)
        return device.ask(question, self.get_input("timeout"))

    def heard(self, request: Request) -> str | None:
        if request.status != DONE:
            return None
        text = answer_text(request.result).strip()
        self.emit("answered", text=text, by=request.feedback.get("person", ""))
        return text

    def kept(self):
        from dialog.grounding.game import CorruptWords, Words, load_words

        try:
            return load_words(self.context.data / WORDS_FILE)
        except CorruptWords as error:
            self.emit("words_unreadable", reason=str(error))
            return Words()

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        problems = {}
        if literals.get("channel", "screen") not in CHANNELS:
            problems["channel"] = f"channel is voice or screen, not '{literals['channel']}'"
        if not isinstance(literals.get("objects", []), list):
            problems["objects"] = "objects is a list of the building's objects on the table"
        return problems


CHANNEL = PortInformation(str, default_value="screen", description="voice or screen")
TIMEOUT = PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait per answer")
TABLE = PortInformation(list, description="the objects on the table (the building's names)")


class PlayIspy(Playing, tag="play_ispy"):
    """Explore the objects on the table, then play `rounds` of I Spy with the person there, learning
    the words from every answer; what it learned is kept in the data folder's learned/ispy.json."""

    INPUT_PORTS = {
        "objects": TABLE,
        "rounds": PortInformation(int, default_value=4, description="rounds (a person's turn and the robot's)"),
        "trials": PortInformation(int, default_value=2, description="explorations of each object"),
        "channel": CHANNEL,
        "timeout": TIMEOUT,
    }
    OUTPUT_PORTS = {"guesses": PortInformation(list, default_value=[], description="the robot's guesses per round")}

    def steps(self) -> Game:
        from dialog.grounding.game import Grounder, save_words, words_of

        table = [str(o) for o in self.get_input("objects")]
        words = self.kept()
        arm = self.context.require_robot(self.TAG).arm
        if arm is None:
            return self.fail(NO_ARM)
        for obj in table:  # the trials not yet kept from earlier games
            for _ in range(max(0, self.get_input("trials") - len(words.explorations.get(obj, [])))):
                skipped: list[str] = []
                sensed = yield from explore(arm, obj, skipped)
                if sensed is None:
                    return self.fail(f"could not explore {obj}: {'; '.join(skipped)}")
                words.explored(obj, sensed)
        grounder = Grounder(words)
        rng, guesses = self.context.rng, []
        for round_ in range(1, self.get_input("rounds") + 1):
            # the person's turn: they describe, the robot points until it is the one
            answer = yield self.ask(Question("Please pick an object that you see and describe it to me in one phrase.",
                                             kind="ispy_describe", choices=tuple(table)))
            description = self.heard(answer)
            if not description:
                return self.fail("nobody described an object")
            said = words_of(description)
            unknown = [w for w in said if not grounder.knows(w)]
            if unknown:
                self.context.require_robot(self.TAG).voice.say(
                    f"I don't know the word{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} yet.")
                self.emit("new_words", words=unknown)
            target, tries = None, 0
            for obj in grounder.ranked(said, table, rng):
                yield arm.point(obj)
                tries += 1
                reply = self.heard((yield self.ask(Question("Is this the object you have in mind?", kind="ispy_is_it",
                                                            about=obj))))
                if reply is None:
                    return self.fail("nobody answered whether the guess was right")
                if set(reply.lower().split()) & YES:
                    target = obj
                    break
            if target is None:
                return self.fail(f"none of the objects is what '{description}' described")
            guesses.append(tries)
            for word in said:
                grounder.learn(word, target, True)
            # the robot's turn: it describes an object, the person guesses, then it asks about words
            mine = table[(round_ - 1) % len(table)] if len(table) else ""
            chosen, unsure = grounder.describe(mine, table, rng)
            if chosen:
                left = list(table)
                text = f"I am thinking of an object I would describe as {', and '.join(chosen)}."
                while left:
                    guess = self.heard((yield self.ask(Question(text, kind="ispy_guess", about=",".join(chosen),
                                                                choices=tuple(left)))))
                    if guess is None or guess not in left:
                        return self.fail(f"no guess among {', '.join(left)}")
                    if guess == mine:
                        break
                    left.remove(guess)
                yield arm.point(mine)
                for word in chosen + unsure:
                    reply = self.heard((yield self.ask(Question(
                        f"Would you use the word '{word}' when describing this object?", kind="ispy_word",
                        about=f"{word}={mine}"))))
                    if reply is not None:
                        grounder.learn(word, mine, bool(set(reply.lower().split()) & YES))
            self.emit("ispy_round", round=round_, described=description, target=target, guesses=tries,
                      robot_described=mine, words=chosen)
        save_words(self.context.data / WORDS_FILE, words)
        self._set_output("guesses", guesses)
        return Status.SUCCESS


class FetchObject(Playing, tag="fetch_object"):
    """Pick the object on the table that the words of `request` fit best (from what I Spy games
    taught) and grasp and lift it; FAILURE when it knows none of the words, or cannot lift it."""

    INPUT_PORTS = {
        "objects": TABLE,
        "request": PortInformation(str, description='what to bring, in words ("the full red bottle")'),
        "channel": CHANNEL,
        "timeout": TIMEOUT,
    }
    OUTPUT_PORTS = {"object": PortInformation(str, default_value="", description="the object it took")}

    def steps(self) -> Game:
        from dialog.grounding.game import Grounder, request_words, save_words

        table = [str(o) for o in self.get_input("objects")]
        words = self.kept()
        missing = [o for o in table if o not in words.explorations]
        robot = self.context.require_robot(self.TAG)
        if robot.arm is None:
            return self.fail(NO_ARM)
        for obj in missing:  # never explored: explore it now, so its words can be judged
            skipped: list[str] = []
            sensed = yield from explore(robot.arm, obj, skipped)
            if sensed is None:
                return self.fail(f"could not explore {obj}: {'; '.join(skipped)}")
            words.explored(obj, sensed)
        if missing:  # kept, so a retry or the next request need not explore again
            save_words(self.context.data / WORDS_FILE, words)
        grounder = Grounder(words)
        said = request_words(self.get_input("request"))
        known = [w for w in said if grounder.knows(w)]
        unknown = [w for w in said if not grounder.knows(w)]
        if unknown:
            robot.voice.say(f"I don't know the word{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} yet.")
            self.emit("new_words", words=unknown)
        if not known:
            return self.fail(f"I don't know any of the words of '{self.get_input('request')}' yet")
        best = grounder.ranked(known, table, self.context.rng)[0]
        scores = {o: round(grounder.match(known, o), 3) for o in table}
        self.emit("chose", object=best, words=known, scores=scores)
        for step in ("reach", "grasp", "lift"):
            done = yield robot.arm.reach(best) if step == "reach" else getattr(robot.arm, step)()
            if done.status != DONE:
                return self.fail(f"could not {step} {best}: {done.reason}")
        self._set_output("object", best)
        return Status.SUCCESS
