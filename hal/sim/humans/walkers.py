"""Bodies for the people who walk their routes (hal/sim/people.py): the same articulated humanoid as
the scene actors', walking by the walk clip while they move and standing while they wait, so the
robot's Kinect sees everyone, not only the scripted actors.

A walker's body exists only while they are near a robot's camera (created on coming within range,
closed on going out of it): a body is a pybullet client of its own. What a walker is doing, as a
label for a recording, is read from how they move relative to the robot (`activity`): coming
straight at it (approach), coming towards it but passing at its side (side_pass), going away
(walk_away), crossing (pass_by), or standing about (stand: the paper's *stand*, someone standing
in the robot's view, in a room or a corridor).

    walkers = WalkerBodies(rng)
    seen = walkers.near(world.people.values(), floor, (x, y), reach, now)   # {name: (person, Body)}
    joints = walkers.joints(name, person)
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from hal.sim.humans.body import Body
from hal.sim.humans.scenes import WALK_CLIP_SPEED, clip

if TYPE_CHECKING:
    from hal.sim.people import SimPerson

MOVING = 0.2  # m/s: slower than this, a walker is standing
MISS = 0.6  # metres: a walker heading at the robot whose line passes further off it passes by its side
HEADING_AT = 0.8  # cosine: heading within about 37 degrees of the robot is coming at it (or, of away, going)


class _Walker:
    def __init__(self, body: Body, x: float, y: float, now: float):
        self.body, self.x, self.y, self.stamp = body, x, y, now
        self.walked = 0.0
        self.velocity = (0.0, 0.0)


class WalkerBodies:
    """The bodies of the walkers near one camera."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.bodies: dict[str, _Walker] = {}

    def near(self, people: Iterable[SimPerson], floor: str, camera: tuple[float, float], reach: float,
             now: float) -> dict[str, SimPerson]:
        """The walkers on `floor` within `reach` of the camera, each with a body moved to where they
        are now (bodies of those gone out of reach are closed)."""
        near = {p.name: p for p in people if p.floor == floor and math.hypot(p.x - camera[0], p.y - camera[1]) <= reach}
        for name in [n for n in self.bodies if n not in near]:
            self.bodies.pop(name).body.close()
        for name, person in near.items():
            walker = self.bodies.get(name)
            if walker is None:
                body = Body(np.random.default_rng(self.rng.integers(2**63)))
                self.bodies[name] = _Walker(body, person.x, person.y, now)
                continue
            dt = now - walker.stamp
            if dt > 1e-9:
                dx, dy = person.x - walker.x, person.y - walker.y
                walker.velocity = (dx / dt, dy / dt)
                walker.walked += math.hypot(dx, dy)
                walker.x, walker.y, walker.stamp = person.x, person.y, now
        return near

    def body(self, name: str) -> Body:
        return self.bodies[name].body

    def joints(self, name: str, person: SimPerson) -> dict[str, np.ndarray]:
        """The walker's joints now: walking by the walk clip at the distance they have come, or standing."""
        walker = self.bodies[name]
        if math.hypot(*walker.velocity) >= MOVING:
            pose = clip("walk").at(walker.body.phase + walker.walked / WALK_CLIP_SPEED)
            pose.root = np.array([0.0, pose.root[1], 0.0])
        else:
            pose = clip("still").at(0.0)
        return walker.body.pose(pose, person.x, person.y, person.heading)

    def activity(self, name: str, robot: tuple[float, float]) -> str:
        """What the walker is doing relative to a robot at `robot` (x, y), by how they move now."""
        walker = self.bodies[name]
        vx, vy = walker.velocity
        speed = math.hypot(vx, vy)
        if speed < MOVING:
            return "stand"
        to_x, to_y = robot[0] - walker.x, robot[1] - walker.y
        distance = max(math.hypot(to_x, to_y), 1e-6)
        towards = (vx * to_x + vy * to_y) / (speed * distance)  # cosine between heading and the way to the robot
        miss = abs(vx * to_y - vy * to_x) / speed  # how far off the robot their line passes
        if towards > HEADING_AT:
            return "approach" if miss < MISS else "side_pass"
        return "walk_away" if towards < -HEADING_AT else "pass_by"

    def close(self) -> None:
        for walker in self.bodies.values():
            walker.body.close()
        self.bodies = {}
