"""Understanding what people ask for, in their words, and learning from it (dialog/language).

`understand_command` asks "How can I help?" and holds the dialog (dialog.language.agent) by voice
or on the screen until it has a goal the person confirmed; it writes the planner's goal
(`loc(l1_101)`, `served(bob,coffee)`, `carried_to(tea,l1_kitchen,l1_101)`) and the conversation; a move
also tells the knowledge base where the item is to be had (its source). After the robot has acted,
`learn_from_conversation` asks whether that was right and, if it was, learns from the conversation
(dialog.language.learning) and keeps the lexicon, atomically, in the data folder's `learned/`.
The parser, and nltk with it, is imported when a dialog starts: importing nltk takes a second, and
every run imports the skills.

Questions are of kind `command`, `about` the part asked for (command, item, recipient, location,
which, confirm:GOAL, done:GOAL with GOAL as `action=walk,location=l1_101`), so simulated people
can answer from what they want (hal.sim.people).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from dialog.language.goal import Goal
from hal.interfaces import Question
from hal.request import DONE
from skills.asking import ANSWER_TIMEOUT, CHANNELS, answer_text
from skills.base import Skill
from skills.ports import PortInformation
from world.facts import term

CHANNEL = PortInformation(str, default_value="screen", description="voice or screen")
LEXICON = PortInformation(str, default_value="", description="folder of the learned lexicon ('': the data "
                                                               "folder's learned/, 'none': learn nothing to disk)")


def goal_text(goal: Goal) -> str:
    """A goal as `key=value,...` (what questions are `about`)."""
    return ",".join(f"{k}={v}" for k, v in goal.as_dict().items() if v)


def planner_goal(goal: Goal) -> str | None:
    """The planner's fluent for a goal, or None when it is nothing the planner can reach."""
    if goal.action == "walk" and goal.location:
        return f"loc({term(goal.location)})"
    if goal.action == "bring" and goal.item and goal.person:
        return f"served({term(goal.person)},{term(goal.item)})"
    if goal.action == "move" and goal.item and goal.source and goal.location:
        return f"carried_to({term(goal.item)},{term(goal.source)},{term(goal.location)})"
    return None


class _Talking(Skill):
    """Asking questions one after another on a channel; `heard(text)` says what to do next."""

    def channel(self) -> str:
        return str(self.get_input("channel"))

    def ask(self, question: Question) -> None:
        robot = self.context.require_robot(self.TAG)
        device = robot.screen if self.channel() == "screen" else robot.voice
        self._request = device.ask(question, self.get_input("timeout"))
        self.emit("asked", text=question.text, question=question.kind, about=question.about)

    def update(self) -> Status:
        if self._request.pending:
            return Status.RUNNING
        text = answer_text(self._request.result).strip()
        if self._request.status != DONE:
            self.feedback_message = self._request.reason or "no answer"
            self.emit("failed", reason=self.feedback_message)
            return Status.FAILURE
        self.emit("answered", text=text, by=self._request.feedback.get("person", ""))
        result = self._request.result
        hypotheses = [(h.text, h.score) for h in result] if isinstance(result, list) else None
        return self.heard(text, hypotheses)

    def heard(self, text: str, hypotheses: list[tuple[str, float]] | None) -> Status:
        """What to do with an answer (spoken: with the recognizer's n-best)."""
        raise NotImplementedError

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_request", None) is not None:
            self._request.cancel()

    def lexicon_path(self) -> Path | None:
        from dialog.language.learning import lexicon_file

        folder = str(self.get_input("lexicon"))
        return None if folder == "none" else lexicon_file(folder, self.context.data)

    def learned(self) -> Any:
        """The lexicon learned so far (dialog.language.learning.Learned)."""
        from dialog.language.learning import Learned, load_kept

        path = self.lexicon_path()
        if path is None:
            return self.context.lexicon or Learned()
        learned, problem = load_kept(path)
        if problem:
            self.emit("lexicon_unreadable", reason=problem)
        return learned

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        if literals.get("channel", "screen") not in CHANNELS:
            return {"channel": f"channel is voice or screen, not '{literals['channel']}'"}
        return {}


