"""Talking with people: `say`, `ask`, and the base of every skill that asks someone something.

A question goes out through the robot's Voice (spoken; the answer comes back as n-best
hypotheses, the best taken, and checked with "did you say ...?" when the recognizer was unsure;
a "no" takes its second reading) or its Screen (typed or tapped), and the skill is RUNNING until
it is answered or times out. Who answers is up to the backend: in simulation the nearest person,
or the one the question is addressed to; on a real robot whoever is there.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from hal.interfaces import PICTURES, Question
from hal.request import DONE, Request
from skills.base import Skill
from skills.ports import PortInformation
from world.facts import atom, term
from world.spoken import in_words

ANSWER_TIMEOUT = 20.0  # seconds a person has to answer
CONFIRM_BELOW = 0.6  # a spoken answer recognized less surely than this is checked: "did you say ...?"
CHANNELS = ("voice", "screen")


def answer_text(result: Any) -> str:
    """A Voice answer is a list of hypotheses, best first; a Screen answer is the text."""
    if isinstance(result, list):
        return result[0].text if result else ""
    return str(result or "")


def not_here(skill: Skill, person: str) -> None:
    """Note that `person` is not where the robot is (they did not answer there); whoever said they
    were here was wrong, and is not asked about them again. Unless `person` walks about: then the
    teller may have been right a minute ago, and the room is only ruled out for a while."""
    kb = skill.context.knowledge
    here = kb.location() if kb is not None else None
    if kb is not None and here is not None:
        kb.rule_out(person, here, skill.context.clock.now())
        skill.context.observe("-" + atom("inside", term(person), term(here)))
        teller = kb.told.pop((person, here), None)
        if teller is not None and person not in kb.moving:
            skill.emit("told_wrong", person=teller, about=person, place=here)
            skill.context.observe("-" + atom("knows", term(teller), atom("ploc", term(person))))


class Asking(Skill):
    """Ask a question; `answered(text)` decides the status. Subclasses say what `question()` is."""

    def question(self) -> Question:
        raise NotImplementedError

    def answered(self, text: str) -> Status:
        raise NotImplementedError

    def unanswered(self, reason: str) -> Status:
        self.feedback_message = reason
        self.emit("failed", reason=reason)
        return Status.FAILURE

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        problems = {}
        if literals.get("timeout", 1.0) <= 0:
            problems["timeout"] = "timeout must be positive"
        if literals.get("channel", "voice") not in CHANNELS:
            problems["channel"] = f"channel is voice or screen, not '{literals['channel']}'"
        return problems

    def channel(self) -> str:
        return self.get_input("channel") if "channel" in self.input_ports() else "voice"

    def initialise(self) -> None:
        robot = self.context.require_robot(self.TAG)
        question = self.question()
        device = robot.screen if self.channel() == "screen" else robot.voice
        self._heard: list[str] | None = None  # the hypotheses of an answer being checked
        self._request: Request = device.ask(question, self.get_input("timeout"))
        self.emit("asked", text=question.text, question=question.kind, channel=self.channel())

    def update(self) -> Status:
        if self._request.pending:
            return Status.RUNNING
        if self._heard is not None:  # the answer to "did you say ...?"
            return self._checked()
        text = answer_text(self._request.result).strip()
        if self._request.status != DONE or not text:
            return self.unanswered(self._request.reason or "no answer")
        by = self._request.feedback.get("person", "")
        self.emit("answered", text=text, by=by)
        result = self._request.result
        if isinstance(result, list) and result[0].score < CONFIRM_BELOW:
            # Not sure what it heard: ask back before acting on it.
            self._heard = [h.text.strip() for h in result]
            check = Question(f"Sorry, did you say {text}?", kind="heard_right", about=text, to=by)
            self._request = self.context.require_robot(self.TAG).voice.ask(check, self.get_input("timeout"))
            self.emit("asked", text=check.text, question=check.kind, channel="voice")
            return Status.RUNNING
        return self.answered(text)

    def _checked(self) -> Status:
        heard, self._heard = self._heard or [], None
        reply = answer_text(self._request.result).strip().lower()
        if self._request.status == DONE and reply == "yes":
            self.emit("confirmed", text=heard[0])
            return self.answered(heard[0])
        if self._request.status == DONE and reply == "no" and len(heard) > 1:
            self.emit("corrected", text=heard[1], instead_of=heard[0])
            return self.answered(heard[1])  # the recognizer's second reading
        return self.unanswered(f"not sure what was said (heard '{heard[0]}')")

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_request", None) is not None:
            self._request.cancel()

    def here(self) -> str | None:
        return self.context.knowledge.location() if self.context.knowledge is not None else None


class Say(Skill, tag="say"):
    """Say something (and show it on the screen), then SUCCESS."""

    INPUT_PORTS = {"text": PortInformation(str, description="what to say")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        text = in_words(self.context.building, self.get_input("text"))  # a tree's text may hold a parameter's id
        robot.voice.say(text)
        robot.screen.show(text)
        return Status.SUCCESS


class Show(Skill, tag="show"):
    """Show text, and a picture with it, on the robot's screen (it is not said), then SUCCESS."""

    INPUT_PORTS = {
        "text": PortInformation(str, description="what to show"),
        "image": PortInformation(str, default_value="", description="a picture file (PNG or JPEG) to show with it, "
                                                                    "relative to where bwi runs; empty: none"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        image = literals.get("image", "")
        if image and Path(image).suffix.lower() not in PICTURES:
            return {"image": f"a picture is a {' or '.join(sorted(PICTURES))} file, not '{image}'"}
        if image and not Path(image).is_file():
            return {"image": f"no picture file '{image}'"}
        return {}

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        image = self.get_input("image")
        robot.screen.show(in_words(self.context.building, self.get_input("text")),
                          str(Path(image).resolve()) if image else "")
        return Status.SUCCESS


class Ask(Asking, tag="ask"):
    """Ask a question, free text or one of `choices`, by voice or on the screen; the answer goes to `answer`."""

    INPUT_PORTS = {
        "question": PortInformation(str, description="what to ask"),
        "choices": PortInformation(list, default_value=[], description="possible answers (empty: free text)"),
        "channel": PortInformation(str, default_value="voice", description="voice or screen"),
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait"),
    }
    OUTPUT_PORTS = {"answer": PortInformation(str, default_value="", description="what the person answered")}

    def question(self) -> Question:
        choices = tuple(str(c) for c in self.get_input("choices") or [])
        return Question(self.get_input("question"), kind="choice" if choices else "free", choices=choices)

    def answered(self, text: str) -> Status:
        choices = [str(c) for c in self.get_input("choices") or []]
        if choices:
            matching = [c for c in choices if c.lower() == text.lower()]
            if not matching:
                return self.unanswered(f"'{text}' is none of {', '.join(choices)}")
            text = matching[0]
        self._set_output("answer", text)
        return Status.SUCCESS
