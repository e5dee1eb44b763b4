"""Taking the elevator: call it to the robot's floor, ride it to another floor.

`call_elevator` is done from the landing, facing the elevator's door; `change_floor` from inside
the cab. Both wait on the HAL's Elevator request and observe the door that opened (and, after a
ride, the cab the robot is in on the new floor).
"""

from __future__ import annotations

from py_trees.common import Status

from hal.interfaces import OUT_OF_SERVICE
from hal.request import Request
from skills.base import Skill
from skills.ports import PortInformation
from world.building import Building
from world.facts import atom, term


class _Elevator(Skill):
    def building(self) -> Building:
        if self.context.building is None:
            raise RuntimeError(f"{self.TAG} needs the building")
        return self.context.building

    def floor(self) -> str:
        robot = self.context.require_robot(self.TAG)
        return robot.navigator.pose().floor if robot.navigator is not None else ""

    def start(self) -> Request | str:
        raise NotImplementedError

    def arrived(self, floor: str) -> None:
        raise NotImplementedError

    def initialise(self) -> None:
        self._request = self.start()

    def update(self) -> Status:
        waiting = self.awaiting(self._request)
        if waiting == Status.FAILURE and self.feedback_message.endswith(OUT_OF_SERVICE):
            # Not worth calling again: the planner takes another elevator, or says there is none.
            name = self.feedback_message[:-len(OUT_OF_SERVICE)].strip()
            self.context.observe(atom("out_of_service", term(name)))
            self.emit("elevator_out_of_service", elevator=name)
        if waiting is not None:
            return waiting
        assert not isinstance(self._request, str)
        self.arrived(str(self._request.result))
        return Status.SUCCESS


class CallElevator(_Elevator, tag="call_elevator"):
    """Call an elevator to the robot's floor (to go up or down) and wait for its door to open."""

    INPUT_PORTS = {
        "elevator": PortInformation(str, description="the elevator's name"),
        "direction": PortInformation(str, default_value="up", description="up or down"),
    }
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    @classmethod
    def check_literals(cls, literals: dict) -> dict[str, str]:
        way = literals.get("direction", "up")
        return {} if way in ("up", "down") else {"direction": f"direction is up or down, not '{way}'"}

    def start(self) -> Request | str:
        name, floor = self.get_input("elevator"), self.floor()
        elevator = self.building().elevators.get(name)
        if elevator is None or floor not in elevator.stops:
            return f"{name} does not stop at floor {floor}"
        return self.context.require_robot(self.TAG).elevator.call(name, floor)

    def arrived(self, floor: str) -> None:
        door = self.building().elevators[self.get_input("elevator")].stops[floor].door
        self.context.observe(atom("open", term(door)),
                             atom("called", term(self.get_input("elevator")), self.get_input("direction")))


class ChangeFloor(_Elevator, tag="change_floor"):
    """Ride the elevator the robot is in to the cab location `location` on another floor."""

    INPUT_PORTS = {"location": PortInformation(str, description="the cab's location on the floor to go to")}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def _stop(self) -> tuple[str, str] | None:
        target = self.get_input("location")
        for elevator in self.building().elevators.values():
            for floor, stop in elevator.stops.items():
                if stop.location == target:
                    return elevator.name, floor
        return None

    def start(self) -> Request | str:
        found = self._stop()
        if found is None:
            return f"{self.get_input('location')} is no elevator's cab"
        return self.context.require_robot(self.TAG).elevator.ride(*found)

    def arrived(self, floor: str) -> None:
        found = self._stop()
        assert found is not None
        elevator, stop = found
        door = self.building().elevators[elevator].stops[stop].door
        self.context.observe(atom("loc", term(self.get_input("location"))), atom("open", term(door)))
