"""Who hears the robot, and what the robot hears them say, in the simulated building.

Sound follows the building, not straight lines: a person hears the robot when they are within
hearing range and in the same location, in one joined to it without a door, or behind a door
that is open now. A closed door stops speech, but a knock on it carries: asked to open a door,
someone within reach of it on either side hears.

The robot's recognizer is not perfect either. A spoken answer from a known vocabulary (the
question's choices, yes / no, the rooms of a floor) is misheard as another word of it with a
set chance (yes / no, a two-word grammar, at a fifth of it); the best hypothesis then carries
the wrong text and a lower score, with the right words second. Scores are drawn from a spread
(right readings mostly confident, misheard ones around even), so a policy that weighs them
(CORPP) sees what it would see on a robot.
"""

from __future__ import annotations

import math

import numpy as np

from hal.interfaces import Hypothesis, Pose2D, Question
from world.building import Building

YES_NO = ("yes", "no")
YES_NO_KINDS = ("confirm", "favour", "identity", "heard_right")
# Beta shapes of a recognizer's score: right readings mean 0.82, misheard ones mean 0.5.
RIGHT_SCORE, MISHEARD_SCORE = (9.0, 2.0), (4.0, 4.0)
# A two-word grammar (yes / no) is far easier to recognize than a list of rooms or items.
TWO_WORD_EASIER = 5.0


def audible_from(building: Building, door_open: dict[str, bool], location: str) -> set[str]:
    """Locations whose people can hear someone speaking in `location`: itself, those joined to it
    without a door, and those behind its open doors."""
    around = {location} | building.open_neighbours(location)
    for door in building.doors_of(location):
        if door_open.get(door.name, False):
            around |= set(door.locations)
    return around


def hears(building: Building, door_open: dict[str, bool], speaker: Pose2D, floor: str, x: float, y: float,
          within: float) -> bool:
    """Whether someone at (x, y) on `floor` hears a voice at `speaker`."""
    if floor != speaker.floor or math.hypot(x - speaker.x, y - speaker.y) > within:
        return False
    here = building.nearest_location(speaker)  # type: ignore[arg-type]
    there = building.nearest_location(Pose2D(x, y, 0.0, floor))  # type: ignore[arg-type]
    return there in audible_from(building, door_open, here)


def hears_knock(building: Building, door: str, floor: str, x: float, y: float, reach: float) -> bool:
    """Whether someone at (x, y) hears a knock on `door`: on one of its sides, within `reach` of it."""
    d = building.doors.get(door)
    if d is None or d.floor != floor:
        return False
    cx, cy = d.centre
    return math.hypot(x - cx, y - cy) <= reach and building.location_at(x, y, floor) in d.locations


def vocabulary(building: Building, question: Question, said: str) -> list[str]:
    """The words an answer to `question` is recognized among (empty: free speech, never misheard)."""
    if question.choices:
        return list(question.choices)
    if question.kind in YES_NO_KINDS or said.lower() in YES_NO:
        return list(YES_NO)
    if question.kind == "where_is" and said in building.locations:
        return sorted(building.rooms_on(building.floor_of(said)))
    return []


def recognize(said: str, words: list[str], misheard: float, rng: np.random.Generator) -> list[Hypothesis]:
    """The n-best hypotheses a recognizer gives for `said` among `words`, best first."""
    others = [w for w in words if w.lower() != said.lower()]
    if len(words) <= 2:
        misheard /= TWO_WORD_EASIER
    if others and rng.random() < misheard:
        wrong = others[int(rng.integers(len(others)))]
        top = float(rng.beta(*MISHEARD_SCORE))
        return [Hypothesis(wrong, round(top, 3)), Hypothesis(said, round((1.0 - top) * rng.random(), 3))]
    top = float(rng.beta(*RIGHT_SCORE))
    if not others:
        return [Hypothesis(said, round(top, 3))]
    runner_up = others[int(rng.integers(len(others)))]
    return [Hypothesis(said, round(top, 3)), Hypothesis(runner_up, round((1.0 - top) * rng.random(), 3))]

