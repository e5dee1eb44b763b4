"""Pictures of buildings and routes: PNG, SVG and PDF from one drawing, checked before a run starts,
with people, a legend, a scale bar and labels that keep clear of each other."""

import itertools
import subprocess
import sys

import cv2
import pytest

from app.cli import main
from world.loader import load_building
from world.render import finish, floor_figure, map_legend, output_problem

from .conftest import data_set

GDC = data_set("utexas_gdc") / "maps" / "simulation" / "multimap" / "combined.yaml"


def bwi(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True, cwd=cwd)


def test_world_render_writes_png_svg_and_pdf_with_people_legend_and_scale(tmp_path, capsys):
    for suffix in ("png", "svg", "pdf"):
        out = tmp_path / "new" / f"map.{suffix}"  # the folder is made
        assert main(["world", "render", "default", "-o", str(out)]) == 0
        assert out.stat().st_size > 1000
    assert cv2.imread(str(tmp_path / "new" / "map.png")) is not None
    assert (tmp_path / "new" / "map.pdf").read_bytes().startswith(b"%PDF")
    svg = (tmp_path / "new" / "map.svg").read_text()
    for text in ("alice", "bob", "door (open)", "door (closed)", "person", "charger", "5 m", "l1_101", "d1_101"):
        assert f">{text}<" in svg, text
    assert "carol" not in svg  # she works on floor 2


def test_the_same_building_gives_the_same_svg(tmp_path):
    for name in ("a.svg", "b.svg"):
        assert main(["world", "render", "default", "-o", str(tmp_path / name)]) == 0
    assert (tmp_path / "a.svg").read_bytes() == (tmp_path / "b.svg").read_bytes()


def test_world_render_every_floor(tmp_path, capsys):
    one, every = tmp_path / "one.png", tmp_path / "all.png"
    assert main(["world", "render", "default", "-o", str(one)]) == 0
    assert main(["world", "render", "default", "--floor", "all", "-o", str(every)]) == 0
    assert cv2.imread(str(every)).shape[0] > 1.6 * cv2.imread(str(one)).shape[0]
    capsys.readouterr()
    assert main(["world", "render", "default", "--floor", "3", "-o", str(one)]) == 2
    err = capsys.readouterr().err
    assert "no floor '3'" in err and "floors: 1, 2, or all" in err


@pytest.mark.parametrize("name", ["route.gif", "route", "route.PDFX"])
def test_unsupported_picture_formats_are_refused_before_the_robot_moves(repo, name):
    result = bwi("run", "missions/delivery.yaml", "--plot", name, cwd=repo)
    assert result.returncode == 2
    assert "supported" in result.stderr or "pictures are written as" in result.stderr
    assert ".png, .svg, .pdf" in result.stderr
    assert "mission delivery" not in result.stdout and "Traceback" not in result.stderr
    result = bwi("world", "render", "default", "-o", name, cwd=repo)
    assert result.returncode == 2 and ".png, .svg, .pdf" in result.stderr and "Traceback" not in result.stderr


def test_a_run_plots_its_route_as_pdf_without_a_traceback(repo, tmp_path):
    out = tmp_path / "plots" / "route.pdf"
    result = bwi("run", "missions/delivery.yaml", "--plot", str(out), cwd=repo)
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert out.read_bytes().startswith(b"%PDF")


def test_route_picture_has_start_end_direction_questions_and_legend(repo, tmp_path, capsys):
    out = tmp_path / "route.svg"
    assert main(["run", str(repo / "missions" / "delivery.yaml"), "--plot", str(out), "--quiet"]) == 0
    svg = out.read_text()
    for text in ("start", "end", "route (arrows: direction)", "?1", "Hello alice, I have your coffee. Please take it"):
        assert text in svg, text
    png = tmp_path / "route.png"
    assert main(["run", str(repo / "missions" / "delivery.yaml"), "--plot", str(png), "--quiet"]) == 0
    image = cv2.imread(str(png)).astype(int)
    def pixels(bgr):
        return int((abs(image - bgr).sum(axis=2) < 40).sum())
    assert pixels((50, 125, 46)) > 30  # the start marker (#2e7d32)
    assert pixels((40, 40, 198)) > 30  # the end marker (#c62828)
    assert pixels((192, 101, 21)) > 300  # the route (#1565c0)


def test_output_problem_names_what_is_supported():
    assert output_problem("a.png") is None and output_problem("b.SVG") is None and output_problem("c.pdf") is None
    assert output_problem("x.jpg") == "cannot write .jpg pictures ('x.jpg'); supported: .png, .svg, .pdf"


def _overlapping(boxes) -> int:
    return sum(1 for a, b in itertools.combinations(boxes, 2)
               if min(a.x1, b.x1) - max(a.x0, b.x0) > 0.5 and min(a.y1, b.y1) - max(a.y0, b.y0) > 0.5)


def test_labels_of_the_default_building_do_not_overlap(tmp_path):
    building = load_building("default")
    fig, drawn = floor_figure(building, list(building.floors))
    finish(fig, drawn, map_legend(), tmp_path / "m.png")
    for floor in drawn:
        assert len(floor.placed) >= 25
        assert _overlapping(floor.placed) == 0


@pytest.mark.data("utexas_gdc")
def test_labels_of_the_gdc_mostly_keep_clear_and_the_picture_is_large_enough(tmp_path):
    building = load_building(GDC)
    fig, drawn = floor_figure(building, list(building.floors))
    finish(fig, drawn, map_legend(), tmp_path / "gdc.png")
    boxes = [b for floor in drawn for b in floor.placed]
    assert _overlapping(boxes) <= len(boxes) * 0.05
    assert min(b.height for b in boxes) >= 9  # pixels: small labels are still readable at 150 dpi
    assert cv2.imread(str(tmp_path / "gdc.png")).shape[1] >= 2400


@pytest.mark.parametrize("questions", [1, 7])
def test_the_questions_under_a_route_keep_clear_of_the_legend_and_the_maps(tmp_path, questions):
    from app.run.route_plot import plot_route

    building = load_building("default")
    route = [("1", 23.0 + 0.5 * i, 10.5) for i in range(12)] + [("2", 23.0, 10.5 + 0.5 * i) for i in range(6)]
    asked = [(f, x, y, f"Could you please open door d1_10{k}? I would like to go through it, thank you")
             for k, (f, x, y) in enumerate(route[::2][:questions])]
    assert len(asked) == questions
    fig = plot_route(building, route, asked, tmp_path / "route.png")
    renderer = fig.canvas.get_renderer()
    key, notes = sorted((legend.get_window_extent(renderer) for legend in fig.legends), key=lambda b: -b.y0)
    assert not key.overlaps(notes) and notes.y1 <= key.y0  # the questions under the legend
    assert notes.y0 >= 0 and notes.height > 8 * questions  # all of them in the picture, one a line
    for ax in fig.axes:
        assert not ax.get_tightbbox(renderer).overlaps(key)  # the maps (titles, scale bars) above the legend
        assert not ax.get_tightbbox(renderer).overlaps(notes)
    shown = cv2.imread(str(tmp_path / "route.png"))
    assert shown.shape[0] == round(fig.get_figheight() * fig.dpi)  # the file is the figure measured
