"""Patrolling: visit a list of doors or locations round after round, recharging when the battery
runs low and noting the people seen at each stop.

`patrol` is an `execute_plan` whose goal moves on: facing the next door (from either side) or in the
next location; when the battery is below `low_battery` percent, a full battery first. With no list
it patrols every door of the building that is not an elevator's. Before it sets off, the round is
planned (world/rounds.py): the places the map has no way to are left out, each named with its reason
in the trace and the summary, and the patrol then ends partial unless `reachable_only` says that is
what was asked; the rest are ordered into the shortest round by the planner's costs (`order: route`;
`listed` keeps the order given, or the map's). A round driven more than once ends where it began;
`return_to` (the charger, say) is driven to when the patrol is over, and the round planned to end
there. A stop it cannot reach is skipped (and said so in the trace), not the end of the patrol. The
round's planned length and the length driven (odometry) are in `patrol_done`.
"""

from __future__ import annotations

from collections.abc import Collection

from py_trees.common import Status

from hal.odometry import driven_step
from perception.people import detect_people
from skills.planning import ExecutePlan
from skills.ports import PortInformation
from world.building import Building
from world.facts import atom, term, things
from world.planner import Plan
from world.rounds import ORDERS, LeftOut, every_door, plan_round, split

# Seconds between two looks at the battery gauge while patrolling (a battery monitor's rate): a reading
# that glitches for a few seconds is refused when it comes, not only if an action happens to end then.
BATTERY_EVERY = 1.0


def patrol_doors(building: Building, start: str | None = None,
                 out_of_reach: Collection[tuple[str, str]] = ()) -> list[str]:
    """Every door but the elevators' that a patrol from `start` can stop at (the map has a way to a side
    of it the robot can drive to; with no start, any such side), floor by floor, left to right."""
    doors = every_door(building)
    if start is None:
        return [d for d in doors if any((d, side) not in out_of_reach for side in building.doors[d].locations)]
    return split(building, doors, ("at", start, atom("centre", term(start))), out_of_reach)[0]


def place_goal(building: Building, place: str) -> str | None:
    """The fluent that holds when the robot has got to `place`: facing a door, in a location, near an
    object (the charger); None when the building has no such place."""
    if place in building.doors:
        return atom("facing", term(place))
    if place in building.locations:
        return atom("loc", term(place))
    if any(t.name == place for t in things(building)):
        return atom("near", term(place))
    return None


