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

import math

import numpy as np
import pybullet
import pybullet_data
from scipy.spatial.transform import Rotation

from hal.sim.humans.clips import REVOLUTE, SPHERICAL, Pose
from hal.sim.quiet import silenced

SCALE = 0.25  # the DeepMimic humanoid's scale for a person about 1.7 m tall
Y_UP = (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))  # the clips' frame (y up) in pybullet's (z up): 90 deg about x
# Kinect v2 joints from the humanoid's links (its wrists and ankles stand for hands and feet too)
KINECT = {"SpineBase": "root", "SpineMid": "chest", "Neck": "neck", "ShoulderRight": "right_shoulder",
          "ElbowRight": "right_elbow", "WristRight": "right_wrist", "ShoulderLeft": "left_shoulder",
          "ElbowLeft": "left_elbow", "WristLeft": "left_wrist", "HipRight": "right_hip", "KneeRight": "right_knee",
          "AnkleRight": "right_ankle", "HipLeft": "left_hip", "KneeLeft": "left_knee", "AnkleLeft": "left_ankle"}


# A standing person's Kinect joints as fractions of their height (z) and half-width (y, left +),
# x forward: what a detector fits to a person-sized cluster that is none (clutter: furniture).
FITTED = {"Head": (0, 0, 0.97), "Neck": (0, 0, 0.86), "SpineMid": (0.02, 0, 0.72), "SpineBase": (0.02, 0, 0.53),
          "ShoulderRight": (0, -1, 0.83), "ElbowRight": (0.02, -1, 0.67), "WristRight": (0.02, -0.9, 0.53),
          "ShoulderLeft": (0, 1, 0.83), "ElbowLeft": (0.02, 1, 0.67), "WristLeft": (0.02, 0.9, 0.53),
          "HipRight": (0.02, -0.45, 0.5), "KneeRight": (0.01, -0.5, 0.28), "AnkleRight": (0, -0.8, 0.03),
          "HipLeft": (0.02, 0.45, 0.5), "KneeLeft": (0.01, 0.5, 0.28), "AnkleLeft": (0, 0.8, 0.03)}
