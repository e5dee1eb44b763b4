"""`bwi run ... --record-people DIR`: save every person the robot's body tracker followed as a
detection (perception/activity/detection.py) with the activity they were really doing, for
training and evaluating activity recognition (bench/activity.py).

The true label comes from the simulation (`truth`); on a robot without it, detections are saved
`unknown`, to be labelled by hand as the BWIBots' were.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from perception.activity.detection import UNKNOWN, Detection, save_recording
from perception.activity.tracker import Track, Tracks


class PeopleLog:
    def __init__(self, folder: str | Path, runner: Any):
        self.folder = Path(folder)
        self.robot = runner.robots[0]
        self.tracks = Tracks()
        self.truth: dict[str, Counter] = {}
        self.sources: dict[str, Counter] = {}
        self.detections: list[Detection] = []
        tracker = getattr(self.robot, "skeletons", None)
        if tracker is not None:
            tracker.want_depth()  # recordings keep every descriptor's input, HON4D's depth too

    def tick(self) -> None:
        tracker = getattr(self.robot, "skeletons", None)
        if tracker is None or self.robot.navigator is None:
            return
        frame = tracker.frame()
        truth = getattr(tracker, "truth", None)
        source = getattr(tracker, "source", None)
        if truth is not None and frame.stamp > self.tracks.stamp:
            for body in frame.bodies:
                self.truth.setdefault(body.id, Counter())[truth(body.id) or UNKNOWN] += 1
                if source is not None:
                    self.sources.setdefault(body.id, Counter())[source(body.id)] += 1
        for track in self.tracks.add(frame, self.robot.navigator.pose()):
            self._keep(track)

    def _keep(self, track: Track) -> None:
        votes = self.truth.pop(track.body, Counter())
        label = votes.most_common(1)[0][0] if votes else UNKNOWN
        sources = self.sources.pop(track.body, Counter())
        detection = track.detection(label)
        detection.source = sources.most_common(1)[0][0] if sources else "person"
        self.detections.append(detection)

    def close(self) -> int:
        """Save what was recorded; how many detections."""
        for track in self.tracks.close():
            self._keep(track)
        save_recording(self.folder, self.detections)
        return len(self.detections)
