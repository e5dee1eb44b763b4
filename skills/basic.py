"""Skills that need no robot: fixed outcomes, waiting on the clock, blackboard data, log lines.

They are the glue of trees (wait, set, check) and the building blocks of mock-ups and
tests (succeed, fail, running, scripted).
"""

from __future__ import annotations

import operator
from typing import Any

from py_trees.common import Status

from skills.base import Skill
from skills.context import Context
from skills.ports import PortInformation

_STATUS = {"success": Status.SUCCESS, "failure": Status.FAILURE, "running": Status.RUNNING}


class Succeed(Skill, tag="succeed"):
    """Return SUCCESS at once."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        return Status.SUCCESS


class Fail(Skill, tag="fail"):
    """Return FAILURE at once."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        return Status.FAILURE


class Running(Skill, tag="running"):
    """Return RUNNING on every tick (never finishes by itself)."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        return Status.RUNNING


class Scripted(Skill, tag="scripted"):
    """Return the listed statuses, one per tick this node receives, then keep the last (or loop).

    The script runs on across re-entries (it never restarts), so a test can see exactly
    which ticks reached the node. For mock-ups of skills not written yet and for
    tick-by-tick tests of tree logic.
    """

    INPUT_PORTS = {
        "statuses": PortInformation(list[str], description="success / failure / running, one per tick"),
        "loop": PortInformation(bool, default_value=False, description="start the list again when it runs out"),
    }
    OUTPUT_PORTS = {"ticks": PortInformation(int, default_value=0, description="ticks received so far")}

    def __init__(self, name: str, context: Context):
        super().__init__(name, context)
        self._ticks = 0

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        bad = [w for w in literals.get("statuses", []) if str(w).lower() not in _STATUS]
        return {"statuses": f"unknown status '{bad[0]}' (use success, failure or running)"} if bad else {}

    def update(self) -> Status:
        statuses = self.get_input("statuses")
        self._ticks += 1
        self._set_output("ticks", self._ticks)
        if not statuses:
            return Status.SUCCESS
        if self.get_input("loop"):
            word = statuses[(self._ticks - 1) % len(statuses)].lower()
        else:
            word = statuses[min(self._ticks, len(statuses)) - 1].lower()
        if word not in _STATUS:
            raise ValueError(f"scripted: unknown status '{word}' (use success, failure or running)")
        return _STATUS[word]


class Wait(Skill, tag="wait"):
    """RUNNING until `seconds` of mission time have passed since it started, then SUCCESS."""

    INPUT_PORTS = {"seconds": PortInformation(float, description="how long to wait")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        return {"seconds": "seconds must not be negative"} if literals.get("seconds", 0.0) < 0 else {}

    def initialise(self) -> None:
        self._until = self.context.clock.now() + self.get_input("seconds")

    def update(self) -> Status:
        return Status.SUCCESS if self.context.clock.now() >= self._until - 1e-9 else Status.RUNNING


class SetValue(Skill, tag="set"):
    """Write `value` to the blackboard key wired to `output`, then SUCCESS."""

    INPUT_PORTS = {"value": PortInformation(object, description="the value to write")}
    OUTPUT_PORTS = {"output": PortInformation(object, description="where to write it")}

    def update(self) -> Status:
        self._set_output("output", self.get_input("value"))
        return Status.SUCCESS


COMPARISONS = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt,
    "<=": operator.le, ">": operator.gt, ">=": operator.ge,
}


class Check(Skill, tag="check"):
    """SUCCESS when `input <op> value` holds (op one of == != < <= > >=), else FAILURE."""

    CONDITION = True

    INPUT_PORTS = {
        "input": PortInformation(object, description="the value to test, usually a blackboard key"),
        "op": PortInformation(str, default_value="==", description="comparison: == != < <= > >="),
        "value": PortInformation(object, description="what to compare with"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    @classmethod
    def check_literals(cls, literals: dict[str, Any]) -> dict[str, str]:
        op = literals.get("op", "==")
        return {} if op in COMPARISONS else {"op": f"unknown op '{op}' (use one of {' '.join(COMPARISONS)})"}

    def update(self) -> Status:
        op = self.get_input("op")
        if op not in COMPARISONS:
            raise ValueError(f"check: unknown op '{op}' (use one of {' '.join(COMPARISONS)})")
        try:
            holds = COMPARISONS[op](self.get_input("input"), self.get_input("value"))
        except TypeError:
            holds = False
        return Status.SUCCESS if holds else Status.FAILURE


class Log(Skill, tag="log"):
    """Put `message` into the trace as a `log` event, then SUCCESS."""

    INPUT_PORTS = {"message": PortInformation(str, description="the text to record")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def update(self) -> Status:
        self.emit("log", node=self.name, message=self.get_input("message"))
        return Status.SUCCESS


