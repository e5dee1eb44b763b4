"""Minding the people around the robot: what they are doing (Section 9), and acting on it.

`watch_people` is the perception node: it follows the body tracker's people (perception/activity
tracker), labels each one's last few seconds with the activity model every half second, and puts
the nearest person's activity on the blackboard once two labels in a row agree (a first glimpse of
someone standing and facing the robot may be a wave as well as a picture). `react_to_people` acts
on it, once per person and reaction: it holds still when someone takes the robot's picture, waits
(saying so) when someone blocks its way, and greets someone who waves or comes up to it.
trees/mind_people.yaml runs the two side by side with a task (patrol, delivery).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from py_trees.common import Status

from hal.interfaces import BodyTracker
from perception import activity
from perception.activity.descriptors import DESCRIPTORS
from perception.activity.detection import MIN_FRAMES, UNKNOWN, J
from perception.activity.model import ActivityModel, ModelError
from perception.activity.tracker import Tracks
from skills.base import Skill
from skills.ports import PortInformation

DEFAULT_MODEL = Path(activity.__file__).with_name("model.npz")  # shipped with the package
WINDOW = 30  # frames (3 s) each label is given from
CONFIRMED = 2  # labels in a row that must agree before the robot acts on one
NOBODY = "none"


class WatchPeople(Skill, tag="watch_people"):
    """Label the activity of each person the body tracker follows (never finishes by itself)."""

    INPUT_PORTS = {
        "model": PortInformation(str, default_value="", description="activity model file (empty: the one shipped, "
                                                                    "trained on simulated patrols; none: follow "
                                                                    "people but label nobody)"),
        "descriptor": PortInformation(str, default_value="", description="refuse a model of another descriptor "
                                                                         "(COV, HOJ3D, PRM, HODV, HON4D; empty: any)"),
        "every": PortInformation(float, default_value=0.5, description="seconds between labels of a person"),
    }
    OUTPUT_PORTS = {
        "activity": PortInformation(str, default_value=NOBODY, description="what the nearest labelled person does"),
        "person": PortInformation(str, default_value="", description="that person's tracking id"),
    }

    @classmethod
    def check_literals(cls, literals: dict) -> dict[str, str]:
        descriptor = literals.get("descriptor", "")
        if descriptor and descriptor not in DESCRIPTORS:
            return {"descriptor": f"unknown descriptor '{descriptor}' (one of {', '.join(DESCRIPTORS)})"}
        return {}

    def initialise(self) -> None:
        self.tracks = Tracks()
        self.labelled: dict[str, tuple[str, float, int]] = {}  # track -> (label, when, times in a row)
        self.model: ActivityModel | None = None
        self.warned = False
        self.watched = (NOBODY, "")
        self.depth_asked = False
        self._set_output("activity", NOBODY)
        self._set_output("person", "")

    def update(self) -> Status:
        robot = self.context.require_robot(self.TAG)
        tracker = getattr(robot, "skeletons", None)
        if tracker is None or robot.navigator is None:
            if not self.warned:
                self.warned = True
                self.emit("no_body_tracker", reason=f"robot {robot.name} has no body tracker: nobody is watched")
            return Status.RUNNING
        if not self.depth_asked:
            self.depth_asked = True
            self._ask_for_depth(tracker)
        frame = tracker.frame()
        if not frame.bodies and not self.tracks.open:
            return Status.RUNNING  # nobody in view: nothing to do (most ticks of most missions)
        for track in self.tracks.add(frame, robot.navigator.pose()):
            label = self.labelled.pop(track.name, (UNKNOWN, 0.0, 0))[0]
            self.emit("person_gone", person=track.name, activity=label, frames=len(track.stamps))
        now = self.context.clock.now()
        nearest: tuple[float, str, str] | None = None
        for track in self.tracks.open.values():
            name = track.name
            if len(track.stamps) < MIN_FRAMES or track.stamps[-1] < frame.stamp:
                continue
            label, when, streak = self.labelled.get(name, (UNKNOWN, -1e9, 0))
            if now - when >= self.get_input("every") - 1e-9 and self.get_input("model") != "none":
                model = self._model()
                if model is None:
                    return Status.FAILURE
                new = model.label(track.detection(last=WINDOW))
                if new != label:
                    self.emit("activity", person=name, activity=new, frames=len(track.stamps))
                label, streak = new, (streak + 1 if new == label else 1)
                self.labelled[name] = (label, now, streak)
            if streak < CONFIRMED:
                continue
            distance = float(np.linalg.norm(track.joints[-1][J["SpineMid"]]))
            if label != UNKNOWN and np.isfinite(distance) and (nearest is None or distance < nearest[0]):
                nearest = (distance, name, label)
        watched = (nearest[2], nearest[1]) if nearest else (NOBODY, "")
        if watched != self.watched:
            self.watched = watched
            self._set_output("activity", watched[0])
            self._set_output("person", watched[1])
        return Status.RUNNING

    def _ask_for_depth(self, tracker: BodyTracker) -> None:
        """Have the tracker give depth crops if the model is of a depth descriptor: rendering them
        is most of the simulated Kinect's cost, and the shipped model (HOJ3D) reads skeletons only."""
        if self.get_input("model") == "none":
            return
        descriptor = self.get_input("descriptor")
        if not descriptor:
            try:
                descriptor = ActivityModel.features_of(self._model_path()).descriptor
            except ModelError:
                return  # _model() reports it when someone is to be labelled
        if descriptor == "HON4D":
            tracker.want_depth()

    def _model_path(self) -> str:
        return self.get_input("model") or str(DEFAULT_MODEL)

    def _model(self) -> ActivityModel | None:
        if self.model is None:
            path = self._model_path()
            descriptor = self.get_input("descriptor")
            try:
                self.model = ActivityModel.load(path)
                if descriptor and self.model.features.descriptor != descriptor:
                    raise ModelError(f"{path}: made for {self.model.features.descriptor}; expected {descriptor}")
            except ModelError as error:
                self.feedback_message = str(error)
                self.emit("failed", reason=str(error))
                return None
        return self.model