class UnderstandCommand(_Talking, tag="understand_command"):
    """Ask how to help and hold the dialog until the person confirms a goal; write the planner's goal."""

    INPUT_PORTS = {
        "channel": CHANNEL,
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait per answer"),
        "lexicon": LEXICON,
    }
    OUTPUT_PORTS = {
        "goal": PortInformation(str, default_value="", description="the planner's goal, e.g. served(bob,coffee)"),
        "request": PortInformation(dict, default_value={}, description="action, location, item, person"),
        "conversation": PortInformation(list, default_value=[], description="what was said: [text, asked]"),
        "back": PortInformation(str, default_value="", description="the planner's goal of coming back here, to "
                                                                   "ask whether it was right: loc(l1_lab)"),
    }

    def initialise(self) -> None:
        from dialog.language.agent import DialogAgent
        from dialog.language.learning import Learner

        here = self.context.knowledge.location() if self.context.knowledge is not None else None
        self._set_output("back", f"loc({term(here)})" if here else "")
        if self.context.building is None:
            raise RuntimeError("understand_command needs a building")
        self.learner = Learner(self.context.building, self.learned())
        self.agent = DialogAgent(self.learner.parser, self.learner.grounder)
        self.ask(Question(self.agent.start(), kind="command", about="command"))

    def heard(self, text: str, hypotheses: list[tuple[str, float]] | None) -> Status:
        reply = self.agent.hear(text, hypotheses)
        if not reply.done:
            proposal = self.agent.proposal()
            about = f"confirm:{goal_text(proposal)}" if proposal else self.agent.asked.split(":")[0]
            self.ask(Question(reply.text, kind="command", about=about, choices=tuple(self.agent.options)))
            return Status.RUNNING
        said = [[s.text, s.asked] for s in self.agent.conversation]
        self._set_output("conversation", said)
        goal = reply.goal
        fluent = planner_goal(goal) if goal is not None else None
        if goal is None or fluent is None:
            self.feedback_message = "did not understand what was wanted" if goal is None else \
                f"cannot plan for {goal_text(goal)}"
            self.emit("failed", reason=self.feedback_message, questions=self.agent.questions)
            return Status.FAILURE
        if goal.action == "move" and self.context.knowledge is not None:  # the person said where it is
            self.context.knowledge.item_at.add((str(goal.item), str(goal.source)))
        self._set_output("request", goal.as_dict())
        self._set_output("goal", fluent)
        self.emit("understood", goal=fluent, request=goal.as_dict(), questions=self.agent.questions,
                  not_understood=self.agent.not_understood)
        return Status.SUCCESS


class LearnFromConversation(_Talking, tag="learn_from_conversation"):
    """Ask whether the robot did the right thing; if so, learn from the conversation and keep the lexicon."""

    INPUT_PORTS = {
        "request": PortInformation(dict, description="the goal understood (understand_command's request)"),
        "conversation": PortInformation(list, description="understand_command's conversation"),
        "channel": CHANNEL,
        "timeout": PortInformation(float, default_value=ANSWER_TIMEOUT, description="seconds to wait"),
        "lexicon": LEXICON,
    }
    OUTPUT_PORTS = {"learned": PortInformation(list, default_value=[], description="the words learned")}

    def initialise(self) -> None:
        self.goal = Goal(**self.get_input("request"))
        self.ask(Question("Did I do the right thing?", kind="command", about=f"done:{goal_text(self.goal)}",
                          choices=("yes", "no")))

    def heard(self, text: str, hypotheses: list[tuple[str, float]] | None) -> Status:
        if text.lower() not in ("yes", "y", "yeah", "yep", "correct"):
            self.emit("not_learned", reason=f"the person said '{text}'")
            return Status.SUCCESS
        from dialog.language.agent import Said
        from dialog.language.learning import Learner, save

        learner = Learner(self.context.building, self.learned())
        said = [Said(t, asked) for t, asked in self.get_input("conversation")]
        added = learner.learn(said, self.goal)
        path = self.lexicon_path()
        if path is not None:
            save(path, learner.learned)
        else:
            self.context.lexicon = learner.learned
        words = [e.word.replace("_", " ") for e in added]
        self._set_output("learned", words)
        self.emit("learned", words=words, version=learner.learned.version)
        return Status.SUCCESS
