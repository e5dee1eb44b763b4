"""`bwi sim serve`: the pybullet simulation dressed as ROS robots (our stand-in for Gazebo).

For each robot, under its namespace (the root for a single robot, `/<robot>/...` for several), it
publishes what a BWIBot's drivers and
navigation stack publish: `odom` (nav_msgs/Odometry, each step), `scan` (sensor_msgs/LaserScan,
10 Hz), `amcl_pose` (our AMCL's estimate), `battery` (sensor_msgs/BatteryState, 1 Hz), the camera
(`camera/rgb/image_raw`, `camera/depth/image_raw`, `camera/rgb/camera_info`, 5 Hz and only while
someone listens), `tf` (map -> odom -> base_link) and `tf_static` with `robot_description`
(hal.serve.frames: the lidar's and camera's mounts), and each floor's map (hal.serve.maps); it takes
`cmd_vel` (with a base's watchdog: no command for half a second stops it) and serves move_base
backed by `hal/nav` (hal.serve.move_base: the action, `move_base_simple/goal`, `make_plan`,
`clear_costmaps`), and the robot side of dialog (hal.serve.dialog: the simulated people answer) and
the arm (hal.serve.arm: the simulated Panda at its table).
`/clock` carries the simulated time, and `/use_sim_time` is set, so nodes follow it. What it takes
in (cmd_vel, initialpose, move_base goals, dialog, arm) is checked first (hal.ros.checks): a bad
message is dropped and logged, a bad goal rejected with the reason, and the world steps on.

It paces itself to `rate` times real time (the served world has no reason to wait for anyone:
clients keep up or see late data, as with a real robot).
"""

from __future__ import annotations

import math
import queue
import threading
from collections.abc import Callable

import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped, Twist
from nav_msgs.msg import Odometry as OdometryMsg
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, CameraInfo, Image, LaserScan
from tf2_msgs.msg import TFMessage

from hal.clock import Pacer
from hal.interfaces import Pose2D, Velocity
from hal.ros import checks
from hal.ros import messages as m
from hal.ros.checks import guarded
from hal.ros.config import namespace_of
from hal.serve.arm import ArmServer
from hal.serve.covariance import OdometryCovariance
from hal.serve.dialog import DialogServer
from hal.serve.frames import RobotFrames, StaticFrames
from hal.serve.maps import SimMaps
from hal.serve.move_base import MoveBaseServer
from hal.sim import SimBackend, SimConfig
from hal.sim.robot import SimRobot
from hal.sim.warm import warm_up
from world.building import Building

STEP = 0.05  # seconds of simulated time per step
CMD_TIMEOUT = 0.5  # seconds without cmd_vel before the base stops (as a base driver's watchdog)
BATTERY_PERIOD, CAMERA_PERIOD = 1.0, 0.2
EPOCH = 0.0  # the served ROS time is the simulated time


