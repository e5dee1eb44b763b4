"""Reading map files as map_server does, and every bad input named by file and entry."""

import shutil

import cv2
import numpy as np
import pytest

from app.cli import main
from tests.conftest import data_set
from world.diagnostics import LoadError
from world.loader import load_building
from world.occupancy import FREE, OCCUPIED, UNKNOWN, read_map_yaml

SIM_3NE = data_set("utexas_gdc") / "maps" / "simulation" / "3ne"


def tiny_map(tmp_path, extra: str = "", pixels=None):
    image = np.array(pixels if pixels is not None else [[0, 50, 205, 254]], dtype=np.uint8)
    cv2.imwrite(str(tmp_path / "m.pgm"), image)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n" + extra)
    return tmp_path / "m.yaml"


def test_trinary_scale_raw_and_negate(tmp_path):
    grid, _ = read_map_yaml(tiny_map(tmp_path))
    assert grid.cells.tolist() == [[OCCUPIED, OCCUPIED, UNKNOWN, FREE]]
    grid, _ = read_map_yaml(tiny_map(tmp_path, "negate: 1\n"))
    assert grid.cells.tolist() == [[FREE, UNKNOWN, OCCUPIED, OCCUPIED]]  # 50/255 is not below free_thresh
    grid, _ = read_map_yaml(tiny_map(tmp_path, "mode: scale\n"))
    assert grid.cells[0, 0] == OCCUPIED and grid.cells[0, 3] == FREE and 0 < grid.cells[0, 2] < 100
    grid, _ = read_map_yaml(tiny_map(tmp_path, "mode: raw\n", [[0, 50, 100, 255]]))
    assert grid.cells.tolist() == [[0, 50, 100, 100]]
    assert grid.blocked.tolist() == [[False, True, True, True]]


def test_rows_count_from_the_bottom_like_ros(tmp_path):
    grid, _ = read_map_yaml(tiny_map(tmp_path, pixels=[[0, 0], [254, 254]]))  # top row occupied
    assert grid.cells[0].tolist() == [FREE, FREE] and grid.cells[1].tolist() == [OCCUPIED, OCCUPIED]
    assert grid.cell_of(1.1, 2.1) == (0, 0) and grid.centre_of(1, 1) == (1.75, 2.75)
    assert grid.is_free(1.2, 2.2) and not grid.is_free(1.2, 2.7) and not grid.is_free(0.0, 0.0)


@pytest.fixture
def floor_copy(tmp_path):
    target = tmp_path / "3ne"
    shutil.copytree(SIM_3NE, target)
    return target


def errors_of(path, capsys) -> str:
    assert main(["world", "info", str(path)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


@pytest.mark.data("utexas_gdc")
def test_missing_map_image(floor_copy, capsys):
    (floor_copy / "3ne.pgm").unlink()
    err = errors_of(floor_copy / "3ne.yaml", capsys)
    assert "3ne.yaml:1:8: map image not found" in err


@pytest.mark.data("utexas_gdc")
def test_wrong_keys_in_the_map_yaml(floor_copy, capsys):
    text = (floor_copy / "3ne.yaml").read_text().replace("resolution:", "resolutoin:")
    (floor_copy / "3ne.yaml").write_text(text)
    err = errors_of(floor_copy / "3ne.yaml", capsys)
    assert "unknown map key 'resolutoin' (did you mean 'resolution'?)" in err and "needs 'resolution'" in err


@pytest.mark.data("utexas_gdc")
def test_door_outside_the_map(floor_copy, capsys):
    text = (floor_copy / "doors.yaml").read_text()
    first = text.index("door_corner_pt_1: [")
    text = text[:first] + "door_corner_pt_1: [500.0, 500.0]" + text[text.index("]", first) + 1:]
    (floor_copy / "doors.yaml").write_text(text)
    err = errors_of(floor_copy / "3ne.yaml", capsys)
    assert "doors.yaml:" in err and "door_corner_pt_1 (500.00, 500.00) is outside the map" in err
    assert "door 'd3_" in err


@pytest.mark.data("utexas_gdc")
def test_unknown_location_in_connectivity(floor_copy, capsys):
    with open(floor_copy / "connectivity.yaml", "a") as f:
        f.write("l3_nowhere: [l3_500]\n")
    err = errors_of(floor_copy / "3ne.yaml", capsys)
    assert "connectivity.yaml:" in err and "unknown location 'l3_nowhere'" in err


def test_compact_format_errors(tmp_path, capsys):
    path = tmp_path / "b.yaml"
    path.write_text("""building: bad
floors:
  "1":
    rooms:
      a: {rect: [0, 0, 4, 4]}
      b: {rect: [4, 0, 8, 4]}
      c: {rect: [5, 5, 4, 9]}
    doors:
      d_ab: {between: [a, b], at: [4, 2]}
      d_far: {between: [a, b], at: [2, 2]}
      d_x: {between: [a, zz], at: [4, 1]}
people:
  pat: {office: q}
charger: {room: a, at: [6, 1, 0]}
""")
    with pytest.raises(LoadError) as err:
        load_building(path)
    text = str(err.value)
    assert "b.yaml:7:17: room 'c': rect must be [x0, y0, x1, y1] with x1 > x0, y1 > y0" in text
    assert "door 'd_far': (2.0, 2.0) is not on a wall shared by a and b" in text
    assert "door 'd_x': unknown room 'zz' on floor 1" in text
    assert "person 'pat': office must be a room" in text
    assert "charger: (6, 1) is not inside a" in text
    assert main(["world", "info", str(path)]) == 2


def test_not_a_building(tmp_path, capsys):
    (tmp_path / "x.yaml").write_text("hello: world\n")
    err = errors_of(tmp_path / "x.yaml", capsys)
    assert "not a building" in err


def test_world_info_json_and_render(tmp_path, capsys):
    assert main(["world", "info", "default", "--json"]) == 0
    import json

    info = json.loads(capsys.readouterr().out)
    assert {k: info[k] for k in ("floors", "locations", "doors", "objects", "elevators", "people")} == {
        "floors": 2, "locations": 24, "doors": 24, "objects": 6, "elevators": 1, "people": 5}
    assert info["floor_sizes"][0]["cells"] == [760, 340]
    out = tmp_path / "f2.png"
    assert main(["world", "render", "default", "--floor", "2", "-o", str(out)]) == 0
    image = cv2.imread(str(out))
    assert image is not None and image.shape[1] > 1000
    assert main(["world", "render", "default", "--floor", "7", "-o", str(out)]) == 2
