"""Faults injected into the simulation on purpose, to see that a mission survives them.

A fault is a kind, a simulated time and the kind's arguments: `lidar_dropout@30:5` (no scans for
5 s from t = 30 s), `door_jam@0:d1_101`, `kidnap@40:l1_lab`, `kill@60`. Missions declare them under
`world: faults:` (the same strings, or mappings such as {kind: lidar_dropout, at: 30, seconds: 5});
`bwi run --fault` adds more. Each one acts on the ground truth or on one robot's devices, never on
what the robot believes, and leaves `fault` events in the trace when it starts and, if it lasts,
when it ends. Arguments left out that name something (a place to be kidnapped to) are drawn from
the world's seeded generator, so a run with faults is as repeatable as one without.
"""

from __future__ import annotations

import math
import os
import signal
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hal.interfaces import Pose2D
from hal.nav.costmap import static_costs
from hal.nav.planner import in_driveable_part
from hal.sim import bodies

if TYPE_CHECKING:
    from hal.sim.robot import SimBackend, SimRobot

FOREVER = math.inf
SPOTS = 100  # of a room's free spots nearest its centre, those kept to set a kidnapped robot down on


@dataclass(frozen=True)
class Param:
    name: str
    kind: type
    default: Any = None  # None: required (or, for a name, drawn at random where the kind says so)
    doc: str = ""


KINDS: dict[str, tuple[Param, ...]] = {
    "lidar_dropout": (Param("seconds", float, 5.0, "how long no scan arrives"),),
    "lidar_spurious": (Param("seconds", float, 5.0, "how long the lidar sees what is not there"),
                       Param("returns", int, 20, "phantom returns in each scan")),
    "odometry_slip": (Param("seconds", float, 5.0, "how long the wheels slip"),
                      Param("slip", float, 0.3, "share of the motion the odometry counts that does not happen")),
    "kidnap": (Param("location", str, "", "where the robot is carried (default: a random room on its floor)"),),
    "door_jam": (Param("door", str, None, "the door that jams shut"),
                 Param("seconds", float, FOREVER, "until it is freed, as it was (default: to the end)")),
    "elevator_out": (Param("elevator", str, None, "the elevator taken out of service"),
                     Param("seconds", float, FOREVER, "for how long (default: to the end)")),
    "person_wrong": (Param("person", str, None, "who answers wrongly"),
                     Param("seconds", float, FOREVER, "for how long (default: to the end)")),
    "person_leaves": (Param("person", str, "", "who walks away when next asked (default: whoever is)"),),
    "battery_glitch": (Param("seconds", float, 5.0, "how long the reading is wrong"),
                       Param("reading", float, 0.0, "the percentage it reads")),
    "kill": (),
}
"""Each kind of fault and its arguments, in the order ARGS gives them."""


class FaultError(ValueError):
    """A fault that is not well formed (the message says what is wrong with it)."""


@dataclass(frozen=True)
class Fault:
    kind: str
    at: float  # simulated seconds from the start
    args: dict[str, Any] = field(default_factory=dict)
    robot: str = ""  # whose devices (default: the first robot's)

    def arg(self, name: str) -> Any:
        params = {p.name: p for p in KINDS[self.kind]}
        return self.args.get(name, params[name].default)

    def spelled(self) -> str:
        """The fault as `--fault` takes it."""
        given = ",".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in self.args.items())
        return f"{self.kind}@{self.at:g}" + (f":{given}" if given else "")


def make_fault(kind: str, at: object, args: dict[str, object], robot: str = "") -> Fault:
    """A checked fault from its parts (values as read from YAML or text)."""
    from world.diagnostics import nearest

    if kind not in KINDS:
        raise FaultError(f"no fault '{kind}'{nearest(kind, KINDS)} (kinds: {', '.join(KINDS)})")
    when = _number(at, f"{kind}: the time")
    if when < 0:
        raise FaultError(f"{kind}: the time is simulated seconds from the start, 0 or more, not {at}")
    params = {p.name: p for p in KINDS[kind]}
    out: dict[str, Any] = {}
    for name, value in args.items():
        if name not in params:
            known = ", ".join(params) or "none"
            raise FaultError(f"{kind} has no argument '{name}'{nearest(name, params)} (its arguments: {known})")
        p = params[name]
        if p.kind is str:
            out[name] = str(value)
        else:
            number = _number(value, f"{kind}: {name}")
            if number < 0 or (p.kind is int and number != int(number)):
                raise FaultError(f"{kind}: {name} is {'a whole number' if p.kind is int else 'a number'}, "
                                 f"0 or more, not {value}")
            out[name] = int(number) if p.kind is int else float(number)
    missing = [p.name for p in params.values() if p.default is None and p.name not in out]
    if missing:
        raise FaultError(f"{kind} needs {', '.join(missing)} (e.g. {kind}@{when:g}:{missing[0].upper()})")
    return Fault(kind, when, out, robot)


