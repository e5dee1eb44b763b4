"""The ROS path measured through a real rosmaster: rates as received, command latency, and how fast
the served simulation runs with one robot driven over ROS.

It starts its own rosmaster on a free loopback port and `bwi sim serve` (the delivery mission's
world: the default building), and drives the robot from this process through the `ros` backend
(hal/ros), as `bwi run --hal ros` does.

- odom_hz, scan_hz: messages received per wall second, the simulation served at real time
  (median over one-second windows, with the spread).
- tf_hz: /tf messages received per wall second, served at real time (median over one-second
  windows, with the spread); /tf_static is latched once.
- tf_lag_ms: how far the newest map -> base_laser a tf2_ros Buffer (with its TransformListener)
  can look up lags the newest /clock, in milliseconds of simulated time (served at real time, so
  about wall time), sampled every 50 ms: one served step (50 ms) at most, plus delivery.
- tf_delivery_ms: wall milliseconds from a step's /clock arriving to its /tf arriving (median).
- cmd_latency_ms: from publishing a cmd_vel to the first odometry that shows the robot moving
  (median of `--commands` trials, with the spread). It includes the served simulation's step
  (50 ms of simulated time, a step at real time) and the base's acceleration limit.
- rtf_ros: simulated seconds per wall second of the simulation served as fast as it can, the
  robot navigating to random goals by move_base goals from here, every tick of the client
  running (clock, odom/scan checks, navigation state), over `--seconds` simulated seconds
  (median over ten-second windows, with the spread). Goal: >= 5.

    python bench/ros.py [--seconds S] [--commands N] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from hal.ros import reach_ros  # noqa: E402

reach_ros()

import os  # noqa: E402

from hal.interfaces import Pose2D, Velocity  # noqa: E402
from hal.ros.launch import serve, start_master, stop  # noqa: E402
from world.loader import load_building  # noqa: E402

DT = 0.1


def spread(values: list[float]) -> str:
    return f"{min(values):.3g}..{max(values):.3g}" if values else "-"


def connect(master, building):
    for key in ("ROS_MASTER_URI", "ROS_HOSTNAME", "ROS_HOME"):
        os.environ[key] = master.env[key]
    from app.run.mission import start_pose
    from hal.ros.backend import RosBackend
    from hal.ros.config import RosConfig

    return RosBackend(building, [("bwibot", start_pose(building))], RosConfig(), lambda event: None)


def rates(backend, seconds: float = 10.0) -> tuple[list[float], list[float]]:
    robot = backend.robots[0]
    odom, scan = robot.base.odom, robot.lidar.topic
    odom_hz, scan_hz = [], []
    for _ in range(int(seconds)):
        o, s, t = odom.count, scan.count, time.monotonic()
        time.sleep(1.0)  # a benchmark of rates: counting what one wall second brings
        elapsed = time.monotonic() - t
        odom_hz.append((odom.count - o) / elapsed)
        scan_hz.append((scan.count - s) / elapsed)
    return odom_hz, scan_hz


def tf_figures(seconds: float = 10.0) -> tuple[list[float], list[float], list[float]]:
    """/tf per wall second; the lag of the newest map -> base_laser behind /clock (simulated ms); and
    wall ms from each /clock to the /tf of the same stamp."""
    import rospy
    import tf2_ros
    from rosgraph_msgs.msg import Clock
    from tf2_msgs.msg import TFMessage

    heard: dict[str, float] = {"tf": 0}
    clocks: dict[float, float] = {}  # stamp -> wall time it arrived
    delivery: list[float] = []
    newest: list = [None]

    def on_clock(msg: Clock) -> None:
        newest[0] = msg.clock
        clocks[msg.clock.to_sec()] = time.monotonic()

    def on_tf(msg: TFMessage) -> None:
        heard["tf"] += 1
        if msg.transforms:
            arrived = clocks.pop(msg.transforms[0].header.stamp.to_sec(), None)
            if arrived is not None:
                delivery.append(1000 * (time.monotonic() - arrived))

    subscribers = [rospy.Subscriber("/clock", Clock, on_clock), rospy.Subscriber("/tf", TFMessage, on_tf)]
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)
    hz, lag = [], []
    try:
        for _ in range(int(seconds)):
            count, start = heard["tf"], time.monotonic()
            while time.monotonic() - start < 1.0:
                time.sleep(0.05)  # a benchmark of rates: sampling the lag through one wall second
                if newest[0] is not None and buffer.can_transform("map", "base_laser", rospy.Time(0)):
                    stamp = buffer.lookup_transform("map", "base_laser", rospy.Time(0)).header.stamp
                    lag.append(1000 * (newest[0] - stamp).to_sec())
            hz.append((heard["tf"] - count) / (time.monotonic() - start))
    finally:
        listener.unregister()
        for subscriber in subscribers:
            subscriber.unregister()
    return hz, lag, delivery


def latencies(backend, trials: int) -> list[float]:
    robot = backend.robots[0]
    out = []
    for _ in range(trials):
        robot.base.stop()
        while robot.base.odometry().velocity.linear != 0.0:
            backend.clock.advance(DT)
        backend.clock.advance(0.5)
        before = robot.base.odom.count
        sent = time.monotonic()
        robot.base.set_velocity(Velocity(0.3, 0.0))
        while robot.base.odometry().velocity.linear <= 0.0 or robot.base.odom.count == before:
            time.sleep(0.0005)
        out.append(1000 * (time.monotonic() - sent))
        robot.base.set_velocity(Velocity(-0.3, 0.0))  # back to where it was, so trials do not drift off
        backend.clock.advance(0.5)
        for _ in range(5):
            backend.clock.advance(DT)
            backend.step(DT)
    robot.base.stop()
    return out


def real_time_factor(backend, building, seconds: float, seed: int = 1) -> tuple[list[float], int]:
    """The client ticking at 10 Hz of ROS time, the robot sent to random free goals."""
    rng = np.random.default_rng(seed)
    robot, grid = backend.robots[0], building.floors["1"].grid
    free = np.argwhere(grid.cells == 0)
    windows, reached = [], 0
    request = None
    start_sim, start_wall = backend.clock.now(), time.monotonic()
    window = (start_sim, start_wall)
    while backend.clock.now() - start_sim < seconds:
        if request is None or not request.pending:
            reached += request is not None and request.status == "done"
            r, c = free[rng.integers(len(free))]
            x, y = grid.centre_of(int(r), int(c))
            request = robot.navigator.go_to(Pose2D(x, y, 0.0, "1"))
        backend.clock.advance(DT)
        backend.step(DT)
        now = backend.clock.now()
        if now - window[0] >= 10.0:
            windows.append((now - window[0]) / (time.monotonic() - window[1]))
            window = (now, time.monotonic())
    return windows, reached


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="simulated seconds for rtf_ros (10 or more: "
                        "it is the median of ten-second windows)")
    parser.add_argument("--commands", type=int, default=30, help="cmd_vel latency trials")
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args()
    if args.seconds < 10:
        parser.error(f"--seconds {args.seconds:g}: 10 or more (rtf_ros is the median of ten-second windows)")
    building = load_building("default")
    figures: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as home:
        master = start_master(Path(home))
        try:
            robot = serve(master, "delivery", "--rate", "1")
            backend = connect(master, building)
            try:
                odom_hz, scan_hz = rates(backend)
                tf_hz, tf_lag, tf_delivery = tf_figures()
                lat = latencies(backend, args.commands)
            finally:
                backend.close()
                stop(robot)
            robot = serve(master, "delivery", "--rate", "0")
            backend = connect(master, building)
            try:
                windows, reached = real_time_factor(backend, building, args.seconds)
            finally:
                backend.close()
                stop(robot)
        finally:
            master.stop()
    figures = {"odom_hz": round(statistics.median(odom_hz), 1), "scan_hz": round(statistics.median(scan_hz), 1),
               "tf_hz": round(statistics.median(tf_hz), 1), "tf_lag_ms": round(statistics.median(tf_lag), 1),
               "tf_delivery_ms": round(statistics.median(tf_delivery), 2),
               "cmd_latency_ms": round(statistics.median(lat), 1), "rtf_ros": round(statistics.median(windows), 2)}
    print("measure                        median    spread         goal   notes")
    print(f"{'odom, received':28} {figures['odom_hz']:>8} Hz {spread(odom_hz):>12}          served at 1x; sent 20 Hz")
    print(f"{'scan, received':28} {figures['scan_hz']:>8} Hz {spread(scan_hz):>12}          served at 1x; sent 10 Hz")
    print(f"{'tf, received':28} {figures['tf_hz']:>8} Hz {spread(tf_hz):>12}          served at 1x; sent 20 Hz")
    print(f"{'tf lag behind /clock':28} {figures['tf_lag_ms']:>8} ms {spread(tf_lag):>12}          "
          f"map -> base_laser via tf2_ros, {len(tf_lag)} lookups")
    print(f"{'/clock -> its /tf arrives':28} {figures['tf_delivery_ms']:>8} ms {spread(tf_delivery):>12}          "
          f"{len(tf_delivery)} steps")
    print(f"{'cmd_vel -> odometry moves':28} {figures['cmd_latency_ms']:>8} ms {spread(lat):>12}          "
          f"{len(lat)} trials; includes one 50 ms step")
    print(f"{'rtf, one robot over ROS':28} {figures['rtf_ros']:>9}x {spread(windows):>12}   >= 5   "
          f"{args.seconds:g} s simulated, {reached} goals reached")
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
