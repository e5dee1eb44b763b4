"""Robot interfaces (Protocols) and the plain dataclasses that cross them.

A backend (simulation or real robot) implements `Backend` and a `Robot` per robot. Skills only
ever see these types, never pybullet or ROS. Ground truth of a simulated world is not reachable
from here: `Base.odometry()` is what the wheels report (it drifts), a lidar scan is what the
laser sees, a door's state is known only when the robot can see the door.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, TypeVar

import numpy as np

from hal.request import Request

if TYPE_CHECKING:
    from hal.keyboard import Keyboard


@dataclass(frozen=True)
class Pose2D:
    """A pose on one floor: metres and radians in the floor's map frame."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    floor: str = ""

    def distance_to(self, other: "Pose2D") -> float:
        return math.hypot(other.x - self.x, other.y - self.y)


@dataclass(frozen=True)
class Velocity:
    """A velocity command or reading: linear (m/s, forward) and angular (rad/s, counter-clockwise)."""

    linear: float = 0.0
    angular: float = 0.0


@dataclass(frozen=True)
class DriveLimits:
    """Speed and acceleration limits of a base (BWIBot defaults)."""

    max_linear: float = 0.75
    max_angular: float = 1.0
    linear_accel: float = 1.0
    angular_accel: float = 2.0

    def clip(self, command: Velocity) -> Velocity:
        """The command within the speed limits."""
        return Velocity(max(-self.max_linear, min(self.max_linear, command.linear)),
                        max(-self.max_angular, min(self.max_angular, command.angular)))

    def ramp(self, current: Velocity, target: Velocity, dt: float) -> Velocity:
        """Where the velocity gets from `current` towards `target` in dt within the acceleration limits."""
        def toward(now: float, want: float, step: float) -> float:
            return now + max(-step, min(step, want - now))
        return Velocity(toward(current.linear, target.linear, self.linear_accel * dt),
                        toward(current.angular, target.angular, self.angular_accel * dt))


@dataclass(frozen=True)
class Odometry:
    """What the wheels report: the integrated pose and the current velocity."""

    pose: Pose2D
    velocity: Velocity
    stamp: float


@dataclass(frozen=True)
class LidarScan:
    """A planar scan: one range per angle (radians, the lidar's frame, 0 = ahead); inf = no return.
    `mount` is where the lidar sits on the base (x, y metres, yaw; hal.robot_description.in_base turns
    beams into points on the base)."""

    angles: np.ndarray
    ranges: np.ndarray
    range_max: float
    stamp: float
    mount: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CameraIntrinsics:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True)
class CameraImage:
    """An RGB image (H x W x 3, uint8) and its depth (H x W, metres; inf = nothing seen)."""

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: CameraIntrinsics
    stamp: float


@dataclass(frozen=True)
class ArmReading:
    """What the arm sensed during an action: end-effector force/torque and joint positions."""

    success: bool
    forces: np.ndarray  # (6,) N and N·m at the wrist
    joints: np.ndarray  # joint positions, radians (fingers last)
    message: str = ""


@dataclass(frozen=True)
class Hypothesis:
    """One reading of what a person said, with the recogniser's score (0..1)."""

    text: str
    score: float


@dataclass(frozen=True)
class Question:
    """Something the robot asks a person. `kind` tells a person what is wanted:
    free (any text), choice (one of `choices`), where_is (`about` a person), open_door (`about` a door),
    favour (do something simple for the robot, `about` what: hand over mail; answered yes or no),
    identity (are you `about`? yes or no), request (which `about` = item / room / person of what they
    want, one of `choices`), confirm (`about` = "item=coffee": yes or no), heard_right (did you say
    `about`? yes or no). A question `to` someone is answered only by them."""

    text: str
    kind: str = "free"
    about: str = ""
    choices: tuple[str, ...] = ()
    to: str = ""


@dataclass(frozen=True)
class NavigationFeedback:
    distance_left: float
    stamp: float


class Base(Protocol):
    """Velocity-level control of a differential-drive base."""

    def set_velocity(self, command: Velocity) -> None: ...

    def odometry(self) -> Odometry: ...

    def stop(self) -> None:
        """Command zero velocity now."""
        ...


class Navigator(Protocol):
    """Navigation-level control: go to a pose on a floor, avoiding obstacles."""

    def go_to(self, pose: Pose2D) -> Request[NavigationFeedback]:
        """Drive to `pose` on the robot's current floor; pending until there, failed if it cannot."""
        ...

    def cancel(self) -> None: ...

    def pose(self) -> Pose2D:
        """Where the robot believes it is (its localization's estimate, on its current floor)."""
        ...

    def path(self) -> list[tuple[float, float]]:
        """The way it means to go to its goal, on its current floor (empty when it has none)."""
        ...

    def pause(self, seconds: float) -> None:
        """Stand still for `seconds` (0: go on now), keeping the goal: its request stays pending, and
        the time paused does not count as being stuck."""
        ...

    def change_floor(self, floor: str, pose: Pose2D) -> None:
        """The robot is now on `floor` at `pose` (after an elevator ride): that floor's map, localized there."""
        ...

    def localize_at(self, pose: Pose2D, std: tuple[float, float, float]) -> None:
        """Start localization again around `pose` on this floor, within `std` (x, y metres, theta radians),
        as an operator's initial pose."""
        ...

    def can_reach(self, floor: str, x: float, y: float) -> bool:
        """Whether its map lets it be driven to (x, y) on `floor` (False: a place its planner can never
        reach, such as a room whose doorways the map leaves narrower than the robot)."""
        ...