def parse_fault(text: str) -> Fault:
    """`KIND@TIME[:ARGS]`, ARGS positional or NAME=VALUE, comma separated: `person_wrong@0:alice,seconds=60`."""
    kind, at_sign, rest = text.strip().partition("@")
    if not at_sign:
        raise FaultError(f"'{text}' is not KIND@TIME[:ARGS] (e.g. lidar_dropout@30:5)")
    at, _, given = rest.partition(":")
    if kind not in KINDS:
        return make_fault(kind, 0, {})  # says which kinds there are
    order = [p.name for p in KINDS[kind]]
    args: dict[str, object] = {}
    for i, part in enumerate(p for p in given.split(",") if p.strip()) if given else ():
        name, equals, value = part.partition("=")
        if equals:
            args[name.strip()] = value.strip()
        elif i < len(order):
            args[order[i]] = part.strip()
        else:
            raise FaultError(f"{kind} takes {len(order)} argument(s) ({', '.join(order) or 'none'}), not '{given}'")
    return make_fault(kind, at, args)


def _number(value: object, what: str) -> float:
    if isinstance(value, bool):
        raise FaultError(f"{what} is a number, not {value}")
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise FaultError(f"{what} is a number, not '{value}'") from None


class FaultInjector:
    """Schedules a run's faults on its world and carries each one out on the devices it hits."""

    def __init__(self, backend: SimBackend, faults: list[Fault]):
        self.backend, self.world = backend, backend.world
        self.rng = self.world.named_rng("faults")  # outside the fixed order: a run without faults draws the same
        self.injected: list[Fault] = []
        self._spots_of: dict[tuple, list[tuple[float, float]]] = {}  # (location, room, costs) -> its spots
        for fault in faults:
            self.world.at(fault.at, lambda f=fault: self._start(f))

    def _robot(self, fault: Fault) -> SimRobot:
        robots = self.backend.robots
        return next((r for r in robots if r.name == fault.robot), robots[0])

    def _emit(self, fault: Fault, event: str, **more: Any) -> None:
        self.world.emit({"kind": "fault", "fault": fault.kind, "event": event, "robot": self._robot(fault).name,
                         **fault.args, **more})

    def _lasting(self, fault: Fault, undo: Callable[[], None]) -> None:
        seconds = fault.arg("seconds")
        if seconds < FOREVER:
            def end() -> None:
                undo()
                self._emit(fault, "end")

            self.world.at(seconds, end)

    def _start(self, fault: Fault) -> None:
        self.injected.append(fault)
        robot, world, now = self._robot(fault), self.world, self.world.now
        more: dict[str, Any] = {}
        if fault.kind == "kill":
            self._emit(fault, "start")
            os.kill(os.getpid(), signal.SIGKILL)
        elif fault.kind == "lidar_dropout":
            robot.lidar.silent_until = now + fault.arg("seconds")
        elif fault.kind == "lidar_spurious":
            robot.lidar.phantoms = (now + fault.arg("seconds"), fault.arg("returns"), self.rng)
        elif fault.kind == "odometry_slip":
            robot.base.slip = fault.arg("slip")
            self._lasting(fault, lambda: setattr(robot.base, "slip", 0.0))
        elif fault.kind == "battery_glitch":
            robot.battery.glitch = fault.arg("reading")
            self._lasting(fault, lambda: setattr(robot.battery, "glitch", None))
        elif fault.kind == "kidnap":
            pose = self._somewhere(robot, fault.arg("location"))
            more = {"to": [round(pose.x, 2), round(pose.y, 2), pose.floor]}
            if pose == world.robot_poses[robot.name]:
                more["stayed"] = "nowhere there to set it down that is free and its map lets it drive on from"
            world.teleport_robot(robot.name, pose)
        elif fault.kind == "door_jam":
            door = fault.arg("door")
            was_open = world.door_open[door]
            world.jammed.add(door)
            world.set_door(door, False, by="fault")

            def freed() -> None:
                world.jammed.discard(door)
                world.set_door(door, was_open, by="fault")

            self._lasting(fault, freed)
        elif fault.kind == "elevator_out":
            name = fault.arg("elevator")
            self.backend.elevators.out_of_service.add(name)
            self._lasting(fault, lambda: self.backend.elevators.out_of_service.discard(name))
        elif fault.kind == "person_wrong":
            name = fault.arg("person")
            world.responder.liars.add(name)
            self._lasting(fault, lambda: world.responder.liars.discard(name))
        elif fault.kind == "person_leaves":
            world.leaving.append(fault.arg("person"))
        self._emit(fault, "start", **more)
        if fault.kind in ("lidar_dropout", "lidar_spurious"):
            self._lasting(fault, lambda: None)

    def _somewhere(self, robot: SimRobot, location: str) -> Pose2D:
        """A free spot in `location` (or in a random room on the robot's floor other than its own),
        nearest its centre, clear of walls and people by the room to stop, turned a random way; only
        where the robot's map lets it drive on from (as `Navigator.can_reach` says). People carry a robot off
        to where robots go: 9 of GDC floor 3's 60 rooms have doorways the real map leaves too narrow to
        plan through (l3_516's, 0.6 m), and a robot set down in one can neither be believed there by its
        filter (it cannot be where it could not have driven) nor plan a way out (the seed-0 soak's end
        at 6.0 h: "none of the 31 stops could be reached")."""
        b = self.world.building
        here = self.world.robot_poses[robot.name]
        if location:
            spot = self._spot_in(robot, location)
        else:
            now_in = b.location_at(here.x, here.y, here.floor)
            rooms = sorted(n for n, loc in b.locations.items() if loc.floor == here.floor and n != now_in)
            spots = [spot for spot in (self._spot_in(robot, name) for name in rooms) if spot is not None]
            spot = spots[int(self.rng.integers(len(spots)))] if spots else None
        if spot is None:
            return here  # nowhere free: it stays (the trace says where it was to be carried)
        return Pose2D(spot[0], spot[1], float(self.rng.uniform(-math.pi, math.pi)), b.locations[location].floor
                      if location else here.floor)

    def _spot_in(self, robot: SimRobot, location: str) -> tuple[float, float] | None:
        """The free spot nearest the centre of `location` where the robot can be set down (None: none)."""
        floor = self.world.building.locations[location].floor
        # Set down with room to stop: it drives on as it was when carried off, and from 0.75 m/s at
        # 1 m/s^2 a base needs 0.28 m to stop (nearer a wall, the fault's own bump would count).
        room = bodies.ROBOT_RADIUS + 0.45
        for x, y in self._spots(robot, location, room):
            if all(math.hypot(p.x - x, p.y - y) > room + bodies.PERSON_RADIUS for p in self.world.people.values()
                   if p.floor == floor) and all(math.hypot(o.x - x, o.y - y) > 2 * room for name, o in
                                                self.world.robot_poses.items() if name != robot.name
                                                and o.floor == floor):
                return x, y
        return None

    def _spots(self, robot: SimRobot, location: str, room: float) -> list[tuple[float, float]]:
        """The spots of `location` nearest its centre (rings 0.2 m apart) clear of walls by `room` and in
        its floor's driveable part, the first SPOTS of them: found once (the map does not change)."""
        key = (location, room, robot.navigator.config.costmap.shape_of_costs)
        if key in self._spots_of:
            return self._spots_of[key]
        b = self.world.building
        floor = b.locations[location].floor
        cx, cy = b.locations[location].centre
        grid, clear = b.floors[floor].grid, self.world.clear[floor]
        costs = static_costs(grid, robot.navigator.config.costmap)  # what Navigator.can_reach asks
        found: list[tuple[float, float]] = []
        for ring in range(0, 40):
            for k in range(max(1, 6 * ring)):
                a = 2 * math.pi * k / max(1, 6 * ring)
                x, y = cx + 0.2 * ring * math.cos(a), cy + 0.2 * ring * math.sin(a)
                row, col = grid.cell_of(x, y)
                if 0 <= row < grid.rows and 0 <= col < grid.cols and clear[row, col] * grid.resolution >= room \
                        and in_driveable_part(grid, costs, x, y) and b.location_at(x, y, floor) == location:
                    found.append((x, y))
            if len(found) >= SPOTS:
                break
        self._spots_of[key] = found[:SPOTS]
        return self._spots_of[key]


def check_names(fault: Fault, doors: set[str], elevators: set[str], people: set[str], locations: set[str],
                elevator_doors: set[str]) -> str:
    """What in `fault` names nothing of the building ('' when all is known)."""
    from world.diagnostics import nearest

    for arg, known, what in (("door", doors, "door"), ("elevator", elevators, "elevator"),
                             ("person", people, "person"), ("location", locations, "location")):
        name = fault.args.get(arg)
        if name and name not in known:
            return f"{fault.kind}: no {what} '{name}'{nearest(name, known)}"
    if fault.kind == "door_jam" and fault.args["door"] in elevator_doors:
        return f"door_jam: {fault.args['door']} is an elevator's door (elevator_out takes an elevator out)"
    return ""
