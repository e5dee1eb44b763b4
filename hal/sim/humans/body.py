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

SCALE = 0.25  # the DeepMimic humanoid's scale for a person about 1.7 m tall
Y_UP = Rotation.from_euler("x", 90, degrees=True)  # the clips' frame (y up) in pybullet's (z up)
# Kinect v2 joints from the humanoid's links (its wrists and ankles stand for hands and feet too)
KINECT = {"SpineBase": "root", "SpineMid": "chest", "Neck": "neck", "ShoulderRight": "right_shoulder",
          "ElbowRight": "right_elbow", "WristRight": "right_wrist", "ShoulderLeft": "left_shoulder",
          "ElbowLeft": "left_elbow", "WristLeft": "left_wrist", "HipRight": "right_hip", "KneeRight": "right_knee",
          "AnkleRight": "right_ankle", "HipLeft": "left_hip", "KneeLeft": "left_knee", "AnkleLeft": "left_ankle"}


class Body:
    """One person's body; `pose` places it and says where its joints are."""

    def __init__(self, rng: np.random.Generator):
        self.scale = SCALE * float(rng.uniform(0.9, 1.1))  # 1.55 to 1.9 m
        self.pace = float(rng.uniform(0.85, 1.15))  # how fast they move through a clip
        self.phase = float(rng.uniform(0.0, 1.0))  # where in a looping clip they start, seconds
        self.client = pybullet.connect(pybullet.DIRECT)
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        self.body = pybullet.loadURDF("humanoid/humanoid.urdf", [0, 0, 1], globalScaling=self.scale, useFixedBase=True,
                                      flags=pybullet.URDF_MAINTAIN_LINK_ORDER, physicsClientId=self.client)
        self.links = {pybullet.getJointInfo(self.body, j, physicsClientId=self.client)[12].decode(): j
                      for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client))}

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
        orientation = turn * Y_UP * pose.orientation
        pybullet.resetBasePositionAndOrientation(self.body, root.tolist(), orientation.as_quat().tolist(),
                                                 physicsClientId=c)
        for name in SPHERICAL:
            rotation = pose.joints[name]
            assert isinstance(rotation, Rotation)
            pybullet.resetJointStateMultiDof(self.body, self.links[name], rotation.as_quat().tolist(),
                                             physicsClientId=c)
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
