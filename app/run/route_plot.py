"""`bwi run --plot route.png`: the robot's route drawn on the floor maps it drove on (floors stacked
top to bottom, in the order visited), with where it started and ended, arrows for the direction
it drove, and numbered marks where it asked someone something (the questions listed below)."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from world.building import Building
from world.labels import Label
from world.render import finish, floor_figure, map_legend

ROUTE, START, END, ASKED = "#1565c0", "#2e7d32", "#c62828", "#ef6c00"
ARROW_EVERY = 6.0  # metres of route between direction arrows


def plot_route(building: Building, route: list[tuple[str, float, float]], asked: list[tuple[str, float, float, str]],
               path: str | Path) -> Figure:
    """Write the picture and return it. `route`: (floor, x, y) in the map frame; `asked`: (floor, x, y, what)."""
    floors = list(dict.fromkeys(f for f, _, _ in route)) or [next(iter(building.floors))]
    fig, drawn = floor_figure(building, floors)
    for floor in drawn:
        points = np.array([(x, y) for f, x, y in route if f == floor.floor], float).reshape(-1, 2)
        ax = floor.ax
        if len(points) > 1:
            ax.plot(points[:, 0], points[:, 1], color=ROUTE, lw=1.6, zorder=7, solid_capstyle="round")
            _arrows(ax, points)
        if len(points) and route[0][0] == floor.floor:
            ax.plot(*points[0], "o", ms=8, color=START, mec="white", mew=1.0, zorder=8)
        if len(points) and route[-1][0] == floor.floor:
            ax.plot(*points[-1], "s", ms=7, color=END, mec="white", mew=1.0, zorder=8)
        for number, (f, x, y, _) in enumerate(asked, 1):
            if f == floor.floor:
                ax.plot(x, y, "o", ms=4, color=ASKED, mec="white", mew=0.6, zorder=9)
                floor.labels.append(Label(f"?{number}", (x, y), ASKED, 7, priority=-1, bold=True))
        floor.keep_clear = points  # labels keep off the route
    legend = [Line2D([], [], color=ROUTE, lw=1.6, marker=">", ms=4, label="route (arrows: direction)"),
              Line2D([], [], ls="none", marker="o", ms=7, color=START, mec="white", label="start"),
              Line2D([], [], ls="none", marker="s", ms=6, color=END, mec="white", label="end"),
              Line2D([], [], ls="none", marker="o", ms=4, color=ASKED, mec="white", label="?N: asked (below)")]
    questions = [Line2D([], [], ls="none", marker=f"$?{n}$", ms=9, color=ASKED,
                        label=textwrap.shorten(what, 100)) for n, (_, _, _, what) in enumerate(asked, 1)]
    finish(fig, drawn, legend + map_legend(), path, questions)
    return fig


def _arrows(ax, points: np.ndarray) -> None:
    """An arrowhead every ARROW_EVERY metres along the route, pointing the way the robot drove."""
    steps = np.hypot(*np.diff(points, axis=0).T)
    along = np.concatenate([[0.0], np.cumsum(steps)])
    for mark in np.arange(ARROW_EVERY / 2, along[-1], ARROW_EVERY):
        i = int(np.searchsorted(along, mark))
        i = min(max(i, 1), len(points) - 1)
        (x0, y0), (x1, y1) = points[i - 1], points[i]
        if math.hypot(x1 - x0, y1 - y0) < 1e-6:
            continue
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0), zorder=8,
                    arrowprops={"arrowstyle": "-|>", "color": ROUTE, "lw": 0, "mutation_scale": 9})
