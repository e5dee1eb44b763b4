"""What the page draws that does not change during a run: each floor's map (a PNG and where it
lies), the doors and rooms, and the tree's nodes with their ports.

The scene is built from the building and the tree's description in the trace's record 0, so a
live run and a replay of its trace draw the same thing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from app.run.map_greys import FREE, OCCUPIED, UNKNOWN
from hal.robot_description import sensor_pose
from world.building import Building


@dataclass
class Scene:
    """The page's static half: `floors` (name -> map geometry), `maps` (name -> PNG bytes), doors,
    rooms, tree nodes (path, kind, args, ports), and the run's description."""

    run: dict[str, Any]
    tree: list[dict[str, Any]]
    floors: dict[str, dict[str, Any]] = field(default_factory=dict)
    maps: dict[str, bytes] = field(default_factory=dict)
    doors: dict[str, dict[str, Any]] = field(default_factory=dict)
    rooms: list[dict[str, Any]] = field(default_factory=list)
    ports: dict[str, list[dict[str, Any]]] = field(default_factory=dict)  # a fleet's: each kind's, for its trees

    def as_dict(self) -> dict[str, Any]:
        return {"run": self.run, "tree": self.tree, "floors": self.floors, "doors": self.doors, "rooms": self.rooms,
                **({"ports": self.ports} if self.ports else {})}


def scan_points(x: float, y: float, theta: float, angles: np.ndarray, ranges: np.ndarray,
                mount: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> list[list[float]]:
    """A scan's returns (finite, positive ranges) as map points to the centimetre, seen from pose (x, y, theta)
    by a lidar at `mount` (x, y, yaw) on the base."""
    x, y, theta = sensor_pose(x, y, theta, mount)
    ranges = np.asarray(ranges, dtype=float)
    hit = np.isfinite(ranges) & (ranges > 0)
    toward = np.asarray(angles, dtype=float)[hit] + theta
    return np.round(np.stack([x + ranges[hit] * np.cos(toward), y + ranges[hit] * np.sin(toward)], axis=1), 2).tolist()


def shown_pictures(record: dict[str, Any]) -> set[str]:
    """The picture files a trace record's events showed on a robot's screen."""
    return {e["image"] for e in record.get("events", ()) if e.get("kind") == "hal" and e.get("image")}


def map_png(cells: np.ndarray) -> bytes:
    """An occupancy grid (row 0 at the map's lowest y; -1 unknown, 0..100 occupied) as a PNG with
    north up."""
    grey = np.full(cells.shape, UNKNOWN, dtype=np.uint8)
    grey[(cells >= 0) & (cells < 50)] = FREE
    grey[cells >= 50] = OCCUPIED
    ok, png = cv2.imencode(".png", np.flipud(grey))
    assert ok
    return png.tobytes()


def ports_of_kinds() -> dict[str, list[dict[str, Any]]]:
    """Each skill's ports as `bwi skills` lists them (control nodes have none)."""
    from app.trees.palette import skill_listing

    return {s["name"]: s["ports"] for s in skill_listing()}


def scene_of(header: dict[str, Any], building: Building | None) -> Scene:
    """The scene of a run from its trace's record 0 and its building (None: no map to draw)."""
    ports = ports_of_kinds()
    tree = [{**node, "ports": ports.get(node["kind"], [])} for node in header.get("tree", [])]
    run = {k: header.get(k) for k in ("mission", "seed", "rate", "hal", "building", "robots", "format", "doors_from",
                                      "robot_trees")}
    scene = Scene(run, tree, ports=ports if header.get("robot_trees") else {})  # a fleet's trees come later
    if building is None:
        return scene
    for name, floor in building.floors.items():
        grid = floor.grid
        scene.floors[name] = {"origin": [grid.origin[0], grid.origin[1]], "resolution": grid.resolution,
                              "cols": grid.cols, "rows": grid.rows}
        scene.maps[name] = map_png(grid.cells)
    for door in building.doors.values():
        (ax, ay), (bx, by) = door.corners
        scene.doors[door.name] = {"floor": door.floor, "a": [ax, ay], "b": [bx, by]}
    scene.rooms = [{"name": loc.name, "floor": loc.floor, "kind": loc.kind, "at": list(loc.centre)}
                   for loc in building.locations.values()]
    return scene


def grid_scene(header: dict[str, Any], grids: dict[str, tuple[np.ndarray, tuple[float, float], float]]) -> Scene:
    """The scene of a run from record 0 and its floor maps alone (cells, origin, resolution), as an
    MCAP file holds them: no doors or rooms."""
    scene = scene_of(header, None)
    for name, (cells, origin, resolution) in grids.items():
        scene.floors[name] = {"origin": list(origin), "resolution": resolution, "cols": int(cells.shape[1]),
                              "rows": int(cells.shape[0])}
        scene.maps[name] = map_png(cells)
    return scene
