"""Patrolling: visit a list of doors or locations round after round, recharging when the battery
runs low and noting the people seen at each stop.

`patrol` is an `execute_plan` whose goal moves on: facing the next door (or in the next
location); when the battery is below `low_battery` percent, a full battery first. A stop it
cannot reach is skipped (and said so in the trace), not the end of the patrol. With no list it
patrols every door of the building it can reach that is not an elevator's, floor by floor.
"""

from __future__ import annotations

from collections.abc import Collection

from py_trees.common import Status

from perception.people import detect_people
from skills.planning import ExecutePlan
from skills.ports import PortInformation
from world.building import Building
from world.facts import atom, term
from world.planner import Plan


def patrol_doors(building: Building, start: str | None = None,
                 out_of_reach: Collection[tuple[str, str]] = ()) -> list[str]:
    """Every door but the elevators' (that can be reached from `start`, on a side the robot can drive
    to), floor by floor, along each floor from left to right."""
    elevator_doors = building.elevator_doors()
    joined = building.reachable_from(start) if start is not None else set(building.locations)
    doors = [d for d in building.doors.values() if d.name not in elevator_doors
             and any(side in joined and (d.name, side) not in out_of_reach for side in d.locations)]
    return [d.name for d in sorted(doors, key=lambda d: (d.floor, d.centre[0], d.centre[1], d.name))]


