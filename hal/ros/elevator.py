"""Taking the elevator on a robot that cannot press buttons: ask a person (what the BWIBots did).

The question goes out on the robot's voice with kind `elevator` ("call ELEVATOR FLOOR": call it
here; "ride ELEVATOR FLOOR": take us there), and the person says yes when the door is open. After a
ride the robot side's map server is asked for the new floor's map (hal.ros.maps), then the navigator
is told the same spot of the cab on that floor (as the simulation's map multiplexer does)."""

from __future__ import annotations

from hal.interfaces import Hypothesis, Pose2D, Question, Voice
from hal.request import DONE, Request
from hal.ros.maps import RobotMap
from hal.ros.robot import RosNavigator
from world.building import Building

WAIT = 180.0  # seconds a person may take to bring the elevator and say so


class RosElevator:
    def __init__(self, voice: Voice, navigator: RosNavigator, robot_map: RobotMap, building: Building):
        self.voice, self.navigator, self.map, self.building = voice, navigator, robot_map, building
        self._pending: list[tuple[Request[list[Hypothesis]], Request[str], str, str]] = []

    def call(self, elevator: str, floor: str) -> Request[str]:
        question = Question(f"Could you please call the elevator to floor {floor} for me, and tell me when its "
                            "door is open?", kind="elevator", about=f"call {elevator} {floor}")
        return self._ask(question, "call", elevator, floor)

    def ride(self, elevator: str, floor: str) -> Request[str]:
        question = Question(f"Could you please press the button for floor {floor}, and tell me when the door "
                            "opens there?", kind="elevator", about=f"ride {elevator} {floor}")
        return self._ask(question, "ride", elevator, floor)

    def _ask(self, question: Question, action: str, elevator: str, floor: str) -> Request[str]:
        request: Request[str] = Request(f"{action} {elevator} to floor {floor}")
        if elevator not in self.building.elevators or floor not in self.building.elevators[elevator].stops:
            request.fail(f"elevator {elevator} does not stop at floor {floor}")
            return request
        self._pending.append((self.voice.ask(question, WAIT), request, action, elevator))
        return request

    def step(self) -> None:
        still = []
        for asked, request, action, elevator in self._pending:
            if asked.pending and request.pending:
                still.append((asked, request, action, elevator))
                continue
            floor = request.what.rsplit(" ", 1)[-1]
            if asked.status != DONE or not asked.result or asked.result[0].text.lower() != "yes":
                request.fail(asked.reason or f"nobody took the elevator {elevator} to floor {floor}")
            else:
                if action == "ride":
                    self._arrive(elevator, floor)
                request.finish(floor)
        self._pending = still

    def _arrive(self, elevator: str, floor: str) -> None:
        stops = self.building.elevators[elevator].stops
        here = self.navigator.pose()
        if here.floor not in stops:
            return
        a = self.building.locations[stops[here.floor].location].centre
        z = self.building.locations[stops[floor].location].centre
        self.map.change_floor(floor)
        self.navigator.change_floor(floor, Pose2D(z[0] + here.x - a[0], z[1] + here.y - a[1], here.theta, floor))
