"""Did a robot drive into anything? Ground truth, watched tick by tick, for tests and the soak bench.

Two measures, both from the simulation's truth rather than from what the robots believe:

- touches: each time a robot's base pressed into something (a wall, a closed door, a person,
  another robot) and was held back by the world, as a bumper would stop it;
- the closest each robot came to a wall (centre to the nearest solid map cell, less its radius)
  and to a person (body to body: the walkers and a scene's actor).

A robot closer to a wall than one map cell, or to a person than 1 cm, counts as a collision too:
the world lets a body rest against another, never inside it, so either means something is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hal.sim import bodies
from hal.sim.robot import SimBackend


@dataclass
class Safety:
    touches: int = 0
    overlaps: int = 0  # ticks where a robot was inside a wall's cell margin or a person's body
    wall_m: float = math.inf  # the closest to a wall, metres of free space left between them
    person_m: float = math.inf  # the closest to a person, body to body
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

    def step(self) -> None:
        s, world = self.safety, self.world
        for robot in self.backend.robots:
            pose = world.robot_poses[robot.name]
            if robot.base.bumped and not self._bumped[robot.name]:
                s.touches += 1
                what = world.touched.get(robot.name, "something")
                s.where.append((round(world.now, 2), robot.name, f"touched {what}"))
            self._bumped[robot.name] = robot.base.bumped
            grid = world.building.floors[pose.floor].grid
            row, col = grid.cell_of(pose.x, pose.y)
            cells = int(world.clear[pose.floor][row, col]) if 0 <= row < grid.rows and 0 <= col < grid.cols else 0
            wall = cells * grid.resolution - bodies.ROBOT_RADIUS
            person = min((math.hypot(x - pose.x, y - pose.y) - bodies.ROBOT_RADIUS - bodies.PERSON_RADIUS
                          for x, y in self._people(pose.floor)), default=math.inf)
            s.wall_m, s.person_m = min(s.wall_m, wall), min(s.person_m, person)
            if wall < -grid.resolution or person < -0.01:
                s.overlaps += 1
                s.where.append((round(world.now, 2), robot.name, "in a wall" if wall < -grid.resolution
                                else "in a person"))

    def _people(self, floor: str) -> list[tuple[float, float]]:
        """Where everyone with a body is on `floor`: the walkers and a scene's actor."""
        at = [(p.x, p.y) for p in self.world.people.values() if p.floor == floor]
        director = self.world.director
        if director is not None and director.actor is not None and director.floor == floor:
            at.append((director.actor.x, director.actor.y))
        return at
