"""HON4D (Oreifej and Liu 2013): the histogram of oriented 4D normals of a depth sequence.

A depth sequence is a surface z(x, y, t); its normal at a pixel is (dz/dx, dz/dy, dz/dt, -1),
normalised. The normals are projected onto the 120 vertices of the 600-cell (a regular 4D
polychoron, which spreads directions of 4D space evenly), negative projections dropped, and summed
over cells of the person's depth crop: 4 rows x 3 columns of cells, as Oreifej and Liu divide the
frame, so a frame's feature is 12 x 120 = 1440 numbers. Depth is taken in millimetres, as the Kinect gives it, and only
inside the person's silhouette (its edge against the background is no surface of theirs).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

CELLS = (4, 3)  # rows, columns of the spatial grid over the crop


def polychoron() -> np.ndarray:
    """(120, 4) the vertices of the 600-cell on the unit sphere."""
    phi = (1 + math.sqrt(5)) / 2
    vertices: set[tuple[float, ...]] = set()
    for i in range(4):
        for sign in (1.0, -1.0):
            v = [0.0] * 4
            v[i] = sign
            vertices.add(tuple(v))
    for signs in itertools.product((0.5, -0.5), repeat=4):
        vertices.add(signs)
    even = [p for p in itertools.permutations(range(4)) if _parity(p) == 0]
    for signs in itertools.product((1, -1), repeat=3):
        base = (signs[0] * phi / 2, signs[1] * 0.5, signs[2] / (2 * phi), 0.0)
        for p in even:
            vertices.add(tuple(round(base[p[k]], 12) + 0.0 for k in range(4)))
    out = np.array(sorted(vertices))
    assert out.shape == (120, 4)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _parity(permutation: tuple[int, ...]) -> int:
    p, swaps = list(permutation), 0
    for i in range(len(p)):
        while p[i] != i:
            j = p[i]
            p[i], p[j] = p[j], p[i]
            swaps += 1
    return swaps % 2


VERTICES = polychoron()


def hon4d(depth: np.ndarray) -> np.ndarray:
    """(T, 1440): each frame's 4D-normal histograms over the crop's 4 x 3 cells, each cell's normalised
    to sum 1 (an empty cell is all zeros). The first frame's time derivative is taken as 0."""
    mm = np.asarray(depth, dtype=np.float64) * 1000.0
    person = mm > 0
    rows, cols = mm.shape[1:]
    out = np.zeros((len(mm), CELLS[0] * CELLS[1] * len(VERTICES)))
    for t in range(len(mm)):
        inside = person[t].copy()
        # only pixels whose neighbours are the person too: no edge against the background
        inside[1:-1, 1:-1] &= person[t, :-2, 1:-1] & person[t, 2:, 1:-1] & person[t, 1:-1, :-2] & person[t, 1:-1, 2:]
        inside[[0, -1], :] = False
        inside[:, [0, -1]] = False
        if t:
            inside &= person[t - 1]
        if not inside.any():
            continue
        dy, dx = np.gradient(mm[t])
        dt = mm[t] - mm[t - 1] if t else np.zeros_like(mm[t])
        normals = np.stack([dx, dy, dt, -np.ones_like(dx)], axis=-1)
        normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
        projected = np.maximum(normals @ VERTICES.T, 0.0)  # (rows, cols, 120)
        for r in range(CELLS[0]):
            for c in range(CELLS[1]):
                rs = slice(r * rows // CELLS[0], (r + 1) * rows // CELLS[0])
                cs = slice(c * cols // CELLS[1], (c + 1) * cols // CELLS[1])
                cell = projected[rs, cs][inside[rs, cs]].sum(axis=0)
                total = cell.sum()
                k = (r * CELLS[1] + c) * len(VERTICES)
                if total > 0:
                    out[t, k:k + len(VERTICES)] = cell / total
    return out
