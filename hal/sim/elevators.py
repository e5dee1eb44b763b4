"""Simulated elevators: a cab per shaft that travels between floors and opens its door there.

A ride carries every robot standing in the cab to the same spot in the cab of the other
floor (floors may have different map frames, as the GDC multimap's do).
"""

from __future__ import annotations

from collections.abc import Callable

from hal.interfaces import OUT_OF_SERVICE, Pose2D
from hal.request import Request
from hal.sim.world import SimWorld

DOOR_TIME, FLOOR_TIME, HOLD_OPEN = 1.5, 4.0, 30.0


class SimElevators:
    """All shafts of the building; the HAL `Elevator` of each robot talks to this."""

    def __init__(self, world: SimWorld):
        self.world = world
        self.car = {name: next(iter(e.stops)) for name, e in world.building.elevators.items()}
        self.busy_until = {name: 0.0 for name in self.car}
        self._closing: dict[str, int] = {name: 0 for name in self.car}
        self.out_of_service: set[str] = set()  # a fault (hal/sim/faults.py): calls fail
        self.on_carried: dict[str, Callable[[str, str, str], None]] = {}  # robot -> (elevator, from, to)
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
            if self._closing[elevator] == ticket:
                self.world.set_door(door, False, by=elevator)

        self.world.at(HOLD_OPEN, close)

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

        self.world.at(delay, arrive)
        return request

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
        self._close_all(elevator)
        delay = DOOR_TIME + self._travel(elevator, floor) + DOOR_TIME
        self.busy_until[elevator] = self.world.now + delay

        def arrive() -> None:
            self._carry(elevator, here, floor)
            self.car[elevator] = floor
            self._open_at(elevator, floor)
            request.finish(floor)

        self.world.at(delay, arrive)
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
