"""The simulated arm: a Franka Panda at a table (hal/sim/tabletop), exploring a building's object
the way the I Spy robot did: reach, then look, grasp, lift, hold, lower, drop, push, press, each run
as physics and each sensing the wrist's force and the joints.

An object is a thing the arm can handle when the things table (hal/sim/tabletop/things.yaml) has
its make (things.make_for: `o1_mug` is a mug). Each
reach puts the object on the table before the arm; a behaviour's request finishes when the
behaviour's simulated time has passed, and fails with the reason when it did not work (nothing
reached, out of reach, too wide to grasp, slipped).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet

from hal.interfaces import ArmReading
from hal.request import Request
from hal.sim.tabletop.features import features
from hal.sim.tabletop.scene import ARM, FINGERS, HZ, Recording, Tabletop
from hal.sim.tabletop.things import Make, load_things, make_for
from hal.sim.world import SimWorld

REACH = 1.0  # metres from the robot's centre to an object it can put on its table
FELT = HZ // 4  # a reading reports the wrist's strongest quarter second of the behaviour


class SimArm:
    def __init__(self, world: SimWorld, robot: str):
        self.world, self.robot = world, robot
        self.rng = world.spawn_rng()
        self.things: dict[str, Make] | None = None  # read at the first reach
        self.table: Tabletop | None = None
        self.target: str | None = None
        self.recordings: list[Recording] = []

    # -- the behaviours ---------------------------------------------------------------------------

    def reach(self, target: str) -> Request[ArmReading]:
        """Put `target` on the table before the arm and look at it."""
        make, reason = self._make_of(target)
        if make is None:
            return self._failed("reach", reason, target)
        if self.table is not None:
            self.table.close()
        self.table, self.target, self.recordings = Tabletop(make, self.rng), target, []
        return self._behave("look", command="reach")

    def point(self, target: str) -> Request[ArmReading]:
        """Point at an object within reach (a gesture: the hand held toward it for a second)."""
        make, reason = self._make_of(target)
        if make is None:
            return self._failed("point", reason, target)
        request: Request[ArmReading] = Request("point")
        self._emit("point", target)
        reading = ArmReading(True, np.zeros(6), np.zeros(len(ARM) + len(FINGERS)))
        self.world.at(1.0, lambda: request.finish(reading))
        return request

    def look(self) -> Request[ArmReading]:
        return self._behave("look")

    def grasp(self) -> Request[ArmReading]:
        return self._behave("grasp", lambda t: None if t.touching else f"could not close the fingers on {self.target}")

    def lift(self) -> Request[ArmReading]:
        return self._behave("lift", self._held, needs_hold=True)

    def hold(self) -> Request[ArmReading]:
        return self._behave("hold", self._held, needs_hold=True)

    def lower(self) -> Request[ArmReading]:
        return self._behave("lower", needs_hold=True)

    def drop(self) -> Request[ArmReading]:
        return self._behave("drop", needs_hold=True)

    def release(self) -> Request[ArmReading]:
        return self._behave("release", needs_hold=True)

    def push(self) -> Request[ArmReading]:
        return self._behave("push")

    def press(self) -> Request[ArmReading]:
        return self._behave("press")

    def close(self) -> None:
        if self.table is not None:
            self.table.close()
            self.table = None

    @property
    def holding(self) -> bool:
        return self.table is not None and self.table.holding

    def features(self) -> dict[tuple[str, str], np.ndarray]:
        """What the behaviours since the last reach sensed, in the I Spy dataset's layout."""
        return features(self.recordings)

    # -- running them -----------------------------------------------------------------------------

    def _behave(self, behaviour: str, check=None, needs_hold: bool = False, command: str = "") -> Request[ArmReading]:
        table = self.table
        if table is None:
            return self._failed(behaviour, "nothing reached")
        if needs_hold and not table.touching:
            return self._failed(behaviour, f"not holding {self.target}")
        record = getattr(table, behaviour)()
        self.recordings.append(record)
        reason = check(table) if check else None
        reading = self._reading(record, reason)
        request: Request[ArmReading] = Request(command or behaviour)
        self._emit(command or behaviour, self.target)
        self.world.at(len(record.contact) / HZ, lambda: request.fail(reason) if reason else request.finish(reading))
        return request

    def _held(self, table: Tabletop) -> str | None:
        return None if table.holding else f"{self.target} slipped from the fingers"

    def _reading(self, record: Recording, reason: str | None) -> ArmReading:
        table = self.table
        states = pybullet.getJointStates(table.arm, ARM + FINGERS, physicsClientId=table.client)
        joints = np.array([s[0] for s in states])
        return ArmReading(reason is None, _strongest(record.wrist), joints, reason or "")

    def _failed(self, action: str, reason: str, target: str | None = None) -> Request[ArmReading]:
        request: Request[ArmReading] = Request(action)
        self._emit(action, target or self.target)
        self.world.at(0.5, lambda: request.fail(reason))
        return request

    def _emit(self, action: str, target: str | None) -> None:
        self.world.emit({"kind": "hal", "robot": self.robot, "command": f"arm_{action}",
                         **({"object": target} if target else {})})

    def _make_of(self, target: str) -> tuple[Make | None, str]:
        thing = self.world.building.objects.get(target)
        pose = self.world.robot_poses[self.robot]
        if thing is None or thing.floor != pose.floor or \
                math.hypot(thing.pose.x - pose.x, thing.pose.y - pose.y) > REACH:
            return None, f"{target} is out of reach"
        if self.things is None:
            self.things = load_things()
        make = make_for(target, self.things)
        if make is not None:
            return make, ""
        return None, f"{target} is not something the arm can handle (hal/sim/tabletop/things.yaml has no make for it)"


def _strongest(wrist: np.ndarray) -> np.ndarray:
    """The wrist's force and torque, averaged over a quarter second, where the force was strongest."""
    window = min(FELT, len(wrist))
    kernel = np.ones(window) / window
    smooth = np.stack([np.convolve(wrist[:, i], kernel, mode="valid") for i in range(6)], axis=1)
    return smooth[int(np.argmax(np.linalg.norm(smooth[:, :3], axis=1)))]
