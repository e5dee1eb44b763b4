"""The `ros` backend: robots driven over a ROS 1 master, on the ROS time of hal.ros.clock.

Each robot's topics sit under its namespace (`ros: {namespace: /robot1}`; with several robots
and no namespace, each under `/<name>`). At start the backend checks the master (a clear error
naming ROS_MASTER_URI within `master_timeout`), waits for the first odometry and scan and for the
robot side's map (hal.ros.maps), and sends `initialpose`. Each tick it checks that `odom` and `scan`
still arrive: a required topic silent for `silence` seconds of ROS time stops the robot and fails
the mission with the topic's name (a simulation that stops altogether is caught by the clock, which
then stands still).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hal.channels import ChannelScreen, ChannelVoice
from hal.interfaces import DoorSensor, Pose2D, Screen, Voice
from hal.keyboard import Keyboard
from hal.ros.arm import RosArm, arm_offered
from hal.ros.clock import RosClock
from hal.ros.config import RosConfig, namespace_of
from hal.ros.dialog import RosDialog, dialog_offered
from hal.ros.elevator import RosElevator
from hal.ros.maps import RobotMap
from hal.ros.node import Latest, MasterWatch, TopicSilent, node, wait_connected
from hal.ros.robot import RosBase, RosBattery, RosCamera, RosLidar, RosNavigator
from hal.terminal import Terminal
from world.building import Building

Emit = Callable[[dict[str, Any]], None]


class RosRobot:
    """One robot's HAL over ROS: base, lidar, camera, battery, navigator (move_base), voice and screen
    through the robot side's dialog, the elevator by asking a person, the arm where the robot side
    has one. The door sensor is the app's."""

    def __init__(self, name: str, start: Pose2D, config: RosConfig, clock: RosClock, building: Building,
                 emit: Emit):
        self.name, self.config = name, config
        self.base = RosBase(config, clock, start.floor)
        self.lidar = RosLidar(config, clock)
        self.camera = RosCamera(config, clock)
        self.battery = RosBattery(config)
        self.required: list[Latest] = [self.base.odom, self.lidar.topic]
        for topic in self.required:
            topic.wait(config.start_timeout)
        self.map = RobotMap(config, building, start.floor)  # the robot side's, on the start floor, before initialpose
        self.navigator = RosNavigator(config, clock, start, self.base, building)
        # People through the robot side's dialog where it offers one, else at this computer's terminal.
        self.dialog: RosDialog | Terminal
        self.voice: Voice
        self.screen: Screen
        if dialog_offered(config):
            self.dialog = RosDialog(config, clock, name, emit)
        else:
            self.dialog = Terminal(clock.now, name, emit)
        self.voice, self.screen = ChannelVoice(self.dialog), ChannelScreen(self.dialog)
        self.elevator = RosElevator(self.voice, self.navigator, self.map, building)
        # what is sent before the robot side has connected is lost: wait for it (it is there: odom came)
        wait_connected(self.base.publisher, config.start_timeout)
        if isinstance(self.dialog, RosDialog):
            for publisher in (self.dialog.ask_topic, self.dialog.say_topic):
                wait_connected(publisher, config.start_timeout)
        # the arm where the robot side offers one (hal.ros.arm), else none
        self.arm: RosArm | None = RosArm(config, clock, name, emit) if arm_offered(config) else None
        if self.arm is not None:
            wait_connected(self.arm.command_topic, config.start_timeout)
        self.doors: DoorSensor | None = None  # the app's perception.doors
        self.skeletons = None  # no body tracking over ROS yet

    def check(self) -> None:
        for topic in self.required:
            if topic.silent_for() > self.config.silence:
                self.stop()
                raise TopicSilent(f"{topic.topic} has been silent for {self.config.silence:g} s")

    def stop(self) -> None:
        self.navigator.cancel()
        self.base.stop()

    def close(self) -> None:
        for topic in (self.base.odom, self.lidar.topic, self.camera.rgb, self.camera.depth, self.camera.info,
                      self.battery.topic, self.navigator.amcl):
            topic.close()
        self.lidar.frames.close()
        self.camera.frames.close()
        self.base.publisher.unregister()
        self.navigator.initial.unregister()
        self.map.close()
        self.navigator.planning.close()
        self.dialog.close()
        if self.arm is not None:
            self.arm.close()


class RosBackend:
    """Robots over ROS; `step` checks their topics and follows their navigation goals."""

    def __init__(self, building: Building, robots: list[tuple[str, Pose2D]], config: RosConfig, emit: Emit):
        self.building, self.emit = building, emit
        node(config)
        self.master = MasterWatch(config.master_timeout)
        self.clock = RosClock(config.clock_timeout)
        self.robots: list[RosRobot] = []
        for name, start in robots:
            namespace = config.namespace or namespace_of(name, len(robots))
            self.robots.append(RosRobot(name, start, config.under(namespace), self.clock, building, emit))
            emit({"kind": "hal", "robot": name, "backend": "ros", "namespace": namespace or "/"})
        # the person at this computer, when a robot talks through this terminal (and its touchscreen page)
        typed = [r.dialog.keyboard for r in self.robots if isinstance(r.dialog, Terminal)]
        self.keyboard: Keyboard | None = typed[0] if typed else None

    def people(self) -> dict[str, tuple[float, float, str]]:
        """Nobody: a real robot has no people tracker yet (issue 19)."""
        return {}

    def step(self, dt: float) -> None:
        self.master.check()
        for robot in self.robots:
            robot.check()
            robot.base.step()
            robot.navigator.step()
            robot.dialog.step()
            robot.elevator.step()
            if robot.arm is not None:
                robot.arm.step()

    def close(self) -> None:
        for robot in self.robots:
            robot.stop()
            robot.close()
        self.clock.close()
        self.master.stop()
