"""Did a robot drive into anything? Ground truth, watched tick by tick, for tests and the soak bench.

Two measures, both from the simulation's truth rather than from what the robots believe:

- touches: each time a robot's base pressed into something (a wall, a closed door, a person,
  another robot) and was held back by the world, as a bumper would stop it;
- the closest each robot came to a wall (centre to the nearest solid map cell, less its radius)
  and to a person (body to body: the walkers and a scene's actor).

A robot closer to a wall than one map cell, or to a person than 1 cm, counts as a collision too:
the world lets a body rest against another, never inside it, so either means something is wrong.

What is measured is the robot's own avoidance. People who do not yield (world: non_yielding) walk
into a robot as well: a contact with a person that begins in a tick where the robot did not move
towards them (it stood still, or drew away) is not the robot's doing. It is counted apart, once per
contact, as `struck_while_stopped` (with its time in `where`), and neither it nor the bumps and
overlap ticks with that person until they part count as collisions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hal.interfaces import Pose2D
from hal.sim import bodies
from hal.sim.robot import SimBackend


@dataclass
class Safety:
    touches: int = 0
    overlaps: int = 0  # ticks where a robot was inside a wall's cell margin or a person's body
    wall_m: float = math.inf  # the closest to a wall, metres of free space left between them
    person_m: float = math.inf  # the closest to a person, body to body
    struck_while_stopped: int = 0  # contacts a person began with a robot that was not moving towards them
    where: list[tuple[float, str, str]] = field(default_factory=list)  # (time, robot, what) of each

    @property
    def collisions(self) -> int:
        return self.touches + self.overlaps


class SafetyWatch:
    """Call `step()` after every tick of `backend`."""

    def __init__(self, backend: SimBackend):
        self.backend, self.world = backend, backend.world
        self.safety = Safety()
        self._bumped = {r.name: False for r in backend.robots}
        self._last = {r.name: self.world.robot_poses[r.name] for r in backend.robots}
        self._in_touch: dict[str, dict[str, bool]] = {r.name: {} for r in backend.robots}  # person -> struck?
        self._where: dict[str, tuple[float, float]] = {}  # the people on the floor of the robot last looked at

    def step(self) -> None:
        s, world = self.safety, self.world
        for robot in self.backend.robots:
            pose, last = world.robot_poses[robot.name], self._last[robot.name]
            self._last[robot.name] = pose
            struck = self._contacts(robot.name, pose, last)
            if robot.base.bumped and not self._bumped[robot.name]:
                what = world.touched.get(robot.name, "something")
                if not struck.get("actor" if what.startswith("actor") else what.removeprefix("person "), False):
                    s.touches += 1
                    s.where.append((round(world.now, 2), robot.name, f"touched {what}"))
            self._bumped[robot.name] = robot.base.bumped
            grid = world.building.floors[pose.floor].grid
            row, col = grid.cell_of(pose.x, pose.y)
            cells = int(world.clear[pose.floor][row, col]) if 0 <= row < grid.rows and 0 <= col < grid.cols else 0
            wall = cells * grid.resolution - bodies.ROBOT_RADIUS
            near = [(gap, name) for name, gap in self._gaps(pose).items()]
            person = min((gap for gap, _ in near), default=math.inf)
            s.wall_m, s.person_m = min(s.wall_m, wall), min(s.person_m, person)
            inside = [name for gap, name in near if gap < -0.01 and not struck.get(name, False)]
            if wall < -grid.resolution or inside:
                s.overlaps += 1
                s.where.append((round(world.now, 2), robot.name, "in a wall" if wall < -grid.resolution
                                else "in a person"))

    def _contacts(self, robot: str, pose: Pose2D, last: Pose2D) -> dict[str, bool]:
        """The people touching `robot` now (within 1 cm), each with whether they struck it: their contact
        began in a tick where the robot did not move towards them (by 1 mm or more)."""
        touching, before = {}, self._in_touch[robot]
        for name, gap in self._gaps(pose).items():
            if gap >= 0.01:
                continue
            if name in before:
                touching[name] = before[name]
                continue
            x, y = self._where[name]
            away = math.hypot(x - last.x, y - last.y)
            toward = (away - math.hypot(x - pose.x, y - pose.y)) if last.floor == pose.floor else 0.0
            touching[name] = toward < 1e-3
            if touching[name]:
                self.safety.struck_while_stopped += 1
                self.safety.where.append((round(self.world.now, 2), robot, f"struck by {name} while stopped"))
        self._in_touch[robot] = touching
        return touching

    def _gaps(self, pose: Pose2D) -> dict[str, float]:
        """Body to body, metres between the robot at `pose` and each person on its floor."""
        self._where = self._people(pose.floor)
        return {name: math.hypot(x - pose.x, y - pose.y) - bodies.ROBOT_RADIUS - bodies.PERSON_RADIUS
                for name, (x, y) in self._where.items()}

    def _people(self, floor: str) -> dict[str, tuple[float, float]]:
        """Where everyone with a body is on `floor`: the walkers and a scene's actor."""
        at = {name: (p.x, p.y) for name, p in self.world.people.items() if p.floor == floor}
        director = self.world.director
        if director is not None and director.actor is not None and director.floor == floor:
            at["actor"] = (director.actor.x, director.actor.y)
        return at
