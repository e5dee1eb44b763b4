"""The simulation backend: a `SimWorld` with robots in it, each with its own HAL devices."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

from hal.interfaces import DoorSensor, Pose2D
from hal.nav.navigator import Navigator
from hal.sim.arm import SimArm
from hal.sim.base import SimBase
from hal.sim.battery import SimBattery
from hal.sim.elevators import SimElevator, SimElevators
from hal.sim.faults import FaultInjector
from hal.sim.interaction import SimScreen, SimVoice
from hal.sim.scans import scan_all
from hal.sim.sensors import SimCamera, SimLidar
from hal.sim.skeletons import SimSkeletons
from hal.sim.world import SimConfig, SimWorld
from world.building import Building

Emit = Callable[[dict[str, Any]], None]


class HeldEvents:
    """A robot's events, held while the robots' navigation steps in threads and let out afterwards
    in the robots' order: the trace is the same whichever thread finished first."""

    def __init__(self, emit: Emit):
        self._emit, self.held, self._kept = emit, False, []

    def emit(self, event: dict[str, Any]) -> None:
        if self.held:
            self._kept.append(event)
        else:
            self._emit(event)

    def release(self) -> None:
        self.held = False
        kept, self._kept = self._kept, []
        for event in kept:
            self._emit(event)


class SimRobot:
    """One simulated robot's HAL: base, lidar, camera, arm, voice, screen, elevator. Its door sensor is
    perception's (perception.doors), from the lidar, as on a real robot: the app attaches it."""

    def __init__(self, world: SimWorld, elevators: SimElevators, name: str, start: Pose2D):
        self.name = name
        self.world = world
        world.add_robot(name, start)
        self.events = HeldEvents(world.emit)  # what its base and navigation emit
        self.base = SimBase(name, lambda: world.robot_poses[name], lambda pose: world.move_robot(name, pose),
                            self.events.emit, world.spawn_rng())
        self.lidar = SimLidar(world, name)
        self.camera = SimCamera(world, name)
        self.skeletons = SimSkeletons(world, name)
        self.arm = SimArm(world, name)
        self.voice = SimVoice(world, name)
        self.screen = SimScreen(world, name)
        self.doors: DoorSensor | None = None
        self.elevator = SimElevator(elevators, name)
        self.battery = SimBattery(world.building, world.config.battery)
        # Navigation from the robot's own sensing; it is told the start pose, as an operator would.
        self.navigator = Navigator(name, self.base, self.lidar, world.building, world.robot_poses[name],
                                   self.events.emit, world.spawn_rng(), world.config.navigation)
        elevators.on_carried[name] = self._rode
        elevators.on_its_way[name] = self._on_its_way

    def _on_its_way(self) -> bool:
        """Whether its navigation has a goal (a car it is inside waits for it: hal/sim/elevators.py)."""
        return self.navigator.request is not None and self.navigator.request.pending

    def _rode(self, elevator: str, source: str, target: str) -> None:
        """After a ride: the same spot in the other floor's cab, by the robot's own estimate."""
        b = self.world.building
        stops = b.elevators[elevator].stops
        a, z = b.locations[stops[source].location].centre, b.locations[stops[target].location].centre
        here = self.navigator.pose()
        self.navigator.change_floor(target, Pose2D(z[0] + here.x - a[0], z[1] + here.y - a[1], here.theta, target))

    def stop(self) -> None:
        self.base.stop()
        if self.navigator is not None:
            self.navigator.cancel()


class SimBackend:
    """The `sim` backend: steps the world, the robots' bases, and their lidars in one ray batch."""

    def __init__(self, building: Building, robots: list[tuple[str, Pose2D]], seed: int, emit: Emit,
                 config: SimConfig | None = None):
        self.world = SimWorld(building, seed, emit, config)
        self.elevators = SimElevators(self.world)
        self.robots = [SimRobot(self.world, self.elevators, name, pose) for name, pose in robots]
        # Each robot's navigation reads only its own sensing and the floors' shared, read-only maps, and
        # its compiled parts let go of the GIL: with several robots, it steps in threads.
        self._threads = max(min(self.world.config.navigation_threads or len(os.sched_getaffinity(0)),
                                len(self.robots)), 1)
        self._pool = ThreadPoolExecutor(self._threads, thread_name_prefix="navigation") if self._threads > 1 else None
        if self.world.config.gui:
            self.world.look_at(robots[0][1] if robots else None)
        self._scan_all()
        self.keyboard = self.world.keyboard
        self.faults = FaultInjector(self, list(self.world.config.faults))

    def people(self) -> dict[str, tuple[float, float, str]]:
        """Where each simulated person really is: x, y, floor."""
        return {name: (p.x, p.y, p.floor) for name, p in self.world.people.items()}

    def step(self, dt: float) -> None:
        self.world.step(dt)
        for robot in self.robots:
            robot.base.step(dt)
            robot.battery.step(self.world.robot_poses[robot.name], dt)
        self._scan_all()
        self._navigate(dt)

    def _navigate(self, dt: float) -> None:
        if self._pool is None:
            for robot in self.robots:
                robot.navigator.step(dt)
            return
        for robot in self.robots:
            robot.events.held = True
        # Each thread takes the next robot as it comes free: a robot that searches a whole floor does
        # not leave the other threads idle behind a fixed share.
        queue, lock = iter(self.robots), threading.Lock()

        def work() -> None:
            while True:
                with lock:
                    robot = next(queue, None)
                if robot is None:
                    return
                robot.navigator.step(dt)

        try:
            for _ in self._pool.map(lambda _: work(), range(self._threads)):
                pass
        finally:
            for robot in self.robots:
                robot.events.release()

    def _scan_all(self) -> None:
        scan_all(self.world, [robot.lidar for robot in self.robots], self._pool, self._threads)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
        for robot in self.robots:
            robot.arm.close()
            robot.skeletons.close()
        self.world.close()


class OneRobot:
    """One robot of a shared `SimBackend`, as a backend of its own: a fleet member's mission sees its
    robot only, and never steps or closes the world, which the fleet steps once for all robots and
    which outlives each mission (`bwi fleet sim`)."""

    def __init__(self, shared: SimBackend, name: str):
        self.shared = shared
        self.robots = [r for r in shared.robots if r.name == name]
        if not self.robots:
            raise KeyError(f"no robot {name} in the shared world")
        self.keyboard = None

    def step(self, dt: float) -> None:
        """Nothing: the fleet has stepped the world for this tick."""

    def people(self) -> dict[str, tuple[float, float, str]]:
        return self.shared.people()

    def close(self) -> None:
        """Nothing: the world goes on after this robot's mission."""
