"""The map the robot side serves, read by the client: the robot's own map server (`bwi sim serve`
runs one, `bwi map serve` does on a robot that has none, hal/serve/maps.py) is what its amcl and
move_base use, so the client publishes no map of its own; it checks that the robot's agrees with
the mission's building and, after an elevator ride, asks it to change floors.

At start it waits `start_timeout` seconds for `map` (latched) and fails naming the topic when none
comes. Where the robot side serves floors (a latched `floor`, std_msgs/String, and a
`change_floor` service, nav_msgs/LoadMap with the floor's name as `map_url`), the start floor is
made current. A map whose resolution or origin differ from the building's floor is an error: the
mission's poses would land elsewhere on the robot's map (a map of another size with the same
origin and cells agrees where both have cells, and is fine).
"""

from __future__ import annotations

import rospy
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.srv import LoadMap, LoadMapResponse
from std_msgs.msg import String

from hal.interfaces import BackendError
from hal.ros import checks
from hal.ros import messages as m
from hal.ros.config import RosConfig
from hal.ros.node import Latest, TopicSilent, published
from world.building import Building

RESULTS = {LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST: "it has no map of that floor",
           LoadMapResponse.RESULT_INVALID_MAP_DATA: "its map of that floor is invalid",
           LoadMapResponse.RESULT_INVALID_MAP_METADATA: "its map of that floor has invalid metadata",
           LoadMapResponse.RESULT_UNDEFINED_FAILURE: "it did not switch in time"}
ORIGIN_TOLERANCE = 1e-3  # metres (and radians): float32 round trips and YAML's decimals


class NoRobotMap(BackendError):
    """The robot side serves no map, or one that does not agree with the mission's building."""


def floor_name(msg: String) -> String:
    """std_msgs/String naming a floor: printable, at most 256 characters."""
    if not (0 < len(msg.data) <= 256 and msg.data.isprintable()):
        raise checks.Bad(f"a floor named {msg.data[:40]!r}")
    return msg


class RobotMap:
    """The robot side's map and floor, as its map server serves them."""

    def __init__(self, config: RosConfig, building: Building, floor: str):
        self.config, self.building = config, building
        self.map: Latest[GridMsg] = Latest(config.topic("map"), GridMsg, checks.grid)
        self.floor: Latest[String] = Latest(config.topic("floor"), String, floor_name)
        try:
            served = self.map.wait(config.start_timeout)
        except TopicSilent:
            raise NoRobotMap(f"no map on {rospy.resolve_name(config.topic('map'))} within "
                             f"{config.start_timeout:g} s: the robot side serves none (bwi sim serve does; on a "
                             "robot without a map server, run bwi map serve BUILDING)") from None
        if published(config.topic("floor")):
            if self.floor.wait(config.start_timeout).data != floor:
                served = self.change_floor(floor)
        self.agrees(served, floor)

    def change_floor(self, floor: str) -> GridMsg:
        """Make `floor` the robot side's current floor (after a ride): its map once the robot has it."""
        name = self.config.topic("change_floor")
        try:
            rospy.wait_for_service(name, self.config.start_timeout)
        except rospy.ROSException:
            raise NoRobotMap(f"the robot side has no {rospy.resolve_name(name)} service: its map stays that of "
                             f"the floor it has, not floor {floor}") from None
        try:
            answer = rospy.ServiceProxy(name, LoadMap)(map_url=floor)
        except rospy.ServiceException as exc:
            raise NoRobotMap(f"{rospy.resolve_name(name)} failed for floor {floor}: {exc}") from None
        if answer.result != LoadMapResponse.RESULT_SUCCESS:
            why = RESULTS.get(answer.result, f"result {answer.result}")
            raise NoRobotMap(f"the robot side did not change to floor {floor}: {why}")
        try:
            self.floor.wait(self.config.start_timeout, lambda msg: msg.data == floor)
        except TopicSilent:
            raise NoRobotMap(f"{self.floor.topic} did not say floor {floor} within "
                             f"{self.config.start_timeout:g} s of the change") from None
        self.agrees(answer.map, floor)
        return answer.map

    def agrees(self, served: GridMsg, floor: str) -> None:
        """NoRobotMap when the robot's map of `floor` puts a cell elsewhere than the building does."""
        if floor not in self.building.floors:
            return
        ours, info = self.building.floors[floor].grid, served.info
        origin = (info.origin.position.x, info.origin.position.y, m.yaw_of(info.origin.orientation))
        apart = max(abs(a - b) for a, b in zip(ours.origin, origin))
        if not (abs(ours.resolution - info.resolution) <= 1e-6 and apart <= ORIGIN_TOLERANCE):  # NaN: apart too
            raise NoRobotMap(
                f"the robot's map on {self.map.topic} ({info.resolution:g} m/cell, origin {_xyt(origin)}) is "
                f"not the building's floor {floor} ({ours.resolution:g} m/cell, origin {_xyt(ours.origin)}): "
                "run the mission on the robot's building (--building), or serve this one")

    def close(self) -> None:
        self.map.close()
        self.floor.close()


def _xyt(origin: tuple[float, float, float]) -> str:
    return "(" + ", ".join(f"{v:g}" for v in origin) + ")"
