"""The three non-visual features (Gori et al. 2015; Section 9.1), per frame of a detection:

- velocity: how the person moves with respect to the robot (across and towards or away, m/s, in the
  camera's frame, from their spine's change since the frame before);
- distance: how far the person is from the robot (metres);
- location: the robot's pose in the map (x, y, and its heading as cos, sin).

Each is quantised on its own (perception/activity/model.py), so each is its own group of columns.
"""

from __future__ import annotations

import numpy as np

from perception.activity.detection import Detection, J

GROUPS = {"velocity": slice(0, 2), "distance": slice(2, 3), "location": slice(3, 7)}


def nonvisual(detection: Detection, joints: np.ndarray) -> np.ndarray:
    """(T, 7): velocity across and along the view, distance, robot x, y, cos and sin of its heading.
    `joints` is the detection's filled joint sequence (descriptors.fill)."""
    spine = joints[:, J["SpineMid"]]
    dt = np.diff(detection.stamps, prepend=detection.stamps[0] - 0.1)
    dt = np.where(dt > 1e-6, dt, 0.1)
    moved = np.vstack([np.zeros((1, 3)), np.diff(spine, axis=0)]) / dt[:, None]
    robot = detection.robot
    return np.column_stack([moved[:, 0], moved[:, 2], np.linalg.norm(spine, axis=1), robot[:, 0], robot[:, 1],
                            np.cos(robot[:, 2]), np.sin(robot[:, 2])])
