"""BWI's semantic layers of a floor as rviz draws them: its doors and its locations as
visualization_msgs/MarkerArray, for the multimap server (hal.serve.maps).

Each array starts with a DELETEALL, so a viewer that showed another floor's layer forgets it; then,
per door, a slab across the doorway (green when the building says it is open by default, red when
closed) and its name, and per location, its outline (where the building has a polygon) and its name
at its centre. Marker ids are the place's rank by name, so the same floor always gives the same ids.
These are the building's layers as its files say (doors.yaml, locations.yaml), not the doors' state
now: that is what the robot perceives (perception.doors).
"""

from __future__ import annotations

import math

import rospy
from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from hal.ros import messages as m
from world.building import Building

DOOR_HEIGHT, DOOR_DEPTH = 2.0, 0.1  # metres: the slab drawn across a doorway
TEXT_HEIGHT, TEXT_UP = 0.4, 2.3  # metres: a name's letters, and how high above the floor it floats
OPEN, CLOSED = ColorRGBA(0.1, 0.8, 0.2, 0.8), ColorRGBA(0.9, 0.1, 0.1, 0.8)
OUTLINE, NAME = ColorRGBA(0.2, 0.4, 1.0, 0.9), ColorRGBA(1.0, 1.0, 1.0, 1.0)


def door_markers(building: Building, floor: str, frame: str, stamp: rospy.Time) -> MarkerArray:
    markers = [_clear(frame, stamp)]
    for i, door in enumerate(sorted((d for d in building.doors.values() if d.floor == floor), key=lambda d: d.name)):
        (x1, y1), (x2, y2) = door.corners
        slab = _marker(frame, stamp, "doors", i, Marker.CUBE, OPEN if door.open_by_default else CLOSED)
        slab.pose.position.x, slab.pose.position.y, slab.pose.position.z = *door.centre, DOOR_HEIGHT / 2
        slab.pose.orientation = m.quaternion_of(math.atan2(y2 - y1, x2 - x1))
        slab.scale.x, slab.scale.y, slab.scale.z = max(door.width, 0.05), DOOR_DEPTH, DOOR_HEIGHT
        markers += [slab, _name(frame, stamp, "door_names", i, door.name, door.centre)]
    return MarkerArray(markers=markers)


def location_markers(building: Building, floor: str, frame: str, stamp: rospy.Time) -> MarkerArray:
    markers = [_clear(frame, stamp)]
    places = sorted((loc for loc in building.locations.values() if loc.floor == floor), key=lambda loc: loc.name)
    for i, place in enumerate(places):
        if len(place.polygon) >= 3:
            outline = _marker(frame, stamp, "locations", i, Marker.LINE_STRIP, OUTLINE)
            outline.pose.orientation.w = 1.0
            outline.scale.x = 0.05  # the line's width
            outline.points = [Point(x, y, 0.02) for x, y in [*place.polygon, place.polygon[0]]]
            markers.append(outline)
        markers.append(_name(frame, stamp, "location_names", i, place.name, place.centre))
    return MarkerArray(markers=markers)


def _marker(frame: str, stamp: rospy.Time, ns: str, number: int, kind: int, colour: ColorRGBA) -> Marker:
    marker = Marker(type=kind, action=Marker.ADD, ns=ns, id=number, color=colour, frame_locked=True)
    marker.header.frame_id, marker.header.stamp = frame, stamp
    return marker


def _name(frame: str, stamp: rospy.Time, ns: str, number: int, text: str, at: tuple[float, float]) -> Marker:
    label = _marker(frame, stamp, ns, number, Marker.TEXT_VIEW_FACING, NAME)
    label.text = text
    label.pose.position.x, label.pose.position.y, label.pose.position.z = at[0], at[1], TEXT_UP
    label.pose.orientation.w = 1.0
    label.scale.z = TEXT_HEIGHT
    return label


def _clear(frame: str, stamp: rospy.Time) -> Marker:
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id, clear.header.stamp = frame, stamp
    return clear
