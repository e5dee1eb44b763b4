"""A table with one thing on it and a Franka Panda arm (pybullet_data's URDF, 7 joints and a
two-finger gripper) at its edge, in a pybullet client of its own, and the I Spy robot's eight
exploratory behaviours run as physics: look, grasp, lift, hold, lower, drop, push, press.

Each behaviour is a few moves of the hand (pybullet's inverse kinematics, position control with
the Panda's joint effort limits) and of the fingers, stepped at 240 Hz, and records what the arm
felt: joint efforts, finger positions, the wrist's force, and the contact forces on the thing
(their changes are the simulation's stand-in for sound). `look` takes a colour and a depth image.
Before look, grasp, push and press the thing is set back upright where it was (unless held), as
the I Spy experimenters did.

    table = Tabletop(make, np.random.default_rng(1))
    grasp = table.grasp(); lift = table.lift()   # Recording(efforts, fingers, wrist, contact)
    table.holding                                # True: it is off the table, between the fingers
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet
import pybullet_data

from hal.sim.tabletop.things import Make

HZ = 240
ARM = list(range(7))
FINGERS = [9, 10]
HAND, TIP = 8, 11  # the hand (where the wrist sensor sits) and the point between the fingertips
EFFORT = [87.0] * 4 + [12.0] * 3  # the Panda's joint effort limits, N m
GRIP = 30.0  # N per finger
OPEN = 0.04  # m per finger
HOME = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785]
DOWN = pybullet.getQuaternionFromEuler([np.pi, 0.0, 0.0])
SPOT = (0.5, 0.0)  # where the thing stands, metres from the arm's base


@dataclass
class Recording:
    """What the arm felt during one behaviour, one row per physics step (1/240 s)."""

    behaviour: str
    efforts: np.ndarray  # (steps, 7) N m
    fingers: np.ndarray  # (steps, 2) m
    wrist: np.ndarray  # (steps, 6) N, N m: force and torque the thing puts on the hand, world frame
    contact: np.ndarray  # (steps,) N: total normal force on the thing
    rgb: np.ndarray | None = None  # look: (h, w, 3) uint8
    depth: np.ndarray | None = None  # look: (h, w) metres
    mask: np.ndarray | None = None  # look: (h, w) bool, the thing's pixels


class Tabletop:
    """One thing on a table in front of the arm; its behaviours, run as physics."""

    def __init__(self, make: Make, rng: np.random.Generator):
        self.make, self.rng = make, rng
        self.client = pybullet.connect(pybullet.DIRECT)
        c = self.client
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        pybullet.setGravity(0, 0, -9.81, physicsClientId=c)
        pybullet.setTimeStep(1.0 / HZ, physicsClientId=c)
        pybullet.loadURDF("plane.urdf", physicsClientId=c)
        turned = pybullet.getQuaternionFromEuler([0, 0, np.pi / 2])
        self.table = pybullet.loadURDF("table/table.urdf", [0.5, 0, 0], turned, useFixedBase=True, physicsClientId=c)
        self.top = max(pybullet.getAABB(self.table, j, physicsClientId=c)[1][2]
                       for j in range(-1, pybullet.getNumJoints(self.table, physicsClientId=c)))
        self.arm = pybullet.loadURDF("franka_panda/panda.urdf", [0, 0, self.top], useFixedBase=True, physicsClientId=c)
        for finger in FINGERS:
            pybullet.changeDynamics(self.arm, finger, lateralFriction=1.5, physicsClientId=c)
        self.thing = self._body(make)
        self.spot = (SPOT[0] + rng.normal(0, 0.004), SPOT[1] + rng.normal(0, 0.004))
        self._home()
        self._place()

    def close(self) -> None:
        if self.client is not None:
            pybullet.disconnect(self.client)
            self.client = None

    # -- what the arm knows of the thing -------------------------------------------------------

    @property
    def thing_height(self) -> float:
        return pybullet.getBasePositionAndOrientation(self.thing, physicsClientId=self.client)[0][2] - self.top

    @property
    def touching(self) -> bool:
        """Both fingers on the thing (grasped, whether or not it is lifted)."""
        return all(pybullet.getContactPoints(self.arm, self.thing, f, -1, physicsClientId=self.client)
                   for f in FINGERS)

    @property
    def holding(self) -> bool:
        """Off the table and touched by both fingers."""
        on_table = bool(pybullet.getContactPoints(self.thing, self.table, physicsClientId=self.client))
        return self.touching and not on_table

    @property
    def grip_height(self) -> float:
        """Where the fingertips close: near the top of a tall thing, the middle of a short one."""
        height = self.make.height
        return self.top + max(height / 2, height - 0.035)

    # -- the behaviours ---------------------------------------------------------------------------

    def look(self, size: int = 64) -> Recording:
        self._place()
        x, y = self.spot
        view = pybullet.computeViewMatrix([x - 0.35, y, self.top + 0.45], [x, y, self.top + self.make.height / 2],
                                          [0, 0, 1])
        near, far = 0.05, 3.0
        projection = pybullet.computeProjectionMatrixFOV(50, 1.0, near, far)
        _, _, rgba, depth, segment = pybullet.getCameraImage(size, size, view, projection,
                                                             renderer=pybullet.ER_TINY_RENDERER,
                                                             physicsClientId=self.client)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[:, :, :3]
        buffer = np.asarray(depth, dtype=np.float64).reshape(size, size)
        metres = far * near / (far - (far - near) * buffer)
        mask = np.asarray(segment).reshape(size, size) == self.thing
        record = self._run("look", [(self._above(0.25), OPEN, 0.5)])
        record.rgb, record.depth, record.mask = rgb, metres + self.rng.normal(0, 0.001, metres.shape), mask
        return record

    def grasp(self) -> Recording:
        self._place()
        return self._run("grasp", [(self._above(0.12), OPEN, 0.6), (self._above(0.0), OPEN, 0.8),
                                   (self._above(0.0), 0.0, 0.8)])

    def lift(self) -> Recording:
        return self._run("lift", [(self._above(0.2), 0.0, 1.0)])

    def hold(self) -> Recording:
        return self._run("hold", [(self._above(0.2), 0.0, 1.0)])

    def lower(self) -> Recording:
        return self._run("lower", [(self._above(0.005), 0.0, 1.0)])

    def drop(self) -> Recording:
        return self._run("drop", [(self._above(0.15), 0.0, 0.6), (self._above(0.15), OPEN, 0.9)])

    def release(self) -> Recording:
        """Open the fingers where the hand is (after `lower`: the thing is set down)."""
        return self._run("release", [(self._above(0.005), OPEN, 0.6), (self._above(0.12), OPEN, 0.5)])

    def push(self) -> Recording:
        self._place()
        x, y = self.spot
        z = self.top + min(self.make.height / 2, 0.05)
        side = self.make.width / 2 + 0.04
        return self._run("push", [((x, y - side, z + 0.12), 0.0, 0.5), ((x, y - side, z), 0.0, 0.6),
                                  ((x, y - side + 0.1, z), 0.0, 0.8), ((x, y - side + 0.1, z + 0.12), 0.0, 0.4)])

    def press(self) -> Recording:
        self._place()
        top = self.top + self.make.height
        x, y = self.spot
        return self._run("press", [((x, y, top + 0.1), 0.0, 0.5), ((x, y, top - 0.01), 0.0, 0.8),
                                   ((x, y, top + 0.1), 0.0, 0.4)])

    # -- physics ----------------------------------------------------------------------------------

    def _above(self, dz: float) -> tuple[float, float, float]:
        return (*self.spot, self.grip_height + dz)

    def _run(self, behaviour: str, moves: list[tuple[tuple[float, float, float], float, float]]) -> Recording:
        c, rows = self.client, []
        for target, fingers, seconds in moves:
            joints = pybullet.calculateInverseKinematics(self.arm, TIP, target, DOWN, maxNumIterations=100,
                                                         residualThreshold=1e-4, physicsClientId=c)
            pybullet.setJointMotorControlArray(self.arm, ARM, pybullet.POSITION_CONTROL, targetPositions=joints[:7],
                                               forces=EFFORT, physicsClientId=c)
            pybullet.setJointMotorControlArray(self.arm, FINGERS, pybullet.POSITION_CONTROL,
                                               targetPositions=[fingers] * 2, forces=[GRIP] * 2, physicsClientId=c)
            for _ in range(int(seconds * HZ)):
                pybullet.stepSimulation(physicsClientId=c)
                rows.append(self._sense())
        efforts, fingers_at, wrist, contact = (np.array(column) for column in zip(*rows))
        noise = self.rng.normal
        return Recording(behaviour, efforts + noise(0, 0.05, efforts.shape),
                         fingers_at + noise(0, 2e-4, fingers_at.shape), wrist + noise(0, 0.05, wrist.shape),
                         contact + noise(0, 0.02, contact.shape))

    def _sense(self):
        c = self.client
        states = pybullet.getJointStates(self.arm, ARM + FINGERS, physicsClientId=c)
        contact = sum(point[9] for point in pybullet.getContactPoints(self.thing, physicsClientId=c))
        return [s[3] for s in states[:7]], [s[0] for s in states[7:]], self._wrist(), contact

    def _wrist(self) -> np.ndarray:
        """The force and torque the thing puts on the hand and fingers (world frame, torque about the
        hand): each contact's normal force and friction, as a wrist force/torque sensor would feel."""
        c = self.client
        centre = np.array(pybullet.getLinkState(self.arm, HAND, physicsClientId=c)[0])
        force, torque = np.zeros(3), np.zeros(3)
        for point in pybullet.getContactPoints(self.arm, self.thing, physicsClientId=c):
            on_arm = (point[9] * np.array(point[7]) + point[10] * np.array(point[11]) + point[12] * np.array(point[13]))
            force += on_arm
            torque += np.cross(np.array(point[5]) - centre, on_arm)
        return np.concatenate([force, torque])

    def _home(self) -> None:
        for joint, angle in zip(ARM, HOME):
            pybullet.resetJointState(self.arm, joint, angle, physicsClientId=self.client)
        for finger in FINGERS:
            pybullet.resetJointState(self.arm, finger, OPEN, physicsClientId=self.client)
        for _ in range(30):
            pybullet.stepSimulation(physicsClientId=self.client)

    def _place(self) -> None:
        """Stand the thing upright on its spot, at rest."""
        if self.holding:
            return
        yaw = self.rng.uniform(-np.pi, np.pi)
        centre = self.make.height / 2
        upright = pybullet.getQuaternionFromEuler([0, 0, yaw])
        pybullet.resetBasePositionAndOrientation(self.thing, [*self.spot, self.top + centre + 0.001], upright,
                                                 physicsClientId=self.client)
        pybullet.resetBaseVelocity(self.thing, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def _body(self, make: Make) -> int:
        c = self.client
        if make.shape == "cylinder":
            shape = dict(shapeType=pybullet.GEOM_CYLINDER, radius=make.size[0])
            collision = pybullet.createCollisionShape(**shape, height=make.size[1], physicsClientId=c)
            visual = pybullet.createVisualShape(**shape, length=make.size[1], rgbaColor=[*make.color, 1],
                                                physicsClientId=c)
        elif make.shape == "box":
            half = [s / 2 for s in make.size]
            collision = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=c)
            visual = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*make.color, 1],
                                                physicsClientId=c)
        else:
            collision = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=make.size[0], physicsClientId=c)
            visual = pybullet.createVisualShape(pybullet.GEOM_SPHERE, radius=make.size[0], rgbaColor=[*make.color, 1],
                                                physicsClientId=c)
        body = pybullet.createMultiBody(make.total_mass, collision, visual, [*SPOT, self.top + make.height / 2],
                                        physicsClientId=c)
        pybullet.changeDynamics(body, -1, lateralFriction=make.friction, restitution=make.restitution,
                                rollingFriction=0.001, spinningFriction=0.001, physicsClientId=c)
        return body
