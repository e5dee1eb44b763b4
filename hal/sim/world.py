"""The simulated world: one pybullet client (DIRECT; GUI on request) holding a building's walls,
door leaves, people and robots, stepped at a fixed dt on the injected clock.

This is ground truth. Robots see it only through their HAL devices (`hal.sim.robot`): the
base's drifting odometry, lidar returns, camera images, doors in sight, people's answers.
"""

from __future__ import annotations

import bisect
import heapq
import itertools
import math
import os
import sys
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pybullet

from hal.clock import Pacer
from hal.interfaces import Pose2D
from hal.keyboard import Keyboard
from hal.nav.floor_maps import NavigationConfig
from hal.robot_description import RobotDescription
from hal.sim import bodies
from hal.sim.humans.director import ActivityConfig, Director
from hal.sim.people import PeopleConfig, Responder, SimPerson, hurry, misplace
from hal.sim.raycast import WALL_GROUP, clearances
from hal.sim.walls import boundary_segments, build_walls
from world.building import Building

Emit = Callable[[dict[str, Any]], None]
MAX_RAYS_PER_BATCH = 16383  # pybullet fails on larger batches
# pybullet casts only the rays that meet a body the compiled caster leaves to it (door leaves), a few
# hundred a tick: one thread. More only got in the way of whatever else the cores run (a sweep's other
# workers, the suite): 6 delivery runs beside a busy core took a median 3.6-3.9 s with one, 4.1-4.2 s with two.
RAY_THREADS = 1


class SimulationError(RuntimeError):
    """The simulation cannot start as asked (e.g. a window without a display)."""


@dataclass
class SimConfig:
    """Everything about the simulation that is not the building."""

    lidar_rays: int = 360
    lidar_range: float = 20.0
    lidar_rate: float = 10.0
    lidar_noise: float = 0.01  # metres, standard deviation
    camera_size: tuple[int, int] = (160, 120)
    camera_fov: float = 60.0  # degrees, vertical
    people: PeopleConfig = field(default_factory=PeopleConfig)
    gui: bool = False
    # How this run's world differs from the building's defaults (a mission's `world:` section):
    doors: dict[str, bool] = field(default_factory=dict)  # door -> open
    people_at: dict[str, str] = field(default_factory=dict)  # person -> the location they start in
    battery: float = 100.0  # percent, each robot's at the start
    faults: list = field(default_factory=list)  # hal.sim.faults.Fault: what goes wrong, and when
    navigation: NavigationConfig = field(default_factory=NavigationConfig)  # each robot's navigation stack
    navigation_threads: int = 0  # threads the robots' navigation steps in (0: one per core this process may use)
    activities: ActivityConfig = field(default_factory=ActivityConfig)  # people doing things near the robot
    robot: RobotDescription = field(default_factory=RobotDescription)  # where its lidar and camera are mounted

    @property
    def lidar_height(self) -> float:
        """Metres above the floor of the lidar's plane (the robot description's)."""
        return self.robot.laser.z


def _spans(levels: list[float], z0: float, z1: float) -> bool:
    """Whether some level of `levels` (ascending) is within [z0, z1]: the first not below z0 is not above z1."""
    i = bisect.bisect_left(levels, z0)
    return i < len(levels) and levels[i] <= z1


