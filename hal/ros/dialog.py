"""Talking to people through the robot side: Voice and Screen over ROS topics.

Where the robot side offers dialog (`bwi sim serve` does: its simulated people hear and answer;
a touchscreen or speech node on a real robot can), questions and answers travel as JSON in
std_msgs/String, version 1:

- `dialog/say`    {"v": 1, "channel": "voice" | "screen", "text": ...[, "image": a picture file's path]}
- `dialog/ask`    {"v": 1, "id": N, "channel": "voice" | "screen" | "listen", "timeout": s,
                   "question": {"text", "kind", "about", "choices", "to"}}
- `dialog/answer` {"v": 1, "id": N, "status": "done" | "failed", "result": [[text, score], ...] for
                   voice and listen, "text" for the screen, "reason": ..., "feedback": {...}}

Answers are taken in on the tick (`step`), not on rospy's threads, so a Request changes only
between ticks as everywhere else. A question the robot side never answers fails `GRACE` seconds
after its timeout. An answer that is not of this protocol (hal.ros.checks' schema), answers no
question in flight, or has a result of the wrong shape for its channel (text for the screen, a
list of [text, score] for voice and listen) is dropped and logged, and its question stays in flight.
"""

from __future__ import annotations

import itertools
import json
import queue
from collections.abc import Callable
from dataclasses import asdict
from typing import Any

import rospy
from std_msgs.msg import String

from hal.interfaces import Hypothesis, Question
from hal.request import Request
from hal.ros.checks import DROPS, guarded, payload
from hal.ros.clock import RosClock
from hal.ros.config import RosConfig
from hal.ros.node import published

VERSION = 1
GRACE = 5.0


def dialog_offered(config: RosConfig) -> bool:
    """Whether something on the robot side answers on `dialog/answer`."""
    return published(config.topic("dialog_answer"))


class RosDialog:
    """One robot's questions in flight."""

    def __init__(self, config: RosConfig, clock: RosClock, robot: str, emit: Callable[[dict[str, Any]], None]):
        self.clock, self.robot, self.emit = clock, robot, emit
        self.say_topic = rospy.Publisher(config.topic("dialog_say"), String, queue_size=10)
        self.ask_topic = rospy.Publisher(config.topic("dialog_ask"), String, queue_size=10)
        self._answers: queue.Queue[dict] = queue.Queue()
        self.answer_topic = rospy.resolve_name(config.topic("dialog_answer"))
        self.subscriber = rospy.Subscriber(self.answer_topic, String,
                                           guarded(self.answer_topic, lambda m: payload("dialog/answer", m),
                                                   self._answers.put), queue_size=20)
        self._ids = itertools.count(1)
        self._pending: dict[int, tuple[Request, str, float]] = {}

    def say(self, channel: str, text: str, image: str = "") -> None:
        command = "say" if channel == "voice" else "show"
        pictured = {"image": image} if image else {}
        self.emit({"kind": "hal", "robot": self.robot, "command": command, "text": text, **pictured})
        self.say_topic.publish(String(json.dumps({"v": VERSION, "channel": channel, "text": text, **pictured})))

    def ask(self, channel: str, question: Question | None, timeout: float) -> Request:
        number = next(self._ids)
        request: Request = Request(f"{channel}: {question.text if question else 'listen'}")
        self._pending[number] = (request, channel, self.clock.now() + timeout + GRACE)
        if question is not None:
            self.emit({"kind": "hal", "robot": self.robot, "command": f"ask_{channel}", "text": question.text,
                       "question": question.kind, **({"about": question.about} if question.about else {})})
        self.ask_topic.publish(String(json.dumps({
            "v": VERSION, "id": number, "channel": channel, "timeout": timeout,
            "question": asdict(question) if question is not None else None})))
        return request

    def step(self) -> None:
        while not self._answers.empty():
            answer = self._answers.get()
            entry = self._pending.get(answer["id"])
            if entry is None:
                DROPS.drop(self.answer_topic, f"id {answer['id']}: no question in flight (answered already, or "
                           "never asked)")
                continue
            request, channel, _ = entry
            wrong = _wrong_shape(channel, answer)
            if wrong:
                DROPS.drop(self.answer_topic, f"id {answer['id']}: {wrong}")
                continue
            del self._pending[answer["id"]]
            request.feedback.update(answer.get("feedback") or {})
            if answer.get("status") != "done":
                request.fail(str(answer.get("reason") or "no answer"))
                continue
            if channel == "screen":
                request.finish(str(answer.get("result", "")))
            else:
                request.finish([Hypothesis(str(t), float(s)) for t, s in answer.get("result") or []])
            says = request.result if channel == "screen" else (request.result[0].text if request.result else "")
            self.emit({"kind": "person", "person": str(request.feedback.get("person", "")), "robot": self.robot,
                       "says": says})
        now = self.clock.now()
        for number, (request, _, deadline) in list(self._pending.items()):
            if not request.pending:
                del self._pending[number]
            elif now > deadline:
                request.fail("the robot side never answered")
                del self._pending[number]

    def close(self) -> None:
        self.subscriber.unregister()
        self.say_topic.unregister()
        self.ask_topic.unregister()


def _wrong_shape(channel: str, answer: dict[str, Any]) -> str:
    """What is wrong with a checked answer's result for a question on `channel`, or ''."""
    if answer["status"] != "done":
        return ""
    result = answer.get("result")
    if channel == "screen":
        return "" if isinstance(result, str) else "a screen's answer is a text"
    return "" if isinstance(result, list) else f"a {channel} answer is a list of [text, score]"
