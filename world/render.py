"""Draw a floor of a building as an image: walls, rooms with their names, doors, objects, charger."""

from __future__ import annotations

import cv2
import numpy as np

from world.building import Building
from world.occupancy import FREE, UNKNOWN

FONT = cv2.FONT_HERSHEY_SIMPLEX
OPEN_DOOR, CLOSED_DOOR = (60, 170, 60), (40, 40, 220)  # BGR
OBJECT, CHARGER, ELEVATOR, TEXT = (200, 120, 30), (0, 160, 230), (170, 60, 170), (60, 60, 60)


def default_scale(building: Building, floor: str) -> float:
    """Pixels per cell that fit a floor about 1800 px wide."""
    return max(1.0, min(4.0, 1800 / building.floors[floor].grid.cols))


def to_pixels(building: Building, floor: str, scale: float):
    """(x, y) metres on `floor` -> (column, row) pixels of `render_floor`'s image at `scale`."""
    grid = building.floors[floor].grid
    res, (ox, oy, _) = grid.resolution, grid.origin

    def px(x: float, y: float) -> tuple[int, int]:
        return int(round((x - ox) / res * scale)), int(round((grid.rows - (y - oy) / res) * scale))

    return px


def render_floor(building: Building, floor: str, scale: float | None = None) -> np.ndarray:
    """A BGR image of one floor, north up. `scale` pixels per cell (default: fit about 1800 px wide)."""
    f = building.floors[floor]
    grid = f.grid
    if scale is None:
        scale = default_scale(building, floor)
    base = np.full((grid.rows, grid.cols, 3), 255, np.uint8)
    base[grid.cells == UNKNOWN] = (205, 205, 205)
    base[(grid.cells != FREE) & (grid.cells != UNKNOWN)] = (30, 30, 30)
    image = cv2.resize(np.flipud(base), None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    px = to_pixels(building, floor, scale)

    text_scale = 0.35 * max(1.0, scale / 2)
    for loc in building.locations.values():
        if loc.floor != floor:
            continue
        colour = ELEVATOR if loc.kind == "elevator" else TEXT
        _label(image, loc.name, px(*loc.centre), text_scale, colour)
    for door in building.doors.values():
        if door.floor != floor:
            continue
        colour = OPEN_DOOR if door.open_by_default else CLOSED_DOOR
        cv2.line(image, px(*door.corners[0]), px(*door.corners[1]), colour, max(2, int(scale * 1.5)))
        for pose in door.approach.values():
            cv2.circle(image, px(pose.x, pose.y), max(2, int(scale)), colour, -1)
        _label(image, door.name, px(*door.centre), text_scale * 0.8, colour, dy=-int(6 * scale))
    for thing in building.objects.values():
        if thing.floor == floor:
            cv2.drawMarker(image, px(thing.pose.x, thing.pose.y), OBJECT, cv2.MARKER_DIAMOND, int(8 * scale), 2)
            _label(image, thing.name, px(thing.pose.x, thing.pose.y), text_scale * 0.8, OBJECT, dy=int(10 * scale))
    if building.charger is not None and building.charger.floor == floor:
        p = px(building.charger.pose.x, building.charger.pose.y)
        cv2.drawMarker(image, p, CHARGER, cv2.MARKER_STAR, int(10 * scale), 2)
        _label(image, "charger", p, text_scale * 0.8, CHARGER, dy=int(10 * scale))
    cv2.putText(image, f"{building.name} - floor {floor}", (10, 24), FONT, 0.7, TEXT, 2, cv2.LINE_AA)
    return image


def _label(image: np.ndarray, text: str, at: tuple[int, int], size: float, colour, dy: int = 0) -> None:
    (w, h), _ = cv2.getTextSize(text, FONT, size, 1)
    cv2.putText(image, text, (at[0] - w // 2, at[1] + h // 2 + dy), FONT, size, colour, 1, cv2.LINE_AA)
