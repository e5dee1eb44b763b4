"""`bwi world check`: what a robot cannot do on a map and why, each problem with its file; the groups
`bwi world info` names; and where a robot nobody placed starts (Building.main_location)."""

import json
import shutil

import cv2
import numpy as np
import pytest
import yaml

from app.cli import main
from tests.conftest import data_set
from world.loader import load_building

MAPS = data_set("utexas_gdc") / "maps"
needs_data = pytest.mark.data("utexas_gdc")

# A corridor with the most doors, every one of them closed (and closed to the other corridor too), and a
# smaller corridor whose doors are open: the robot should start in the one it can drive out of.
WALLED_OFF = """\
building: walled_off
floors:
  "1":
    rooms:
      c_big: {rect: [0, 0, 20, 3], kind: corridor}
      r1: {rect: [0, 3, 4, 7], kind: office}
      r2: {rect: [4, 3, 8, 7], kind: office}
      r3: {rect: [8, 3, 12, 7], kind: office}
      r4: {rect: [12, 3, 16, 7], kind: office}
      c_small: {rect: [20, 0, 30, 3], kind: corridor}
      s1: {rect: [20, -4, 25, 0], kind: office}
      s2: {rect: [25, -4, 30, 0], kind: office}
      s3: {rect: [30, 0, 34, 3], kind: lab}
      lonely: {rect: [40, 0, 44, 3]}
    doors:
      d_r1: {between: [r1, c_big], at: [2, 3], open: false}
      d_r2: {between: [r2, c_big], at: [6, 3], open: false}
      d_r3: {between: [r3, c_big], at: [10, 3], open: false}
      d_r4: {between: [r4, c_big], at: [14, 3], open: false}
      d_cc: {between: [c_big, c_small], at: [20, 1.5], open: false}
      d_s1: {between: [s1, c_small], at: [22.5, 0]}
      d_s2: {between: [s2, c_small], at: [27.5, 0]}
      d_s3: {between: [s3, c_small], at: [30, 1.5]}
people:
  ann: {office: s1}
  ben: {office: c_small}
  cal: {office: r2}
"""


def _check(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["world", "check", *args])
    out, err = capsys.readouterr()
    return code, out, err


