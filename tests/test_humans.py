"""Simulated people's bodies: the humanoid walks by the motion-capture clip, waves, sits and stands by
keyframed gestures, in the building's frame, and bodies differ by seed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hal.sim.humans.body import KINECT, Body
from hal.sim.humans.clips import GESTURES, load_clip
from hal.sim.humans.kinect import Kinect


@pytest.fixture
def body():
    made = Body(np.random.default_rng(0))
    yield made
    made.close()


def test_walking_by_the_motion_capture_clip_moves_forward_on_alternating_feet(body):
    walk = load_clip("walk")
    assert walk.loop and 1.0 < walk.duration < 1.5
    poses = [body.pose(walk.at(t), 2.0, 1.0, math.pi / 2) for t in np.arange(0.0, 3.0, 0.05)]
    assert set(KINECT) | {"Head"} == set(poses[0])
    base = np.array([p["SpineBase"] for p in poses])
    speed = (base[-1, 1] - base[0, 1]) / 2.95
    assert 0.8 < speed < 1.4  # along +y: the heading turned the clip's +x
    assert np.all(np.abs(base[:, 0] - 2.0) < 0.1)
    heads = np.array([p["Head"][2] for p in poses])
    assert np.all(heads > 1.3) and np.all(heads < 2.0)
    # the feet take turns: each is sometimes ahead of the other
    lead = np.array([p["AnkleRight"][1] - p["AnkleLeft"][1] for p in poses])
    assert lead.max() > 0.3 and lead.min() < -0.3
    assert min(p["AnkleRight"][2] for p in poses) < 0.1 and min(p["AnkleLeft"][2] for p in poses) < 0.1


def test_a_wave_raises_the_hand_above_the_head_and_moves_it(body):
    wave = GESTURES["wave"]()
    poses = [body.pose(wave.at(t), 0.0, 0.0, 0.0) for t in np.arange(0.0, 1.6, 0.1)]
    assert all(p["WristRight"][2] > p["Head"][2] for p in poses)
    assert all(p["WristLeft"][2] < p["SpineMid"][2] for p in poses)
    sideways = [p["WristRight"][0] for p in poses]
    assert max(sideways) - min(sideways) > 0.1


def test_sitting_lowers_the_body_and_standing_raises_it_again(body):
    sit, stand = GESTURES["sit"](), GESTURES["stand"]()
    before, seated = body.pose(sit.at(0.0), 0, 0, 0), body.pose(sit.at(5.0), 0, 0, 0)
    assert seated["SpineBase"][2] < before["SpineBase"][2] - 0.3
    assert seated["KneeRight"][0] > seated["HipRight"][0] + 0.3  # thighs forward
    assert body.pose(stand.at(5.0), 0, 0, 0)["SpineBase"][2] == pytest.approx(before["SpineBase"][2], abs=0.01)
    picture = GESTURES["take_picture"]()
    held = body.pose(picture.at(2.0), 0, 0, 0)
    assert held["WristRight"][0] > 0.1 and abs(held["WristRight"][2] - held["Head"][2]) < 0.15  # before the face


def test_bodies_differ_by_seed_and_the_same_seed_gives_the_same_body():
    walk = load_clip("walk")
    bodies = [Body(np.random.default_rng(seed)) for seed in (1, 1, 2)]
    try:
        heads = [b.pose(walk.at(b.clip_time(0.5)), 0, 0, 0)["Head"] for b in bodies]
        assert np.array_equal(heads[0], heads[1]) and not np.allclose(heads[0], heads[2])
        assert bodies[0].pace != bodies[2].pace
    finally:
        for b in bodies:
            b.close()


def test_the_kinect_reports_people_in_its_view_and_range_with_jitter_and_states(body):
    walk = load_clip("walk")
    near = body.pose(walk.at(0.3), 2.0, 0.0, math.pi)  # 2 m ahead, coming towards the robot
    far = {j: p + [4.0, 0.0, 0.0] for j, p in near.items()}  # 6 m ahead: out of range
    side = {j: p + [0.0, 3.0, 0.0] for j, p in near.items()}  # 2 m ahead, 3 m to the left: out of view
    kinect = Kinect(np.random.default_rng(5))
    camera = (0.0, 0.0, 1.0, 0.0)  # at 1 m, looking along +x
    frames = [kinect.sense({"ann": near, "bob": far, "cat": side}, camera) for _ in range(200)]
    assert all(set(f) <= {"ann"} for f in frames) and 0.9 < sum("ann" in f for f in frames) / 200 < 1.0
    seen = [f["ann"] for f in frames if "ann" in f]
    head = np.array([s["Head"].position for s in seen if s["Head"].state == "tracked"])
    # the camera's frame: forward 2 m, up by the head's height over the camera, the jitter a few mm
    assert head[:, 2].mean() == pytest.approx(near["Head"][0], abs=0.01)
    assert head[:, 1].mean() == pytest.approx(near["Head"][2] - 1.0, abs=0.01)
    assert 0.002 < head[:, 2].std() < 0.02
    states = [j.state for s in seen for j in s.values()]
    assert 0.0 < states.count("inferred") / len(states) < 0.1


def test_someone_seen_from_behind_gets_a_mirrored_skeleton_as_from_the_kinect_sdk(body):
    walk = load_clip("walk")
    away = body.pose(walk.at(0.3), 2.5, 0.0, 0.0)  # 2.5 m ahead, walking away from the camera
    toward = body.pose(walk.at(0.3), 2.5, 0.0, math.pi)
    kinect = Kinect(np.random.default_rng(2))
    camera = (0.0, 0.0, 1.0, 0.0)
    seen_away, seen_toward = kinect.sense({"a": away}, camera)["a"], kinect.sense({"a": toward}, camera)["a"]
    # facing the camera, the person's right hand is on the camera's left (x < 0); from behind, the
    # SDK still calls the hand on the camera's left the right one
    assert seen_toward["WristRight"].position[0] < 0 < seen_toward["WristLeft"].position[0]
    assert seen_away["WristRight"].position[0] < 0 < seen_away["WristLeft"].position[0]
    assert np.allclose(seen_away["WristRight"].position, [-away["WristLeft"][1], away["WristLeft"][2] - 1.0,
                                                          away["WristLeft"][0]], atol=0.1)
