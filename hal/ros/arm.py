"""The arm over ROS: each behaviour a command, each result with what the arm felt.

Where the robot side offers an arm (`bwi sim serve` does: its Panda at a table, hal/sim/arm.py; an
arm node on a real robot can), commands and results travel as JSON in std_msgs/String, version 1:

- `arm/command` {"v": 1, "id": N, "action": reach | look | point | grasp | lift | hold | lower |
                 release | drop | push | press, "target": the object (reach, point)}
- `arm/result`  {"v": 1, "id": N, "status": "done" | "failed", "reason": ..., "forces": [6 numbers,
                 N and N m at the wrist], "joints": [radians, fingers last], "features":
                 {"behaviour/modality": [numbers in the I Spy dataset's layout], ...} since the last reach}

Results are taken in on the tick (`step`); a command the robot side never answers fails `WAIT`
seconds of ROS time after it was sent. A result that is not of this protocol (hal.ros.checks'
schema) or answers no command in flight is dropped and logged.
"""

from __future__ import annotations

import itertools
import json
import queue
from collections.abc import Callable
from typing import Any

import numpy as np
import rospy
from std_msgs.msg import String

from hal.interfaces import ArmReading
from hal.request import Request
from hal.ros.checks import DROPS, guarded, payload
from hal.ros.clock import RosClock
from hal.ros.config import RosConfig
from hal.ros.node import published

VERSION = 1
WAIT = 30.0  # seconds of ROS time a behaviour may take before it counts as unanswered
ACTIONS = ("reach", "look", "point", "grasp", "lift", "hold", "lower", "release", "drop", "push", "press")


def arm_offered(config: RosConfig) -> bool:
    """Whether something on the robot side answers on `arm/result`."""
    return published(config.topic("arm_result"))


class RosArm:
    """One robot's arm commands in flight."""

    def __init__(self, config: RosConfig, clock: RosClock, robot: str, emit: Callable[[dict[str, Any]], None]):
        self.clock, self.robot, self.emit = clock, robot, emit
        self.command_topic = rospy.Publisher(config.topic("arm_command"), String, queue_size=10)
        self._results: queue.Queue[dict] = queue.Queue()
        self.result_topic = rospy.resolve_name(config.topic("arm_result"))
        self.subscriber = rospy.Subscriber(self.result_topic, String,
                                           guarded(self.result_topic, lambda m: payload("arm/result", m),
                                                   self._results.put), queue_size=20)
        self._ids = itertools.count(1)
        self._pending: dict[int, tuple[Request[ArmReading], float]] = {}
        self._features: dict[tuple[str, str], np.ndarray] = {}

    def _send(self, action: str, target: str = "") -> Request[ArmReading]:
        number = next(self._ids)
        request: Request[ArmReading] = Request(action)
        self._pending[number] = (request, self.clock.now() + WAIT)
        named = {"object": target} if target else {}
        self.emit({"kind": "hal", "robot": self.robot, "command": f"arm_{action}", **named})
        self.command_topic.publish(String(json.dumps({"v": VERSION, "id": number, "action": action, "target": target})))
        return request

    def reach(self, target: str) -> Request[ArmReading]:
        return self._send("reach", target)

    def point(self, target: str) -> Request[ArmReading]:
        return self._send("point", target)

    def look(self) -> Request[ArmReading]:
        return self._send("look")

    def grasp(self) -> Request[ArmReading]:
        return self._send("grasp")

    def lift(self) -> Request[ArmReading]:
        return self._send("lift")

    def hold(self) -> Request[ArmReading]:
        return self._send("hold")

    def lower(self) -> Request[ArmReading]:
        return self._send("lower")

    def release(self) -> Request[ArmReading]:
        return self._send("release")

    def drop(self) -> Request[ArmReading]:
        return self._send("drop")

    def push(self) -> Request[ArmReading]:
        return self._send("push")

    def press(self) -> Request[ArmReading]:
        return self._send("press")

    def features(self) -> dict[tuple[str, str], np.ndarray]:
        """What the behaviours since the last reach sensed, in the I Spy dataset's layout."""
        return dict(self._features)

    def step(self) -> None:
        while not self._results.empty():
            result = self._results.get()
            entry = self._pending.pop(result["id"], None)
            if entry is None:
                DROPS.drop(self.result_topic, f"id {result['id']}: no command in flight")
                continue
            request, _ = entry
            try:
                features = {tuple(str(k).split("/", 1)): np.asarray(v, dtype=float)
                            for k, v in (result.get("features") or {}).items()}
                reading = ArmReading(result.get("status") == "done", np.asarray(result.get("forces", [0.0] * 6),
                                                                                dtype=float),
                                     np.asarray(result.get("joints", []), dtype=float), str(result.get("reason", "")))
            except (TypeError, ValueError) as exc:
                request.fail(f"the robot side sent a result that does not make sense: {exc}")
                continue
            self._features = features  # type: ignore[assignment]
            if reading.success:
                request.finish(reading)
            else:
                request.fail(reading.message or "the arm failed")
        now = self.clock.now()
        for number, (request, deadline) in list(self._pending.items()):
            if not request.pending:
                del self._pending[number]
            elif now > deadline:
                request.fail("the robot side never answered")
                del self._pending[number]

    def close(self) -> None:
        self.subscriber.unregister()
        self.command_topic.unregister()
