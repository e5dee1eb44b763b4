"""Pictures of a building: each floor's map with its rooms, doors, objects, people and charger,
a legend and a scale bar, written as PNG, SVG or PDF (matplotlib, without pyplot's global state).

`floor_figure` draws floors stacked top to bottom and hands back the axes of each, so that other
pictures (the route of a run, app/run/route_plot.py) draw on the same maps. Labels are placed by
`world.labels` so that they do not cover each other.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from world.building import Building
from world.labels import Label, place_labels
from world.occupancy import FREE, UNKNOWN

FORMATS = ("png", "svg", "pdf")
DPI = 150
INCH_PER_METRE = 0.2  # 38 m -> 7.6 in; the GDC's 90 m -> 18 in (then capped)
MIN_WIDTH, MAX_WIDTH = 8.0, 18.0  # inches
FONT = 6.5  # points: room and people labels; doors and objects a little smaller

WALL, UNKNOWN_GREY = "#1e1e1e", "#d2d2d2"
OPEN_DOOR, CLOSED_DOOR = "#2e9e3e", "#d62828"
OBJECT, CHARGER, ELEVATOR, PERSON, ROOM_TEXT = "#1f6fb4", "#e69500", "#9b3fa8", "#c2185b", "#3c3c3c"


def output_problem(path: str | Path) -> str | None:
    """Why a picture cannot be written to `path` (an unsupported suffix), or None when it can."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix in FORMATS:
        return None
    have = ", ".join(f".{f}" for f in FORMATS)
    if not suffix:
        return f"'{path}' has no file extension; pictures are written as {have}"
    return f"cannot write .{suffix} pictures ('{path}'); supported: {have}"


@dataclass
class FloorAxes:
    """One floor's drawing: its axes (in metres) and the labels waiting to be placed."""

    floor: str
    ax: Axes
    labels: list[Label]
    keep_clear: np.ndarray | None = None  # (N, 2) points that labels should not cover (a route)
    placed: list = field(default_factory=list)  # the labels' boxes once placed (pixels)


def floor_figure(building: Building, floors: list[str], people: bool = True,
                 title: str | None = None) -> tuple[Figure, list[FloorAxes]]:
    """A figure with each floor's map (north up, metres), stacked, with labels still to place."""
    sizes = [building.floors[f].grid.size_m for f in floors]
    widest = max(w for w, _ in sizes)
    width = min(MAX_WIDTH, max(MIN_WIDTH, widest * INCH_PER_METRE))
    per_metre = width / widest
    heights = [max(1.5, h * per_metre) + 0.3 for _, h in sizes]
    fig = Figure(figsize=(width + 0.4, sum(heights) + 0.7), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)  # measures the labels; savefig picks the SVG or PDF canvas by the suffix
    axes = fig.subplots(len(floors), 1, squeeze=False, height_ratios=heights)[:, 0]
    drawn = [draw_floor(building, f, ax, people) for f, ax in zip(floors, axes)]
    if title:
        fig.suptitle(title, fontsize=9)
    return fig, drawn


def draw_floor(building: Building, floor: str, ax: Axes, people: bool = True) -> FloorAxes:
    """Draw one floor's map and its features on `ax`; return the labels to place."""
    grid = building.floors[floor].grid
    ox, oy, _ = grid.origin
    w, h = grid.size_m
    image = np.full((grid.rows, grid.cols, 3), 255, np.uint8)
    image[grid.cells == UNKNOWN] = (210, 210, 210)
    image[(grid.cells != FREE) & (grid.cells != UNKNOWN)] = (30, 30, 30)
    ax.imshow(image, origin="lower", extent=(ox, ox + w, oy, oy + h), interpolation="nearest", zorder=0)
    ax.set_xlim(ox, ox + w)
    ax.set_ylim(oy, oy + h)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"{building.name}: floor {floor}", fontsize=8, loc="left")
    labels: list[Label] = []
    for loc in building.locations.values():
        if loc.floor == floor:
            colour = ELEVATOR if loc.kind == "elevator" else ROOM_TEXT
            labels.append(Label(loc.name, loc.centre, colour, FONT, priority=0, beside=False))
    for door in building.doors.values():
        if door.floor != floor:
            continue
        colour = OPEN_DOOR if door.open_by_default else CLOSED_DOOR
        (x1, y1), (x2, y2) = door.corners
        ax.plot([x1, x2], [y1, y2], color=colour, lw=2.2, solid_capstyle="butt", zorder=3)
        labels.append(Label(door.name, door.centre, colour, FONT - 1.5, priority=2))
    for thing in building.objects.values():
        if thing.floor == floor:
            ax.plot(thing.pose.x, thing.pose.y, "D", ms=4, mfc="none", mec=OBJECT, mew=1.2, zorder=4)
            labels.append(Label(thing.name, (thing.pose.x, thing.pose.y), OBJECT, FONT - 1.5, priority=3))
    if building.charger is not None and building.charger.floor == floor:
        at = (building.charger.pose.x, building.charger.pose.y)
        ax.plot(*at, "*", ms=9, color=CHARGER, mec="black", mew=0.4, zorder=4)
        labels.append(Label("charger", at, CHARGER, FONT - 1.5, priority=3))
    if people:
        for person, at in people_positions(building, floor).items():
            ax.plot(*at, "o", ms=5, color=PERSON, mec="white", mew=0.6, zorder=5)
            labels.append(Label(person, at, PERSON, FONT, priority=1, bold=True))
    ax.add_artist(AnchoredSizeBar(ax.transData, scale_length(w), f"{scale_length(w):g} m", "lower right",
                                  pad=0.3, sep=2, frameon=True, size_vertical=h * 0.006, fontproperties={"size": 6}))
    return FloorAxes(floor, ax, labels)