def _line_of(path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def test_the_start_is_the_corridor_the_robot_can_drive_out_of_not_the_one_walled_off_by_closed_doors(tmp_path):
    building = load_building(_write(tmp_path, "walled.yaml", WALLED_OFF))
    assert len(building.doors_of("c_big")) == 5 > len(building.doors_of("c_small")) == 4  # c_big: the most doors
    assert building.joined_groups()[0] == ["c_small", "s1", "s2", "s3"]
    assert building.main_location() == "c_small"


def test_check_names_closed_doors_islands_and_offices_with_their_lines(tmp_path, capsys):
    path = _write(tmp_path, "walled.yaml", WALLED_OFF)
    code, out, _ = _check(capsys, str(path))
    assert code == 0  # warnings only: the robot works on the rest
    assert (f"{path}:{_line_of(path, 'd_r1:')}:7: warning: c_big is joined to the rest only through d_r1, d_r2, "
            "d_r3, d_r4 and d_cc, closed by default (open: false)") in out
    assert "r2 (cal's office) is joined to the rest only through d_r2, closed by default (open: false)" in out
    assert (f"{path}:{_line_of(path, 'lonely:')}:7: warning: lonely: no door, corridor or elevator joins it to the "
            "rest; the nearest other location, s3, is 6.00 m from lonely") in out
    assert f"{path}:{_line_of(path, 'ben:')}:" in out and "ben's office c_small is a corridor, not a room" in out
    assert "d_r1 (between r1 and c_big) is closed by default (open: false)" in out
    # the island, 5 groups behind closed doors, the 5 doors, an office, and lonely's cells (none it can drive to)
    assert out.rstrip().endswith("walled_off: 0 error(s), 13 warning(s)")
    code, out, _ = _check(capsys, str(path), "--json")
    problems = json.loads(out)
    assert code == 0 and {p["kind"] for p in problems} == {"closed_off", "island", "door_closed", "office",
                                                        "location_out_of_reach"}
    island = next(p for p in problems if p["kind"] == "island")
    assert island["names"] == ["lonely"] and island["severity"] == "warning" and island["file"] == str(path)


def test_world_info_says_into_which_groups_the_building_falls(tmp_path, capsys):
    path = _write(tmp_path, "walled.yaml", WALLED_OFF)
    assert main(["world", "info", str(path), "--json"]) == 0
    groups = json.loads(capsys.readouterr().out)["groups"]
    assert groups[0] == {"locations": ["c_small", "s1", "s2", "s3"], "through": ["d_cc"]}
    assert {"locations": ["lonely"], "through": []} in groups and len(groups) == 7
    assert main(["world", "info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "7 groups of locations" in out and "nothing joins it to another\n      lonely" in out


def test_wrong_arguments_print_usage_and_exit_2(capsys):
    with pytest.raises(SystemExit) as done:
        main(["world", "check"])
    assert done.value.code == 2 and "usage: bwi world check" in capsys.readouterr().err
    code, out, err = _check(capsys, "no_such_building", "--json")
    assert code == 2 and "building not found" in err and json.loads(out)[0]["severity"] == "error"


def _write(folder, name: str, text: str):
    path = folder / name
    path.write_text(text)
    return path


def _broken_3ne(tmp_path):
    """GDC 3ne with a door moved into open space, an approach point put in a wall, a location shrunk
    away from the others it touched (3ne has no connectivity.yaml: its joins come from the polygons) and
    one drawn as wall."""
    folder = tmp_path / "3ne"
    shutil.copytree(MAPS / "real/3ne", folder)
    grid = load_building(MAPS / "real/3ne/3ne.yaml").floors["3ne"].grid
    metres = cv2.distanceTransform((~grid.blocked).view(np.uint8), cv2.DIST_L2, 5) * grid.resolution
    open_x, open_y = grid.centre_of(*np.unravel_index(int(metres.argmax()), metres.shape))
    assert metres.max() > 2.5  # open space, far from any wall
    doors = yaml.safe_load((folder / "doors.yaml").read_text())
    for door in doors:
        if door["name"] == "d3_508":
            door["door_corner_pt_1"] = [float(open_x) - 0.45, float(open_y)]
            door["door_corner_pt_2"] = [float(open_x) + 0.45, float(open_y)]
        if door["name"] == "d3_510":
            side = next(a for a in door["approach"] if a["from"] == "l3_510")
            walls = np.argwhere(grid.blocked)
            near = walls[np.argmin(np.hypot(*(walls - grid.cell_of(*side["point"][:2])).T))]
            side["point"][:2] = [float(v) for v in grid.centre_of(*near)]
            wall_cell = tuple(int(v) for v in near)
    (folder / "doors.yaml").write_text(yaml.safe_dump(doors, default_flow_style=None))
    locations = yaml.safe_load((folder / "locations.yaml").read_text())
    i = locations["locations"].index("l3_520")
    points = np.array(locations["polygons"][i], dtype=float).reshape(-1, 2)
    middle = points.mean(axis=0)
    locations["polygons"][i] = ((points - middle) * 0.7 + middle).ravel().tolist()
    (folder / "locations.yaml").write_text(yaml.safe_dump(locations, default_flow_style=None))
    # l3_504 drawn as wall all over (the image's row 0 is the map's top)
    floor = load_building(MAPS / "real/3ne/3ne.yaml").floors["3ne"]
    image = cv2.imread(str(folder / "3ne.pgm"), cv2.IMREAD_UNCHANGED)
    image[np.flipud(floor.labels == floor.location_names.index("l3_504"))] = 0
    cv2.imwrite(str(folder / "3ne.pgm"), image)
    return folder, wall_cell


@needs_data
def test_a_broken_floor_lists_each_problem_with_its_file_and_exits_2(tmp_path, capsys):
    folder, (row, col) = _broken_3ne(tmp_path)
    doors, locations = folder / "doors.yaml", folder / "locations.yaml"
    code, out, _ = _check(capsys, str(folder / "3ne.yaml"))
    assert code == 2, out
    lines = out.splitlines()
    off_wall = next(x for x in lines if "d3_508: its corners" in x)
    assert off_wall.startswith(f"{doors}:") and ": error: " in off_wall and "lie in open space" in off_wall
    assert "door_corner_pt_1" in doors.read_text().splitlines()[int(off_wall.split(":")[1]) - 1]
    in_wall = next(x for x in lines if "d3_510: the robot cannot drive to its side in l3_510" in x)
    assert in_wall.startswith(f"{doors}:") and f"cell (row {row}, col {col})" in in_wall
    assert "is wall or unknown on the map" in in_wall
    island = next(x for x in lines if x.split(": ", 2)[-1].startswith("l3_520: no door, corridor or elevator"))
    assert island.startswith(f"{locations}:") and ": warning: " in island
    no_floor = next(x for x in lines if "l3_504 has no free cell" in x)
    assert no_floor.startswith(f"{locations}:") and ": error: " in no_floor
    assert lines[0] == off_wall and lines[1] == no_floor  # errors first
    problems = json.loads(_check(capsys, str(folder / "3ne.yaml"), "--json")[1])
    assert {"door_off_wall", "no_free_cell", "door_side", "island", "door_closed", "closed_off"} <= \
        {p["kind"] for p in problems}
    assert all(p["file"] in (str(doors), str(locations)) and p["line"] > 0 for p in problems)


@needs_data
def test_a_person_whose_office_is_no_location_is_the_loaders_error_and_a_cab_a_warning(tmp_path, capsys):
    people = _write(tmp_path, "people.yaml", "people:\n  zoe: {office: l3_999}\n")
    code, out, err = _check(capsys, str(MAPS / "real/3ne/3ne.yaml"), "--people", str(people), "--json")
    assert code == 2 and f"{people}:2:8: person 'zoe': office must be a room" in err
    [problem] = json.loads(out)
    assert problem["message"].startswith("person 'zoe': office must be a room (did you mean 'l3_520'")
    assert (problem["kind"], problem["severity"], problem["file"], problem["line"]) == ("file", "error", str(people), 2)
    people.write_text("people:\n  zoe: {office: l3_elev_east}\n")
    code, out, _ = _check(capsys, str(MAPS / "real/3ne/3ne.yaml"), "--people", str(people))
    assert code == 0 and f"{people}:2:17: warning: zoe's office l3_elev_east is an elevator cab, not a room" in out


FLOORS = {  # what `bwi world check` says of each floor of the data set, in the fewest words that pin it
    "real/3/3.yaml": ["l3_402 is joined to the rest only through d3_402, drawn closed on the map",
                      "d3_400 (between l3_400 and l3_300) is drawn closed on the map",
                      "d3_710a3: the robot cannot drive to its side in l3_710", "3: 0 error(s), 18 warning(s)"],
    "real/3ne/3ne.yaml": ["l3_518: no door, corridor or elevator joins it to the rest; the nearest other location, "
                          "l3_516, is 0.05 m from l3_518", "3ne: 0 error(s), 11 warning(s)"],
    "simulation/3ne/3ne.yaml": ["connectivity.yaml:22:18: warning: l3_432 and l3_436 are listed as joined",
                                "3ne: 0 error(s), 4 warning(s)"],
    "simulation/multimap/combined.yaml": ["l3_434: no door, corridor or elevator joins it to the rest",
                                          "combined: 0 error(s), 1 warning(s)"],
}


@needs_data
@pytest.mark.parametrize("floor", sorted(FLOORS))
def test_each_floor_of_the_data_set_checks_with_warnings_only(floor, capsys):
    code, out, _ = _check(capsys, str(MAPS / floor))
    assert code == 0
    for said in FLOORS[floor]:
        assert said in out, out


def test_the_default_building_checks_with_its_closed_doors_named(capsys):
    code, out, _ = _check(capsys, "default")
    assert code == 0
    assert "l2_201 (carol's office) is joined to the rest only through d2_201, closed by default" in out
    assert out.rstrip().endswith("bwi_default: 0 error(s), 3 warning(s)")
