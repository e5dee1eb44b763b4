"""The robot side of dialog over ROS, in `bwi sim serve`: the simulated people hear the robot's
questions (hearing, knowledge and mistakes as in any simulation) and their answers go back on
`dialog/answer` (the protocol is in hal.ros.dialog; what is not of it is dropped and logged, hal.ros.checks).

An `elevator` question ("call ELEVATOR FLOOR" or "ride ELEVATOR FLOOR") is someone pressing the
button for the robot: the served world's elevator does it, and the answer is "yes" once its door
is open on that floor.
"""

from __future__ import annotations

import json
import math
import queue
from typing import Any

import rospy
from std_msgs.msg import String

from hal.interfaces import Hypothesis, Question
from hal.request import DONE, Request
from hal.ros.checks import guarded, payload
from hal.ros.dialog import VERSION
from hal.sim.robot import SimRobot


class DialogServer:
    def __init__(self, robot: SimRobot, namespace: str):
        self.robot = robot
        self.answers = rospy.Publisher(f"{namespace}/dialog/answer", String, queue_size=20)
        self._incoming: queue.Queue[tuple[str, dict]] = queue.Queue()
        for kind in ("ask", "say"):
            topic = f"{namespace}/dialog/{kind}"
            rospy.Subscriber(topic, String, guarded(topic, lambda m, k=kind: (k, payload(f"dialog/{k}", m)),
                                                    self._incoming.put), queue_size=20)
        self._pending: list[tuple[int, str, Request]] = []  # (id, channel or "elevator", request)

    def before_step(self) -> None:
        while not self._incoming.empty():
            kind, body = self._incoming.get()
            if kind == "say":
                if body.get("channel") == "screen":
                    self.robot.screen.show(str(body.get("text", "")), str(body.get("image", "")))
                else:
                    self.robot.voice.say(str(body.get("text", "")))
                continue
            number, channel, timeout = body["id"], body["channel"], float(body.get("timeout", 10))
            try:
                request = self._start(channel, body.get("question"), timeout)
            except (TypeError, ValueError) as exc:
                self._answer(number, "failed", None, f"a question that does not make sense: {exc}", {})
                continue
            if isinstance(body.get("question"), dict) and body["question"].get("kind") == "elevator":
                channel = f"elevator {channel}"
            self._pending.append((number, channel, request))

    def _start(self, channel: str, fields: Any, timeout: float) -> Request:
        if channel == "listen":
            return self.robot.voice.listen(timeout)
        if not isinstance(fields, dict):
            raise ValueError("no question")
        question = Question(**{**fields, "choices": tuple(fields.get("choices", ()))})
        if question.kind == "elevator":
            return self._press(question.about)
        return (self.robot.screen if channel == "screen" else self.robot.voice).ask(question, timeout)

    def _press(self, about: str) -> Request:
        action, elevator, floor = (about.split() + ["", "", ""])[:3]
        if action == "call":
            return self.robot.elevator.call(elevator, floor)
        if action == "ride":
            return self.robot.elevator.ride(elevator, floor)
        raise ValueError(f"an elevator question is about 'call ELEVATOR FLOOR' or 'ride ELEVATOR FLOOR', not {about!r}")

    def after_step(self) -> None:
        still = []
        for number, channel, request in self._pending:
            if request.pending:
                still.append((number, channel, request))
            elif request.status == DONE:
                self._answer(number, "done", _result(channel, request.result), "", request.feedback)
            else:
                self._answer(number, "failed", None, request.reason, request.feedback)
        self._pending = still

    def _answer(self, number: int, status: str, result: Any, reason: str, feedback: dict) -> None:
        safe = {k: v for k, v in feedback.items()  # what the mission's check of an answer takes
                if isinstance(v, (str, int, float, bool)) and not (isinstance(v, float) and not math.isfinite(v))}
        self.answers.publish(String(json.dumps({"v": VERSION, "id": number, "status": status, "result": result,
                                                "reason": reason, "feedback": safe})))


def _result(channel: str, result: Any) -> Any:
    if channel.startswith("elevator"):  # the door is open there: the person says so
        return "yes" if channel.endswith("screen") else [["yes", 1.0]]
    if channel == "screen":
        return str(result)
    return [[h.text, h.score] for h in result or [] if isinstance(h, Hypothesis)]
