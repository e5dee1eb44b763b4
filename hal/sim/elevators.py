"""Simulated elevators: a cab per shaft that travels between floors and opens its door there.

A ride carries every robot standing in the cab to the same spot in the cab of the other
floor (floors may have different map frames, as the GDC multimap's do).

One elevator serves several robots (a fleet) as a building's does: its door has a sensor, and the
car waits for whoever is still getting in or out. The door does not close on a robot in its
doorway, and the car does not leave a floor (for a ride, or for a call from another floor) while
another robot is in the doorway or inside the cab on its way somewhere (its navigation has a
goal: boarding, leaving, or stepping aside for another robot): it holds, looks again every
SENSE seconds, and goes once they are through; calls made meanwhile are served after it left.
So a robot is only ever carried standing in the cab with nowhere to go, never in the middle of
going through the door, and its mission finds it where it believes it is. The wait ends because
navigation does: a goal is reached, or given up after the navigator's patience. (The alternative,
letting a robot carried off mid-doorway call or steer the cab from inside, would have the
planning domain model a robot that no longer knows which floor it is on; the building's own
behaviour removes the case.) With one robot nothing holds the car: its timing is as before.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hal.interfaces import OUT_OF_SERVICE, Pose2D
from hal.request import Request
from hal.sim.bodies import ROBOT_RADIUS
from hal.sim.world import SimWorld

DOOR_TIME, FLOOR_TIME, HOLD_OPEN = 1.5, 4.0, 30.0
SENSE = 0.1  # seconds between two looks of a held car's door sensor (one tick of the missions)
DOORWAY = ROBOT_RADIUS + 0.1  # metres from the door's line within which a robot's body holds the door


class SimElevators:
    """All shafts of the building; the HAL `Elevator` of each robot talks to this."""

    def __init__(self, world: SimWorld):
        self.world = world
        self.car = {name: next(iter(e.stops)) for name, e in world.building.elevators.items()}
        self.busy_until = {name: 0.0 for name in self.car}
        self._closing: dict[str, int] = {name: 0 for name in self.car}
        self.out_of_service: set[str] = set()  # a fault (hal/sim/faults.py): calls fail
        self.on_carried: dict[str, Callable[[str, str, str], None]] = {}  # robot -> (elevator, from, to)
        self.on_its_way: dict[str, Callable[[], bool]] = {}  # robot -> whether its navigation has a goal
        self._held: dict[str, list[Callable[[], None]]] = {}  # a held car -> calls to serve once it left
        for e in world.building.elevators.values():
            for stop in e.stops.values():
                world.set_door(stop.door, False)

    def _travel(self, elevator: str, floor: str) -> float:
        floors = list(self.world.building.elevators[elevator].stops)
        return abs(floors.index(floor) - floors.index(self.car[elevator])) * FLOOR_TIME

    def _open_at(self, elevator: str, floor: str) -> None:
        door = self.world.building.elevators[elevator].stops[floor].door
        self.world.set_door(door, True, by=elevator)
        self._closing[elevator] += 1
        ticket = self._closing[elevator]

        def close() -> None:
            if self._closing[elevator] != ticket:
                return
            if self._in_doorway(door):
                self.world.at(SENSE, close)  # the sensor sees a robot in the doorway: the door stays open
            else:
                self.world.set_door(door, False, by=elevator)

        self.world.at(HOLD_OPEN, close)

    def _in_doorway(self, door: str) -> str | None:
        """A robot whose body is in `door`'s doorway, if any."""
        d = self.world.building.doors[door]
        (x1, y1), (x2, y2) = d.corners
        a, ab = np.array([x1, y1]), np.array([x2 - x1, y2 - y1])
        for robot, pose in sorted(self.world.robot_poses.items()):
            if pose.floor != d.floor:
                continue
            p = np.array([pose.x, pose.y])
            t = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0))
            if float(np.linalg.norm(p - (a + t * ab))) < DOORWAY:
                return robot
        return None

    def _holding(self, elevator: str, floor: str, rider: str | None = None) -> str | None:
        """Who keeps the car at `floor`: a robot in the doorway, or one inside the cab on its way
        somewhere (not `rider`, who asked to ride)."""
        b = self.world.building
        stop = b.elevators[elevator].stops[floor]
        robot = self._in_doorway(stop.door)
        if robot is not None and robot != rider:
            return robot
        for robot, pose in sorted(self.world.robot_poses.items()):
            if (robot != rider and pose.floor == floor and robot in self.on_its_way and self.on_its_way[robot]()
                    and b.location_at(pose.x, pose.y, floor) == stop.location):
                return robot
        return None

    def _when_clear(self, elevator: str, floor: str, rider: str | None, go: Callable[[], None]) -> None:
        """`go` (the car leaves `floor`) now, or once nobody holds the car there; calls made while it is
        held wait for it to have left."""
        holder = self._holding(elevator, floor, rider)
        if holder is None:
            go()
            return
        first = elevator not in self._held
        self._held.setdefault(elevator, [])
        if first:
            self.world.emit({"kind": "world", "elevator": elevator, "floor": floor, "held_by": holder})

        def again() -> None:
            if self._holding(elevator, floor, rider) is not None:
                self.world.at(SENSE, again)
                return
            calls = self._held.pop(elevator, [])
            go()
            for call in calls:
                call()

        self.world.at(SENSE, again)

    def _close_all(self, elevator: str) -> None:
        for stop in self.world.building.elevators[elevator].stops.values():
            self.world.set_door(stop.door, False, by=elevator)

    def call(self, elevator: str, floor: str) -> Request[str]:
        request: Request[str] = Request(f"call {elevator} to {floor}")
        stops = self.world.building.elevators.get(elevator)
        if stops is None or floor not in stops.stops:
            request.fail(f"{elevator} does not stop at floor {floor}")
            return request
        if elevator in self.out_of_service:
            self.world.at(DOOR_TIME, lambda: request.fail(f"{elevator} {OUT_OF_SERVICE}"))
            return request
        if elevator in self._held:
            self._held[elevator].append(lambda: self._come(elevator, floor, request))
        else:
            self._come(elevator, floor, request)
        return request

    def _come(self, elevator: str, floor: str, request: Request[str]) -> None:
        start = max(self.world.now, self.busy_until[elevator]) - self.world.now
        travel = self._travel(elevator, floor)
        delay = start + (DOOR_TIME + travel if travel else 0.0) + DOOR_TIME
        self.busy_until[elevator] = self.world.now + delay

        def arrive() -> None:
            if self.car[elevator] != floor:
                self._close_all(elevator)
            self.car[elevator] = floor
            self._open_at(elevator, floor)
            request.finish(floor)

        def leave() -> None:
            if self.car[elevator] == floor:
                arrive()
            else:
                self._when_clear(elevator, self.car[elevator], None, arrive)

        self.world.at(delay, leave)

    def ride(self, elevator: str, floor: str, robot: str) -> Request[str]:
        request: Request[str] = Request(f"ride {elevator} to {floor}")
        e = self.world.building.elevators.get(elevator)
        here = self.car.get(elevator)
        if e is None or floor not in e.stops:
            request.fail(f"{elevator} does not stop at floor {floor}")
            return request
        pose = self.world.robot_poses[robot]
        cab = e.stops[here].location
        if pose.floor != here or self.world.building.location_at(pose.x, pose.y, pose.floor) != cab:
            request.fail(f"{robot} is not in the cab of {elevator} (at floor {here})")
            return request

        def arrive() -> None:
            if floor != here:  # to the floor it is at: the button only opens the door again
                self._carry(elevator, here, floor)
            self.car[elevator] = floor
            self._open_at(elevator, floor)
            request.finish(floor)

        def leave() -> None:
            self._close_all(elevator)
            delay = DOOR_TIME + self._travel(elevator, floor) + DOOR_TIME
            self.busy_until[elevator] = self.world.now + delay
            self.world.at(delay, arrive)

        self._when_clear(elevator, here, robot, leave)
        return request

    def _carry(self, elevator: str, source: str, target: str) -> None:
        b = self.world.building
        e = b.elevators[elevator]
        a, z = b.locations[e.stops[source].location], b.locations[e.stops[target].location]
        for robot, pose in list(self.world.robot_poses.items()):
            if pose.floor == source and b.location_at(pose.x, pose.y, source) == a.name:
                moved = Pose2D(z.centre[0] + pose.x - a.centre[0], z.centre[1] + pose.y - a.centre[1],
                               pose.theta, target)
                self.world.teleport_robot(robot, moved)
                self.world.emit({"kind": "world", "robot": robot, "elevator": elevator, "floor": target})
                if robot in self.on_carried:
                    self.on_carried[robot](elevator, source, target)


class SimElevator:
    """One robot's HAL view of the elevators."""

    def __init__(self, elevators: SimElevators, robot: str):
        self.elevators, self.robot = elevators, robot

    def call(self, elevator: str, floor: str) -> Request[str]:
        self.elevators.world.emit({"kind": "hal", "robot": self.robot, "command": "call_elevator",
                                   "elevator": elevator, "floor": floor})
        return self.elevators.call(elevator, floor)

    def ride(self, elevator: str, floor: str) -> Request[str]:
        self.elevators.world.emit({"kind": "hal", "robot": self.robot, "command": "ride_elevator",
                                   "elevator": elevator, "floor": floor})
        return self.elevators.ride(elevator, floor, self.robot)
