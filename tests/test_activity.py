"""Activity recognition (perception/activity): the descriptors on hand-made joint and depth sequences
with known answers, the tracker, the recordings and models on disk, and a classifier learned from
simulated people."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hal.interfaces import BodyFrame, Pose2D, TrackedBody
from hal.sim.humans.kinect import Kinect
from hal.sim.humans.scenes import Actor
from perception.activity.descriptors import CENTRES, cov, hodv, hoj3d, hoj3d_bin, prm
from perception.activity.detection import (
    DEPTH_SHAPE,
    JOINTS,
    Detection,
    J,
    RecordingError,
    load_recording,
    save_recording,
)
from perception.activity.evaluation import cross_validate
from perception.activity.hon4d import VERTICES, hon4d
from perception.activity.model import ActivityModel, FeatureSet, ModelError, describe
from perception.activity.tracker import Tracks

# A person standing 2 m in front of the camera, facing it (camera frame: x right, y up, z forward).
STANDING = {"Head": (0, 1.65, 2), "Neck": (0, 1.45, 2), "SpineMid": (0, 1.2, 2), "SpineBase": (0, 0.95, 2),
            "ShoulderLeft": (-0.2, 1.4, 2), "ElbowLeft": (-0.25, 1.15, 2), "WristLeft": (-0.25, 0.9, 2),
            "ShoulderRight": (0.2, 1.4, 2), "ElbowRight": (0.25, 1.15, 2), "WristRight": (0.25, 0.9, 2),
            "HipLeft": (-0.1, 0.9, 2), "KneeLeft": (-0.1, 0.5, 2), "AnkleLeft": (-0.1, 0.08, 2),
            "HipRight": (0.1, 0.9, 2), "KneeRight": (0.1, 0.5, 2), "AnkleRight": (0.1, 0.08, 2)}


def pose(**moved: tuple[float, float, float]) -> np.ndarray:
    return np.array([moved.get(name, STANDING[name]) for name in JOINTS], dtype=float)


def sequence(frames: int, **moved) -> np.ndarray:
    return np.stack([pose(**moved)] * frames)


def test_cov_of_a_static_pose_is_zero_and_of_a_moving_hand_its_variance():
    assert np.allclose(cov(sequence(12)), 0.0)
    joints = sequence(12)
    joints[::2, J["WristRight"], 0] += 0.1  # the right hand goes back and forth by 10 cm
    last = cov(joints)[-1]
    # COV_JOINTS puts WristRight third: its x is coordinate 6, the first of the upper triangle's row 6
    row6 = sum(30 - i for i in range(6))
    assert last[row6] == pytest.approx(0.05 ** 2)
    assert np.count_nonzero(np.abs(last) > 1e-12) == 1


def test_hoj3d_puts_a_raised_hand_in_the_top_bin_and_a_hand_out_on_the_hips_axis_at_azimuth_zero():
    # the hips' axis runs left hip -> right hip: +x in the camera's frame
    assert hoj3d_bin(np.array([0.0, 1.0, 0.0])) == 0  # straight up: the top cap
    assert hoj3d_bin(np.array([1.0, 0.0, 0.0])) == 3 * 12 + 0  # level, along the hips: row 3, azimuth 0
    assert hoj3d_bin(np.array([0.0, 0.0, 1.0])) == 3 * 12 + 3  # level, 90 degrees round
    assert hoj3d_bin(np.array([0.0, -1.0, 0.0])) == 6 * 12  # straight down
    raised = pose(WristRight=(0.0, 1.95, 2.0))  # right hand straight above the hip centre
    out = pose(WristRight=(0.95, 0.95, 2.0))  # right hand out along the hips' axis at hip height
    h_raised, h_out = hoj3d(np.stack([raised])), hoj3d(np.stack([out]))
    assert h_raised.sum() == pytest.approx(1.0) and h_out.sum() == pytest.approx(1.0)
    change = h_out[0] - hoj3d(np.stack([pose()]))[0]
    assert int(np.argmax(change)) == 3 * 12 + 0
    assert (h_raised[0] - hoj3d(np.stack([pose()]))[0])[:12].sum() > 0.05  # more weight in the top cap
    assert len(CENTRES) == 84


def test_prm_measures_pairs_in_torso_lengths_and_their_change():
    joints = sequence(3)
    joints[2, J["WristRight"], 1] += 0.25  # the hand rises half a torso in the last frame
    features = prm(joints)
    pairs = [(a, b) for a in range(16) for b in range(a + 1, 16)]
    neck_base = pairs.index((J["Neck"], J["SpineBase"]))
    assert features[0, neck_base] == pytest.approx(1.0)  # the torso is one torso long
    head_neck = pairs.index((J["Head"], J["Neck"]))
    assert features[0, head_neck] == pytest.approx(0.4)
    assert np.allclose(features[1, 120:], 0.0) and not np.allclose(features[2, 120:], 0.0)


def test_hodv_bins_the_pose_directions_and_the_motion():
    joints = sequence(3)
    joints[1:] += [0.1, 0.0, 0.0]  # the whole body steps right by 10 cm
    features = hodv(joints)
    assert np.allclose(features[0, 24:], 0.0) and np.allclose(features[2, 24:], 0.0)  # no motion
    motion = features[1, 24:].reshape(3, 8)
    # xy plane: all towards 0 degrees; zx plane (angle from z towards x): 90 degrees, bin 2
    assert motion[0, 0] == pytest.approx(16 * 0.1 / 0.5) and motion[0, 1:].sum() == pytest.approx(0.0)
    assert motion[2, 2] == pytest.approx(16 * 0.1 / 0.5)
    # the head is straight above the spine base: the pose's xy plane has it at 90 degrees
    assert features[0, 2] >= 1.4 / 0.5


def test_hon4d_a_still_tilted_plane_and_one_coming_closer():
    assert VERTICES.shape == (120, 4)
    nearest = np.sort(VERTICES @ VERTICES.T, axis=1)[:, -2]
    assert np.allclose(nearest, math.cos(math.radians(36)))  # the 600-cell's vertices are 36 degrees apart
    rows, cols = DEPTH_SHAPE
    # 2 mm deeper per column, 1 mm per row: every pixel's normal is (2, 1, 0, -1), normalised
    ramp = 2.0 + 0.002 * np.arange(cols)[None, :] + 0.001 * np.arange(rows)[:, None]
    still = hon4d(np.stack([ramp, ramp]))
    projected = np.maximum(VERTICES @ (np.array([2.0, 1.0, 0.0, -1.0]) / math.sqrt(6)), 0)
    assert still.shape == (2, 12 * 120)
    for cell in range(12):
        assert np.allclose(still[1, cell * 120:(cell + 1) * 120], projected / projected.sum())
    closer = hon4d(np.stack([ramp, ramp - 0.05]))  # 50 mm nearer in one frame: dz/dt = -50 dominates
    towards = np.maximum(VERTICES @ np.array([2.0, 1.0, -50.0, -1.0]) / np.linalg.norm([2, 1, 50, 1]), 0)
    assert np.allclose(closer[1, :120], towards / towards.sum())
    assert np.allclose(hon4d(np.zeros((2, rows, cols))), 0.0)  # nobody there: no normals


def frame(stamp: float, *ids: str) -> BodyFrame:
    joints = {name: tuple(p) for name, p in STANDING.items()}
    return BodyFrame(tuple(TrackedBody(i, joints, frozenset(), np.full((80, 40), 2.0, np.float32)) for i in ids),
                     stamp)


def test_tracks_end_after_a_second_unseen_and_a_person_found_again_is_a_new_track():
    tracks, here = Tracks(), Pose2D(1.0, 2.0, 0.5, "1")
    ended = []
    for k in range(30):
        t = 0.1 * k
        seen = ("ann",) if k < 10 or k >= 25 else ()
        ended += tracks.add(frame(t, *seen, *(("bob",) if k % 5 else ())), here)
    assert [t.name for t in ended] == ["ann.1"]
    assert set(t.name for t in tracks.open.values()) == {"ann.2", "bob.1"}  # bob's one-frame gaps are no end
    detection = ended[0].detection("wave")
    assert detection.frames == 10 and detection.joints.shape == (10, 16, 3) and detection.depth.shape == (10, 48, 32)
    assert np.allclose(detection.robot[0], [1.0, 2.0, 0.5])


def scene_detections(kinds: tuple[str, ...], per_kind: int) -> list[Detection]:
    """Detections of simulated people doing `kinds` in front of a robot standing still."""
    out = []
    for kind in kinds:
        for k in range(per_kind):
            rng = np.random.default_rng(1000 * kinds.index(kind) + k)
            actor, kinect, tracks = Actor(kind, (0.0, 0.0, 0.0), rng), Kinect(rng), Tracks()
            ended = []  # a person at the frame's edge may leave it for a while: more than one track
            try:
                now = 0.0
                while not actor.done and now < 6.0:
                    actor.step(0.1, now, (0.0, 0.0, 0.0))
                    seen = kinect.sense({"p": actor.joints(now)}, (0.31, 0.0, 1.0, 0.0))
                    bodies = tuple(TrackedBody("p", {j: s.position for j, s in joints.items()}, frozenset(), None)
                                   for joints in seen.values())
                    ended += tracks.add(BodyFrame(bodies, now), Pose2D(0.0, 0.0, 0.0, "1"))
                    now += 0.1
            finally:
                actor.close()
            longest = max(ended + tracks.close(), key=lambda t: len(t.stamps))
            out.append(longest.detection(kind))
    return out


def test_a_classifier_learned_from_simulated_people_tells_a_wave_from_walking_away(tmp_path):
    detections = scene_detections(("wave", "walk_away", "false"), 8)
    described = [describe(d, ("HOJ3D", "HODV")) for d in detections]
    labels = [d.label for d in detections]
    scores = cross_validate(described, labels, "HODV", repetitions=1, folds=4, words=12)
    assert scores["visual"].kappa > 0.8, scores["visual"].confusion
    # a model saved, loaded, and asked for another feature set
    model = ActivityModel.fit(described, labels, FeatureSet(descriptor="HOJ3D", words=12))
    model.save(tmp_path / "model.npz")
    again = ActivityModel.load(tmp_path / "model.npz", expect=FeatureSet(descriptor="HOJ3D", words=12))
    assert again.predict(described[:3]) == model.predict(described[:3])
    with pytest.raises(ModelError, match=r"made for HOJ3D \(12 words\).*expected HON4D \(40 words\)"):
        ActivityModel.load(tmp_path / "model.npz", expect=FeatureSet(descriptor="HON4D"))
    short = detections[0]
    short.joints, short.depth, short.robot, short.stamps = (a[:3] for a in (short.joints, short.depth, short.robot,
                                                                           short.stamps))
    assert model.label(short) == "unknown"  # too few frames to describe


def test_recordings_round_trip_and_broken_files_are_named(tmp_path):
    t = 6
    made = Detection(np.zeros((t, 16, 3)), np.ones((t, *DEPTH_SHAPE), np.float32), np.zeros((t, 3)),
                     np.arange(t) * 0.1, "wave", "ann.1")
    save_recording(tmp_path, [made])
    [back] = load_recording(tmp_path)
    assert back.label == "wave" and back.frames == t and np.array_equal(back.depth, made.depth)
    with pytest.raises(RecordingError, match="index.json: no such file"):
        load_recording(tmp_path / "nothing")
    (tmp_path / "00000_ann.1.npz").write_bytes(b"not a zip")
    with pytest.raises(RecordingError, match="00000_ann.1.npz: not a detection file"):
        load_recording(tmp_path)
    (tmp_path / "index.json").write_text("{")
    with pytest.raises(RecordingError, match="index.json: not a recording index"):
        load_recording(tmp_path)
    with pytest.raises(ModelError, match="no such model file"):
        ActivityModel.load(tmp_path / "missing.npz")
