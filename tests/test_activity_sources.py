"""What the simulated Kinect sees besides the scripted actors, and how the Figure 15 bench keeps it
honest: walkers labelled by how they move relative to the robot, false detections from what a
people detector really mistakes (clutter, partial bodies, two people overlapping), depth crops with
what stands in front of a person, recordings that say what each detection was of and are keyed by
the code and settings that made them, and the position feature ablated."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from hal.sim.humans.body import Body
from hal.sim.humans.kinect import FOV_V, Kinect
from hal.sim.humans.scenes import Actor
from hal.sim.humans.walkers import WalkerBodies
from hal.sim.people import SimPerson
from hal.sim.skeletons import DEPTH_SIZE, _nearest
from perception.activity.detection import DEPTH_SHAPE, Detection, RecordingError, load_recording, save_recording
from perception.activity.evaluation import cross_validate
from perception.activity.model import ActivityModel, FeatureSet
from perception.activity.nonvisual import GROUPS
from world.loader import load_building

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def walker():
    return SimPerson(load_building("default").people["alice"], load_building("default"), 0)


def test_walkers_are_labelled_by_how_they_move_relative_to_the_robot(walker):
    robot = (0.0, 0.0)
    walkers = WalkerBodies(np.random.default_rng(1))
    try:
        clock = iter(np.arange(0.0, 100.0, 0.1))

        def after(start, velocity):
            walker.floor = "1"
            walker.x, walker.y = start
            walkers.near([walker], "1", robot, 5.5, next(clock))
            walker.x, walker.y = start[0] + velocity[0] * 0.1, start[1] + velocity[1] * 0.1
            walkers.near([walker], "1", robot, 5.5, next(clock))
            return walkers.activity(walker.name, robot)

        assert after((3.0, 0.0), (-1.2, 0.0)) == "approach"
        assert after((3.0, 1.0), (-1.2, 0.0)) == "side_pass"  # towards, but passing a metre off
        assert after((2.0, 0.2), (1.1, 0.0)) == "walk_away"
        assert after((2.0, -2.0), (0.0, 1.2)) == "pass_by"
        assert after((2.0, 1.0), (0.0, 0.0)) == "stand"  # standing about in view
        joints = walkers.joints(walker.name, walker)
        assert 1.4 < joints["Head"][2] < 2.1 and np.hypot(*(joints["SpineBase"][:2] - [2.0, 1.0])) < 0.3
        walker.x = 20.0  # out of reach: the body goes
        assert walkers.near([walker], "1", robot, 5.5, next(clock)) == {} and walkers.bodies == {}
    finally:
        walkers.close()


def false_actors() -> dict[str, Actor]:
    found: dict[str, Actor] = {}
    for seed in range(40):
        actor = Actor("false", (0.0, 0.0, 0.0), np.random.default_rng(seed))
        if actor.source in found:
            actor.close()
        else:
            found[actor.source] = actor
        if len(found) == 3:
            break
    return found


def test_false_detections_are_clutter_partial_bodies_and_people_overlapping():
    actors = false_actors()
    try:
        assert set(actors) == {"clutter", "partial", "overlap"}
        camera = (0.31, 0.0, 1.0, 0.0)
        # clutter: a skeleton over a piece of furniture, which the depth camera sees
        clutter = actors["clutter"]
        joints = clutter.joints(0.0)
        height, _ = clutter.body.furniture
        assert abs(joints["Head"][2] - 0.97 * height) < 0.2
        eye, target = [0.31, 0.0, 1.0], [1.31, 0.0, 1.0]
        assert (clutter.body.depth(eye, target, DEPTH_SIZE, math.degrees(FOV_V), 0.5, 5.5) > 0).sum() > 20
        # partial: a person at the frame's edge, some of their joints out of view (only inferred)
        kinect = Kinect(np.random.default_rng(0))
        inferred = [sum(j.state == "inferred" for j in skeleton.values())
                    for t in range(10) for skeleton in kinect.sense({"p": actors["partial"].joints(0.1 * t)},
                                                                     camera).values()]
        assert inferred and np.mean(inferred) >= 2
        # overlap: one skeleton from two people, the legs the one behind's
        overlap = actors["overlap"]
        merged = overlap.joints(0.0)
        assert len(overlap.bodies()) == 2
        hips_to_spine = np.hypot(*(merged["HipLeft"][:2] - merged["SpineMid"][:2]))
        assert hips_to_spine > 0.2  # the legs stand apart from the torso they are reported with
    finally:
        for actor in actors.values():
            actor.close()


def test_a_depth_crop_has_in_it_who_stands_in_front_of_the_person():
    back, front = Body(np.random.default_rng(2)), Body(np.random.default_rng(3))
    try:
        from hal.sim.humans.scenes import clip

        back.pose(clip("still").at(0.0), 3.5, 0.0, math.pi)
        front.pose(clip("still").at(0.0), 2.2, 0.25, math.pi)
        eye, target = [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]
        own = back.depth(eye, target, DEPTH_SIZE, math.degrees(FOV_V), 0.5, 5.5)
        scene = _nearest([own, front.depth(eye, target, DEPTH_SIZE, math.degrees(FOV_V), 0.5, 5.5)])
        rows, cols = np.nonzero(own)
        crop, alone = (image[rows.min():rows.max() + 1, cols.min():cols.max() + 1] for image in (scene, own))
        assert alone[alone > 0].min() > 3.0  # alone, the person is all that is in their box
        assert ((crop > 0) & (crop < 2.6)).sum() > 20  # laid over the scene, the one in front is there too
    finally:
        back.close()
        front.close()


def test_recordings_say_what_each_detection_was_of(tmp_path):
    t = 6
    made = [Detection(np.zeros((t, 16, 3)), np.ones((t, *DEPTH_SHAPE), np.float32), np.zeros((t, 3)),
                      np.arange(t) * 0.1, "false", f"d{i}", source) for i, source in enumerate(("clutter", "person"))]
    save_recording(tmp_path, made)
    assert [d.source for d in load_recording(tmp_path)] == ["clutter", "person"]
    index = (tmp_path / "index.json").read_text().replace('"clutter"', '"lamp"')
    (tmp_path / "index.json").write_text(index)
    with pytest.raises(RecordingError, match="unknown source 'lamp'"):
        load_recording(tmp_path)


def bench():
    spec = importlib.util.spec_from_file_location("activity_bench", ROOT / "bench" / "activity.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_recordings_are_keyed_by_their_settings_and_the_code_that_made_them(tmp_path):
    activity = bench()
    for name in activity.RECORDED_BY:  # a copy of the modules that make recordings
        there = tmp_path / name
        there.parent.mkdir(parents=True, exist_ok=True)
        if (ROOT / name).is_dir():
            there.mkdir(exist_ok=True)
            (there / "a.py").write_text("x = 1\n")
        else:
            there.write_text("y = 1\n")
    settings = {"seconds": 600.0, "every": 6.0}
    key = activity.recording_key(settings, tmp_path)
    assert key == activity.recording_key(dict(settings), tmp_path)
    assert key != activity.recording_key({**settings, "every": 8.0}, tmp_path)
    (tmp_path / "hal/sim/humans/a.py").write_text("x = 2\n")
    assert key != activity.recording_key(settings, tmp_path)


def test_figure_15_scores_the_non_visual_features_without_the_position_too(tmp_path):
    rng = np.random.default_rng(5)
    labels = ["wave", "sit"] * 6
    # the visual feature tells nothing; the robot's position (location) tells everything
    described = [{"HOJ3D": rng.normal(size=(8, 6)),
                  "nonvisual": np.column_stack([rng.normal(size=(8, 3)),
                                                np.full((8, 4), 5.0 if label == "sit" else -5.0) +
                                                rng.normal(0, 0.1, (8, 4))])} for label in labels]
    scores = cross_validate(described, labels, "HOJ3D", repetitions=1, folds=3, words=4)
    assert set(scores) == {"visual", "visual+nonvisual", "visual+nonvisual-position"}
    assert scores["visual+nonvisual"].kappa > 0.9 and scores["visual+nonvisual-position"].kappa < 0.6
    features = FeatureSet(descriptor="HOJ3D", words=4, nonvisual_groups=tuple(g for g in GROUPS if g != "location"))
    model = ActivityModel.fit(described, labels, features)
    assert "location" not in model.codebooks
    model.save(tmp_path / "m.npz")
    assert ActivityModel.load(tmp_path / "m.npz", expect=features).features == features
