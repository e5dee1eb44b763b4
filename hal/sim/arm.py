"""A simulated arm for exploring objects the way the I Spy robot did: reach, grasp, lift, drop,
push, press, each sensing wrist forces and joint positions.

Objects are the building's named objects. Each has a fixed, made-up physical make-up (width,
weight, stiffness) derived from its name, so the same object always feels the same; readings
carry sensor noise from the world's seed.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from hal.interfaces import ArmReading
from hal.request import Request
from hal.sim.world import SimWorld

REACH = 1.0  # metres from the robot's centre
DURATION = {"reach": 2.0, "grasp": 1.5, "lift": 2.0, "drop": 1.0, "push": 1.5, "press": 1.0}
ARM_JOINTS = 6


def make_up(name: str) -> tuple[float, float, float]:
    """(width m, mass kg, stiffness 0..1) of an object, fixed by its name."""
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    return float(rng.uniform(0.03, 0.12)), float(rng.uniform(0.05, 1.5)), float(rng.uniform(0.0, 1.0))


class SimArm:
    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.rng = world.spawn_rng()
        self.target: str | None = None
        self.holding = False
        self.lifted = False

    def _reading(self, success: bool, force: np.ndarray, fingers: float, message: str = "") -> ArmReading:
        joints = np.concatenate([np.linspace(0.2, -0.4, ARM_JOINTS), [fingers, fingers]])
        noise = self.rng.normal(0, 0.01, joints.shape)
        return ArmReading(success, force + self.rng.normal(0, 0.05, 6), joints + noise, message)

    def _act(self, action: str, outcome) -> Request[ArmReading]:
        request: Request[ArmReading] = Request(action)
        self.world.emit({"kind": "hal", "robot": self.robot, "command": f"arm_{action}",
                         **({"object": self.target} if self.target else {})})
        reading = outcome()
        self.world.at(DURATION[action], lambda: request.finish(reading) if reading.success
                      else request.fail(reading.message))
        return request

    def reach(self, target: str) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            thing = self.world.building.objects.get(target)
            pose = self.world.robot_poses[self.robot]
            if thing is None or thing.floor != pose.floor or \
                    math.hypot(thing.pose.x - pose.x, thing.pose.y - pose.y) > REACH:
                return self._reading(False, np.zeros(6), 0.1, f"{target} is out of reach")
            self.target = target
            return self._reading(True, np.zeros(6), 0.1)

        return self._act("reach", outcome)

    def grasp(self) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            if self.target is None:
                return self._reading(False, np.zeros(6), 0.0, "nothing reached")
            width, _, stiffness = make_up(self.target)
            self.holding = True
            squeeze = 2.0 + 8.0 * stiffness
            return self._reading(True, np.array([0, 0, 0, 0, 0, squeeze * 0.01]) + [squeeze, -squeeze, 0, 0, 0, 0],
                                 width / 2 * (0.9 + 0.1 * (1 - stiffness)))

        return self._act("grasp", outcome)

    def lift(self) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            if not self.holding or self.target is None:
                return self._reading(False, np.zeros(6), 0.0, "not holding anything")
            width, mass, _ = make_up(self.target)
            self.lifted = True
            return self._reading(True, np.array([0, 0, -9.81 * mass, 0.1 * mass, 0, 0]), width / 2)

        return self._act("lift", outcome)

    def drop(self) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            if not self.holding:
                return self._reading(False, np.zeros(6), 0.1, "not holding anything")
            self.holding = self.lifted = False
            return self._reading(True, np.zeros(6), 0.1)

        return self._act("drop", outcome)

    def push(self) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            if self.target is None:
                return self._reading(False, np.zeros(6), 0.0, "nothing reached")
            _, mass, _ = make_up(self.target)
            return self._reading(True, np.array([3.0 * mass + 0.5, 0, 0, 0, 0, 0]), 0.0)

        return self._act("push", outcome)

    def press(self) -> Request[ArmReading]:
        def outcome() -> ArmReading:
            if self.target is None:
                return self._reading(False, np.zeros(6), 0.0, "nothing reached")
            _, _, stiffness = make_up(self.target)
            return self._reading(True, np.array([0, 0, 2.0 + 18.0 * stiffness, 0, 0, 0]), 0.0)

        return self._act("press", outcome)
