"""A simulated person's articulated body: pybullet_data's humanoid (the DeepMimic skeleton, 15
links) in a pybullet client of its own, posed from a clip at a place in the building, and the 3D
positions of the joints a Kinect v2 reports, taken from its links.

Bodies differ by seed: height (the humanoid's scale), how fast they move through a clip, where in
it they start. Poses come in the clip's frame (y up, walking along +x) and are turned into the
building's (z up), at the person's position and heading.

    body = Body(np.random.default_rng(4))
    joints = body.pose(load_clip("walk").at(1.2), x=3.0, y=2.0, heading=0.5)   # {"Head": (x, y, z), ...}
"""

from __future__ import annotations

import numpy as np
import pybullet
import pybullet_data
from scipy.spatial.transform import Rotation

from hal.sim.humans.clips import REVOLUTE, SPHERICAL, Pose
from hal.sim.quiet import silenced

SCALE = 0.25  # the DeepMimic humanoid's scale for a person about 1.7 m tall
Y_UP = Rotation.from_euler("x", 90, degrees=True)  # the clips' frame (y up) in pybullet's (z up)
# Kinect v2 joints from the humanoid's links (its wrists and ankles stand for hands and feet too)
KINECT = {"SpineBase": "root", "SpineMid": "chest", "Neck": "neck", "ShoulderRight": "right_shoulder",
          "ElbowRight": "right_elbow", "WristRight": "right_wrist", "ShoulderLeft": "left_shoulder",
          "ElbowLeft": "left_elbow", "WristLeft": "left_wrist", "HipRight": "right_hip", "KneeRight": "right_knee",
          "AnkleRight": "right_ankle", "HipLeft": "left_hip", "KneeLeft": "left_knee", "AnkleLeft": "left_ankle"}


# the skeleton a Kinect fits to a coat stand (a false detection): metres, stand's frame (x forward, z up)
STAND_SKELETON = {"Head": (0, 0, 1.75), "Neck": (0, 0, 1.55), "SpineMid": (0.05, 0, 1.3), "SpineBase": (0.05, 0, 0.95),
                  "ShoulderRight": (0, -0.22, 1.5), "ElbowRight": (0.05, -0.22, 1.2), "WristRight": (0.05, -0.2, 0.95),
                  "ShoulderLeft": (0, 0.22, 1.5), "ElbowLeft": (0.05, 0.22, 1.2), "WristLeft": (0.05, 0.2, 0.95),
                  "HipRight": (0.05, -0.1, 0.9), "KneeRight": (0.02, -0.12, 0.5), "AnkleRight": (0, -0.2, 0.05),
                  "HipLeft": (0.05, 0.1, 0.9), "KneeLeft": (0.02, 0.12, 0.5), "AnkleLeft": (0, 0.2, 0.05)}


