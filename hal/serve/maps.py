"""The robot side's maps: a multimap server as BWI's robots ran (bwi_common's multi_level_map_server
and its level_mux), serving the floor the robot is on and switching when it changes floors.

Under the robot's namespace (the root for one robot, `/<robot>/` for several: each robot is on a
floor of its own, so each has its own `map`, as each would run its own map_server and amcl):

- `map` (nav_msgs/OccupancyGrid, latched) and `map_metadata` (nav_msgs/MapMetaData, latched): the
  current floor's grid, with map_server's values (0 free, 100 occupied, -1 unknown), in `frame`;
- `floor` (std_msgs/String, latched): the current floor's name. bwi_common's level_mux published
  `level_mux/current_level` as multi_level_map_msgs/LevelMetaData, a package Debian does not have:
  its `level_id` is what this carries;
- `doors`, `locations` (visualization_msgs/MarkerArray, latched): BWI's semantic layers of the
  floor (hal.serve.layers), sent again on each switch;
- `static_map` (nav_msgs/GetMap): the current floor's map, as map_server serves it to amcl;
- `change_floor` (nav_msgs/LoadMap): make `map_url`, a floor's name, the current floor. This is
  level_mux's `change_current_level` (multi_level_map_msgs/ChangeCurrentLevel, not in Debian) in
  the standard type of map_server's own `change_map`: it answers with the new floor's map and
  RESULT_SUCCESS, or RESULT_MAP_DOES_NOT_EXIST naming no map for a floor the building lacks. Like
  level_mux it tells the map and localization, not the wheels: the robot is where it is, and the
  client sends `initialpose` after it (level_mux's publish_initial_pose is that message).

`MultimapServer` is the server (what `bwi map serve` runs on a robot that has none);
`SimMaps` runs one for a robot of `bwi sim serve`, following its navigation's floor, so an
elevator ride in the simulation switches the map by itself.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

import rospy
from nav_msgs.msg import MapMetaData
from nav_msgs.msg import OccupancyGrid as GridMsg
from nav_msgs.srv import GetMap, GetMapResponse, LoadMap, LoadMapRequest, LoadMapResponse
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from hal.interfaces import Pose2D
from hal.ros import messages as m
from hal.serve.layers import door_markers, location_markers
from world.building import Building

if TYPE_CHECKING:  # `bwi map serve` runs no simulation: it need not load one
    from hal.sim.robot import SimRobot

SWITCH_LIMIT = 10.0  # seconds (wall clock) a change_floor call waits for the owner of the floor to switch


class MultimapServer:
    """One robot's current floor served over ROS: its map, metadata, name and semantic layers.

    `show(floor)` switches (a no-op for the floor already served). A `change_floor` call switches
    at once, unless `switch` is given: then the call is handed to it (the simulation switches
    between its steps) and answered once the floor is shown, or failed after SWITCH_LIMIT."""

    def __init__(self, building: Building, namespace: str = "", frame: str = "map", floor: str | None = None,
                 switch: Callable[[str], None] | None = None, stamp: rospy.Time | None = None):
        self.building, self.frame, self._switch = building, frame, switch
        ns = namespace.rstrip("/")
        self.topics = {name: f"{ns}/{name}" if ns else name
                       for name in ("map", "map_metadata", "floor", "doors", "locations", "static_map", "change_floor")}
        self._map = rospy.Publisher(self.topics["map"], GridMsg, queue_size=1, latch=True)
        self._metadata = rospy.Publisher(self.topics["map_metadata"], MapMetaData, queue_size=1, latch=True)
        self._floor = rospy.Publisher(self.topics["floor"], String, queue_size=1, latch=True)
        self._doors = rospy.Publisher(self.topics["doors"], MarkerArray, queue_size=1, latch=True)
        self._locations = rospy.Publisher(self.topics["locations"], MarkerArray, queue_size=1, latch=True)
        self.floor: str | None = None
        self.message: GridMsg | None = None  # the current floor's map as sent
        self._shown = threading.Condition()
        self.show(floor or next(iter(building.floors)), stamp)
        self._services = [rospy.Service(self.topics["static_map"], GetMap, self._on_static_map),
                          rospy.Service(self.topics["change_floor"], LoadMap, self._on_change_floor)]

    def show(self, floor: str, stamp: rospy.Time | None = None) -> None:
        """Serve `floor` (one of the building's) from now on, stamped `stamp` (default: ROS time now)."""
        with self._shown:
            if floor == self.floor:
                return
            stamp = rospy.Time.now() if stamp is None else stamp
            grid = m.grid_msg(self.building.floors[floor].grid, self.frame, 0.0, 0.0)
            grid.header.stamp = grid.info.map_load_time = stamp
            # a fresh message each time: rospy keeps the latched one and sends it to later subscribers
            self._metadata.publish(grid.info)
            self._map.publish(grid)
            self._doors.publish(door_markers(self.building, floor, self.frame, stamp))
            self._locations.publish(location_markers(self.building, floor, self.frame, stamp))
            self._floor.publish(String(floor))
            self.floor, self.message = floor, grid
            self._shown.notify_all()

    # -- services (rospy's threads) ------------------------------------------------------------

    def _on_static_map(self, _request: object) -> GetMapResponse:
        with self._shown:
            return GetMapResponse(map=self.message)

    def _on_change_floor(self, request: LoadMapRequest) -> LoadMapResponse:
        floor = str(request.map_url)
        if floor not in self.building.floors:
            rospy.logwarn(f"{self.topics['change_floor']}: no floor '{floor[:80]}' in {self.building.name} "
                          f"(floors: {', '.join(self.building.floors)})")
            return LoadMapResponse(result=LoadMapResponse.RESULT_MAP_DOES_NOT_EXIST)
        if self._switch is None:
            self.show(floor)
        else:
            self._switch(floor)
        with self._shown:
            if not self._shown.wait_for(lambda: self.floor == floor, SWITCH_LIMIT):
                return LoadMapResponse(result=LoadMapResponse.RESULT_UNDEFINED_FAILURE)
            return LoadMapResponse(map=self.message, result=LoadMapResponse.RESULT_SUCCESS)

    def close(self) -> None:
        for service in self._services:
            service.shutdown("the map server stopped")
        for publisher in (self._map, self._metadata, self._floor, self._doors, self._locations):
            publisher.unregister()


class SimMaps:
    """The multimap server of one robot of `bwi sim serve`: it serves the floor the robot's navigation
    is on (an elevator ride switches it), and a `change_floor` call tells that navigation it is on
    another floor at the same spot (between steps, as the served robot takes everything in)."""

    def __init__(self, robot: SimRobot, namespace: str, stamp: rospy.Time):
        self.robot = robot
        self._asked: queue.Queue[str] = queue.Queue()
        self.server = MultimapServer(robot.world.building, namespace, "map", robot.navigator.floor,
                                     self._asked.put, stamp)

    def before_step(self) -> None:
        navigator = self.robot.navigator
        while not self._asked.empty():
            floor = self._asked.get()
            if floor != navigator.floor:
                here = navigator.pose()
                navigator.change_floor(floor, Pose2D(here.x, here.y, here.theta, floor))

    def after_step(self, stamp: rospy.Time) -> None:
        self.server.show(self.robot.navigator.floor, stamp)

    def close(self) -> None:
        self.server.close()
