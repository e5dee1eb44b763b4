"""Labels on a map that do not cover each other: each label tries a few places around its anchor
(centred, above, below, right, left, then farther out) and takes the first that overlaps no label
placed before it, nor the points to keep clear (a route); failing that, the one that overlaps least.

Labels are placed in order of priority (rooms, then people, doors, objects), so the more
important ones keep the best places. The placement is deterministic: same map, same picture.
(adjustText does this by iterative repulsion; fixed candidate places are faster on the GDC's
hundreds of labels and never move a label far from what it names.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.transforms import Bbox

# (dx, dy) in points, horizontal and vertical alignment
CANDIDATES = [((0, 0), "center", "center"), ((0, 5), "center", "bottom"), ((0, -5), "center", "top"),
              ((5, 0), "left", "center"), ((-5, 0), "right", "center"), ((5, 5), "left", "bottom"),
              ((-5, 5), "right", "bottom"), ((5, -5), "left", "top"), ((-5, -5), "right", "top"),
              ((0, 12), "center", "bottom"), ((0, -12), "center", "top"), ((14, 0), "left", "center"),
              ((-14, 0), "right", "center")]


@dataclass
class Label:
    text: str
    at: tuple[float, float]  # anchor, data coordinates (metres)
    colour: str
    size: float  # points
    priority: int = 0  # lower is placed first
    bold: bool = False
    beside: bool = True  # it names a mark at its anchor: place it beside the mark, never on it


def _overlap(box: Bbox, others: list[Bbox]) -> float:
    total = 0.0
    for o in others:
        w = min(box.x1, o.x1) - max(box.x0, o.x0)
        h = min(box.y1, o.y1) - max(box.y0, o.y0)
        if w > 0 and h > 0:
            total += w * h
    return total


def _covers(box: Bbox, points: np.ndarray) -> float:
    if not len(points):
        return 0.0
    inside = (points[:, 0] >= box.x0) & (points[:, 0] <= box.x1) & (points[:, 1] >= box.y0) & (points[:, 1] <= box.y1)
    return float(inside.sum()) * 4.0  # a route point counts like a few square pixels of label


def place_labels(ax: Axes, labels: list[Label], renderer, keep_clear: np.ndarray | None = None) -> list[Bbox]:
    """Add `labels` to `ax` where they overlap least; return their boxes (pixels).
    `keep_clear`: (N, 2) data points to avoid."""
    marks = [label.at for label in labels if label.beside]
    points = np.vstack([np.asarray(keep_clear, float).reshape(-1, 2) if keep_clear is not None else np.empty((0, 2)),
                        np.asarray(marks, float).reshape(-1, 2)])
    clear = ax.transData.transform(points) if len(points) else np.empty((0, 2))
    frame = ax.get_window_extent(renderer)
    placed: list[Bbox] = []
    for label in sorted(labels, key=lambda item: item.priority):
        text = ax.annotate(label.text, xy=label.at, xytext=(0, 0), textcoords="offset points", fontsize=label.size,
                           color=label.colour, fontweight="bold" if label.bold else "normal", zorder=6,
                           annotation_clip=False,
                           bbox={"boxstyle": "round,pad=0.12", "fc": "white", "ec": "none", "alpha": 0.75})
        best, best_cost = None, np.inf
        for offset, ha, va in CANDIDATES[1:] if label.beside else CANDIDATES:
            text.xyann = offset
            text.set_ha(ha)
            text.set_va(va)
            box = text.get_window_extent(renderer)
            outside = box.x0 < frame.x0 or box.x1 > frame.x1 or box.y0 < frame.y0 or box.y1 > frame.y1
            cost = _overlap(box, placed) + _covers(box, clear) + (1e6 if outside else 0.0)
            if cost < best_cost:
                best, best_cost = (offset, ha, va, box), cost
            if cost == 0.0:
                break
        assert best is not None
        offset, ha, va, box = best
        text.xyann = offset
        text.set_ha(ha)
        text.set_va(va)
        placed.append(box)
    return placed
