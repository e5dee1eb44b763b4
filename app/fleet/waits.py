"""What robots sharing one building lose to each other, measured from the simulator's truth (a
measurement, not something a robot knows), through the shared world's hooks (app.fleet.sim):

- `waiting`: per robot, seconds busy with a task while its way was blocked with another robot
  within NEAR metres, or stepping aside for another (giving way);
- `elevator_queue`: per robot, seconds its elevator calls and rides waited for others: a call
  waits for the car to finish what it was doing (`busy_until` when it is called); a ride waits for
  the cab's door to be clear (the time from the ride's order to being carried, beyond the doors'
  and the travel's own time).
"""

from __future__ import annotations

import math
from collections import defaultdict

from app.fleet.giving_way import NEAR
from app.fleet.sim import DT, FleetSim
from hal.sim.elevators import DOOR_TIME, FLOOR_TIME


class Waits:
    """Attached to `world` (its hooks) from now on."""

    def __init__(self, world: FleetSim):
        self.world = world
        self.waiting: dict[str, float] = defaultdict(float)
        self.elevator_queue: dict[str, float] = defaultdict(float)
        self.elevator_calls = 0
        self._rides: dict[str, tuple[float, str, str]] = {}  # robot -> (ordered at, elevator, to floor)
        world.after_tick.append(self._tick)
        world.listeners.append(self._event)

    def _tick(self) -> None:
        world = self.world
        truth = world.backend.world.robot_poses
        for name, agent in world.agents.items():
            if not agent.busy:
                continue
            here = truth[name]
            crowded = any(other != name and there.floor == here.floor
                          and math.hypot(there.x - here.x, there.y - here.y) <= NEAR for other, there in truth.items())
            if (world.robots[name].navigator.blocked and crowded) or world.making_room.away(name, world.now):
                self.waiting[name] += DT

    def _event(self, event: dict) -> None:
        backend = self.world.backend
        now, robot, elevator = backend.world.now, event.get("robot"), event.get("elevator")
        if robot is None or elevator is None:
            return
        if event.get("command") == "call_elevator":
            self.elevator_calls += 1
            self.elevator_queue[robot] += max(0.0, backend.elevators.busy_until[elevator] - now)
        elif event.get("command") == "ride_elevator":
            self._rides[robot] = (now, elevator, backend.elevators.car[elevator])
        elif event.get("kind") == "world" and robot in self._rides:
            ordered, name, source = self._rides.pop(robot)
            stops = list(backend.world.building.elevators[name].stops)
            own = 2 * DOOR_TIME + abs(stops.index(event["floor"]) - stops.index(source)) * FLOOR_TIME
            self.elevator_queue[robot] += max(0.0, now - ordered - own)
