"""A detection: everything the robot saw of one tracked person, frame by frame, and how a folder of
them is saved (`bwi run ... --record-people DIR`) and read back.

As the BWIBots recorded them (Section 9.1): the person's joints in the depth camera's frame, a depth
image of the person, and the robot's pose in the map, at each frame of the track; plus the true
activity when the simulation knows it, and what the tracker really followed (`source`: a person,
or what a people detector mistakes for one: clutter, a partial body at the frame's edge or behind a
door frame, two people overlapping). A recording folder holds `index.json` (one entry per
detection: file, label, source, frames) and one `.npz` per detection.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from world.storage import write_atomically

# The Kinect v2 joints the simulated bodies give (hal/sim/humans/body.py), in the order they are stored.
JOINTS = ("Head", "Neck", "SpineMid", "SpineBase", "ShoulderLeft", "ElbowLeft", "WristLeft", "ShoulderRight",
          "ElbowRight", "WristRight", "HipLeft", "KneeLeft", "AnkleLeft", "HipRight", "KneeRight", "AnkleRight")
J = {name: i for i, name in enumerate(JOINTS)}
# The paper's ten classes (Section 9.2), and what a detection too short to describe is called.
LABELS = ("approach", "block", "pass_by", "take_picture", "side_pass", "sit", "stand", "walk_away", "wave", "false")
UNKNOWN = "unknown"
# What a detection was of (the simulation knows; a real robot's are `person` until looked at).
SOURCES = ("person", "clutter", "partial", "overlap")
MIN_FRAMES = 5  # fewer frames than this cannot be described: the detection is `unknown`
DEPTH_SHAPE = (48, 32)  # rows, columns: each frame's depth crop of the person, resized
FORMAT = 1


class RecordingError(ValueError):
    """A recording folder or detection file that cannot be read: the message names the file."""


@dataclass
class Detection:
    """One tracked person. T frames: `joints` (T, 16, 3) metres in the camera's frame (x right, y up,
    z forward; NaN where a joint was not tracked), `depth` (T, 48, 32) metres of the person's pixels
    (0 elsewhere), `robot` (T, 3) the robot's pose in the map (x, y, theta), `stamps` (T,) seconds."""

    joints: np.ndarray
    depth: np.ndarray
    robot: np.ndarray
    stamps: np.ndarray
    label: str = UNKNOWN
    name: str = ""
    source: str = "person"

    @property
    def frames(self) -> int:
        return len(self.stamps)


def save_recording(folder: str | Path, detections: list[Detection]) -> None:
    """Write `detections` to `folder` (created if need be): one .npz each, then the index, atomically."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    index = []
    for i, d in enumerate(detections):
        file = f"{i:05d}_{d.name or 'detection'}.npz"
        buffer = io.BytesIO()
        np.savez_compressed(buffer, joints=d.joints.astype(np.float32), depth=d.depth.astype(np.float16),
                            robot=d.robot.astype(np.float64), stamps=d.stamps.astype(np.float64))
        write_atomically(folder / file, buffer.getvalue())
        index.append({"file": file, "label": d.label, "source": d.source, "frames": d.frames})
    write_atomically(folder / "index.json", json.dumps({"format": FORMAT, "detections": index}, indent=1))


def load_recording(folder: str | Path) -> list[Detection]:
    """The detections of a recording folder; a missing or corrupt file is a RecordingError naming it."""
    folder = Path(folder)
    index_file = folder / "index.json"
    try:
        index = json.loads(index_file.read_text())
        entries = index["detections"]
        if index.get("format") != FORMAT or not isinstance(entries, list):
            raise ValueError(f"format {index.get('format')!r}, expected {FORMAT}")
    except FileNotFoundError:
        raise RecordingError(f"{index_file}: no such file (is {folder} a recording of bwi run --record-people?)")
    except (ValueError, KeyError, TypeError) as error:
        raise RecordingError(f"{index_file}: not a recording index ({error})") from None
    detections = []
    for entry in entries:
        if not isinstance(entry, dict) or not isinstance(entry.get("file"), str):
            raise RecordingError(f"{index_file}: an entry without a file: {entry!r}")
        detection = _read(folder / entry["file"], str(entry.get("label", UNKNOWN)))
        detection.source = str(entry.get("source", "person"))
        if detection.source not in SOURCES:
            raise RecordingError(f"{index_file}: unknown source '{detection.source}' for {entry['file']} "
                                 f"(sources: {', '.join(SOURCES)})")
        detections.append(detection)
    return detections


def _read(file: Path, label: str) -> Detection:
    try:
        with np.load(file) as data:
            joints, depth = np.asarray(data["joints"], float), np.asarray(data["depth"], np.float32)
            robot, stamps = np.asarray(data["robot"], float), np.asarray(data["stamps"], float)
    except FileNotFoundError:
        raise RecordingError(f"{file}: no such file (listed in index.json)") from None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
        raise RecordingError(f"{file}: not a detection file ({error})") from None
    t = len(stamps)
    if joints.shape != (t, len(JOINTS), 3) or depth.shape != (t, *DEPTH_SHAPE) or robot.shape != (t, 3):
        raise RecordingError(f"{file}: arrays of the wrong shape (joints {joints.shape}, depth {depth.shape}, "
                             f"robot {robot.shape} for {t} frames)")
    if label not in LABELS and label != UNKNOWN:
        raise RecordingError(f"{file}: unknown label '{label}' (labels: {', '.join(LABELS)})")
    return Detection(joints, depth, robot, stamps, label, file.stem)
