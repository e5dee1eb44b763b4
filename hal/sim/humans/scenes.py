"""What a person does around the robot: the ten activities of Section 9 as scripts relative to the
robot, played out by an `Actor` with a body.

Each activity starts from where the robot is when it begins (the scene's frame: the robot at the
origin looking along +x); approach and block follow the robot as it moves. Every actor's speed,
distances, timing and body differ by its seed. Sitting down and standing up happen on a bench
(in view of the depth camera), wherever the robot is, corridor or room.

A *false* detection is what a people detector really mistakes for a person (`source`): `clutter`,
a person-sized piece of furniture with a skeleton fitted to it; `partial`, a person at the edge of
the frame, half out of view (their joints there only inferred); `overlap`, two people close
together, one behind the other, whom the tracker merges into one skeleton (the front one's upper
body on the back one's legs).

    actor = Actor("approach", robot_pose, np.random.default_rng(1))
    actor.step(dt, now, robot_pose)      # moves on; actor.x, actor.y, actor.heading; actor.done
    joints = actor.joints(now)           # {"Head": (x, y, z), ...} in the building's frame
"""

from __future__ import annotations

import math

import numpy as np

from hal.sim.humans.body import FURNITURE, Body
from hal.sim.humans.clips import GESTURES, Clip, gesture, load_clip

FALSE_SOURCES = {"clutter": 0.5, "partial": 0.3, "overlap": 0.2}  # how false detections arise
HALF_FOV = math.radians(35.3)  # the Kinect's half field of view across
KINDS = ("approach", "block", "pass_by", "take_picture", "side_pass", "sit", "stand", "walk_away", "wave", "false")
WALK_CLIP_SPEED = 1.05  # m/s the walk clip's root moves at
_CLIPS: dict[str, Clip] = {}


def clip(name: str) -> Clip:
    if name not in _CLIPS:
        _CLIPS[name] = load_clip("walk") if name == "walk" else \
            gesture([(0.0, {}), (1.0, {})]) if name == "still" else GESTURES[name]()
    return _CLIPS[name]


