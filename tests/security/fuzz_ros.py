"""Fuzzing the ROS topics a robot subscribes to (the Surface of tests/security/fuzzing.py).

`with RosSurface():` starts a real rosmaster (or uses this process's, see ros_robot.process_master)
and a robot ticking over ROS against its drivers (tests/security/ros_robot.py), with a question and
an arm command in flight. `messages()` is what an attacker on the graph sends: dialog answers and arm
results as JSON, hostile and malformed (wrong types, NaN, 1e999, huge texts, other versions, not JSON,
answers to the question in flight and to none), and genpy messages with NaN, inf and huge values and
sizes that disagree on odom, scan, amcl_pose, battery and the camera's three topics; and to the robot
side's move_base (tests/security/served_move_base.py, `bwi sim serve`'s, under `<ns>/served`)
`move_base_simple/goal` poses and `move_base/make_plan` requests. `send()` publishes one (or calls
make_plan, ticking until it answers) and then ticks the robot once, reading its sensors as a
mission's tick does, and steps the served robot.

The tally counts:
- tried: messages published;
- crashes: ticks that raised (stepping the backend or the served robot, or reading odometry, scan,
  pose, battery, camera); make_plan answers saying the planner broke, or none;
- dropped: messages hal.ros.checks dropped on this robot's topics (its per-topic count), each also
  kept with its logged reason in `logged`;
- ticks_lost: every `send()` owes the robot one tick, and `tally()` more while it waits; a tick is
  lost if it raised, or if the robot could not take the last message sent on every topic (a valid
  sentinel, waited for) within START_LIMIT seconds.
`tally()` first publishes a valid sentinel on every topic it sent to, after everything else on the
same connection (so in order), and waits until the robot has it: a question answered, a command's
result taken, a sensor's newest message the sentinel, the served move_base's goal the sentinel goal.
"""

from __future__ import annotations

import json
import logging
import math
from typing import Any

from hypothesis import strategies as st

from hal.ros.launch import START_LIMIT
from tests.security import served_move_base as served
from tests.security.fuzzing import Tally
from tests.security.ros_robot import BEAMS, Robot

HUGE = [math.nan, math.inf, -math.inf, 1e308, -1e308, 1e6, 0.0, -0.0, 1.0]
_f64 = st.floats() | st.sampled_from(HUGE)
_f32 = st.floats(width=32) | st.sampled_from([math.nan, math.inf, -math.inf, 3e38, 0.0, 1.0])
_json = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
                     lambda inner: st.lists(inner, max_size=4)
                     | st.dictionaries(st.text(max_size=8), inner, max_size=4),
                     max_leaves=12)
_frame = st.sampled_from(["odom", "map", "base_laser", "camera", "r1/odom", "", "a b", "../x", "\x00", "f" * 300])
# a field a driver could get wrong, per topic: (attribute path, what to put there)
BREAKS = {
    "odom": [("pose.pose.position.x", _f64), ("pose.pose.orientation.w", _f64), ("twist.twist.linear.x", _f64),
             ("pose.covariance", st.lists(_f64, min_size=36, max_size=36)), ("child_frame_id", _frame)],
    "amcl_pose": [("pose.pose.position.y", _f64), ("pose.pose.orientation.z", _f64),
                  ("pose.covariance", st.lists(_f64, min_size=36, max_size=36))],
    "scan": [("angle_min", _f32), ("angle_increment", _f32), ("angle_max", _f32), ("range_max", _f32),
             ("ranges", st.lists(_f32, max_size=20)), ("intensities", st.lists(_f32, max_size=5))],
    "battery": [("percentage", _f32), ("power_supply_status", st.integers(0, 255))],
    "camera/rgb/camera_info": [("width", st.integers(0, 2**32 - 1)), ("K", st.lists(_f64, min_size=9, max_size=9)),
                               ("D", st.lists(_f64, max_size=20))],
    "camera/rgb/image_raw": [("step", st.integers(0, 2**32 - 1)), ("data", st.binary(max_size=300)),
                             ("encoding", st.sampled_from(["yuv422", "", "32FC1", "mono8"])),
                             ("width", st.integers(0, 2**32 - 1)), ("is_bigendian", st.integers(0, 255))],
}
BREAKS["camera/depth/image_raw"] = BREAKS["camera/rgb/image_raw"]
for _breaks in BREAKS.values():
    _breaks.append(("header.frame_id", _frame))
