"""The floor plan's layout as people describe it: which rooms share a wall, which face each other
across a corridor, which lie at a corridor's end or in a corner of the floor, and where north is.

Plain geometry over the building's outlines (metres, map frame) and doors; places.py turns it into
ASP facts. What each relation means:

    shared_wall(a, b)  metres of wall two outlines share: parallel edges at most WALL apart, summed
                       over how far they run side by side
    facing(a, b)       two doors onto one corridor, in parallel walls, opposite each other: at least
                       a metre and at most CORRIDOR apart across, at most FACING apart along
    across(a, b)       two rooms on either side of a corridor, overlapping along it by OVERLAP or
                       more, with the middle of the gap between them inside a corridor; across_near:
                       at most ASKEW apart along it instead
    Corridor.at_end    a point (a room's door, else its centre) within END (or the corridor's width
                       and a half metre more) of either end of the corridor's long axis
    corners(floor)     the corners of the floor's outline (its convex hull, simplified): a room
                       within CORNER of one is a corner room
    Frame              the building's north (heading counterclockwise from +x, 90 = +y), east 90
                       degrees clockwise from it: map points as (east, north)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from world.building import Building, Door
from world.geometry import Point

WALL = 0.8  # metres between two outlines that share a wall (the wall, and the map's margins)
OVERLAP = 1.0  # metres two neighbours' outlines run side by side
CORRIDOR = 6.0  # metres, at most, across a corridor
FACING = 2.5  # metres two facing doors may be apart along the corridor
ASKEW = 4.0  # metres apart along a corridor that two rooms across it may be, read loosely
END = 3.0  # metres from a corridor's end that are still "at the end"
CORNER = 1.5  # metres from a corner of the floor's outline to a corner room
PARALLEL = math.sin(math.radians(15))


@dataclass(frozen=True)
class Frame:
    """Where the building says north is: `north` degrees counterclockwise from the map's +x."""

    north: float = 90.0

    def east_north(self, x: float, y: float) -> tuple[float, float]:
        t = math.radians(self.north)
        return x * math.sin(t) - y * math.cos(t), x * math.cos(t) + y * math.sin(t)


@dataclass(frozen=True)
class Box:
    x0: float
    y0: float
    x1: float
    y1: float

    @classmethod
    def of(cls, polygon: list[Point], centre: Point) -> Box:
        if not polygon:
            x, y = centre
            return cls(x - 0.5, y - 0.5, x + 0.5, y + 0.5)
        xs, ys = [p[0] for p in polygon], [p[1] for p in polygon]
        return cls(min(xs), min(ys), max(xs), max(ys))

    def distance(self, x: float, y: float) -> float:
        return math.hypot(max(self.x0 - x, 0.0, x - self.x1), max(self.y0 - y, 0.0, y - self.y1))

    def gap(self, other: Box) -> float:
        """How far apart two boxes are (0 when they touch or overlap)."""
        return math.hypot(max(other.x0 - self.x1, self.x0 - other.x1, 0.0),
                          max(other.y0 - self.y1, self.y0 - other.y1, 0.0))


def shared_wall(a: list[Point], b: list[Point]) -> float:
    """Metres of wall two outlines share: their parallel edges at most WALL apart, side by side."""
    if len(a) < 2 or len(b) < 2:
        return 0.0
    p0, q0 = np.asarray(a, float), np.asarray(b, float)
    p1, q1 = np.roll(p0, -1, axis=0), np.roll(q0, -1, axis=0)
    d = p1 - p0
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 1e-6
    p0, d, length = p0[keep], d[keep], length[keep]
    u = d / length[:, None]
    e = q1 - q0
    e_len = np.hypot(e[:, 0], e[:, 1])
    keep = e_len > 1e-6
    q0, q1, e, e_len = q0[keep], q1[keep], e[keep], e_len[keep]
    v = e / e_len[:, None]
    parallel = np.abs(u[:, None, 0] * v[None, :, 1] - u[:, None, 1] * v[None, :, 0]) < PARALLEL

    def across(q: np.ndarray) -> np.ndarray:  # distance of q's points from each of a's edge lines
        r = q[None, :, :] - p0[:, None, :]
        return np.abs(u[:, None, 0] * r[..., 1] - u[:, None, 1] * r[..., 0])

    def along(q: np.ndarray) -> np.ndarray:
        r = q[None, :, :] - p0[:, None, :]
        return u[:, None, 0] * r[..., 0] + u[:, None, 1] * r[..., 1]

    near = (across(q0) <= WALL) & (across(q1) <= WALL)
    t0, t1 = along(q0), along(q1)
    lo = np.maximum(np.minimum(t0, t1), 0.0)
    hi = np.minimum(np.maximum(t0, t1), length[:, None])
    overlap = np.where(parallel & near, np.clip(hi - lo, 0.0, None), 0.0)
    return float(min(overlap.sum(), overlap.max(axis=0).sum(), overlap.max(axis=1).sum()))


