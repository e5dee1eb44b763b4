"""Who does what around the robot, when: scenes of the ten activities played by actors near the
first robot, at random (every so many seconds, by weights) or as a mission scripts them.

A mission's `world: activities:` says it (app/run/beliefs.py reads it):

    activities: {every: 20}                              # a scene about every 20 s, the default mix
    activities: {every: 15, kinds: {wave: 2, sit: 1}}    # only these, by these weights
    activities: {scenes: [{at: 8, kind: take_picture}]}  # exactly these

One scene at a time. A scene starts only where its actor has room (its start and first metres of
way clear of walls on the map); every activity happens wherever the robot is, room or corridor
(sitting and standing up on a bench, hal/sim/humans/scenes.py); an actor who would walk into a wall
ends their scene there. The people who walk their routes (hal/sim/people.py) have bodies too
(hal/sim/humans/walkers.py): the Kinect sees them as it sees actors. Each actor is a capsule in the
world (the lidar sees it, the robot drives round it) with an articulated body for the depth camera
(hal/sim/skeletons.py).
Scenes start and end as `world` events in the trace.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from hal.sim import bodies

if TYPE_CHECKING:
    from hal.sim.humans.scenes import Actor
    from hal.sim.world import SimWorld  # which owns the director

# Assumed mix of what people did in front of the patrolling robot: the paper's 1,204 detections were
# "very imbalanced" without counts given; passers-by dominate, gestures at the robot are rare.
MIX = {"pass_by": 0.22, "walk_away": 0.14, "side_pass": 0.12, "false": 0.12, "approach": 0.10, "block": 0.07,
       "take_picture": 0.06, "wave": 0.06, "sit": 0.06, "stand": 0.05}
CLEARANCE = 0.3  # metres an actor keeps from walls


@dataclass
class ActivityConfig:
    every: float = 0.0  # mean seconds between random scenes (0: none)
    kinds: dict[str, float] = field(default_factory=lambda: dict(MIX))
    scenes: list[tuple[float, str]] = field(default_factory=list)  # (at seconds, kind), scripted

    @property
    def active(self) -> bool:
        return self.every > 0 or bool(self.scenes)


class Director:
    """Starts, steps and ends the scenes of one world (SimWorld owns it)."""

    def __init__(self, world: SimWorld, config: ActivityConfig, rng: np.random.Generator):
        from hal.sim.humans import scenes  # bodies and clips (scipy, pybullet_data): only in worlds with actors

        self.scenes = scenes
        self.world, self.config, self.rng = world, config, rng
        self.actor: Actor | None = None
        self.capsule = bodies.person_body(world.client, colour=(0.3, 0.7, 0.3, 1.0))
        self.floor = ""
        self.count = 0
        self.scripted = sorted(config.scenes)
        self.next_at = self._gap() if config.every > 0 else math.inf

    def _gap(self) -> float:
        return float(self.rng.uniform(0.5, 1.5) * self.config.every)

    def robot(self) -> tuple[str, tuple[float, float, float]] | None:
        if not self.world.robot_poses:
            return None
        pose = next(iter(self.world.robot_poses.values()))
        return pose.floor, (pose.x, pose.y, pose.theta)

    def step(self, dt: float) -> None:
        now, seen = self.world.now, self.robot()
        if seen is None:
            return
        floor, robot = seen
        if self.actor is not None:
            self._act(dt, now, robot)
            if self.actor.done or not self._free(self.floor, self.actor.x, self.actor.y, CLEARANCE * 0.6):
                self._end("done" if self.actor.done else "met a wall")
            else:
                self._place()
            return
        if self.scripted and now >= self.scripted[0][0] - 1e-9:
            # a scripted scene waits until its actor has room (tried afresh each step)
            if any(self._start(self.scripted[0][1], floor, robot) for _ in range(8)):
                self.scripted.pop(0)
        elif now >= self.next_at:
            kinds = [k for k in self.config.kinds if k in self.scenes.KINDS]
            for _ in range(8):
                kind = kinds[int(self.rng.choice(len(kinds), p=self._weights(kinds)))]
                if self._start(kind, floor, robot):
                    break
            self.next_at = now + (self._gap() if self.actor is not None else 2.0)

    def _act(self, dt: float, now: float, robot: tuple[float, float, float]) -> None:
        """The actor plays on, but as a walker does (hal/sim/people.py) never into a robot: a step that
        leaves no room and less than there was is not taken. The script goes on in time (passing and
        blocking end by the clock; an approach stops short of the robot anyway), so an actor held back
        ends their scene rather than waiting for ever."""
        a = self.actor
        assert a is not None
        before = (a.x, a.y, a.walked)
        had = self.world.room_from_robots(a.x, a.y, self.floor)
        a.step(dt, now, robot)
        left = self.world.room_from_robots(a.x, a.y, self.floor)
        if left < 0 and left < had:
            a.x, a.y, a.walked = before
            a.moving = False

    def _weights(self, kinds: list[str]) -> np.ndarray:
        w = np.array([self.config.kinds[k] for k in kinds], dtype=float)
        return w / w.sum()

    def _start(self, kind: str, floor: str, robot: tuple[float, float, float]) -> bool:
        self.count += 1
        rng = np.random.default_rng(self.rng.integers(2**63))
        actor = self.scenes.Actor(kind, robot, rng, name=f"actor{self.count}")
        ahead = 2.5 if kind in ("pass_by", "side_pass", "walk_away") else 0.0
        way = [(actor.x + math.cos(actor.heading) * d, actor.y + math.sin(actor.heading) * d)
               for d in np.arange(0.0, ahead + 0.01, 0.5)]
        # and the robot can see where they start: no wall between
        sight = [(robot[0] + (actor.x - robot[0]) * f, robot[1] + (actor.y - robot[1]) * f)
                 for f in np.linspace(0.2, 1.0, 9)]
        if not all(self._free(floor, x, y, CLEARANCE) for x, y in way) or \
                not all(self._free(floor, x, y, 0.05) for x, y in sight):
            actor.close()
            return False
        self.actor, self.floor = actor, floor
        self._place()
        self.world.emit({"kind": "world", "activity": kind, "actor": actor.name, "event": "start",
                         "at": [round(actor.x, 2), round(actor.y, 2)]})
        return True

    def _end(self, why: str) -> None:
        actor = self.actor
        assert actor is not None
        self.world.emit({"kind": "world", "activity": actor.kind, "actor": actor.name, "event": "end", "why": why})
        actor.close()
        self.actor = None
        bodies.place(self.world.client, self.capsule, 0, 0, bodies.PARKED)
        if self.config.every > 0:
            self.next_at = max(self.next_at, self.world.now + self._gap())

    def _place(self) -> None:
        a = self.actor
        assert a is not None
        at = self.world.to_sim(self.floor, a.x, a.y, bodies.PERSON_HEIGHT / 2)  # a coat stand's coat too
        bodies.place(self.world.client, self.capsule, *at, a.heading)

    def _free(self, floor: str, x: float, y: float, margin: float) -> bool:
        grid = self.world.building.floors[floor].grid
        row, col = grid.cell_of(x, y)
        clear = self.world.clear[floor]
        if not (0 <= row < grid.rows and 0 <= col < grid.cols):
            return False
        return bool(clear[row, col] * grid.resolution >= margin and grid.cells[row, col] < 50)

    def close(self) -> None:
        if self.actor is not None:
            self.actor.close()
            self.actor = None