_good_frame = st.sampled_from(["odom", "map", "base_laser", "camera", "r1/odom", "/map"])
SENSORS = ("odom", "scan", "amcl_pose", "battery", "camera/rgb/image_raw", "camera/depth/image_raw",
           "camera/rgb/camera_info")


class RosSurface:
    name = "ros"

    def __init__(self) -> None:
        self.robot: Robot | None = None
        self.logged: list[tuple[str, str]] = []  # (topic, reason) of each drop on this robot's topics
        self.problems: list[str] = []  # what the crashes and lost ticks were

    # -- the robot, its question and command in flight ------------------------------------------

    def __enter__(self) -> "RosSurface":
        import rospy
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from sensor_msgs.msg import BatteryState, CameraInfo, Image

        from hal.ros.checks import DROPS

        self.robot = robot = Robot(prefix="fuzz")
        self.publishers = {"dialog/answer": robot.answers, "arm/result": robot.results, "odom": robot.odom,
                           "scan": robot.scan}
        for topic, kind in (("amcl_pose", PoseWithCovarianceStamped), ("battery", BatteryState),
                            ("camera/rgb/image_raw", Image), ("camera/depth/image_raw", Image),
                            ("camera/rgb/camera_info", CameraInfo)):
            self.publishers[topic] = rospy.Publisher(f"{robot.ns}/{topic}", kind, queue_size=1000)
        self._handler = _Logged(robot.ns, self.logged)
        logging.getLogger("hal.ros.checks").addHandler(self._handler)
        self._before = DROPS.by_topic()
        self.tried = self.crashes = self.owed = self.ticked = 0
        self.sent: set[str] = set()
        self.served = served.ServedMoveBase(f"{robot.ns}/served")
        self.question, self.question_id = robot.ask()
        self.command, self.command_id = self._command()
        return self

    def __exit__(self, *exc: object) -> None:
        logging.getLogger("hal.ros.checks").removeHandler(self._handler)
        if self.robot is not None:
            for topic in SENSORS[2:]:
                self.publishers[topic].unregister()
            self.served.close()
            self.robot.close()

    def _command(self) -> tuple[Any, int]:
        from tests.ros_support import wait_until

        assert self.robot is not None and self.robot.robot.arm is not None
        heard = len(self.robot.commands)
        request = self.robot.robot.arm.look()
        wait_until(lambda: len(self.robot.commands) > heard, why="the arm command to be heard")
        return request, int(self.robot.commands[-1]["id"])

    # -- what an attacker sends ----------------------------------------------------------------

    def messages(self) -> st.SearchStrategy[tuple[str, Any]]:
        ids = st.sampled_from([self.question_id, self.command_id, 0, -1, 2**31, 2**64]) | st.integers() | _json
        answers = st.fixed_dictionaries(
            {"v": st.sampled_from([1, 1, 1, 2, "1", None]), "id": ids},
            optional={"status": st.sampled_from(["done", "failed"]) | _json,
                      "result": st.lists(st.tuples(st.text(max_size=10), _f64 | _json), max_size=3) | _json,
                      "reason": st.text(max_size=10) | _json, "feedback": _json,
                      "forces": st.lists(_f64, max_size=7) | _json, "joints": st.lists(_f64, max_size=4),
                      "features": st.dictionaries(st.sampled_from(["look/color", "x", "grasp/haptics"]),
                                                  st.lists(_f64, max_size=4) | _json, max_size=2)})
        text = (answers.map(lambda body: json.dumps(body, allow_nan=True))
                | st.text(max_size=40) | st.sampled_from(['{"v": 1, "id": 1e999}', "{", "NaN", "[]", "x" * 70000]))
        strings = st.tuples(st.sampled_from(["dialog/answer", "arm/result"]), text.map(_string))
        # move_base's two as two topics among the sensors' seven (a share of the fuzz as the others have)
        topics = st.tuples(st.sampled_from(SENSORS + served.TOPICS), st.data())
        return strings | topics.map(lambda drawn: (served.message if drawn[0] in served.TOPICS else _sensor)(drawn))

    def send(self, message: tuple[str, Any]) -> None:
        topic, body = message
        self.tried += 1
        if topic == "move_base/make_plan":
            if (problem := self.served.call(body, self._tick)) is not None:
                self.crashes += 1
                self.problems.append(problem)
            return
        (self.served.goals if topic == "move_base_simple/goal" else self.publishers[topic]).publish(body)
        self.sent.add(topic)
        self._tick()

    def _tick(self) -> bool:
        """One tick, as the runner's: step the backend, then read the sensors a mission's tree reads."""
        assert self.robot is not None
        self.owed += 1
        try:
            self.robot.tick()
            self.served.step()
            _read(self.robot.robot)
        except Exception as exc:  # noqa: BLE001 - whatever the tick raised is what we count
            self.crashes += 1
            self.problems.append(f"tick raised {type(exc).__name__}: {exc}")
            return False
        self.ticked += 1
        if not self.question.pending:  # answered by the attacker, or given up: keep one in flight
            self.question, self.question_id = self.robot.ask()
        if not self.command.pending:
            self.command, self.command_id = self._command()
        return True

    # -- what became of it ---------------------------------------------------------------------

    def tally(self) -> Tally:
        from hal.ros.checks import DROPS
        from tests.ros_support import wait_until

        assert self.robot is not None
        robot = self.robot
        try:
            for n, topic in enumerate(t for t in SENSORS if t in self.sent):
                marker = f"sentinel_{self.tried}_{n}"
                self.publishers[topic].publish(_valid(topic, marker, robot.now))
                latest = _latest(robot.robot, topic)
                wait_until(lambda: latest.message is not None and latest.message.header.frame_id == marker,
                           START_LIMIT, f"the sentinel on {topic}")
            if "move_base_simple/goal" in self.sent:
                at = (3.0 + 0.001 * (self.tried % 1000), 5.5)  # a corridor goal of its own
                self.served.goals.publish(served.sentinel(at))
                wait_until(lambda: self._tick() and self.served.goal_taken(*at), START_LIMIT,
                           "the sentinel goal on move_base_simple/goal")
            question, command = self.question, self.command
            robot.answers.publish(_string(robot.answer(self.question_id, "sentinel")))
            robot.results.publish(_string(json.dumps({"v": 1, "id": self.command_id, "status": "done",
                                                      "forces": [0.0] * 6, "joints": [], "features": {}})))
            wait_until(lambda: self._tick() and not question.pending and not command.pending, START_LIMIT,
                       "the sentinel answer and arm result")
            if question.status != "done" or [h.text for h in question.result] != ["sentinel"]:
                self.problems.append(f"the sentinel answer was not taken: {question.status} {question.reason}")
                self.owed += 1
        except AssertionError as exc:  # the robot did not take it all in: the ticks since are lost
            self.problems.append(str(exc))
            self.owed += 1
        now = DROPS.by_topic()
        dropped = sum(now[t] - self._before.get(t, 0) for t in now if t.startswith(f"{robot.ns}/"))
        return Tally(self.name, tried=self.tried, crashes=self.crashes, dropped=dropped,
                     ticks_lost=self.owed - self.ticked,
                     unexplained=abs(dropped - sum(1 for _, reason in self.logged if reason)))