def facing(a: Door, b: Door) -> bool:
    """Whether two doors face each other across a corridor (see the module's docstring)."""
    (ax0, ay0), (ax1, ay1) = a.corners
    (bx0, by0), (bx1, by1) = b.corners
    ua, ub = np.array([ax1 - ax0, ay1 - ay0]), np.array([bx1 - bx0, by1 - by0])
    if np.linalg.norm(ua) < 1e-6 or np.linalg.norm(ub) < 1e-6:
        return False
    ua, ub = ua / np.linalg.norm(ua), ub / np.linalg.norm(ub)
    if abs(float(ua @ ub)) < math.cos(math.radians(20)):
        return False
    d = np.array(b.centre) - np.array(a.centre)
    along, across_ = abs(float(d @ ua)), abs(float(ua[0] * d[1] - ua[1] * d[0]))
    return 1.0 <= across_ <= CORRIDOR and along <= FACING


def across(building: Building, a: Box, b: Box, floor: str, overlap: float = OVERLAP) -> bool:
    """Whether two rooms' outlines face each other across a corridor (see the module's docstring); with
    a negative `overlap`, whether they are at most that far apart along it (across_near)."""
    along_x = min(a.x1, b.x1) - max(a.x0, b.x0)
    along_y = min(a.y1, b.y1) - max(a.y0, b.y0)
    gap_y = max(b.y0 - a.y1, a.y0 - b.y1)
    gap_x = max(b.x0 - a.x1, a.x0 - b.x1)
    middles = []
    if along_x >= overlap and WALL < gap_y <= CORRIDOR:
        middles.append(((max(a.x0, b.x0) + min(a.x1, b.x1)) / 2, (min(a.y1, b.y1) + max(a.y0, b.y0)) / 2))
    if along_y >= overlap and WALL < gap_x <= CORRIDOR:
        middles.append(((min(a.x1, b.x1) + max(a.x0, b.x0)) / 2, (max(a.y0, b.y0) + min(a.y1, b.y1)) / 2))
    for x, y in middles:
        there = building.location_at(x, y, floor)
        if there is not None and building.locations[there].kind == "corridor":
            return True
    return False


@dataclass(frozen=True)
class Corridor:
    """A corridor's long axis: its middle, direction, half its length and its width (metres)."""

    centre: Point
    axis: Point
    half: float
    width: float

    @classmethod
    def of(cls, polygon: list[Point]) -> Corridor:
        (cx, cy), (w, h), angle = cv2.minAreaRect(np.asarray(polygon, np.float32))
        t = math.radians(angle)
        if w < h:
            w, h, t = h, w, t + math.pi / 2
        return cls((float(cx), float(cy)), (math.cos(t), math.sin(t)), float(w) / 2, float(h))

    def at_end(self, x: float, y: float) -> bool:
        t = (x - self.centre[0]) * self.axis[0] + (y - self.centre[1]) * self.axis[1]
        return abs(t) >= self.half - max(END, self.width + 0.5)


def corners(polygons: list[list[Point]]) -> list[Point]:
    """The corners of the outline around these polygons: its convex hull, straightened, where it turns
    by 45 degrees or more."""
    points = np.asarray([p for polygon in polygons for p in polygon], np.float32)
    if len(points) < 3:
        return []
    hull = cv2.convexHull(points)
    hull = cv2.approxPolyDP(hull, 1.0, True).reshape(-1, 2)
    out = []
    for i, p in enumerate(hull):
        before, after = p - hull[i - 1], hull[(i + 1) % len(hull)] - p
        if np.linalg.norm(before) < 1e-6 or np.linalg.norm(after) < 1e-6:
            continue
        turn = math.acos(max(-1.0, min(1.0, float(before @ after) / (np.linalg.norm(before) * np.linalg.norm(after)))))
        if turn >= math.radians(45):
            out.append((float(p[0]), float(p[1])))
    return out


def near_corner(polygon: list[Point], centre: Point, corner_points: list[Point]) -> bool:
    """Whether a room's outline comes within CORNER of one of the floor's corners."""
    if len(polygon) < 3:
        return any(math.dist(centre, c) <= CORNER for c in corner_points)
    contour = np.asarray(polygon, np.float32).reshape(-1, 1, 2)
    return any(cv2.pointPolygonTest(contour, c, True) >= -CORNER for c in corner_points)