class SimWorld:
    """The simulation backend's world. `SimBackend` (hal.sim.robot) puts robots in it."""

    def __init__(self, building: Building, seed: int, emit: Emit, config: SimConfig | None = None):
        self.building = building
        self.config = config or SimConfig()
        self.emit = emit
        self.now = 0.0
        self._seeds = np.random.SeedSequence(seed)
        self.rng = self.spawn_rng()
        if self.config.gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # pybullet's GUI ends the whole process when it finds no X server: say so instead.
            raise SimulationError("--gui needs a display (DISPLAY is not set); run without --gui")
        self.client = pybullet.connect(pybullet.GUI if self.config.gui else pybullet.DIRECT)
        self._events: list[tuple[float, int, Callable[[], None]]] = []
        self._pacer: Pacer | None = None  # --gui: held to real time from when the window was first shown
        self._paced_from = 0.0
        self._order = itertools.count()
        self.wall_bodies: dict[str, list[int]] = {}
        self.clear: dict[str, np.ndarray] = {}  # whole cells from each cell to the nearest solid one (0: solid)
        self._walls: set[int] | None = None
        # The bodies that are not walls, for the count of bodies they were listed at: bodies are added
        # (a robot, an object), never removed, so the same count is the same list.
        self._others: tuple[int, list[int]] = (-1, [])
        self._shapes: dict[int, tuple[float, float] | None] = {}  # capsules' (half straight part, radius)
        self._joints: dict[int, int] = {}  # each capsule's number of links (a person's head: one)
        # A door leaf's bounding circle and capsule, open and closed, at each lidar height (None: it spans none)
        self._leaf_met: dict[tuple[int, bool, float], Any] = {}
        self._levels: dict[float, list[float]] = {}  # a height above each floor -> the planes it is at
        self._people_at: dict[int, tuple[str, float, float, float]] = {}  # each person's body: where it was put
        # A person's or robot's bounding circle and capsule at a lidar height, and where it stood when they
        # were found: a body the world put in the same place again spans the same (bodies_at, every tick)
        self._placed_met: dict[tuple[int, float], tuple[Any, Any]] = {}
        self._robot_of: dict[int, str] = {}  # each robot's body: the robot
        # Floors stand side by side in the simulation (and at their elevations), so a window
        # looking down on one floor is not blocked by the floors above it.
        self.origins: dict[str, tuple[float, float, float]] = {}
        shift = 0.0
        for name, floor in building.floors.items():
            self.origins[name] = (shift - floor.grid.origin[0], 0.0, floor.elevation)
            shift += floor.grid.size_m[0] + 10.0
        for name, floor in building.floors.items():
            grid = floor.grid
            dx, dy, dz = self.origins[name]
            outline = boundary_segments(grid, grid.cells >= 50)
            self.wall_bodies[name] = build_walls(self.client, outline, (dx, dy, dz))
            for body in self.wall_bodies[name]:
                pybullet.setCollisionFilterGroupMask(body, -1, WALL_GROUP, 0xFFFF, physicsClientId=self.client)
            self.clear[name] = clearances(grid.cells >= 50)  # solid: the cells the wall faces enclose
            w, h = grid.size_m
            bodies.floor_plate(self.client, (dx + grid.origin[0] + w / 2, dy + grid.origin[1] + h / 2),
                               (w / 2, h / 2), dz)
        self.door_open: dict[str, bool] = {}
        self.jammed: set[str] = set()  # doors no one can open (a fault, hal/sim/faults.py)
        self.leaving: list[str] = []  # who walks away when next asked ('': whoever is; a fault)
        self.door_bodies: dict[str, int] = {}
        for door in building.doors.values():
            self.door_open[door.name] = self.config.doors.get(door.name, door.open_by_default)
            self.door_bodies[door.name] = bodies.door_leaf(self.client, max(door.width - 0.02, 0.1))
            self._place_door(door.name)
        self._leaves = {body: name for name, body in self.door_bodies.items()}  # a leaf's door
        chance = self.config.people.misplaced
        wherever = misplace(building, chance, self.spawn_rng()) if chance > 0 else {}
        wherever.update(self.config.people_at)
        placed = {n: replace(p, location=wherever.get(n, p.location)) for n, p in building.people.items()}
        if wherever:
            self.emit({"kind": "world", "people_at": dict(sorted(wherever.items()))})
        self.people = {name: SimPerson(p, building, bodies.person_body(self.client)) for name, p in placed.items()}
        if self.config.people.non_yielding > 0:  # drawn apart: a run without them draws the same as before
            fast = hurry(self.people, self.config.people.non_yielding, self.named_rng("non_yielding"))
            self.emit({"kind": "world", "non_yielding": fast})
        self.responder = Responder(building, self.config.people, self.spawn_rng())
        self.keyboard: Keyboard | None = None  # --interactive: the person here answers for everyone asked
        if self.config.people.interactive:
            self.keyboard = Keyboard()
            self.keyboard.read_terminal()
        self.robot_bodies: dict[str, int] = {}
        self.robot_poses: dict[str, Pose2D] = {}
        self.touched: dict[str, str] = {}  # what each robot last pressed into and was held back by
        self._place_people()
        activities = self.config.activities
        self.director = Director(self, activities, self.named_rng("activities")) if activities.active else None

    def to_sim(self, floor: str, x: float, y: float, z: float = 0.0) -> list[float]:
        """A point of a floor's map frame (z above that floor) in the simulation's frame."""
        dx, dy, dz = self.origins[floor]
        return [x + dx, y + dy, z + dz]

    def spawn_rng(self) -> np.random.Generator:
        """An independent generator for one part of the world, in a fixed order: deterministic runs."""
        return np.random.default_rng(self._seeds.spawn(1)[0])

    def named_rng(self, name: str) -> np.random.Generator:
        """An independent generator for a part named `name`, outside the fixed order: a part added
        later does not change what the others draw."""
        key = (2**31 + zlib.crc32(name.encode()),)
        return np.random.default_rng(np.random.SeedSequence(self._seeds.entropy, spawn_key=key))

    # -- time ----------------------------------------------------------------------------

    def at(self, delay: float, action: Callable[[], None]) -> None:
        """Run `action` `delay` seconds from now (during a later step)."""
        heapq.heappush(self._events, (self.now + delay, next(self._order), action))

    def step(self, dt: float) -> None:
        self.now += dt
        if self.config.gui:
            self._keep_pace()
        while self._events and self._events[0][0] <= self.now + 1e-9:
            _, _, action = heapq.heappop(self._events)
            action()
        for person in self.people.values():
            person.step(dt, self.now, self.room_from_robots)
        self._place_people()
        if self.director is not None:
            self.director.step(dt)

    def look_at(self, pose: Pose2D | None) -> None:
        """Point the window's camera at `pose` (or the first floor's middle) from above."""
        pybullet.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0, physicsClientId=self.client)
        if pose is None:
            floor = next(iter(self.building.floors.values()))
            w, h = floor.grid.size_m
            pose = Pose2D(floor.grid.origin[0] + w / 2, floor.grid.origin[1] + h / 2, 0.0, floor.name)
        pybullet.resetDebugVisualizerCamera(14.0, 0.0, -65.0, self.to_sim(pose.floor, pose.x, pose.y),
                                            physicsClientId=self.client)

    def _keep_pace(self) -> None:
        """With the window open, a person is watching: hold simulated time to the wall clock.
        This changes only how fast the run goes, never what happens in it."""
        if self._pacer is None:
            self._pacer, self._paced_from = Pacer(1.0), self.now
        self._pacer.wait(self.now - self._paced_from)

    # -- doors ---------------------------------------------------------------------------

    def set_door(self, name: str, is_open: bool, by: str = "") -> None:
        if self.door_open[name] != is_open:
            self.door_open[name] = is_open
            self._place_door(name)
            event = {"kind": "world", "door": name, "open": is_open}
            if by:
                event["by"] = by
            self.emit(event)

    def _place_door(self, name: str) -> None:
        door = self.building.doors[name]
        body = self.door_bodies[name]
        if self.door_open[name]:
            bodies.place(self.client, body, 0, 0, bodies.PARKED)
            return
        (x1, y1), (x2, y2) = door.corners
        at = self.to_sim(door.floor, (x1 + x2) / 2, (y1 + y2) / 2, bodies.DOOR_HEIGHT / 2)
        bodies.place(self.client, body, *at, math.atan2(y2 - y1, x2 - x1))

    # -- people --------------------------------------------------------------------------

    def _place_people(self) -> None:
        for p in self.people.values():
            at = (p.floor, p.x, p.y, p.heading)
            if self._people_at.get(p.body) != at:  # someone standing still stays where pybullet has them
                self._people_at[p.body] = at
                bodies.place(self.client, p.body, *self.to_sim(p.floor, p.x, p.y, bodies.PERSON_HEIGHT / 2), p.heading)

    def room_from_robots(self, x: float, y: float, floor: str) -> float:
        """Metres between a person standing at (x, y) and the nearest robot on `floor`, less a hand's
        breadth (negative: they would touch)."""
        reach = bodies.ROBOT_RADIUS + bodies.PERSON_RADIUS + 0.05
        return min((math.hypot(p.x - x, p.y - y) - reach for p in self.robot_poses.values() if p.floor == floor),
                   default=math.inf)

    def person_location(self, name: str) -> str | None:
        p = self.people[name]
        return self.building.location_at(p.x, p.y, p.floor)

    # -- robots --------------------------------------------------------------------------

    def add_robot(self, name: str, pose: Pose2D) -> Pose2D:
        if pose.floor not in self.building.floors:
            pose = Pose2D(pose.x, pose.y, pose.theta, next(iter(self.building.floors)))
        self.robot_bodies[name] = bodies.robot_body(self.client)
        self._robot_of[self.robot_bodies[name]] = name
        self.robot_poses[name] = pose
        self._place_robot(name, pose)
        return pose

    def _place_robot(self, name: str, pose: Pose2D) -> None:
        at = self.to_sim(pose.floor, pose.x, pose.y, bodies.ROBOT_HEIGHT / 2 + 0.01)
        bodies.place(self.client, self.robot_bodies[name], *at, pose.theta)

    def move_robot(self, name: str, pose: Pose2D) -> bool:
        """Put robot `name` at `pose` if its cylinder touches nothing there; report whether it moved."""
        body = self.robot_bodies[name]
        self._place_robot(name, pose)
        r = bodies.ROBOT_RADIUS + 0.01
        x, y, z = self.to_sim(pose.floor, pose.x, pose.y)
        near = pybullet.getOverlappingObjects([x - r, y - r, z + 0.02], [x + r, y + r, z + 1.0],
                                              physicsClientId=self.client) or []
        after, other = self._penetration(body, near)
        if after < -1e-3:
            self._place_robot(name, self.robot_poses[name])
            before, _ = self._penetration(body, near)
            if after < before - 1e-4:
                self.touched[name] = self._what(other)
                return False  # it would press further into something: it stays where it was
            self._place_robot(name, pose)  # no deeper than it already was: its way out
        self.robot_poses[name] = pose
        return True

    def _penetration(self, body: int, near: list) -> tuple[float, int]:
        """How deep `body` overlaps anything near it (negative metres; 0 when it touches nothing), and
        the body it overlaps most (-1: none). pybullet also reports pairs within its collision margin,
        at positive distances."""
        deepest, deepest_body = 0.0, -1
        for other, _ in near:
            if other != body:
                for point in pybullet.getClosestPoints(body, other, 0.0, physicsClientId=self.client):
                    if point[8] < deepest:
                        deepest, deepest_body = point[8], other
        return deepest, deepest_body

    def _what(self, body: int) -> str:
        """A body's name in the building: 'wall', 'door d3_414b1', 'person alice', 'robot r2', 'actor'."""
        names = {**{b: f"door {d}" for d, b in self.door_bodies.items()},
                 **{p.body: f"person {n}" for n, p in self.people.items()},
                 **{b: f"robot {r}" for r, b in self.robot_bodies.items()}}
        if self.director is not None and body == self.director.capsule:
            return f"actor ({self.director.actor.kind})" if self.director.actor is not None else "actor"
        return names.get(body, "wall" if any(body in w for w in self.wall_bodies.values()) else "something")

    def teleport_robot(self, name: str, pose: Pose2D) -> None:
        self.robot_poses[name] = pose
        self._place_robot(name, pose)

    # -- sensing -------------------------------------------------------------------------

    def cast_rays(self, starts: np.ndarray, ends: np.ndarray, mask: int = -1) -> np.ndarray:
        """Hit fraction of each ray (1.0: no hit) among the bodies whose group is in `mask` (-1: all,
        walls too), in batches pybullet accepts."""
        out = np.ones(len(starts))
        for i in range(0, len(starts), MAX_RAYS_PER_BATCH):
            hits = pybullet.rayTestBatch(starts[i:i + MAX_RAYS_PER_BATCH], ends[i:i + MAX_RAYS_PER_BATCH],
                                         numThreads=RAY_THREADS, collisionFilterMask=mask,
                                         physicsClientId=self.client)
            out[i:i + len(hits)] = [h[2] if h[0] >= 0 else 1.0 for h in hits]
        return out

    def bodies_at(self, height: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every body but the walls whose extent spans `height` above some floor (robots, people,
        closed doors, whatever else was put in the world): a bounding circle of each (x, y, radius, in
        the simulation's frame), their ids, and for each one that meets those planes as an upright
        capsule alone (robots, people) its (centre z, half its straight part, radius), else NaNs."""
        levels = self._levels.get(height)
        if levels is None:
            levels = sorted({floor.elevation + height for floor in self.building.floors.values()})
            self._levels[height] = levels
        circles, ids, capsules = [], [], []
        for body in self._not_walls():
            door = self._leaves.get(body)
            if door is None:
                placed = self._placed(body)
                key = (body, height)
                last = self._placed_met.get(key)
                if placed is not None and last is not None and last[0] == placed:
                    found = last[1]
                else:
                    found = self._met(body, pybullet.getAABB(body, physicsClientId=self.client), levels)
                    if placed is not None:
                        self._placed_met[key] = (placed, found)
            else:  # a door leaf is where `_place_door` put it: parked when open, in its doorway when closed
                key = (body, self.door_open[door], height)
                if key not in self._leaf_met:
                    self._leaf_met[key] = self._met(body, pybullet.getAABB(body, physicsClientId=self.client), levels)
                found = self._leaf_met[key]
            if found is not None:
                circles.append(found[0])
                ids.append(body)
                capsules.append(found[1])
        return (np.array(circles, dtype=np.float64).reshape(-1, 3), np.array(ids, dtype=np.int64),
                np.array(capsules, dtype=np.float64).reshape(-1, 3))

    def _placed(self, body: int) -> Any:
        """Where the world last put `body` if it is a person's or a robot's (only the world places them, and
        upright), else None: a body placed anew at the same spot spans the same space."""
        if body in self._people_at:
            return self._people_at[body]
        robot = self._robot_of.get(body)
        return None if robot is None else self.robot_poses[robot]

    def _met(self, body: int, box: Any, levels: list[float]) -> tuple[tuple[float, float, float],
                                                                      tuple[float, float, float]] | None:
        """A body's bounding circle and capsule (as `bodies_at` gives them) if its box `box` spans a level."""
        (x0, y0, z0), (x1, y1, z1) = box
        if not _spans(levels, z0, z1):
            return None
        return ((x0 + x1) / 2, (y0 + y1) / 2, math.hypot(x1 - x0, y1 - y0) / 2), self._capsule(body, levels)

    def _not_walls(self) -> list[int]:
        """Every body of the world but the walls, in pybullet's order."""
        count = pybullet.getNumBodies(physicsClientId=self.client)
        if self._others[0] != count:
            if self._walls is None:
                self._walls = {body for ids in self.wall_bodies.values() for body in ids}
            bodies = (pybullet.getBodyUniqueId(i, physicsClientId=self.client) for i in range(count))
            self._others = (count, [body for body in bodies if body not in self._walls])
        return self._others[1]

    def _capsule(self, body: int, levels: list[float]) -> tuple[float, float, float]:
        """(centre z, half straight part, radius) of a body that is one upright capsule where the
        lidar planes cut it (its links, like a person's head, miss them), else NaNs."""
        if body not in self._shapes:
            shape = pybullet.getCollisionShapeData(body, -1, physicsClientId=self.client)
            alone = len(shape) == 1 and shape[0][2] == pybullet.GEOM_CAPSULE and shape[0][5] == (0.0, 0.0, 0.0)
            self._shapes[body] = (shape[0][3][0] / 2, shape[0][3][1]) if alone else None
        shape = self._shapes[body]
        if shape is None:
            return (math.nan,) * 3
        (_, _, z), (qx, qy, _, _) = pybullet.getBasePositionAndOrientation(body, physicsClientId=self.client)
        if abs(qx) > 1e-9 or abs(qy) > 1e-9:
            return (math.nan,) * 3  # tipped over: pybullet knows its shape better
        if body not in self._joints:
            self._joints[body] = pybullet.getNumJoints(body, physicsClientId=self.client)
        for link in range(self._joints[body]):
            (_, _, z0), (_, _, z1) = pybullet.getAABB(body, link, physicsClientId=self.client)
            if _spans(levels, z0, z1):
                return (math.nan,) * 3
        return z, shape[0], shape[1]

    def level_rays(self, floor: str, starts: np.ndarray, directions: np.ndarray, reach: float | np.ndarray,
                   height: float) -> tuple[np.ndarray, np.ndarray]:
        """Rays from map points `starts` of `floor` along unit `directions`, `reach` metres long (one
        length, or one per ray), `height` above the floor: their starts and ends in the simulation's
        frame, for `cast_rays`."""
        dx, dy, dz = self.origins[floor]
        begin = np.empty((len(starts), 3))
        begin[:, 0], begin[:, 1], begin[:, 2] = starts[:, 0] + dx, starts[:, 1] + dy, dz + height
        end = begin.copy()
        reach = np.asarray(reach, dtype=np.float64)
        end[:, :2] += directions * (reach[:, None] if reach.ndim else reach)
        return begin, end

    def close(self) -> None:
        if self.director is not None:
            self.director.close()
        if pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)