class _Logged(logging.Handler):
    """Keeps (topic, reason) of each drop hal.ros.checks logs on the robot's topics."""

    def __init__(self, ns: str, into: list[tuple[str, str]]):
        super().__init__(logging.WARNING)
        self.ns, self.into = ns, into

    def emit(self, record: logging.LogRecord) -> None:
        if record.args and str(record.args[0]).startswith(f"{self.ns}/"):
            self.into.append((str(record.args[0]), str(record.args[1])))


def _string(text: str) -> Any:
    from std_msgs.msg import String

    return String(text)


def _latest(robot: Any, topic: str) -> Any:
    return {"odom": robot.base.odom, "scan": robot.lidar.topic, "amcl_pose": robot.navigator.amcl,
            "battery": robot.battery.topic, "camera/rgb/image_raw": robot.camera.rgb,
            "camera/depth/image_raw": robot.camera.depth, "camera/rgb/camera_info": robot.camera.info}[topic]


def _read(robot: Any) -> None:
    """What a mission's tree reads of the sensors on a tick, converted as it converts them."""
    from hal.ros import messages as m

    robot.base.odometry()
    robot.lidar.scan()
    robot.navigator.pose()
    robot.battery.level()
    for latest in (robot.camera.rgb, robot.camera.depth):
        if latest.message is not None:
            m.image_of(latest.message)
    if robot.camera.info.message is not None:
        m.intrinsics_of(robot.camera.info.message)


def _header(h: Any, data: st.DataObject) -> None:
    import rospy

    h.frame_id = data.draw(_frame)
    h.stamp = rospy.Time(data.draw(st.integers(0, 2**32 - 1)), data.draw(st.integers(0, 999_999_999)))


