"""Lidar rays in the simulation: the static walls on the floor's occupancy grid, robots and people
as the capsules they are, and what else moves through pybullet.

The walls of a floor are the faces between occupied and free cells of its map (`hal.sim.walls`
builds exactly these as pybullet meshes). A ray's first such face is found by walking the cells
it crosses (Amanatides & Woo's traversal, compiled with numba), leaping through open space by the
clearance of the cell it is in: a few microseconds instead of pybullet's tree of wall triangles.
Robots and people are upright capsules, which the lidar's level plane cuts in circles: met
exactly here. Door leaves and anything else are pybullet's: rays that pass near one
are tested against it alone (the walls sit in a collision group the rays leave out), cut short at
what they met first. `cast_lidars` does all of it for a group of lidars in one call.
"""

from __future__ import annotations

import math

import cv2
import numba
import numpy as np

WALL_GROUP = 8  # collision group of the wall meshes; the lidar's pybullet rays skip it
BODY_MASK = 0xFFFF & ~WALL_GROUP
LEAP = 6.0  # cells of clearance from which a ray leaps instead of walking


@numba.njit(cache=True, nogil=True)
def _wall(clear, ox, oy, res, x, y, dx, dy, length):  # pragma: no cover (compiled)
    """For a ray from (x, y) along unit (dx, dy) over `length` metres (map frame): the fraction of
    the length at which it first crosses a face between a solid and an open cell (1.0: none).
    Outside the grid counts as open. `clear` is each cell's whole cells to the nearest solid cell,
    0 for a solid one (`clearances`): in open space the ray leaps over the cells it cannot meet a
    wall in, then walks cell by cell again. One byte a cell: the walk reads one small array."""
    rows, cols = clear.shape
    t = 0.0  # metres along the ray of the point the walk (re)starts from
    step_c = 1 if dx > 0 else -1
    step_r = 1 if dy > 0 else -1
    first = True
    was = False
    while True:
        # Set out from the point at t: its cell, and the metres to the next column and row edge.
        gx, gy = (x + dx * t - ox) / res, (y + dy * t - oy) / res  # in cells
        c, r = math.floor(gx), math.floor(gy)
        inside = 0 <= r < rows and 0 <= c < cols
        if first:
            was = inside and clear[r, c] == 0
            first = False
        if dx != 0.0:
            t_c, d_c = t + (c + (1 if dx > 0 else 0) - gx) * res / dx, res / abs(dx)
        else:
            t_c, d_c = np.inf, np.inf
        if dy != 0.0:
            t_r, d_r = t + (r + (1 if dy > 0 else 0) - gy) * res / dy, res / abs(dy)
        else:
            t_r, d_r = np.inf, np.inf
        while True:
            if inside and not was and clear[r, c] > LEAP:
                # Every point within clear - sqrt(2) cells of this cell's points is open: leap.
                t = max(t_c - d_c, t_r - d_r, t) + (clear[r, c] - 1.5) * res
                break
            if t_c < t_r:
                at = t_c
                c += step_c
                t_c += d_c
            else:
                at = t_r
                r += step_r
                t_r += d_r
            if at > length:
                return 1.0
            inside = 0 <= r < rows and 0 <= c < cols
            now = inside and clear[r, c] == 0
            if now != was:
                return at / length
            if not inside and ((r < 0 and step_r < 0) or (r >= rows and step_r > 0)
                               or (c < 0 and step_c < 0) or (c >= cols and step_c > 0)):
                return 1.0  # off the grid and moving away from it: nothing more to meet
        if t > length:
            return 1.0


