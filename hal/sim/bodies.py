"""The pybullet bodies of the simulation: robots, people, door leaves and floor plates."""

from __future__ import annotations

import pybullet

ROBOT_RADIUS, ROBOT_HEIGHT = 0.3, 1.0
PERSON_RADIUS, PERSON_HEIGHT, HEAD_RADIUS = 0.25, 1.45, 0.12
DOOR_THICKNESS, DOOR_HEIGHT = 0.05, 2.0
PARKED = -50.0  # z of things taken out of the world (an open door leaf)


def robot_body(client: int, colour=(0.9, 0.45, 0.1, 1.0)) -> int:
    """The paper's low-fidelity robot: a cylinder of radius 0.3 m (origin at its centre).

    It collides as a capsule whose straight part spans the lidar plane and everything above it
    up to 0.7 m, so walls, doors and other robots meet it as the cylinder; pybullet ray-tests a
    capsule about six times faster than a cylinder, and every lidar ray starts beside a robot.
    """
    shape = pybullet.createCollisionShape(pybullet.GEOM_CAPSULE, radius=ROBOT_RADIUS,
                                          height=ROBOT_HEIGHT - 2 * ROBOT_RADIUS, physicsClientId=client)
    look = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=ROBOT_RADIUS, length=ROBOT_HEIGHT,
                                      rgbaColor=list(colour), physicsClientId=client)
    return pybullet.createMultiBody(0, shape, look, basePosition=[0, 0, PARKED], physicsClientId=client)


def person_body(client: int, colour=(0.2, 0.4, 0.8, 1.0)) -> int:
    """A body with a head (a sphere on a fixed link), origin at the body's centre. The body
    collides as a capsule, for the same reason as the robot's."""
    body = pybullet.createCollisionShape(pybullet.GEOM_CAPSULE, radius=PERSON_RADIUS,
                                         height=PERSON_HEIGHT - 2 * PERSON_RADIUS, physicsClientId=client)
    body_look = pybullet.createVisualShape(pybullet.GEOM_CYLINDER, radius=PERSON_RADIUS, length=PERSON_HEIGHT,
                                           rgbaColor=list(colour), physicsClientId=client)
    head = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=HEAD_RADIUS, physicsClientId=client)
    head_look = pybullet.createVisualShape(pybullet.GEOM_SPHERE, radius=HEAD_RADIUS,
                                           rgbaColor=[0.95, 0.8, 0.65, 1.0], physicsClientId=client)
    return pybullet.createMultiBody(
        0, body, body_look, basePosition=[0, 0, PARKED],
        linkMasses=[0], linkCollisionShapeIndices=[head], linkVisualShapeIndices=[head_look],
        linkPositions=[[0, 0, PERSON_HEIGHT / 2 + HEAD_RADIUS]], linkOrientations=[[0, 0, 0, 1]],
        linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
        linkParentIndices=[0], linkJointTypes=[pybullet.JOINT_FIXED], linkJointAxis=[[0, 0, 1]],
        physicsClientId=client)


def door_leaf(client: int, length: float) -> int:
    """A door leaf lying along x, centred on its origin."""
    half = [length / 2, DOOR_THICKNESS / 2, DOOR_HEIGHT / 2]
    shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=client)
    look = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.35, 0.2, 1.0],
                                      physicsClientId=client)
    return pybullet.createMultiBody(0, shape, look, basePosition=[0, 0, PARKED], physicsClientId=client)


def floor_plate(client: int, centre: tuple[float, float], half: tuple[float, float], elevation: float) -> int:
    """A visual-only floor for the camera to see (nothing collides with it)."""
    look = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=[half[0], half[1], 0.01],
                                      rgbaColor=[0.85, 0.82, 0.75, 1.0], physicsClientId=client)
    return pybullet.createMultiBody(0, -1, look, basePosition=[centre[0], centre[1], elevation - 0.01],
                                    physicsClientId=client)


def place(client: int, body: int, x: float, y: float, z: float, yaw: float = 0.0) -> None:
    pybullet.resetBasePositionAndOrientation(body, [x, y, z], pybullet.getQuaternionFromEuler([0, 0, yaw]),
                                             physicsClientId=client)
