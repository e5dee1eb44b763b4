"""What a simulated person's body does over time: motion-capture clips for walking and running (the
DeepMimic clips pybullet_data ships, `data/motions/humanoid3d_walk.txt`, `_run`), and keyframed
gestures (wave, take a picture, sit down, stand up) for the same skeleton.

A pose is the skeleton's root position and orientation and each joint's rotation: the humanoid's
spherical joints (chest, neck, hips, ankles, shoulders) as quaternions (x, y, z, w), its knees and
elbows as angles. A clip gives the pose at any time, interpolating between frames (slerp for
rotations, all joints at once: scipy's Slerp per joint costs milliseconds a pose).

    walk = load_clip("walk")
    pose = walk.at(0.4)        # Pose(root, orientation, joints)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data
from scipy.spatial.transform import Rotation

MOTIONS = Path(pybullet_data.getDataPath()) / "data" / "motions"
SPHERICAL = ("chest", "neck", "right_hip", "right_ankle", "right_shoulder", "left_hip", "left_ankle", "left_shoulder")
REVOLUTE = ("right_knee", "right_elbow", "left_knee", "left_elbow")
# where each joint's values sit in a DeepMimic frame: after the duration, root position and orientation
LAYOUT = [("chest", 4), ("neck", 4), ("right_hip", 4), ("right_knee", 1), ("right_ankle", 4), ("right_shoulder", 4),
          ("right_elbow", 1), ("left_hip", 4), ("left_knee", 1), ("left_ankle", 4), ("left_shoulder", 4),
          ("left_elbow", 1)]


@dataclass
class Pose:
    root: np.ndarray  # (3,) metres, the clip's frame (y up)
    orientation: np.ndarray  # the root's, quaternion (x, y, z, w)
    joints: dict[str, np.ndarray | float]  # spherical joints' quaternions, knees' and elbows' angles (radians)


class Clip:
    """Poses over time, looping (`wrap`) or held at the end."""

    def __init__(self, times: np.ndarray, roots: np.ndarray, orientations: Rotation, joints: dict[str, object],
                 loop: bool):
        self.times, self.roots, self.loop = times, roots, loop
        self.duration = float(times[-1])
        # (frames, 1 + spherical joints, 4): the root's orientation, then each spherical joint's
        quats = [orientations.as_quat()] + [joints[name].as_quat() for name in SPHERICAL]  # type: ignore[union-attr]
        self._quats = np.stack(quats, axis=1)
        # each frame's quaternions on the same side as the frame before's: slerp takes the short way
        for i in range(1, len(times)):
            flip = np.einsum("ij,ij->i", self._quats[i - 1], self._quats[i]) < 0
            self._quats[i, flip] *= -1
        self._angles = np.stack([np.asarray(joints[name], dtype=float) for name in REVOLUTE], axis=1)
        # a looping clip moves on each loop by what it moved in one
        self.stride = roots[-1] - roots[0] if loop else np.zeros(3)
        self.stride[1] = 0.0

    def at(self, t: float) -> Pose:
        loops, local = (divmod(t, self.duration) if self.loop else (0, min(max(t, 0.0), self.duration)))
        i = int(min(max(np.searchsorted(self.times, local, side="right") - 1, 0), len(self.times) - 2))
        span = self.times[i + 1] - self.times[i]
        f = float(min(max((local - self.times[i]) / span, 0.0), 1.0)) if span > 0 else 0.0
        root = self.roots[i] + f * (self.roots[i + 1] - self.roots[i]) + loops * self.stride
        quats = _slerp(self._quats[i], self._quats[i + 1], f)
        angles = self._angles[i] + f * (self._angles[i + 1] - self._angles[i])
        joints: dict[str, np.ndarray | float] = {name: quats[k + 1] for k, name in enumerate(SPHERICAL)}
        joints.update({name: float(angles[k]) for k, name in enumerate(REVOLUTE)})
        return Pose(root, quats[0], joints)


def _slerp(a: np.ndarray, b: np.ndarray, f: float) -> np.ndarray:
    """Spherical interpolation between rows of unit quaternions `a` and `b` (same hemisphere)."""
    dot = np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0)
    angle = np.arccos(dot)
    small = angle < 1e-6
    sin = np.where(small, 1.0, np.sin(angle))
    wa = np.where(small, 1.0 - f, np.sin((1.0 - f) * angle) / sin)
    wb = np.where(small, f, np.sin(f * angle) / sin)
    out = wa[:, None] * a + wb[:, None] * b
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def load_clip(name: str) -> Clip:
    """A DeepMimic motion clip by name (walk, run, ...), from pybullet_data."""
    data = json.loads((MOTIONS / f"humanoid3d_{name}.txt").read_text())
    frames = np.asarray(data["Frames"], dtype=float)
    times = np.concatenate([[0.0], np.cumsum(frames[:-1, 0])])
    roots = frames[:, 1:4]
    orientations = _quaternions(frames[:, 4:8])
    joints: dict[str, object] = {}
    at = 8
    for joint, width in LAYOUT:
        joints[joint] = _quaternions(frames[:, at:at + 4]) if width == 4 else frames[:, at].copy()
        at += width
    return Clip(times, roots, orientations, joints, data.get("Loop") == "wrap")


def _quaternions(wxyz: np.ndarray) -> Rotation:
    return Rotation.from_quat(wxyz[:, [1, 2, 3, 0]])  # DeepMimic writes w first, scipy last


def gesture(keyframes: list[tuple[float, dict[str, tuple[float, float, float] | float]]], loop: bool = False) -> Clip:
    """A clip from keyframes over a standing pose: (time, {joint: Euler angles xyz in degrees (spherical)
    or degrees (knee, elbow)}); joints a keyframe leaves out stand still."""
    times = np.array([t for t, _ in keyframes], dtype=float)
    n = len(times)
    roots = np.tile([0.0, STAND_HEIGHT, 0.0], (n, 1))
    orientations = Rotation.from_quat(np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
    joints: dict[str, object] = {}
    for name in SPHERICAL:
        angles = [frame.get(name, (0.0, 0.0, 0.0)) for _, frame in keyframes]
        joints[name] = Rotation.from_euler("xyz", angles, degrees=True)
    for name in REVOLUTE:
        degrees = [frame.get(name, 0.0) for _, frame in keyframes]
        joints[name] = np.radians(np.asarray(degrees, dtype=float))
    if any("root" in frame for _, frame in keyframes):  # sitting lowers the root
        roots[:, 1] = [float(frame.get("root", STAND_HEIGHT)) for _, frame in keyframes]  # type: ignore[arg-type]
    return Clip(times, roots, orientations, joints, loop)


STAND_HEIGHT = 0.85  # the walk clip's root height, scale 1 (the body is scaled 0.25 in pybullet units)
# In the skeleton's frame (facing +x, y up): a shoulder's x rotation raises the arm sideways
# (negative for the right arm), its z rotation raises it forward; an elbow bends the forearm
# forward-up, a knee bends back (negative), a hip's z rotation lifts the thigh forward.
RAISED = {"right_shoulder": (-150, 0, 0)}
CAMERA = {"right_shoulder": (0, 0, 60), "right_elbow": 110, "left_shoulder": (0, 0, 60), "left_elbow": 110}
SEATED = {"root": 0.45, "right_hip": (0, 0, 90), "left_hip": (0, 0, 90), "right_knee": -90, "left_knee": -90}
GESTURES = {
    "wave": lambda: gesture([(0.0, {**RAISED, "right_elbow": 70}), (0.4, {**RAISED, "right_elbow": 20}),
                             (0.8, {**RAISED, "right_elbow": 70})], loop=True),
    "take_picture": lambda: gesture([(0.0, {}), (0.8, CAMERA), (2.5, CAMERA)]),
    "sit": lambda: gesture([(0.0, {"root": STAND_HEIGHT}), (1.2, SEATED)]),
    "stand": lambda: gesture([(0.0, SEATED), (1.2, {"root": STAND_HEIGHT})]),
}
