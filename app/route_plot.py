"""`bwi run --plot route.png`: the robot's route drawn on the floor maps it drove on, with the
places it stopped to ask someone something (floors stacked top to bottom, in the order visited)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from world.building import Building
from world.render import FONT, default_scale, render_floor, to_pixels

ROUTE, ASKED, START = (220, 80, 0), (0, 0, 230), (0, 150, 0)  # BGR


def plot_route(building: Building, route: list[tuple[str, float, float]], asked: list[tuple[str, float, float, str]],
               path: str | Path) -> None:
    """Write the picture. `route`: (floor, x, y) in the map frame; `asked`: (floor, x, y, what)."""
    floors = list(dict.fromkeys(f for f, _, _ in route)) or [next(iter(building.floors))]
    images = []
    for floor in floors:
        scale = default_scale(building, floor)
        image = render_floor(building, floor, scale)
        px = to_pixels(building, floor, scale)
        points = np.array([px(x, y) for f, x, y in route if f == floor], np.int32)
        if len(points) > 1:
            cv2.polylines(image, [points.reshape(-1, 1, 2)], False, ROUTE, max(2, int(scale)), cv2.LINE_AA)
        if len(points) and route[0][0] == floor:
            cv2.circle(image, tuple(int(v) for v in points[0]), int(6 * scale), START, -1)
        for f, x, y, what in asked:
            if f == floor:
                at = px(x, y)
                cv2.drawMarker(image, at, ASKED, cv2.MARKER_TILTED_CROSS, int(10 * scale), 2)
                cv2.putText(image, what, (at[0] + 8, at[1] - 8), FONT, 0.45, ASKED, 1, cv2.LINE_AA)
        images.append(image)
    width = max(i.shape[1] for i in images)
    padded = [cv2.copyMakeBorder(i, 0, 10, 0, width - i.shape[1], cv2.BORDER_CONSTANT, value=(255, 255, 255))
              for i in images]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), np.vstack(padded)):
        raise OSError(f"could not write {path} (is it a .png?)")
