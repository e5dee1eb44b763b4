"""ROS time as the run's clock: the wall clock, or `/clock` when the robot publishes it."""

from __future__ import annotations

import time

import rospy
from rosgraph_msgs.msg import Clock

from hal.ros import checks
from hal.ros.node import Latest, TopicSilent


class RosClock:
    """ROS time since the run started: the wall clock, or `/clock` when the robot publishes it
    (use_sim_time).

    It follows /clock with a subscription of its own rather than rospy's process-wide sim time,
    which a node keeps from its first run (a second run in the same process, against a restarted
    simulation, must see the new clock). `advance(dt)` waits until dt has passed; if time stands
    still for `stall` wall seconds (the simulation or the master gone), it raises TopicSilent."""

    def __init__(self, stall: float = 10.0):
        self.stall = stall
        self.simulated = bool(rospy.get_param("/use_sim_time", False))
        self.ticks: Latest[Clock] | None = Latest("/clock", Clock, self._forward) if self.simulated else None
        self.epoch = 0.0
        self.epoch = self._ros_now() if self.ticks is None else self.ticks.wait(stall).clock.to_sec()

    def _forward(self, message: Clock) -> Clock:
        """A /clock that is not time or goes back in time is dropped (hal.ros.checks)."""
        checks.clock(message)
        ticks = getattr(self, "ticks", None)  # None until the subscription is made
        last = ticks.message if ticks is not None else None
        if last is not None and message.clock < last.clock:
            raise checks.Bad(f"ROS time went back from {last.clock.to_sec():.3f} to {message.clock.to_sec():.3f}")
        return message

    def _ros_now(self) -> float:
        if self.ticks is None:
            return time.time()
        message = self.ticks.message
        return message.clock.to_sec() if message is not None else self.epoch

    def now(self) -> float:
        return self._ros_now() - self.epoch

    def stamp(self) -> rospy.Time:
        """Now as a ROS time, for message headers."""
        return rospy.Time.from_sec(self._ros_now())

    def advance(self, dt: float) -> None:
        target = self.now() + dt
        last, since = self.now(), time.monotonic()
        while self.now() < target - 1e-9:
            time.sleep(0.002)
            now = self.now()
            if now > last:
                last, since = now, time.monotonic()
            elif time.monotonic() - since > self.stall:
                raise TopicSilent(f"ROS time stood still for {self.stall:g} s (nothing on /clock?)")

    def close(self) -> None:
        if self.ticks is not None:
            self.ticks.close()
