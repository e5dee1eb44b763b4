"""The robot side of the arm over ROS, in `bwi sim serve`: commands on `arm/command` run on the served
robot's simulated arm (hal/sim/arm.py) and their results go back on `arm/result` (the protocol is in
hal.ros.arm; a command that is not of it is dropped and logged, hal.ros.checks)."""

from __future__ import annotations

import json
import queue

import rospy
from std_msgs.msg import String

from hal.request import DONE, Request
from hal.ros.arm import ACTIONS, VERSION
from hal.ros.checks import guarded, payload
from hal.sim.robot import SimRobot


class ArmServer:
    def __init__(self, robot: SimRobot, namespace: str):
        self.robot = robot
        self.results = rospy.Publisher(f"{namespace}/arm/result", String, queue_size=20)
        self._incoming: queue.Queue[dict] = queue.Queue()
        topic = f"{namespace}/arm/command"
        rospy.Subscriber(topic, String, guarded(topic, lambda m: payload("arm/command", m), self._incoming.put),
                         queue_size=20)
        self._pending: list[tuple[int, Request]] = []

    def before_step(self) -> None:
        arm = self.robot.arm
        while not self._incoming.empty():
            body = self._incoming.get()
            number, action, target = body["id"], body["action"], body.get("target", "")
            if action not in ACTIONS:
                self._send(number, "failed", f"the arm has no action {action!r} ({', '.join(ACTIONS)})")
                continue
            request = getattr(arm, action)(target) if action in ("reach", "point") else getattr(arm, action)()
            self._pending.append((number, request))

    def after_step(self) -> None:
        still = []
        for number, request in self._pending:
            if request.pending:
                still.append((number, request))
            elif request.status == DONE:
                reading = request.result
                self._send(number, "done", "", [float(x) for x in reading.forces], [float(x) for x in reading.joints])
            else:
                self._send(number, "failed", request.reason)
        self._pending = still

    def _send(self, number: int, status: str, reason: str, forces: list[float] | None = None,
              joints: list[float] | None = None) -> None:
        features = {"/".join(k): [float(x) for x in v] for k, v in self.robot.arm.features().items()}
        self.results.publish(String(json.dumps({"v": VERSION, "id": number, "status": status, "reason": reason,
                                                "forces": forces or [0.0] * 6, "joints": joints or [],
                                                "features": features})))