class Body:
    """One person's body; `pose` places it and says where its joints are."""

    def __init__(self, rng: np.random.Generator):
        self.scale = SCALE * float(rng.uniform(0.9, 1.1))  # 1.55 to 1.9 m
        self.pace = float(rng.uniform(0.85, 1.15))  # how fast they move through a clip
        self.phase = float(rng.uniform(0.0, 1.0))  # where in a looping clip they start, seconds
        self.client = pybullet.connect(pybullet.DIRECT)
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        with silenced():  # the URDF's joints without axes are spherical: pybullet warns of each
            self.body = pybullet.loadURDF("humanoid/humanoid.urdf", [0, 0, 1], globalScaling=self.scale,
                                          useFixedBase=True, flags=pybullet.URDF_MAINTAIN_LINK_ORDER,
                                          physicsClientId=self.client)
        self.links = {pybullet.getJointInfo(self.body, j, physicsClientId=self.client)[12].decode(): j
                      for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client))}

    def dress_as_stand(self) -> None:
        """Be a coat stand instead (a false detection): a pole with a crossbar, the humanoid put away."""
        c = self.client
        pole = pybullet.createCollisionShape(pybullet.GEOM_CYLINDER, radius=0.03, height=1.7, physicsClientId=c)
        bar = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.03, 0.25, 0.03], physicsClientId=c)
        coat = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.12, 0.2, 0.35], physicsClientId=c)
        self.stand = pybullet.createMultiBody(
            0, pole, -1, [0, 0, 0.85], linkMasses=[0, 0], linkCollisionShapeIndices=[bar, coat],
            linkVisualShapeIndices=[-1, -1], linkPositions=[[0, 0, 0.65], [0.08, 0, 0.3]],
            linkOrientations=[[0, 0, 0, 1]] * 2, linkInertialFramePositions=[[0, 0, 0]] * 2,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 0],
            linkJointTypes=[pybullet.JOINT_FIXED] * 2, linkJointAxis=[[0, 0, 1]] * 2, physicsClientId=c)
        pybullet.resetBasePositionAndOrientation(self.body, [0, 0, -50], [0, 0, 0, 1], physicsClientId=c)

    def stand_joints(self, x: float, y: float, heading: float, rng: np.random.Generator,
                     jitter: float) -> dict[str, np.ndarray]:
        """Place the coat stand; the skeleton a Kinect fits to it (joints along the pole and the coat
        on it), jittering by `jitter` metres: no person's proportions, and never still."""
        c = self.client
        pybullet.resetBasePositionAndOrientation(self.stand, [x, y, 0.85],
                                                 pybullet.getQuaternionFromEuler([0, 0, heading]), physicsClientId=c)
        turn = Rotation.from_euler("z", heading)
        joints = {name: turn.apply(offset) + [x, y, 0.0] + rng.normal(0.0, jitter, 3)
                  for name, offset in STAND_SKELETON.items()}
        return joints

    def depth(self, eye: list[float], target: list[float], size: tuple[int, int], fov: float,
              near: float, far: float) -> np.ndarray:
        """What a depth camera at `eye` looking at `target` sees of this body alone: (rows, cols)
        metres, 0 where it sees nothing (the Kinect's body index keeps only the person's pixels)."""
        w, h = size
        view = pybullet.computeViewMatrix(eye, target, [0, 0, 1])
        projection = pybullet.computeProjectionMatrixFOV(fov, w / h, near, far)
        _, _, _, buffer, _ = pybullet.getCameraImage(
            w, h, view, projection, renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client)
        d = np.asarray(buffer, dtype=np.float64).reshape(h, w)
        metres = far * near / (far - (far - near) * d)
        return np.where(d < 1.0 - 1e-7, metres, 0.0).astype(np.float32)

    def close(self) -> None:
        if self.client is not None:
            pybullet.disconnect(self.client)
            self.client = None

    def clip_time(self, t: float) -> float:
        """The time in a clip at time `t` of the person's own."""
        return self.phase + t * self.pace

    def pose(self, pose: Pose, x: float, y: float, heading: float) -> dict[str, np.ndarray]:
        """Put the body in `pose` at (x, y) facing `heading` (radians, the building's frame); its
        joints' positions there, metres, by their Kinect names (plus Head, above the neck)."""
        c = self.client
        turn = Rotation.from_euler("z", heading)
        root = turn.apply(Y_UP.apply(pose.root * (self.scale / SCALE))) + [x, y, 0.0]
        orientation = turn * Y_UP * Rotation.from_quat(pose.orientation)
        pybullet.resetBasePositionAndOrientation(self.body, root.tolist(), orientation.as_quat().tolist(),
                                                 physicsClientId=c)
        for name in SPHERICAL:
            quat = pose.joints[name]
            assert isinstance(quat, np.ndarray)
            pybullet.resetJointStateMultiDof(self.body, self.links[name], quat.tolist(), physicsClientId=c)
        for name in REVOLUTE:
            angle = pose.joints[name]
            assert isinstance(angle, float)
            pybullet.resetJointStateMultiDof(self.body, self.links[name], [angle], physicsClientId=c)
        joints = {kinect: np.array(root if link == "root" else
                                   pybullet.getLinkState(self.body, self.links[link], physicsClientId=c)[4])
                  for kinect, link in KINECT.items()}
        neck, chest = joints["Neck"], joints["SpineMid"]
        joints["Head"] = neck + (neck - chest) * 0.8
        return joints
