"""A robot ticking over a real ROS master in this process, for the attacks on its topics and their
fuzzing: the ROS backend (hal.ros) on one side, and on the other the robot's drivers as this test
plays them, publishing real messages through the master (/clock, odom and scan on every tick, latched
so the backend finds them when it starts; answers and arm results when told). Ticks go in lockstep
with the drivers' /clock: `tick()` publishes one step of ROS time and steps the backend, so nothing
here waits on the wall clock but for messages to cross the graph.

rospy binds a process to one master for its life: every robot here is on the process's master
(tests.ros_support.process_master), each under a namespace of its own.
"""

from __future__ import annotations

import itertools
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from hal.interfaces import LidarScan, Odometry, Pose2D, Question, Velocity
from hal.request import Request
from tests.ros_support import process_master, wait_until

DT = 0.1
BEAMS = 360
LAB = Path(__file__).resolve().parents[1] / "contract" / "lab.yaml"
START = Pose2D(9.0, 5.5, math.pi, "1")
NOBODY = "nobody_at_all"  # a question to nobody is answered only by what this test publishes
_names = itertools.count(1)


class Robot:
    """The ROS backend driving one robot under `/<name>`, and that robot's drivers."""

    def __init__(self, prefix: str = "atk"):
        process_master()
        import rospy
        from nav_msgs.msg import Odometry as OdometryMsg
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan
        from std_msgs.msg import String

        from hal.ros.backend import RosBackend
        from hal.ros.config import RosConfig
        from hal.ros.node import node
        from hal.serve.maps import MultimapServer
        from world.loader import load_building

        self.name = f"{prefix}{next(_names)}_{os.getpid()}"
        self.ns = f"/{self.name}"
        config = RosConfig(namespace=self.ns)
        node(config)
        rospy.set_param("/use_sim_time", True)  # ROS time is the drivers' /clock
        self.now = 0.0
        self.asked: list[dict[str, Any]] = []  # what the robot side heard on dialog/ask
        self.commands: list[dict[str, Any]] = []  # and on arm/command
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10, latch=True)
        self.odom = rospy.Publisher(f"{self.ns}/odom", OdometryMsg, queue_size=100, latch=True)
        self.scan = rospy.Publisher(f"{self.ns}/scan", LaserScan, queue_size=100, latch=True)
        self.answers = rospy.Publisher(f"{self.ns}/dialog/answer", String, queue_size=1000)
        self.results = rospy.Publisher(f"{self.ns}/arm/result", String, queue_size=1000)
        self._heard = [rospy.Subscriber(f"{self.ns}/dialog/ask", String,
                                        lambda m: self.asked.append(json.loads(m.data))),
                       rospy.Subscriber(f"{self.ns}/arm/command", String,
                                        lambda m: self.commands.append(json.loads(m.data))),
                       rospy.Subscriber(f"{self.ns}/dialog/say", String, lambda m: None),
                       rospy.Subscriber(f"{self.ns}/cmd_vel", rospy.AnyMsg, lambda m: None)]
        self.drive()
        self.events: list[dict[str, Any]] = []
        building = load_building(LAB)
        self.maps = MultimapServer(building, self.ns)  # the robot's map server (the backend reads its map)
        self.backend = RosBackend(building, [(self.name, START)], config, self.events.append)
        self.robot = self.backend.robots[0]

    def drive(self) -> None:
        """One step of the drivers: ROS time on, and the odometry and scan of a robot standing still."""
        from rosgraph_msgs.msg import Clock

        from hal.ros import messages as m

        self.now = round(self.now + DT, 6)
        self.clock.publish(Clock(clock=m.ros_time(self.now, 0.0)))
        self.odom.publish(m.odometry_msg(Odometry(START, Velocity(), self.now), "odom", "base_link", 0.0))
        angles = np.linspace(-math.pi, math.pi, BEAMS, endpoint=False)
        self.scan.publish(m.scan_msg(LidarScan(angles, np.full(BEAMS, 3.0), 10.0, self.now), "base_laser", 0.0))

    def tick(self) -> None:
        """The drivers' step, then the backend's (what it raises, the caller gets)."""
        self.drive()
        self.backend.step(DT)

    def tick_until(self, condition, why: str, limit: float = 30.0) -> None:
        def ticked() -> bool:
            self.tick()
            return condition()

        wait_until(ticked, limit, why)

    def ask(self, text: str = "Is the door open?") -> tuple[Request, int]:
        """A question in flight, and its id as the robot side heard it."""
        heard = len(self.asked)
        request = self.robot.dialog.ask("voice", Question(text, kind="free", to=NOBODY), 600.0)
        wait_until(lambda: len(self.asked) > heard, why="the robot side to hear the question")
        return request, int(self.asked[-1]["id"])

    def answer(self, number: int, says: str = "yes") -> str:
        return json.dumps({"v": 1, "id": number, "status": "done", "result": [[says, 0.9]], "feedback": {}})

    def close(self) -> None:
        self.backend.close()
        self.maps.close()
        for publisher in (self.clock, self.odom, self.scan, self.answers, self.results):
            publisher.unregister()
        for subscriber in self._heard:
            subscriber.unregister()