class Actor:
    """One person (or false detection) doing `kind` near a robot at `robot` (x, y, heading)."""

    def __init__(self, kind: str, robot: tuple[float, float, float], rng: np.random.Generator, name: str = "",
                 body: Body | None = None):
        if kind not in KINDS:
            raise ValueError(f"unknown activity '{kind}' (activities: {', '.join(KINDS)})")
        self.kind, self.name, self.rng = kind, name or kind, rng
        self.body = body or Body(rng)
        self.speed = float(rng.uniform(0.8, 1.3)) * self.body.pace
        self.started: float | None = None
        self.done = False
        self.moving = False
        self.walked = 0.0  # metres, for the walk clip's phase
        self.arrived: float | None = None  # approach: when it reached the robot; block: when it stood in the way
        self.gesture: str | None = None
        self.gesture_from = 0.0
        self.source = "person"
        self.partner: Body | None = None
        self.moving_partial = False
        x, y, th = robot
        self._frame = (x, y, th)
        u = rng.uniform
        # (forward, left) of the start in the scene's frame, and the heading there (0: facing +x)
        if kind == "approach":
            self._set(u(3.6, 4.4), u(-0.8, 0.8), math.pi)
            self.stop_at = float(u(1.0, 1.4))
        elif kind == "block":
            self._set(u(3.0, 3.8), u(-1.8, -1.2) * rng.choice([-1, 1]), math.pi)
            self.hold = float(u(3.0, 5.0))
        elif kind == "pass_by":
            side = float(rng.choice([-1, 1]))
            self._set(u(2.2, 3.6), u(1.6, 2.6) * side, -side * math.pi / 2 + u(-0.2, 0.2))
        elif kind == "side_pass":
            side = float(rng.choice([-1, 1]))
            self._set(u(4.0, 4.5), side * u(0.6, 1.0), math.pi + u(-0.05, 0.05))
        elif kind == "walk_away":
            self._set(u(1.2, 1.8), u(-0.4, 0.4), u(-0.3, 0.3))
        elif kind == "false":
            self.source = str(rng.choice(list(FALSE_SOURCES), p=list(FALSE_SOURCES.values())))
            if self.source == "partial":  # at the frame's edge, at most a few steps along it
                bearing = float(rng.choice([-1, 1]) * u(HALF_FOV - 0.3, HALF_FOV - 0.12))  # the spine just in view
                reach = u(1.5, 3.2)
                self._set(reach * math.cos(bearing), reach * math.sin(bearing), u(-math.pi, math.pi))
                self.moving_partial = bool(rng.random() < 0.5)
            else:
                self._set(u(1.8, 3.4), u(-0.8, 0.8), math.pi + u(-0.6, 0.6))
            if self.source == "clutter":
                self.body.dress_as_furniture(str(rng.choice(list(FURNITURE))), rng)
            elif self.source == "overlap":  # a second person just behind, a little to one side
                self.partner = Body(rng)
                self.partner_offset = (float(u(0.25, 0.6)), float(u(-0.3, 0.3)))
            self.hold = float(u(2.5, 4.5))
        else:  # standing or sitting in place, facing about towards the robot (sitting: any way)
            self._set(u(1.8, 3.2), u(-0.6, 0.6), math.pi + u(-0.5, 0.5))
            if kind in ("sit", "stand"):
                self.heading = float(u(-math.pi, math.pi))
                self.body.add_bench(0.45 * self.body.scale / 0.25 - 0.1)
            self.hold = float(u(2.0, 3.5))
        self.joint_jitter = float(u(0.005, 0.03))  # clutter's fit

    def _set(self, forward: float, left: float, heading: float) -> None:
        x, y, th = self._frame
        c, s = math.cos(th), math.sin(th)
        self.x, self.y = x + c * forward - s * left, y + s * forward + c * left
        self.heading = th + heading

    def step(self, dt: float, now: float, robot: tuple[float, float, float]) -> None:
        """Play the script on by `dt` at time `now`, the robot now at `robot` (x, y, heading)."""
        if self.started is None:
            self.started = now
        t = now - self.started
        rx, ry, rth = robot
        to_robot = math.atan2(ry - self.y, rx - self.x)
        distance = math.hypot(rx - self.x, ry - self.y)
        self.moving = False
        k = self.kind
        if k == "approach":
            if distance > self.stop_at and self.arrived is None:
                self._walk(to_robot, dt)
            else:
                self.arrived = now if self.arrived is None else self.arrived
                self.heading = to_robot
                self.done = now - self.arrived > 1.5
        elif k == "block":
            spot = (rx + 1.3 * math.cos(rth), ry + 1.3 * math.sin(rth))
            if self.arrived is None:
                gap = math.hypot(spot[0] - self.x, spot[1] - self.y)
                if gap > 0.15 and t < 8.0:
                    self._walk(math.atan2(spot[1] - self.y, spot[0] - self.x), dt, min(1.0, gap / (self.speed * dt)))
                else:
                    self.arrived = now
            else:
                self.heading = to_robot
                self.done = now - self.arrived > self.hold
        elif k in ("pass_by", "side_pass", "walk_away"):
            self._walk(self.heading, dt)
            self.done = t > 7.0 or (k == "walk_away" and distance > 5.0)
        elif k == "false" and self.moving_partial:
            self._walk(self.heading, dt, 0.6)
            self.done = t > self.hold
        else:
            name = k if k in GESTURES else None  # a false detection does nothing
            if name is not None and self.gesture is None and t >= 0.5:
                self.gesture, self.gesture_from = name, now
            length = clip(name).duration if name is not None and not clip(name).loop else 0.0
            self.done = t > 0.5 + length + self.hold

    def _walk(self, direction: float, dt: float, fraction: float = 1.0) -> None:
        self.heading = direction
        self.x += math.cos(direction) * self.speed * dt * fraction
        self.y += math.sin(direction) * self.speed * dt * fraction
        self.moving = True
        self.walked += self.speed * dt * fraction

    def bodies(self) -> list[Body]:
        """The bodies the depth camera sees of this actor (two when they are two people)."""
        return [self.body] + ([self.partner] if self.partner is not None else [])

    def close(self) -> None:
        for body in self.bodies():
            body.close()

    def joints(self, now: float) -> dict[str, np.ndarray]:
        """The joints the tracker reports now, in the building's frame (metres, z up from the floor)."""
        if self.source == "clutter":
            return self.body.furniture_joints(self.x, self.y, self.heading, self.rng, self.joint_jitter)
        own = self._pose(now)
        if self.partner is None:
            return own
        back, side = self.partner_offset
        c, s = math.cos(self.heading), math.sin(self.heading)
        px, py = self.x - c * back - s * side, self.y - s * back + c * side
        other = self.partner.pose(clip("still").at(0.0), px, py, self.heading + float(self.rng.normal(0.0, 0.05)))
        # one skeleton over both: the front one's upper body on the back one's legs, the spine between
        merged = {j: (other[j] if j.startswith(("Hip", "Knee", "Ankle")) else own[j]) for j in own}
        merged["SpineBase"] = (own["SpineBase"] + other["SpineBase"]) / 2
        return merged

    def _pose(self, now: float) -> dict[str, np.ndarray]:
        if self.kind == "sit" or self.kind == "stand":
            if self.body.bench is not None:
                self.body.place_static(self.body.bench, self.x, self.y, self.heading)
        if self.moving:
            # the walk clip at the pace the actor walks, in place: the actor's own position carries it on
            pose = clip("walk").at(self.body.phase + self.walked / WALK_CLIP_SPEED)
            pose.root = np.array([0.0, pose.root[1], 0.0])
        elif self.gesture is not None:
            pose = clip(self.gesture).at((now - self.gesture_from) * self.body.pace)
        else:
            pose = clip("stand").at(0.0) if self.kind == "stand" else clip("still").at(0.0)
        return self.body.pose(pose, self.x, self.y, self.heading)