class Lidar(Protocol):
    def scan(self) -> LidarScan:
        """The latest scan (the backend refreshes it at the sensor's rate)."""
        ...


class Camera(Protocol):
    def capture(self) -> CameraImage:
        """Take an RGB-D picture now (costly in simulation: call when needed, not every tick)."""
        ...

    @property
    def intrinsics(self) -> CameraIntrinsics: ...

    @property
    def mount(self) -> tuple[float, float]:
        """Where the camera sits on the robot: metres forward of the centre, and up from the floor."""
        ...


class Arm(Protocol):
    """Manipulation as the I Spy robot explored objects: each action senses forces and joints."""

    def reach(self, target: str) -> Request[ArmReading]:
        """Put the object within the arm's reach (on the table before it) and look at it."""
        ...

    def look(self) -> Request[ArmReading]: ...

    def point(self, target: str) -> Request[ArmReading]:
        """Point at an object within reach, for a person to see which one."""
        ...

    def grasp(self) -> Request[ArmReading]: ...

    def lift(self) -> Request[ArmReading]: ...

    def hold(self) -> Request[ArmReading]: ...

    def lower(self) -> Request[ArmReading]: ...

    def release(self) -> Request[ArmReading]:
        """Open the fingers where the hand is: after `lower`, the object is set down."""
        ...

    def drop(self) -> Request[ArmReading]: ...

    def push(self) -> Request[ArmReading]: ...

    def press(self) -> Request[ArmReading]: ...


class Voice(Protocol):
    def say(self, text: str) -> None: ...

    def listen(self, timeout: float) -> Request[list[Hypothesis]]:
        """What a person says next (n-best hypotheses), or FAILED on silence."""
        ...

    def ask(self, question: Question, timeout: float) -> Request[list[Hypothesis]]:
        """Say the question, then listen for the answer."""
        ...


PICTURES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}  # what a screen shows, by suffix


class Screen(Protocol):
    def show(self, text: str, image: str = "") -> None:
        """Show `text`, and with it the picture in the file `image` (PNG or JPEG) when one is named."""
        ...

    def ask(self, question: Question, timeout: float) -> Request[str]:
        """Show the question and wait for a typed answer or a chosen option."""
        ...


@dataclass(frozen=True)
class TrackedBody:
    """One person a body tracker (a Kinect v2) reports in a frame: its tracking id, its joints in the
    camera's frame (x right, y up, z forward, metres; joints not tracked are left out), the joints it
    only inferred, and the person's depth pixels (a crop around them, metres, 0 = not them) if any."""

    id: str
    joints: dict[str, tuple[float, float, float]]
    inferred: frozenset[str]
    depth: np.ndarray | None


@dataclass(frozen=True)
class BodyFrame:
    bodies: tuple[TrackedBody, ...]
    stamp: float


class BodyTracker(Protocol):
    """The skeletons of the people in front of the robot (the BWIBots' Kinect v2 and its SDK)."""

    def frame(self) -> BodyFrame:
        """The latest frame (the backend refreshes it at the sensor's rate)."""
        ...

    def want_depth(self) -> None:
        """Give each body's depth crop from now on (a tracker may leave `depth` None until asked:
        a simulated one renders it, at a cost)."""
        ...


class DoorSensor(Protocol):
    def state(self, door: str) -> str:
        """'open', 'closed', or 'unknown' when the door is out of the robot's sight."""
        ...


OUT_OF_SERVICE = "is out of service"  # how a call to an elevator that will not come fails: "ELEVATOR is out of service"


class Elevator(Protocol):
    def call(self, elevator: str, floor: str) -> Request[str]:
        """Bring the cab to `floor` and open its door there (result: the floor). An elevator out of
        service fails the call with the reason `f"{elevator} {OUT_OF_SERVICE}"`."""
        ...

    def ride(self, elevator: str, floor: str) -> Request[str]:
        """With the robot in the cab: close the door, go to `floor`, open it (result: the floor)."""
        ...


class Battery(Protocol):
    def level(self) -> float:
        """Charge left, percent."""
        ...

    def charging(self) -> bool:
        """Whether it is charging now (docked at a charger)."""
        ...


class Robot(Protocol):
    """One robot as a backend provides it."""

    name: str
    base: Base
    lidar: Lidar
    camera: Camera
    arm: Arm
    voice: Voice
    screen: Screen
    doors: DoorSensor | None  # given by the app from the robot's lidar (perception.doors), not by the backend
    elevator: Elevator
    battery: Battery
    navigator: Navigator | None  # hal/nav (next issue) where the robot has none of its own
    skeletons: BodyTracker | None  # a depth camera's body tracking, where the robot has one

    def stop(self) -> None:
        """Bring the robot to a safe stop: zero velocity and cancel anything in progress."""
        ...


class Backend(Protocol):
    """A world of robots: the simulation, or the real robots. `step` advances it by dt seconds."""

    robots: list[Robot]
    keyboard: Keyboard | None  # the person at this computer, when they answer the robot (hal.keyboard)

    def step(self, dt: float) -> None: ...

    def people(self) -> dict[str, tuple[float, float, str]]:
        """Where the people around are (x, y, floor) as far as the backend knows: the simulation's truth."""
        ...

    def close(self) -> None: ...


class BackendError(RuntimeError):
    """A backend cannot reach its robots: no ROS master, a robot whose topics are silent."""


Angle = TypeVar("Angle", float, np.ndarray)


def wrap_angle(angle: Angle) -> Angle:
    """Map an angle (or each of an array of them) to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi
