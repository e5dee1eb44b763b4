"""From a body tracker's frames to detections: one per tracking id, from when the person is first
seen until they have been gone for `GONE` seconds (a frame or two missed is the same track).

Each frame adds the person's joints (JOINTS order; NaN where not tracked), their depth crop resized
to DEPTH_SHAPE, and the robot's pose by its own estimate.

    tracks = Tracks()
    ended = tracks.add(robot.skeletons.frame(), robot.navigator.pose())   # detections that just ended
    for detection in tracks.ongoing(): ...                                # those still in view
"""

from __future__ import annotations

import cv2
import numpy as np

from hal.interfaces import BodyFrame, Pose2D
from perception.activity.detection import DEPTH_SHAPE, JOINTS, Detection

GONE = 1.0  # seconds unseen before a track ends


class Track:
    """One person followed: `body` is the tracker's id for them, `name` this track's own (a person
    lost and found again is a new track, as the Kinect gives them a new id)."""

    def __init__(self, body: str, name: str):
        self.body, self.name = body, name
        self.joints: list[np.ndarray] = []
        self.depth: list[np.ndarray] = []
        self.robot: list[tuple[float, float, float]] = []
        self.stamps: list[float] = []

    def detection(self, label: str = "unknown", last: int | None = None) -> Detection:
        """The track as a detection (with `last`: of its last frames only)."""
        start = -last if last else 0
        return Detection(np.array(self.joints[start:]).reshape(-1, len(JOINTS), 3),
                         np.array(self.depth[start:], dtype=np.float32).reshape(-1, *DEPTH_SHAPE),
                         np.array(self.robot[start:], dtype=float).reshape(-1, 3), np.array(self.stamps[start:]),
                         label, self.name)


def depth_crop(depth: np.ndarray | None) -> np.ndarray:
    """A person's depth pixels at DEPTH_SHAPE (nearest neighbour: no depths between them and the background)."""
    if depth is None or depth.size == 0:
        return np.zeros(DEPTH_SHAPE, np.float32)
    return cv2.resize(depth.astype(np.float32), (DEPTH_SHAPE[1], DEPTH_SHAPE[0]), interpolation=cv2.INTER_NEAREST)


class Tracks:
    def __init__(self) -> None:
        self.open: dict[str, Track] = {}  # by body id
        self.stamp = -np.inf
        self.started: dict[str, int] = {}  # tracks started for each body id

    def add(self, frame: BodyFrame, robot: Pose2D) -> list[Track]:
        """Take in a new frame (the same frame twice counts once); the tracks it ended."""
        if frame.stamp <= self.stamp:
            return []
        self.stamp = frame.stamp
        for body in frame.bodies:
            track = self.open.get(body.id)
            if track is None:
                self.started[body.id] = self.started.get(body.id, 0) + 1
                track = self.open[body.id] = Track(body.id, f"{body.id}.{self.started[body.id]}")
            joints = np.full((len(JOINTS), 3), np.nan)
            for i, name in enumerate(JOINTS):
                if name in body.joints:
                    joints[i] = body.joints[name]
            track.joints.append(joints)
            track.depth.append(depth_crop(body.depth))
            track.robot.append((robot.x, robot.y, robot.theta))
            track.stamps.append(frame.stamp)
        ended = [t for t in self.open.values() if frame.stamp - t.stamps[-1] > GONE]
        for track in ended:
            del self.open[track.body]
        return ended

    def close(self) -> list[Track]:
        """End every track (the run is over)."""
        ended, self.open = list(self.open.values()), {}
        return ended