class ServedRobot:
    """One simulated robot's topics and move_base server."""

    def __init__(self, robot: SimRobot, namespace: str):
        self.robot, self.ns = robot, namespace.rstrip("/")
        ns = self.ns
        self.odom = rospy.Publisher(f"{ns}/odom", OdometryMsg, queue_size=5)
        self.scan = rospy.Publisher(f"{ns}/scan", LaserScan, queue_size=2)
        self.amcl = rospy.Publisher(f"{ns}/amcl_pose", PoseWithCovarianceStamped, queue_size=2, latch=True)
        self.battery = rospy.Publisher(f"{ns}/battery", BatteryState, queue_size=1, latch=True)
        self.rgb = rospy.Publisher(f"{ns}/camera/rgb/image_raw", Image, queue_size=1)
        self.depth = rospy.Publisher(f"{ns}/camera/depth/image_raw", Image, queue_size=1)
        self.info = rospy.Publisher(f"{ns}/camera/rgb/camera_info", CameraInfo, queue_size=1, latch=True)
        self._command: tuple[Velocity, float] | None = None  # the latest cmd_vel and when it came (sim time)
        self._lock = threading.Lock()
        rospy.Subscriber(f"{ns}/cmd_vel", Twist, guarded(f"{ns}/cmd_vel", checks.velocity, self._on_cmd_vel),
                         queue_size=1)
        rospy.Subscriber(f"{ns}/initialpose", PoseWithCovarianceStamped,
                         guarded(f"{ns}/initialpose", checks.pose_with_covariance, self._on_initial_pose), queue_size=1)
        self._initial: queue.Queue[Pose2D] = queue.Queue()
        self.move_base = MoveBaseServer(robot, ns)
        self.dialog = DialogServer(robot, ns)
        self.arm = ArmServer(robot, ns)
        self.frames = RobotFrames(robot.world.config.robot, ns, self.frame)
        self.odometry_covariance = OdometryCovariance(robot.base.noise)
        self.maps = SimMaps(robot, ns, m.ros_time(0.0, EPOCH))  # map, floor, change_floor ... (hal.serve.maps)
        self._scan_stamp = -1.0
        self._next_battery = self._next_camera = 0.0
        self._now = 0.0

    def frame(self, name: str) -> str:
        return f"{self.ns.lstrip('/')}/{name}" if self.ns else name

    # -- incoming (rospy's threads) ---------------------------------------------------------

    def _on_cmd_vel(self, msg: Twist) -> None:
        with self._lock:
            self._command = (m.velocity_of(msg), self._now)

    def _on_initial_pose(self, msg: PoseWithCovarianceStamped) -> None:
        self._initial.put(m.pose_of(msg, ""))

    # -- each step (the serving thread) -------------------------------------------------------

    def before_step(self, now: float) -> None:
        self._now = now
        self.dialog.before_step()
        self.arm.before_step()
        self.maps.before_step()
        navigator = self.robot.navigator
        while not self._initial.empty():
            pose = self._initial.get()
            navigator.localize_at(pose, (0.2, 0.2, 0.1))
        self.move_base.before_step(now)
        if not self.move_base.active:  # cmd_vel drives the base only while move_base is idle, as on a robot
            with self._lock:
                command = self._command
            if command is not None:
                velocity, since = command
                self.robot.base.set_velocity(velocity if now - since <= CMD_TIMEOUT else Velocity())

    def after_step(self, now: float) -> list[TransformStamped]:
        robot, navigator = self.robot, self.robot.navigator
        self.maps.after_step(m.ros_time(now, EPOCH))  # a ride's new floor before anything said after it
        odometry, covariance = robot.base.odometry(), self.odometry_covariance
        covariance.update(odometry.pose, odometry.stamp)
        self.odom.publish(m.odometry_msg(odometry, self.frame("odom"), self.frame("base_link"), EPOCH,
                                         covariance.pose, covariance.twist))
        scan = robot.lidar.scan()
        if scan.stamp > self._scan_stamp:
            self._scan_stamp = scan.stamp
            self.scan.publish(m.scan_msg(scan, self.frames.laser, EPOCH))
            self.amcl.publish(m.pose_msg(navigator.pose(), "map", now, EPOCH, covariance=navigator.filter.covariance()))
        if now >= self._next_battery:
            self._next_battery = now + BATTERY_PERIOD
            self.battery.publish(m.battery_msg(robot.battery.level(), robot.battery.charging(), now, EPOCH))
        if now >= self._next_camera and (self.rgb.get_num_connections() or self.depth.get_num_connections()):
            self._next_camera = now + CAMERA_PERIOD
            image = robot.camera.capture()
            frame = self.frames.camera
            self.info.publish(m.camera_info_msg(image.intrinsics, frame, now, EPOCH))
            self.rgb.publish(m.image_msg(image.rgb, "rgb8", frame, now, EPOCH))
            self.depth.publish(m.image_msg(image.depth.astype("float32"), "32FC1", frame, now, EPOCH))
        self.move_base.after_step(now)
        self.dialog.after_step()
        self.arm.after_step()
        return self.frames.moving(odometry.pose, navigator.pose(), now, EPOCH)

    def close(self) -> None:
        self.move_base.close()
        self.maps.close()


class SimServer:
    """Steps a SimBackend and serves its robots over ROS until stopped."""

    def __init__(self, building: Building, robots: list[tuple[str, Pose2D]], seed: int = 0, rate: float = 1.0,
                 config: SimConfig | None = None, on_step: Callable[[], None] | None = None):
        """`on_step`: called after each step, once the step is published (`bwi sim serve --foxglove`
        serves the world to Foxglove from it); it may be set later, before `serve`."""
        if robots:  # compile now, not with the clock running (hal.sim.warm)
            warm_up(building, robots[0][1])
        self.backend = SimBackend(building, robots, seed, lambda event: None, config)
        self.rate = rate
        rospy.set_param("/use_sim_time", True)
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10)
        self.tf = rospy.Publisher("/tf", TFMessage, queue_size=10)
        self.served = [ServedRobot(robot, namespace_of(name, len(robots)))
                       for robot, (name, _) in zip(self.backend.robots, robots)]
        self.static = StaticFrames([served.frames for served in self.served], EPOCH)
        self.stopped = threading.Event()
        self.steps = 0
        self.on_step = on_step

    @property
    def now(self) -> float:
        return self.backend.world.now

    def step(self) -> None:
        for served in self.served:
            served.before_step(self.now)
        self.backend.step(STEP)
        self.steps += 1
        now = self.now
        self.clock.publish(Clock(clock=m.ros_time(now, EPOCH)))
        transforms = [t for served in self.served for t in served.after_step(now)]
        self.tf.publish(TFMessage(transforms=transforms))
        if self.on_step is not None:
            self.on_step()

    def serve(self, seconds: float = math.inf) -> None:
        """Step paced to `rate` x real time (0: as fast as it can) for `seconds` of simulated time."""
        pacer, start_sim = Pacer(self.rate), self.now
        while not self.stopped.is_set() and not rospy.is_shutdown() and self.now - start_sim < seconds:
            self.step()
            pacer.wait(self.now - start_sim)

    def close(self) -> None:
        for served in self.served:
            served.close()
        self.static.close()
        self.backend.close()