class Patrol(ExecutePlan, tag="patrol"):
    """Visit doors or locations in turn for `rounds` rounds (0: until `for_seconds`), recharging when low."""

    INPUT_PORTS = {
        "targets": PortInformation(list, default_value=[], description="doors or locations (empty: every door)"),
        "rounds": PortInformation(int, default_value=1, description="times round the list (0: no limit)"),
        "for_seconds": PortInformation(float, default_value=0.0, description="stop after this long (0: no limit)"),
        "dwell": PortInformation(float, default_value=0.0, description="seconds to stand and watch at each stop"),
        "low_battery": PortInformation(float, default_value=25.0, description="recharge below this percent"),
        "actions": ExecutePlan.INPUT_PORTS["actions"],
        "max_failures": ExecutePlan.INPUT_PORTS["max_failures"],
    }
    OUTPUT_PORTS = {
        **ExecutePlan.OUTPUT_PORTS,
        "visits": PortInformation(int, default_value=0, description="stops reached"),
        "people_seen": PortInformation(int, default_value=0, description="people seen at the stops"),
    }

    @classmethod
    def check_literals(cls, literals: dict) -> dict[str, str]:
        problems = super().check_literals(literals)
        for port in ("rounds", "for_seconds", "dwell"):
            if literals.get(port, 0) < 0:
                problems[port] = f"{port} must not be negative"
        return problems

    def initialise(self) -> None:
        super().initialise()
        building = self.context.building
        assert building is not None
        here = self.context.knowledge.location() if self.context.knowledge is not None else None
        planner = self.context.planner
        out_of_reach = set(planner.out_of_reach) if planner is not None else set()
        self.targets = list(self.get_input("targets") or patrol_doors(building, here, out_of_reach))
        # doors it cannot drive to on any side: said once, not skipped round after round
        self.out_of_reach = [] if self.get_input("targets") else \
            [d for d in patrol_doors(building, here) if d not in self.targets]
        self.index, self.round, self.visits, self.seen = 0, 1, 0, 0
        self.skipped: list[tuple[str, str]] = []  # (stop, why)
        self.skips_in_a_row, self.done_before = 0, 0
        self.recharging = False
        self.watch_until: float | None = None
        self.started_at = self.context.clock.now()
        self.emit("patrol", targets=self.targets, rounds=self.get_input("rounds"),
                  **({"out_of_reach": self.out_of_reach} if self.out_of_reach else {}))

    def initial_plan(self) -> list[str]:
        return []

    def next_plan(self) -> Plan:
        return self.context.require_planner(self.TAG).plan(self.goal(), optimal=True)

    def goal(self) -> str:
        if self.recharging:
            return atom("battery", str(self.context.require_planner(self.TAG).knowledge.battery_max))
        target = self.targets[self.index]
        building = self.context.building
        return atom("facing" if building is not None and target in building.doors else "loc", term(target))

    def update(self) -> Status:
        if not self.targets:
            self.feedback_message = "nothing to patrol: the building has no doors"
            return Status.FAILURE
        if self.watch_until is not None:
            if self.context.clock.now() < self.watch_until - 1e-9:
                return Status.RUNNING
            self.watch_until = None
            if self._advance():
                return self._finished()
        if self.child is None and not self.rest and not self.recharging:
            battery = self.context.require_planner(self.TAG).knowledge.battery()
            if battery is not None and battery < self.get_input("low_battery"):
                self.recharging = True
                self.emit("low_battery", level=battery)
        status = super().update()
        if status == Status.RUNNING:
            return status
        if self.recharging:
            if status == Status.FAILURE:
                return status  # cannot recharge: stopping here is all that is left
            self.recharging = False
            self._again()
            return Status.RUNNING
        if status == Status.SUCCESS:
            self._arrived()
            if self.get_input("dwell") > 0:
                self.watch_until = self.context.clock.now() + self.get_input("dwell")
                return Status.RUNNING
        else:
            self.skipped.append((self.targets[self.index], self.feedback_message))
            self.skips_in_a_row += 1
            self.emit("skipped", target=self.targets[self.index], reason=self.feedback_message)
            if self.skips_in_a_row >= len(self.targets):
                # A whole round without driving to a stop: what stops it is the robot's own state, not the
                # stops (it cannot plan a step, say), and going round again would only do the same.
                self.feedback_message = (f"stopped: none of the {len(self.targets)} stops could be reached, one "
                                         f"after another (the last: {self.feedback_message})")
                self.emit("patrol_stopped", reason=self.feedback_message)
                self._finished()
                return Status.FAILURE
        return self._finished() if self._advance() else Status.RUNNING

    def _arrived(self) -> None:
        self.visits += 1
        if len(self.done) > self.done_before:  # a stop it drove to: one it was already at proves nothing
            self.skips_in_a_row = 0
        robot = self.context.require_robot(self.TAG)
        pose, building = robot.navigator.pose(), self.context.building
        people = detect_people(robot.lidar.scan(), pose, building.floors[pose.floor].grid)
        self.seen += len(people)
        self.emit("patrolled", target=self.targets[self.index], round=self.round,
                  people=[[round(p.x, 2), round(p.y, 2)] for p in people])

    def _advance(self) -> bool:
        """On to the next stop; True when the patrol is over."""
        self.index += 1
        if self.index == len(self.targets):
            self.index, self.round = 0, self.round + 1
        self._again()
        rounds, limit = self.get_input("rounds"), self.get_input("for_seconds")
        over_time = limit > 0 and self.context.clock.now() - self.started_at >= limit
        return over_time or (rounds > 0 and self.round > rounds)

    def _again(self) -> None:
        """Plan afresh for the next goal."""
        self._begin_goal()
        self.done_before = len(self.done)

    def _finished(self) -> Status:
        self._set_output("visits", self.visits)
        self._set_output("people_seen", self.seen)
        self._publish()
        stops = self.visits + len(self.skipped)
        self.emit("patrol_done", visits=self.visits, stops=stops, rounds=self.round - (self.index == 0),
                  people_seen=self.seen, skipped=[s for s, _ in self.skipped],
                  **({"out_of_reach": self.out_of_reach} if self.out_of_reach else {}))
        if self.skipped:
            self.context.fell_short(f"visited {self.visits} of {stops} stops; skipped "
                                    + ", ".join(f"{s} ({why})" for s, why in self.skipped))
        return Status.SUCCESS
