"""The served simulation's Foxglove channels (`bwi sim serve --foxglove`): the world's channels
(app/run/foxglove_world.py) of a `SimBackend` with no Runner, no trace and no events, so the scene is
fed the simulation's own state at each burst: the doors as they are (open, closed, jammed), the
people where they are, each elevator's cab and whether it is out of service, each robot's floor,
planned path and the goal its navigation pursues (move_base's current goal, in `map`).

Frames are the ROS side's (hal/serve/server.py): bare for one robot, `<robot>/odom` for several, and
`/tf_static` is the robots' description (hal/robot_description.py) as the ROS side publishes it,
every fixed joint with its whole mount; times are the simulated time (the served ROS time).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import foxglove
from foxglove import messages as fm

from app.run import foxglove_encode as enc
from app.run.foxglove_world import WorldChannels

if TYPE_CHECKING:  # the backend is given: this module needs no pybullet of its own
    from hal.sim.robot import SimBackend


class SimChannels(WorldChannels):
    """The channels of a served `backend`, stepped by its server (`tick` after each step)."""

    def __init__(self, context: foxglove.Context, backend: SimBackend, base_ns: int, every: float | None = None):
        world = backend.world
        super().__init__(context, world.building, backend.robots, lambda: world.now, base_ns, every)
        self.backend = backend
        self._seen: dict[str, dict[str, Any]] = {"poses": {}, "paths": {}, "doors": {}, "people": {}}
        for robot in backend.robots:  # the description's mount is the one its scans say: nothing to learn
            self._laser_mounts[robot.name] = robot.lidar.mount
        self.start()

    def mounted(self) -> list[fm.FrameTransform]:
        joints = self.backend.world.config.robot.joints()
        return [t for robot in self.robots for t in enc.described_transforms(robot.name, self.several, joints)]

    def _changed(self, kind: str, now: dict[str, Any]) -> dict[str, Any]:
        """The entries of `now` that differ from those last seen (as the trace records them)."""
        seen = self._seen[kind]
        changed = {key: value for key, value in now.items() if seen.get(key) != value}
        seen.update(changed)
        return changed

    def observe(self, now: float, at: int) -> None:
        """The world's state drawn where it changed (at most once a burst)."""
        world, moving = self.backend.world, [r for r in self.robots if r.navigator is not None]
        poses = {r.name: r.navigator.pose() for r in moving}
        record = {
            "poses": self._changed("poses", {name: [round(p.x, 3), round(p.y, 3), round(p.theta, 3), p.floor]
                                             for name, p in poses.items()}),
            "paths": self._changed("paths", {r.name: [list(point) for point in r.navigator.path()] for r in moving}),
            "doors": self._changed("doors", {name: "open" if is_open else "closed"
                                             for name, is_open in world.door_open.items()}),
            "people": self._changed("people", {name: [round(x, 2), round(y, 2), floor]
                                               for name, (x, y, floor) in self.backend.people().items()})}
        goals = {r.name: (r.navigator.goal.x, r.navigator.goal.y) for r in moving
                 if r.navigator.request is not None and r.navigator.request.pending and r.navigator.goal is not None}
        self.scene.observe(set(world.jammed), dict(self.backend.elevators.car),
                           set(self.backend.elevators.out_of_service), goals)
        self.scene.record(record)
        for update in (self.scene.update_world(now, record), self.scene.update_paths(now, record)):
            if update is not None:
                self._log(self.scene_channel, update, at)
