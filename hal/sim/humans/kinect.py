"""A Kinect v2's skeleton stream, simulated: what the robot's depth camera would report of the people
in front of it, from their bodies' true joints (hal/sim/humans/body.py).

As the Kinect v2 does, it reports a body only within its field of view (70.6 x 60 degrees) and range
(0.5 to 4.5 m), each joint in the camera's frame (x right, y up, z forward, metres) with a tracking
state: tracked, inferred (out of view, or guessed: its position is worse) or not tracked (left out).
Its joints jitter by a few millimetres, more the further away they are and more at the hands and
feet, and a body is now and then lost for a frame. Like the SDK, it takes every body to face the
camera: someone seen from behind gets a mirrored skeleton (their left joints reported as right)
and more inferred joints. At most 6 bodies. Its depth pixels have the Kinect v2's noise, growing
with the square of the distance (`depth_noise`).

    kinect = Kinect(np.random.default_rng(3))
    frame = kinect.sense({"ann": joints}, camera=(x, y, z, heading))   # {"ann": {"Head": Joint, ...}}
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FOV_H, FOV_V = math.radians(70.6), math.radians(60.0)
NEAR, FAR = 0.5, 4.5  # metres
BODIES = 6
JITTER = 0.004  # metres of noise per metre of depth (a few millimetres at 1-2 m)
INFERRED_JITTER = 0.03
LOST = 0.02  # chance a body is missing from a frame
GUESSED = 0.03  # chance a joint in view is only inferred in a frame
GUESSED_FROM_BEHIND = 0.15
# how much more the ends of limbs jitter than the trunk
LIMB_JITTER = {"Wrist": 3.0, "Ankle": 3.0, "Elbow": 2.0, "Knee": 2.0}
DEPTH_NOISE = 0.0015  # metres at 1 m, growing with the square of the distance


@dataclass(frozen=True)
class Joint:
    position: tuple[float, float, float]  # camera frame: x right, y up, z forward (metres)
    state: str  # "tracked" | "inferred"


class Kinect:
    def __init__(self, rng: np.random.Generator):
        self.rng = rng

    def sense(self, bodies: dict[str, dict[str, np.ndarray]], camera: tuple[float, float, float, float]
              ) -> dict[str, dict[str, Joint]]:
        """The skeletons seen from a camera at (x, y, height) looking along `heading` (the building's
        frame), nearest first, at most 6; joints not tracked are left out."""
        x, y, z, heading = camera
        forward, left = np.array([math.cos(heading), math.sin(heading), 0.0]), \
            np.array([-math.sin(heading), math.cos(heading), 0.0])
        seen = []
        for name, joints in sorted(bodies.items()):
            local = dict(zip(joints, _all_in_camera(np.array(list(joints.values())) - [x, y, z], forward, left)))
            centre = local.get("SpineMid", next(iter(local.values())))
            if not (NEAR <= centre[2] <= FAR and _in_view(centre)) or self.rng.random() < LOST:
                continue
            # facing away: the person's right hip is on the camera's right (x grows to the right)
            behind = "HipRight" in local and "HipLeft" in local and local["HipRight"][0] > local["HipLeft"][0]
            guessed = GUESSED_FROM_BEHIND if behind else GUESSED
            frame = {}
            for joint, point in local.items():
                inferred = not (_in_view(point) and NEAR <= point[2] <= FAR) or self.rng.random() < guessed
                limb = next((k for part, k in LIMB_JITTER.items() if part in joint), 1.0)
                spread = INFERRED_JITTER if inferred else JITTER * point[2] * limb
                noisy = point + self.rng.normal(0.0, spread, 3)
                frame[_mirrored(joint) if behind else joint] = Joint(
                    (float(noisy[0]), float(noisy[1]), float(noisy[2])), "inferred" if inferred else "tracked")
            seen.append((float(centre[2]), name, frame))
        return {name: frame for _, name, frame in sorted(seen)[:BODIES]}


def _mirrored(joint: str) -> str:
    return joint.replace("Left", "\0").replace("Right", "Left").replace("\0", "Right")


def depth_noise(depth: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The depth pixels (metres, 0: none) with the Kinect v2's noise."""
    seen = depth > 0
    noisy = depth.copy()
    noisy[seen] += rng.normal(0.0, 1.0, int(seen.sum())) * DEPTH_NOISE * depth[seen] ** 2
    return noisy


def _in_camera(offset: np.ndarray, forward: np.ndarray, left: np.ndarray) -> np.ndarray:
    return np.array([-offset @ left, offset[2], offset @ forward])


def _all_in_camera(offsets: np.ndarray, forward: np.ndarray, left: np.ndarray) -> np.ndarray:
    """`_in_camera` of many points (rows of `offsets`) at once, each coordinate summed in the order the
    dot product of one point sums it: the same numbers."""
    o = offsets
    out = np.empty_like(o, dtype=np.float64)
    out[:, 0] = -(o[:, 0] * left[0] + o[:, 1] * left[1] + o[:, 2] * left[2])
    out[:, 1] = o[:, 2]
    out[:, 2] = o[:, 0] * forward[0] + o[:, 1] * forward[1] + o[:, 2] * forward[2]
    return out


def _in_view(point: np.ndarray) -> bool:
    return point[2] > 0 and abs(math.atan2(point[0], point[2])) <= FOV_H / 2 and \
        abs(math.atan2(point[1], point[2])) <= FOV_V / 2