def _sensor(drawn: tuple[str, st.DataObject]) -> tuple[str, Any]:
    """A genpy message for `topic` that can cross the wire: a driver's with one field broken (or
    none), or one made of hostile values throughout."""
    topic, data = drawn
    how = data.draw(st.sampled_from(["valid", "broken", "broken", "hostile"]))
    if how == "hostile":
        return topic, _hostile(topic, data)
    msg = _valid(topic, data.draw(_good_frame), data.draw(st.floats(0, 1e6)))
    if how == "broken":
        path, values = data.draw(st.sampled_from(BREAKS[topic]))
        *parents, name = path.split(".")
        target = msg
        for parent in parents:
            target = getattr(target, parent)
        setattr(target, name, data.draw(values))
    return topic, msg


def _hostile(topic: str, data: st.DataObject) -> Any:
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import BatteryState, CameraInfo, Image, LaserScan

    f64 = lambda: data.draw(_f64)  # noqa: E731
    f32 = lambda: data.draw(_f32)  # noqa: E731
    if topic in ("odom", "amcl_pose"):
        msg = Odometry() if topic == "odom" else PoseWithCovarianceStamped()
        p = msg.pose.pose
        p.position.x, p.position.y, p.position.z = f64(), f64(), f64()
        p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = f64(), f64(), f64(), f64()
        msg.pose.covariance = data.draw(st.lists(_f64, min_size=36, max_size=36))
        if topic == "odom":
            msg.twist.twist.linear.x, msg.twist.twist.angular.z = f64(), f64()
            msg.child_frame_id = data.draw(_frame)
    elif topic == "scan":
        msg = LaserScan()
        msg.angle_min, msg.angle_max, msg.angle_increment = f32(), f32(), f32()
        msg.range_min, msg.range_max, msg.time_increment, msg.scan_time = f32(), f32(), f32(), f32()
        n = data.draw(st.sampled_from([0, 1, 10, BEAMS - 1, BEAMS, BEAMS + 1]))
        msg.ranges = data.draw(st.lists(_f32, min_size=min(n, 3), max_size=min(n, 3))) + [3.0] * max(0, n - 3)
        msg.intensities = [1.0] * data.draw(st.sampled_from([0, n, 5]))
    elif topic == "battery":
        msg = BatteryState()
        msg.percentage, msg.voltage = f32(), f32()
        msg.power_supply_status = data.draw(st.integers(0, 255))
    elif topic == "camera/rgb/camera_info":
        msg = CameraInfo()
        msg.width, msg.height = data.draw(st.integers(0, 2**32 - 1)), data.draw(st.integers(0, 640))
        msg.K = data.draw(st.lists(_f64, min_size=9, max_size=9))
        msg.D = data.draw(st.lists(_f64, max_size=20))
    else:
        msg = Image()
        msg.width, msg.height = data.draw(st.integers(0, 12)), data.draw(st.integers(0, 12))
        msg.encoding = data.draw(st.sampled_from(["rgb8", "bgr8", "mono8", "16UC1", "32FC1", "yuv422", ""]))
        msg.step = data.draw(st.integers(0, 2**32 - 1) | st.integers(0, 40))
        msg.is_bigendian = data.draw(st.integers(0, 255))
        msg.data = data.draw(st.binary(max_size=500))
    _header(msg.header, data)
    return msg


def _valid(topic: str, marker: str, now: float) -> Any:
    """A message on `topic` a driver would send, with `marker` as its frame id (the sentinel)."""
    import numpy as np

    from hal.interfaces import CameraIntrinsics, LidarScan, Odometry, Velocity
    from hal.ros import messages as m
    from tests.security.ros_robot import START

    if topic == "odom":
        return m.odometry_msg(Odometry(START, Velocity(), now), marker, "base_link", 0.0)
    if topic == "scan":
        angles = np.linspace(-math.pi, math.pi, BEAMS, endpoint=False)
        return m.scan_msg(LidarScan(angles, np.full(BEAMS, 3.0), 10.0, now), marker, 0.0)
    if topic == "amcl_pose":
        return m.pose_msg(START, marker, now, 0.0)
    if topic == "battery":
        msg = m.battery_msg(80.0, False, now, 0.0)
        msg.header.frame_id = marker
        return msg
    if topic == "camera/rgb/camera_info":
        return m.camera_info_msg(CameraIntrinsics(8, 6, 10.0, 10.0, 4.0, 3.0), marker, now, 0.0)
    if topic == "camera/rgb/image_raw":
        return m.image_msg(np.zeros((6, 8, 3), np.uint8), "rgb8", marker, now, 0.0)
    return m.image_msg(np.ones((6, 8), np.float32), "32FC1", marker, now, 0.0)