def clearances(solid: np.ndarray) -> np.ndarray:
    """Each cell's whole cells to the nearest solid cell, centre to centre, at most 255; 0 for the solid
    cells themselves (`_wall`'s `clear`)."""
    d = cv2.distanceTransform((~solid).view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return np.minimum(np.floor(d), 255).astype(np.uint8)


@numba.njit(cache=True, nogil=True)
def _passes(cx, cy, dx, dy, reach, r):  # pragma: no cover (compiled)
    """Whether a ray along (dx, dy) for `reach` comes within r of a point (cx, cy) from its start."""
    along = cx * dx + cy * dy
    return abs(cx * dy - cy * dx) <= r and -r <= along <= reach + r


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
            continue  # beyond the longest ray: it cannot be met
        r = _cut(capsules[k, 0], capsules[k, 1], capsules[k, 2], z)
        if r < 0.0:
            continue
        for n in range(len(starts)):
            t = _enters(starts[n, 0] - centres[k, 0], starts[n, 1] - centres[k, 1], directions[n, 0],
                        directions[n, 1], r)
            if t <= reach[n] and reach[n] > 0.0 and t / reach[n] < out[n]:
                out[n] = t / reach[n]
    return out


@numba.njit(cache=True, nogil=True)
def _cut(centre_z, half, radius, z):  # pragma: no cover (compiled)
    """The radius of the circle the plane at height z cuts from an upright capsule (-1: none; NaN: none)."""
    beyond = max(abs(z - centre_z) - half, 0.0)
    if not beyond < radius:
        return -1.0  # the plane passes above or below it (or it is no capsule: NaN)
    return math.sqrt(radius ** 2 - beyond ** 2)


@numba.njit(cache=True, nogil=True)
def _enters(fx, fy, dx, dy, r):  # pragma: no cover (compiled)
    """Metres along a ray from (fx, fy) (relative to a circle's centre) along (dx, dy) to where it
    enters the circle of radius r (inf: never, or it starts inside)."""
    inside = fx * fx + fy * fy - r * r
    if inside <= 0.0:
        return np.inf
    b = fx * dx + fy * dy
    if b >= 0.0:
        return np.inf  # it points away
    disc = b * b - inside
    if disc < 0.0:
        return np.inf
    return -b - math.sqrt(disc)


@numba.njit(cache=True, nogil=True)
def cast_lidars(clear: np.ndarray, ox: float, oy: float, res: float, shift: np.ndarray, z: float,
                poses: np.ndarray, rows: np.ndarray, angles: np.ndarray, r0: np.ndarray, length: np.ndarray,
                centres: np.ndarray, capsules: np.ndarray, own: np.ndarray, circles: np.ndarray,
                fractions: np.ndarray, near: np.ndarray) -> None:  # pragma: no cover (compiled)
    """The lidars at `poses[rows]` (x, y, heading in the map frame of one floor, whose origin is at
    `shift` in the simulation's) fill their rows of `fractions`: each ray n, from `r0[n]` off the
    lidar along heading + angle (`angles` ascending, within a turn) for `length[n]`, to its first wall (on
    `clear`, as `_wall`) or upright capsule but its own (`own[row]`, as `capsule_fractions`);
    and of `near`: whether it then passes within 5 cm of a body bounded by `circles` (`_passes`),
    for pybullet to test. Every ray lies on a line through the lidar's centre, so a body is tested
    only against the rays within the angle it subtends from there."""
    count = len(angles)
    far = np.max(length + r0)  # the longest reach from the lidar
    for row in rows:
        x, y, heading = poses[row, 0], poses[row, 1], poses[row, 2]
        sx, sy = x + shift[0], y + shift[1]
        dx, dy = np.empty(count), np.empty(count)
        for n in range(count):
            a = heading + angles[n]
            dx[n], dy[n] = math.cos(a), math.sin(a)
            fractions[row, n] = _wall(clear, ox, oy, res, x + dx[n] * r0[n], y + dy[n] * r0[n], dx[n], dy[n],
                                      length[n])
        best = np.ones(count)
        for k in range(len(capsules)):
            r = _cut(capsules[k, 0], capsules[k, 1], capsules[k, 2], z)
            if k == own[row] or r < 0.0:
                continue
            lo, hi, span = _subtended(angles, centres[k, 0] - sx, centres[k, 1] - sy, heading, r, far)
            for i in range(lo, hi):
                n = i % span
                if n >= count:
                    continue  # no ray there (a lidar that sees less than a turn)
                reach = length[n] * fractions[row, n]
                t = _enters(sx + dx[n] * r0[n] - centres[k, 0], sy + dy[n] * r0[n] - centres[k, 1], dx[n], dy[n], r)
                if t <= reach and reach > 0.0 and t / reach < best[n]:
                    best[n] = t / reach
        for n in range(count):
            fractions[row, n] *= best[n]
            near[row, n] = False
        for k in range(len(circles)):
            r = circles[k, 2] + 0.05
            lo, hi, span = _subtended(angles, circles[k, 0] - sx, circles[k, 1] - sy, heading, r, far)
            for i in range(lo, hi):
                n = i % span
                if n >= count:
                    continue
                if not near[row, n] and _passes(circles[k, 0] - sx - dx[n] * r0[n], circles[k, 1] - sy - dy[n] * r0[n],
                                                dx[n], dy[n], length[n] * fractions[row, n], r):
                    near[row, n] = True


@numba.njit(cache=True, nogil=True)
def _subtended(angles, cx, cy, heading, r, reach):  # pragma: no cover (compiled)
    """The rays (indices lo:hi, modulo `span`, the rays a whole turn would have) whose lines from the
    centre come within r of the point (cx, cy) relative to it: all of them when it is within r, none
    when it is beyond reach."""
    count = len(angles)
    d = math.hypot(cx, cy)
    if d > reach + r + 1.0:
        return 0, 0, max(count, 1)
    if d <= r * 1.0001 or count < 2:
        return 0, count, count
    half = math.asin(min(r / d, 1.0)) + 1e-6
    bearing = math.atan2(cy, cx) - heading - angles[0]
    bearing = bearing % (2.0 * math.pi)  # from the first ray, within a turn
    spacing = (angles[-1] - angles[0]) / (count - 1)
    lo = int(math.floor((bearing - half) / spacing)) - 1
    hi = int(math.ceil((bearing + half) / spacing)) + 2
    span = max(int(round(2.0 * math.pi / spacing)), count)
    if hi - lo >= span:
        return 0, count, span
    if lo < 0:
        lo, hi = lo + span, hi + span  # the modulo in the caller wraps them
    return lo, hi, span