class ReactToPeople(Skill, tag="react_to_people"):
    """Act on what the watched person does, once per person and reaction (never finishes by itself)."""

    INPUT_PORTS = {
        "activity": PortInformation(str, default_value=NOBODY, description="what they do (watch_people's)"),
        "person": PortInformation(str, default_value="", description="who (their tracking id)"),
        "picture_pause": PortInformation(float, default_value=5.0, description="seconds to hold still for a picture"),
        "yield_for": PortInformation(float, default_value=4.0, description="seconds to wait for someone in the way"),
        "greeting": PortInformation(str, default_value="Hello!", description="what to say to a wave or an approach"),
    }
    OUTPUT_PORTS = {"reactions": PortInformation(int, default_value=0, description="reactions so far")}

    def initialise(self) -> None:
        self.done: set[tuple[str, str]] = set()
        self.count = 0

    def update(self) -> Status:
        activity = self.get_input("activity")
        if activity in (NOBODY, UNKNOWN):
            return Status.RUNNING  # most ticks: one blackboard read
        person = self.get_input("person")
        robot = self.context.require_robot(self.TAG)
        react = {"take_picture": ("pause_for_picture", self.get_input("picture_pause"), "Say cheese!"),
                 "block": ("yield", self.get_input("yield_for"), "Excuse me. I will wait for you."),
                 "wave": ("greet", 2.0, self.get_input("greeting")),
                 "approach": ("greet", 2.0, self.get_input("greeting"))}.get(activity)
        if react is None or (person, react[0]) in self.done:
            return Status.RUNNING
        kind, seconds, words = react
        self.done.add((person, kind))
        self.count += 1
        if robot.navigator is not None:
            robot.navigator.pause(seconds)
        robot.voice.say(words)
        self.emit(kind, person=person, activity=activity, seconds=seconds)
        self._set_output("reactions", self.count)
        return Status.RUNNING
