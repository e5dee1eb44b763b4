"""Voice and Screen over a conversation that can `say(channel, text)` and `ask(channel, question,
timeout)` on the channels "voice", "screen" and "listen": the robot side's dialog over ROS
(hal.ros.dialog) and this computer's terminal (hal.terminal) both are one."""

from __future__ import annotations

from typing import Any, Protocol

from hal.interfaces import Hypothesis, Question
from hal.request import Request


class Conversation(Protocol):
    def say(self, channel: str, text: str, image: str = "") -> None: ...

    def ask(self, channel: str, question: Question | None, timeout: float) -> Request[Any]: ...


class ChannelVoice:
    def __init__(self, conversation: Conversation):
        self.conversation = conversation

    def say(self, text: str) -> None:
        self.conversation.say("voice", text)

    def listen(self, timeout: float) -> Request[list[Hypothesis]]:
        return self.conversation.ask("listen", None, timeout)

    def ask(self, question: Question, timeout: float) -> Request[list[Hypothesis]]:
        return self.conversation.ask("voice", question, timeout)


class ChannelScreen:
    def __init__(self, conversation: Conversation):
        self.conversation = conversation

    def show(self, text: str, image: str = "") -> None:
        self.conversation.say("screen", text, image)

    def ask(self, question: Question, timeout: float) -> Request[str]:
        return self.conversation.ask("screen", question, timeout)