class Patrol(ExecutePlan, tag="patrol"):
    """Visit doors or locations in turn for `rounds` rounds (0: until `for_seconds`), recharging when low."""

    INPUT_PORTS = {
        "targets": PortInformation(list, default_value=[], description="doors or locations (empty: every door)"),
        "rounds": PortInformation(int, default_value=1, description="times round the list (0: no limit)"),
        "for_seconds": PortInformation(float, default_value=0.0, description="stop after this long (0: no limit)"),
        "dwell": PortInformation(float, default_value=0.0, description="seconds to stand and watch at each stop"),
        "low_battery": PortInformation(float, default_value=25.0, description="recharge below this percent"),
        "order": PortInformation(str, default_value="route",
                                 description="route: the shortest round; listed: as listed (every door: map order)"),
        "reachable_only": PortInformation(bool, default_value=False,
                                          description="places the map has no way to are left out, not a shortfall"),
        "return_to": PortInformation(str, default_value="",
                                     description="where to go when the patrol is over (charger, a location, a door)"),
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
        if literals.get("order", "route") not in ORDERS:
            problems["order"] = f"order is {' or '.join(ORDERS)}, not '{literals['order']}'"
        return problems

    def initialise(self) -> None:
        super().initialise()
        building = self.context.building
        assert building is not None
        planner = self.context.require_planner(self.TAG)
        self.asked = list(self.get_input("targets") or every_door(building))
        self.what = "places" if self.get_input("targets") else "doors"
        self.return_to = self.get_input("return_to")
        self.end_goal = place_goal(building, self.return_to) if self.return_to else None
        self.plan_of_round = plan_round(building, planner.knowledge, self.asked, planner.out_of_reach,
                                        self.get_input("order"), self.return_to if self.end_goal else "",
                                        closed=self.get_input("rounds") != 1)
        self.targets = self.plan_of_round.stops
        self.left_out: list[LeftOut] = self.plan_of_round.left_out
        self.index, self.round, self.visits, self.seen = 0, 1, 0, 0
        self.reached: set[str] = set()
        self.skipped: list[tuple[str, str]] = []  # (stop, why)
        self.skips_in_a_row, self.done_before = 0, 0
        self.recharging = self.returning = False
        self.not_back = ""  # why it did not get to `return_to`, if it did not
        self.watch_until: float | None = None
        self.started_at = self.context.clock.now()
        self.driven, self.last_pose = 0.0, None
        self.battery_due, self.refusing = self.started_at, False
        self._drive()
        plan = self.plan_of_round
        self.emit("patrol", targets=self.targets, rounds=self.get_input("rounds"), order=self.get_input("order"),
                  solver=plan.solver, planned_m=plan.planned_metres, planned_s=plan.planned_seconds,
                  **self._left_out(), **({"unrouted": plan.unrouted} if plan.unrouted else {}),
                  **({"return_to": self.return_to} if self.return_to else {}))

    def _left_out(self) -> dict:
        return {"left_out": [[x.place, x.reason] for x in self.left_out]} if self.left_out else {}

    def initial_plan(self) -> list[str]:
        return []

    def next_plan(self) -> Plan:
        return self.context.require_planner(self.TAG).plan(self.goal(), optimal=True)

    def goal(self) -> str:
        if self.recharging:
            return atom("battery", str(self.context.require_planner(self.TAG).knowledge.battery_max))
        if self.returning:
            assert self.end_goal is not None
            return self.end_goal
        building = self.context.building
        assert building is not None
        goal = place_goal(building, self.targets[self.index])
        assert goal is not None  # a stop is a door or location of the building: the tree's names were checked
        return goal

    def update(self) -> Status:
        self._drive()
        self._watch_battery()
        if self.return_to and self.end_goal is None:
            self.feedback_message = (f"return_to: '{self.return_to}' is no door, location or object of "
                                     f"{self.context.building.name}")  # type: ignore[union-attr]
            return Status.FAILURE
        if not self.targets:
            self.feedback_message = ("nothing to patrol: the building has no doors" if not self.asked else
                                     f"nothing to patrol: every one of the {self.what} asked for is left out: "
                                     + ", ".join(f"{x.place} ({x.reason})" for x in self.left_out))
            self._finished()
            return Status.FAILURE
        if self.watch_until is not None:
            if self.context.clock.now() < self.watch_until - 1e-9:
                return Status.RUNNING
            self.watch_until = None
            if self._advance():
                return self._over()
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
        if self.returning:
            if status == Status.FAILURE:
                self.not_back = self.feedback_message
            return self._finished()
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
        return self._over() if self._advance() else Status.RUNNING

    def _over(self) -> Status:
        """The rounds are done: back to `return_to`, if the mission says so, then the end."""
        if self.end_goal is None:
            return self._finished()
        self.returning = True
        self._again()
        return Status.RUNNING

    def _watch_battery(self) -> None:
        """Check the battery's reading every BATTERY_EVERY seconds: a glitch is refused (and said, once
        for each run of refused readings) when it happens. What the planner believes is still the
        reading taken when an action ends (ExecutePlan.battery_reading), so plans change as before."""
        robot, now = self.context.robot, self.context.clock.now()
        battery = getattr(robot, "battery", None) if robot is not None else None
        if battery is None or now < self.battery_due - 1e-9 or self.context.gauge.last is None:
            return
        self.battery_due = now + BATTERY_EVERY
        reading = self.context.gauge.read(battery.level(), now, battery.charging())
        if not reading.accepted and not self.refusing:
            self.emit("battery_reading_refused", reading=round(reading.level, 1),
                      believed=None if reading.kept is None else round(reading.kept, 1))
        self.refusing = not reading.accepted

    def _drive(self) -> None:
        """Count the metres driven, as the run's summary does (hal/odometry.py)."""
        step, self.last_pose = driven_step(self.last_pose, self.context.require_robot(self.TAG).base.odometry().pose)
        self.driven += step

    def _arrived(self) -> None:
        self.visits += 1
        self.reached.add(self.targets[self.index])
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
        plan = self.plan_of_round
        back = {"returned_to": self.return_to} if self.returning and not self.not_back else {}
        self.emit("patrol_done", visits=self.visits, stops=stops, rounds=self.round - (self.index == 0),
                  people_seen=self.seen, skipped=[s for s, _ in self.skipped], asked=len(self.asked),
                  reached=len(self.reached), **self._left_out(), planned_m=plan.planned_metres,
                  planned_s=plan.planned_seconds, driven_m=round(self.driven, 2), **back)
        if self.skipped:
            self.context.fell_short(f"visited {self.visits} of {stops} stops; skipped "
                                    + ", ".join(f"{s} ({why})" for s, why in self.skipped))
        if self.left_out and not self.get_input("reachable_only"):
            self.context.fell_short(f"left out {len(self.left_out)} of the {len(self.asked)} {self.what} asked for: "
                                    + ", ".join(f"{x.place} ({x.reason})" for x in self.left_out))
        if self.not_back:
            self.context.fell_short(f"did not get back to {self.return_to}: {self.not_back}")
        return Status.SUCCESS
