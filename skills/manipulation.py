"""Skills with the arm: grasp an object, lift it, place it, point at it, and explore it the way the
I Spy robot did (look, grasp, lift, hold, lower, drop, push, press), keeping what it sensed.

Each step is one HAL request; the skill is RUNNING while it is pending and FAILS with the arm's
reason (out of reach, too wide to grasp, slipped) so a tree can retry or ask for help. An
exploration that could not do every behaviour still keeps what it sensed, and says what it
skipped (the mission then ends partial).
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

from py_trees.common import Status

from hal.request import DONE, Request
from skills.base import Coroutine
from skills.ports import PortInformation

OBJECT = PortInformation(str, description="the building's object (its name)")
EXPLORATION = ("grasp", "lift", "hold", "lower", "drop", "push", "press")  # after reach, which looks
NEEDS_GRASP = {"lift", "hold", "lower", "drop"}


def explore(arm: Any, obj: str, skipped: list[str]) -> Generator[Request, Request, dict | None]:
    """Every behaviour on `obj`, as requests; what it sensed (None: out of reach). Behaviours that
    failed, or need a grasp that failed, are noted in `skipped` with the reason."""
    done = yield arm.reach(obj)
    if done.status != DONE:
        skipped.append(f"reach: {done.reason}")
        return None
    grasped = True
    for behaviour in EXPLORATION:
        if behaviour in NEEDS_GRASP and not grasped:
            skipped.append(f"{behaviour}: nothing grasped")
            continue
        done = yield getattr(arm, behaviour)()
        if done.status != DONE:
            skipped.append(f"{behaviour}: {done.reason}")
            grasped = grasped and behaviour != "grasp"
    return arm.features()


NO_ARM = "this robot has no arm (its backend offers none)"


class ArmSteps(Coroutine):
    """Arm requests one after another (`ACTIONS`); FAILURE with the first failure's reason."""

    ACTIONS: tuple[str, ...] = ()

    def steps(self) -> Generator[Request, Request, Status]:
        arm = self.context.require_robot(self.TAG).arm
        if arm is None:
            return self.fail(NO_ARM)
        for action in self.ACTIONS:
            done = yield getattr(arm, action)(self.get_input("object")) if action in ("reach", "point") \
                else getattr(arm, action)()
            if done.status != DONE:
                return self.fail(done.reason)
        return Status.SUCCESS


class Grasp(ArmSteps, tag="grasp"):
    """Reach `object` and close the fingers on it."""

    INPUT_PORTS = {"object": OBJECT}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    ACTIONS = ("reach", "grasp")


class Lift(ArmSteps, tag="lift"):
    """Lift what the fingers hold off the table; FAILURE when it slips."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    ACTIONS = ("lift",)


class Place(ArmSteps, tag="place"):
    """Lower what the arm holds onto the table and let go."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    ACTIONS = ("lower", "release")


class Release(ArmSteps, tag="release"):
    """Open the fingers: what the arm holds is let go (taken by a person, or set down after lowering)."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    ACTIONS = ("release",)


class PointAt(ArmSteps, tag="point_at"):
    """Point at `object`, for a person to see which one is meant."""

    INPUT_PORTS = {"object": OBJECT}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    ACTIONS = ("point",)


class ExploreObject(Coroutine, tag="explore_object"):
    """Explore `object` with every behaviour (look, grasp, lift, hold, lower, drop, push, press) and
    write what it sensed, in the I Spy dataset's layout, to `features`. A behaviour that cannot be
    done (too wide to grasp: nothing to lift) is skipped with its reason; FAILURE only when the
    object cannot be reached at all."""

    INPUT_PORTS = {"object": OBJECT}
    OUTPUT_PORTS = {"features": PortInformation(dict, default_value={},
                                                description="(behaviour, modality) -> numbers, the dataset's layout")}

    def steps(self) -> Generator[Request, Request, Status]:
        target, skipped, arm = self.get_input("object"), [], self.context.require_robot(self.TAG).arm
        if arm is None:
            return self.fail(NO_ARM)
        sensed = yield from explore(arm, target, skipped)
        if sensed is None:
            return self.fail(skipped[0].removeprefix("reach: "))
        self._set_output("features", sensed)
        self.emit("explored", object=target, contexts=sorted("/".join(c) for c in sensed), skipped=skipped)
        if skipped:
            self.context.fell_short(f"explored {target} without {', '.join(s.split(':')[0] for s in skipped)} "
                                    f"({'; '.join(skipped)})")
        return Status.SUCCESS