# Person-sized things in corridors and rooms that people detectors take for people: (height range,
# half-width range) in metres, and the boxes (centre, half extents, as fractions of height and
# half-width) that make each one.
FURNITURE = {
    "coat_stand": ((1.6, 1.85), (0.18, 0.28), [((0, 0, 0.5), (0.03, 0.15, 0.5)), ((0.05, 0, 0.7), (0.12, 0.9, 0.2))]),
    "chair_with_coat": ((0.85, 1.05), (0.22, 0.3), [((0, 0, 0.25), (0.25, 1.0, 0.25)),
                                                   ((-0.2, 0, 0.7), (0.05, 1.0, 0.3)),
                                                   ((-0.15, 0, 0.6), (0.1, 0.9, 0.25))]),
    "plant": ((1.1, 1.6), (0.25, 0.4), [((0, 0, 0.12), (0.2, 0.6, 0.12)), ((0, 0, 0.62), (0.3, 1.0, 0.38))]),
    "sign_board": ((1.4, 1.8), (0.25, 0.4), [((0, 0, 0.35), (0.02, 0.1, 0.35)), ((0, 0, 0.8), (0.03, 1.0, 0.2))]),
    "bin_and_boxes": ((0.9, 1.3), (0.25, 0.35), [((0, 0, 0.3), (0.3, 1.0, 0.3)), ((0, 0.2, 0.8), (0.25, 0.7, 0.2))]),
}
BENCH_DEPTH, BENCH_HALF_WIDTH = 0.45, 0.6  # a corridor bench or a room's chair row, metres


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
        self.bench: int | None = None  # sitting: what they sit on
        self.furniture = (0.0, 0.0)  # clutter: height and half-width of the furniture it is instead
        self.links = {pybullet.getJointInfo(self.body, j, physicsClientId=self.client)[12].decode(): j
                      for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client))}

    def dress_as_furniture(self, kind: str, rng: np.random.Generator) -> None:
        """Be a piece of furniture instead (clutter a detector takes for a person), of a size drawn
        from its kind's; the humanoid put away."""
        heights, halves, boxes = FURNITURE[kind]
        self.furniture = (float(rng.uniform(*heights)), float(rng.uniform(*halves)))
        h, w = self.furniture
        self.stand = self._boxes([((cx * h, cy * w, cz * h), (ex * h, ey * w, ez * h))
                                  for (cx, cy, cz), (ex, ey, ez) in boxes])
        pybullet.resetBasePositionAndOrientation(self.body, [0, 0, -50], [0, 0, 0, 1], physicsClientId=self.client)

    def add_bench(self, seat: float) -> None:
        """A bench behind the person, its top at `seat` metres (they sit on it: corridor or room)."""
        self.bench = self._boxes([((-0.05, 0, seat / 2), (BENCH_DEPTH / 2, BENCH_HALF_WIDTH, seat / 2))])

    def _boxes(self, boxes: list[tuple[tuple[float, float, float], tuple[float, float, float]]]) -> int:
        """One static body of boxes (centre, half extents in its frame), visual-free: only the depth
        camera sees it, through collision shapes (the tiny renderer draws those)."""
        c = self.client
        shapes = [pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=list(half), physicsClientId=c)
                  for _, half in boxes]
        return pybullet.createMultiBody(
            0, -1, -1, [0, 0, -50], linkMasses=[0] * len(boxes), linkCollisionShapeIndices=shapes,
            linkVisualShapeIndices=[-1] * len(boxes), linkPositions=[list(centre) for centre, _ in boxes],
            linkOrientations=[[0, 0, 0, 1]] * len(boxes), linkInertialFramePositions=[[0, 0, 0]] * len(boxes),
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(boxes), linkParentIndices=[0] * len(boxes),
            linkJointTypes=[pybullet.JOINT_FIXED] * len(boxes), linkJointAxis=[[0, 0, 1]] * len(boxes),
            physicsClientId=c)

    def place_static(self, thing: int, x: float, y: float, heading: float) -> None:
        pybullet.resetBasePositionAndOrientation(thing, [x, y, 0.0], pybullet.getQuaternionFromEuler([0, 0, heading]),
                                                 physicsClientId=self.client)

    def furniture_joints(self, x: float, y: float, heading: float, rng: np.random.Generator,
                         jitter: float) -> dict[str, np.ndarray]:
        """Place the furniture; the skeleton a detector fits to it (a person's layout stretched over
        its height and width), jittering by `jitter` metres and now and then snapping a limb to
        another fit, as a fit to a cluster that is no body does."""
        h, w = self.furniture
        self.place_static(self.stand, x, y, heading)
        turn = Rotation.from_euler("z", heading)
        joints = {}
        for name, (fx, fy, fz) in FITTED.items():
            offset = np.array([fx * h, fy * w, fz * h]) + rng.normal(0.0, jitter, 3)
            if name.startswith(("Elbow", "Wrist", "Knee", "Ankle")) and rng.random() < 0.05:
                offset += rng.normal(0.0, 0.12, 3)
            joints[name] = turn.apply(offset) + [x, y, 0.0]
        return joints

    def depth(self, eye: list[float], target: list[float], size: tuple[int, int], fov: float,
              near: float, far: float) -> np.ndarray:
        """What a depth camera at `eye` looking at `target` sees of this body (and the furniture in
        its client) alone: (rows, cols) metres, 0 where it sees nothing. hal/sim/skeletons.py lays
        the bodies in view over each other."""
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
        # pybullet's own quaternion products (x, y, z, w), not scipy's: this runs for every body in view each frame
        turn = (0.0, 0.0, math.sin(heading / 2), math.cos(heading / 2))
        _, upright = pybullet.multiplyTransforms((0, 0, 0), turn, (0, 0, 0), Y_UP)
        at = (pose.root * (self.scale / SCALE)).tolist()
        offset, orientation = pybullet.multiplyTransforms((0, 0, 0), upright, at, pose.orientation.tolist())
        root = np.array(offset) + [x, y, 0.0]
        pybullet.resetBasePositionAndOrientation(self.body, root.tolist(), orientation, physicsClientId=c)
        for name in SPHERICAL:
            quat = pose.joints[name]
            assert isinstance(quat, np.ndarray)
            pybullet.resetJointStateMultiDof(self.body, self.links[name], quat.tolist(), physicsClientId=c)
        for name in REVOLUTE:
            angle = pose.joints[name]
            assert isinstance(angle, float)
            pybullet.resetJointStateMultiDof(self.body, self.links[name], [angle], physicsClientId=c)
        links = [self.links[link] for link in KINECT.values() if link != "root"]
        states = iter(pybullet.getLinkStates(self.body, links, physicsClientId=c))
        joints = {kinect: root if link == "root" else np.array(next(states)[4]) for kinect, link in KINECT.items()}
        neck, chest = joints["Neck"], joints["SpineMid"]
        joints["Head"] = neck + (neck - chest) * 0.8
        return joints
