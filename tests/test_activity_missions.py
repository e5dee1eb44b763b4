"""Missions with people doing things near the robot, run headless from their YAML files: the patrol
where someone takes the robot's picture and the robot holds still for it, tick by tick, and the
recording of detections for the activity dataset."""

from __future__ import annotations

from pathlib import Path

import pytest

from app.cli import main
from app.testing import run_mission
from perception.activity.detection import LABELS, SOURCES, load_recording

MISSIONS = Path(__file__).parent / "missions"
ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def picture():
    return run_mission(MISSIONS / "patrol_picture.yaml")


def test_the_robot_holds_still_while_someone_takes_its_picture(picture):
    trace = picture.trace
    assert picture.outcome == "succeeded"
    [(start, scene)] = [(t, e) for t, e in trace.events("world") if e.get("event") == "start"]
    assert scene["activity"] == "take_picture" and start == 40  # 4 s in, as the mission says
    # a first glimpse, half in view, may look like anything (a false detection); then the picture
    labelled = [(t, e) for t, e in trace.events("activity") if e["person"].startswith("actor")]
    assert labelled and labelled[0][0] > start
    seen = next(t for t, e in labelled if e["activity"] == "take_picture")
    assert start < seen <= start + 20  # recognised within two seconds of coming into view
    [(paused, pause)] = [(t, e) for t, e in trace.events("nav") if e.get("event") == "paused"]
    [(resumed, _)] = [(t, e) for t, e in trace.events("nav") if e.get("event") == "resumed"]
    # it acts when the next label, half a second later, agrees
    assert paused == seen + 5 and pause["seconds"] == 5.0 and resumed == paused + 50
    assert [e["text"] for t, e in trace.events("hal") if e.get("command") == "say" and t == paused] == ["Say cheese!"]
    # tick by tick: once it has braked (at most 0.75 m/s, braking at 1 m/s2: 8 ticks) it stands where it
    # was to the end of the pause, then drives on
    moved = [t for t in range(paused, resumed + 30) if "bwibot" in trace.at(t).get("poses", {})]
    assert [t for t in moved if paused + 8 < t <= resumed] == [] and max(moved) > resumed
    assert all(e["linear"] == 0.0 and e["angular"] == 0.0 for t, e in trace.events("hal")
               if e.get("command") == "velocity" and paused < t < resumed)
    [(_, done)] = trace.events("patrol_done")
    assert done["visits"] == 1


def test_a_patrol_records_the_people_it_saw_with_what_they_did(tmp_path, capsys):
    out = tmp_path / "people"
    code = main(["run", str(ROOT / "missions" / "patrol.yaml"), "--set", "targets=[d1_110]",
                 "--set", "activity_model=none", "--record-people", str(out), "--quiet"])
    assert code == 0
    detections = load_recording(out)
    assert detections and all(d.label in LABELS and d.source in SOURCES for d in detections)
    # the people walking their routes are seen too, not only the scripted actors
    assert any(not d.name.split("_", 1)[1].startswith("actor") for d in detections)
    assert all(d.joints.shape == (d.frames, 16, 3) and d.depth.shape == (d.frames, 48, 32) for d in detections)
    assert any((d.depth > 0).any() for d in detections)  # the people's depth pixels came with them


def test_people_doing_things_give_the_same_trace_for_the_same_seed(picture):
    again = run_mission(MISSIONS / "patrol_picture.yaml", ticks=120)
    assert again.trace.records == picture.trace.records[:len(again.trace.records)]


def test_on_a_delivery_it_greets_a_wave_and_waits_for_someone_in_its_way():
    run = run_mission(MISSIONS / "delivery_wave.yaml")
    trace = run.trace
    assert run.outcome == "succeeded"
    scenes = {e["activity"]: t for t, e in trace.events("world") if e.get("event") == "start"}
    assert set(scenes) == {"wave", "block"}
    # the waving person is greeted; one walking up into the robot's way may be greeted too, as
    # someone coming up to it, before they stand in its way: nobody else is
    greets = list(trace.events("greet"))
    (greeted, greet), *others = greets
    [(waited, wait)] = list(trace.events("yield"))
    assert greet["activity"] == "wave" and scenes["wave"] < greeted < scenes["wave"] + 30
    assert all(e["activity"] == "approach" and scenes["block"] < t < waited for t, e in others)
    assert scenes["block"] < waited < scenes["block"] + 30 and wait["seconds"] == 4.0
    # a first glimpse of the waving person looked like a picture; the robot acts only on two labels alike
    first = [e["activity"] for t, e in trace.events("activity") if scenes["wave"] <= t < greeted]
    assert first[-1] == "wave" and not list(trace.events("pause_for_picture"))
    said = [e["text"] for t, e in trace.events("hal") if e.get("command") == "say"]
    assert "Hello!" in said and "Excuse me. I will wait for you." in said
    [(_, served)] = [(t, e) for t, e in trace.events("observe") if "served(alice,coffee)" in str(e)]
