"""Lidar rays in the simulation: the static walls on the floor's occupancy grid, what moves in pybullet.

The walls of a floor are the faces between occupied and free cells of its map (`hal.sim.walls`
builds exactly these as pybullet meshes). A ray's first such face is found by walking the cells
it crosses (Amanatides & Woo's traversal, compiled with numba), which costs a few microseconds
instead of pybullet's tree of wall triangles. Robots, people and door leaves are still pybullet's:
rays that pass near one (`may_meet`) are tested against them alone (the walls sit in a collision
group the rays leave out), cut short at the wall each one hits. The result is pybullet's hit
fraction per ray, as before.
"""

from __future__ import annotations

import math

import numba
import numpy as np

WALL_GROUP = 8  # collision group of the wall meshes; the lidar's pybullet rays skip it
BODY_MASK = 0xFFFF & ~WALL_GROUP


@numba.njit(cache=True, nogil=True)
def wall_fractions(solid: np.ndarray, ox: float, oy: float, res: float, x: np.ndarray, y: np.ndarray,
                   dx: np.ndarray, dy: np.ndarray, length: float) -> np.ndarray:  # pragma: no cover (compiled)
    """For rays from (x, y) along unit (dx, dy) over `length` metres (map frame): the fraction of
    the length at which each first crosses a face between a solid and an open cell (1.0: none).
    Outside the grid counts as open."""
    rows, cols = solid.shape
    out = np.ones(len(x))
    for n in range(len(x)):
        gx, gy = (x[n] - ox) / res, (y[n] - oy) / res  # in cells
        c, r = math.floor(gx), math.floor(gy)
        inside = 0 <= r < rows and 0 <= c < cols
        was = inside and solid[r, c]
        step_c = 1 if dx[n] > 0 else -1
        step_r = 1 if dy[n] > 0 else -1
        # metres along the ray to the next vertical (column) and horizontal (row) cell edge, and between edges
        if dx[n] != 0.0:
            edge = (c + (1 if dx[n] > 0 else 0) - gx) * res
            t_c, d_c = edge / dx[n], res / abs(dx[n])
        else:
            t_c, d_c = np.inf, np.inf
        if dy[n] != 0.0:
            edge = (r + (1 if dy[n] > 0 else 0) - gy) * res
            t_r, d_r = edge / dy[n], res / abs(dy[n])
        else:
            t_r, d_r = np.inf, np.inf
        while True:
            if t_c < t_r:
                t = t_c
                c += step_c
                t_c += d_c
            else:
                t = t_r
                r += step_r
                t_r += d_r
            if t > length:
                break
            inside = 0 <= r < rows and 0 <= c < cols
            now = inside and solid[r, c]
            if now != was:
                out[n] = t / length
                break
            if not inside and ((r < 0 and step_r < 0) or (r >= rows and step_r > 0)
                               or (c < 0 and step_c < 0) or (c >= cols and step_c > 0)):
                break  # off the grid and moving away from it: nothing more to meet
    return out


@numba.njit(cache=True, nogil=True)
def may_meet(starts: np.ndarray, directions: np.ndarray, reach: np.ndarray, circles: np.ndarray,
             margin: float = 0.05) -> np.ndarray:  # pragma: no cover (compiled)
    """Whether each ray (from `starts` along unit `directions`, `reach` metres long) comes within
    `margin` of any circle (x, y, radius): the rays worth testing against the bodies they bound."""
    out = np.zeros(len(starts), dtype=np.bool_)
    if len(starts) == 0:
        return out
    longest = reach.max()
    for k in range(len(circles)):
        r = circles[k, 2] + margin
        # All rays start within a robot's radius of one point: a body beyond the longest ray is missed.
        if math.hypot(circles[k, 0] - starts[0, 0], circles[k, 1] - starts[0, 1]) > longest + r + 1.0:
            continue
        for n in range(len(starts)):
            cx, cy = circles[k, 0] - starts[n, 0], circles[k, 1] - starts[n, 1]
            along = cx * directions[n, 0] + cy * directions[n, 1]
            across = abs(cx * directions[n, 1] - cy * directions[n, 0])
            if across <= r and -r <= along <= reach[n] + r:
                out[n] = True
    return out


@numba.njit(cache=True, nogil=True)
def capsule_fractions(starts: np.ndarray, directions: np.ndarray, reach: np.ndarray, z: float,
                      centres: np.ndarray, capsules: np.ndarray) -> np.ndarray:  # pragma: no cover (compiled)
    """For level rays at height `z` (from `starts` along unit `directions`, `reach` metres long):
    the fraction of its reach at which each first enters an upright capsule (centre x, y in
    `centres`, and centre z, half straight part, radius in `capsules`), 1.0 for none. The plane
    cuts a capsule in a circle, so this is exact; a ray that starts inside one does not see it,
    as a sensor does not see the body it is in."""
    out = np.ones(len(starts))
    if len(starts) == 0:
        return out
    longest = reach.max()
    for k in range(len(capsules)):
        if math.hypot(centres[k, 0] - starts[0, 0], centres[k, 1] - starts[0, 1]) > longest + capsules[k, 2] + 1.0:
            continue  # as in may_meet: beyond the longest ray
        beyond = max(abs(z - capsules[k, 0]) - capsules[k, 1], 0.0)
        if not beyond < capsules[k, 2]:
            continue  # the plane passes above or below it (or it is no capsule: NaN)
        r = math.sqrt(capsules[k, 2] ** 2 - beyond ** 2)
        for n in range(len(starts)):
            fx, fy = starts[n, 0] - centres[k, 0], starts[n, 1] - centres[k, 1]
            inside = fx * fx + fy * fy - r * r
            if inside <= 0.0:
                continue
            b = fx * directions[n, 0] + fy * directions[n, 1]
            if b >= 0.0:
                continue  # it points away
            disc = b * b - inside
            if disc < 0.0:
                continue
            t = -b - math.sqrt(disc)
            if t <= reach[n] and reach[n] > 0.0 and t / reach[n] < out[n]:
                out[n] = t / reach[n]
    return out
