"""Occupancy grids and the ROS map_server format (YAML + PGM/PNG) as map_server reads it.

Cells hold 0 (free), 100 (occupied), -1 (unknown) or, in `scale` mode, 1..99. Row 0 is the
bottom of the map (the YAML `origin` is the lower-left pixel), unlike the image, whose row 0
is the top. For planning, unknown counts as occupied (`blocked`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from world.diagnostics import Diagnostic, Diagnostics, LoadError, nearest
from world.yaml_source import YMap, load_yaml

FREE, OCCUPIED, UNKNOWN = 0, 100, -1
MAP_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")


@dataclass
class OccupancyGrid:
    """A floor's map: `cells[row, col]`, row 0 at y = origin y."""

    cells: np.ndarray  # int8
    resolution: float
    origin: tuple[float, float, float]

    @property
    def rows(self) -> int:
        return int(self.cells.shape[0])

    @property
    def cols(self) -> int:
        return int(self.cells.shape[1])

    @property
    def size_m(self) -> tuple[float, float]:
        return self.cols * self.resolution, self.rows * self.resolution

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding map point (x, y); may lie outside the grid."""
        return (math.floor((y - self.origin[1]) / self.resolution),
                math.floor((x - self.origin[0]) / self.resolution))

    def centre_of(self, row: int, col: int) -> tuple[float, float]:
        return (self.origin[0] + (col + 0.5) * self.resolution, self.origin[1] + (row + 0.5) * self.resolution)

    def contains(self, x: float, y: float) -> bool:
        row, col = self.cell_of(x, y)
        return 0 <= row < self.rows and 0 <= col < self.cols

    def is_free(self, x: float, y: float) -> bool:
        row, col = self.cell_of(x, y)
        return 0 <= row < self.rows and 0 <= col < self.cols and self.cells[row, col] == FREE

    @property
    def blocked(self) -> np.ndarray:
        """True where a robot may not plan to go: occupied or unknown."""
        return (self.cells != FREE) & ((self.cells >= 50) | (self.cells == UNKNOWN))


def read_image(path: Path, where: str, pos: tuple[int, int]) -> np.ndarray:
    """An 8-bit grey image as stored (row 0 at the top)."""
    if not path.is_file():
        raise LoadError([Diagnostic(where, *pos, f"map image not found: {path}")])
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise LoadError([Diagnostic(where, *pos, f"cannot read map image: {path}")])
    if image.ndim == 3:  # colour or alpha: map_server averages the colour channels
        image = image[:, :, :3].mean(axis=2).astype(np.uint8)
    return image


def interpret(image: np.ndarray, mode: str, negate: bool, occupied: float, free: float) -> np.ndarray:
    """map_server's pixel -> occupancy rules, returning cells with row 0 at the top."""
    if mode == "raw":
        return image.astype(np.int16).clip(-1, 100).astype(np.int8)
    value = image.astype(np.float32)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    cells = np.full(image.shape, UNKNOWN, dtype=np.int8)
    cells[p > occupied] = OCCUPIED
    cells[p < free] = FREE
    if mode == "scale":
        between = (p >= free) & (p <= occupied)
        cells[between] = (1 + 98 * (p[between] - free) / max(occupied - free, 1e-9)).astype(np.int8)
    return cells


def read_map_yaml(path: Path) -> tuple[OccupancyGrid, YMap]:
    """Read a map_server YAML and its image. Returns the grid and the YAML (for its neighbours)."""
    data = load_yaml(path)
    file = str(path)
    d = Diagnostics()
    if not isinstance(data, YMap):
        raise LoadError([Diagnostic(file, 1, 1, "a map YAML is a mapping with image, resolution, origin, ...")])
    for key in data:
        if key not in MAP_KEYS:
            d.add(file, *data.key_pos[key], f"unknown map key '{key}'{nearest(str(key), MAP_KEYS)}")
    for key in ("image", "resolution", "origin"):
        if key not in data:
            d.add(file, *data.pos, f"map YAML needs '{key}'")
    d.raise_if_any()
    resolution = data["resolution"]
    if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) or resolution <= 0:
        d.add(file, *data.where("resolution"), "resolution must be a positive number (metres per cell)")
    origin = data["origin"]
    if not (isinstance(origin, list) and len(origin) == 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
        d.add(file, *data.where("origin"), "origin must be [x, y, yaw]")
    mode = data.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        modes = ("trinary", "scale", "raw")
        d.add(file, *data.where("mode"), f"mode must be trinary, scale or raw{nearest(str(mode), modes)}")
    thresholds = {}
    for key, default in (("occupied_thresh", 0.65), ("free_thresh", 0.196)):
        value = data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
            d.add(file, *data.where(key), f"{key} must be a number between 0 and 1")
            value = default
        thresholds[key] = float(value)
    negate = data.get("negate", 0)
    if negate not in (0, 1, True, False):
        d.add(file, *data.where("negate"), "negate must be 0 or 1")
    if not isinstance(data["image"], str):
        d.add(file, *data.where("image"), "image must be a file name")
    d.raise_if_any()
    image = read_image(path.parent / data["image"], file, data.where("image"))
    cells = interpret(image, mode, bool(negate), thresholds["occupied_thresh"], thresholds["free_thresh"])
    grid = OccupancyGrid(np.ascontiguousarray(np.flipud(cells)), float(resolution),
                         (float(origin[0]), float(origin[1]), float(origin[2])))
    return grid, data