def people_positions(building: Building, floor: str) -> dict[str, tuple[float, float]]:
    """Where to draw each person on `floor`: in their location (their office when none is given),
    side by side when several share a room."""
    out: dict[str, tuple[float, float]] = {}
    shared: dict[str, int] = {}
    for person in building.people.values():
        place = person.location or person.office
        loc = building.locations.get(place)
        if loc is None or loc.floor != floor:
            continue
        k = shared.get(place, 0)
        shared[place] = k + 1
        out[person.name] = (loc.centre[0] + 0.9 * k, loc.centre[1] - 1.2)
    return out


def scale_length(width_m: float) -> float:
    """A round length for a scale bar about a tenth of the floor's width."""
    for length in (1, 2, 5, 10, 20, 50, 100):
        if length >= width_m / 10:
            return float(length)
    return 200.0


def map_legend(extra: list[Line2D] | None = None) -> list[Line2D]:
    """Legend entries for what `draw_floor` draws (and `extra` ones in front)."""
    def mark(marker: str, colour: str, label: str, **kw) -> Line2D:
        return Line2D([], [], ls="none", marker=marker, color=colour, label=label, **kw)

    return [*(extra or []),
            Line2D([], [], color=OPEN_DOOR, lw=2.2, label="door (open)"),
            Line2D([], [], color=CLOSED_DOOR, lw=2.2, label="door (closed)"),
            mark("o", PERSON, "person", ms=5, mec="white"),
            mark("D", OBJECT, "object", ms=4, mfc="none", mew=1.2),
            mark("*", CHARGER, "charger", ms=9, mec="black", mew=0.4),
            Line2D([], [], ls="none", marker="s", ms=6, color=WALL, label="wall")]


def finish(fig: Figure, drawn: list[FloorAxes], legend: list[Line2D], path: str | Path,
           notes: list[Line2D] | None = None) -> None:
    """Place every floor's labels, add the legend (and `notes`, one a line, under it) and write the
    picture (its folder made if missing)."""
    problem = output_problem(path)
    if problem:
        raise ValueError(problem)
    renderer = fig.canvas.get_renderer()
    add_key(fig, legend, notes or [])
    fig.draw_without_rendering()  # the constrained layout settles the axes before labels are measured
    for floor in drawn:
        floor.placed = place_labels(floor.ax, floor.labels, renderer, floor.keep_clear)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with rc_context({"svg.fonttype": "none", "svg.hashsalt": "bwibots"}):  # SVG text stays text, ids stable
        fig.savefig(path, dpi=DPI, metadata=_metadata(path))


def add_key(fig: Figure, legend: list[Line2D], notes: list[Line2D]) -> None:
    """The legend under the maps and, under it, the notes one a line: the figure grows by the notes'
    height and the maps are laid out above both. (Two legends both "outside lower" would share one
    margin, each drawn at the figure's foot over the other.)"""
    columns = min(6, len(legend))
    if not notes:
        fig.legend(handles=legend, loc="outside lower center", ncols=columns, fontsize=6.5, frameon=False)
        return
    renderer = fig.canvas.get_renderer()
    below = fig.legend(handles=notes, loc="lower left", ncols=1, fontsize=6.5, frameon=False)
    key = fig.legend(handles=legend, loc="lower center", ncols=columns, fontsize=6.5, frameon=False)
    pad = 0.05  # inches between the notes and the legend, and above the legend

    def inches(artist: Legend) -> float:
        return artist.get_window_extent(renderer).height / fig.dpi

    noted = inches(below) + pad
    height = fig.get_figheight() + noted
    fig.set_figheight(height)
    key.set_bbox_to_anchor((0.0, noted / height, 1.0, 1.0 - noted / height), transform=fig.transFigure)
    bottom = (noted + inches(key) + pad) / height
    fig.get_layout_engine().set(rect=(0.0, bottom, 1.0, 1.0 - bottom))


def _metadata(path: Path) -> dict[str, str | None]:
    """No dates in the files, so the same building and run give the same bytes."""
    suffix = path.suffix.lower()
    if suffix == ".pdf":
        return {"CreationDate": None, "Producer": "bwibots"}
    if suffix == ".svg":
        return {"Date": None}
    return {"Software": "bwibots"}


def render_floors(building: Building, floors: list[str], path: str | Path) -> None:
    """Write the picture of these floors of `building` (`bwi world render`)."""
    fig, drawn = floor_figure(building, floors)
    finish(fig, drawn, map_legend(), path)
